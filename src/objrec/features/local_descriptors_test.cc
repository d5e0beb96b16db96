#include "objrec/features/local_descriptors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "objrec/core/error.h"
#include "objrec/features/dense_keypoints.h"

namespace objrec {
namespace {

// A colourful object: saturated discs of several hues on black.
cv::Mat ColourfulImage() {
  cv::Mat image(120, 120, CV_8UC3, cv::Scalar::all(0));
  cv::RNG rng(3);
  for (int i = 0; i < 40; ++i) {
    cv::Mat hsv(1, 1, CV_8UC3,
                cv::Scalar(rng.uniform(0, 180), rng.uniform(150, 256), 230));
    cv::Mat bgr;
    cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
    const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
    cv::circle(image, {rng.uniform(15, 105), rng.uniform(15, 105)},
               rng.uniform(6, 20), cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
  }
  return image;
}

std::vector<cv::KeyPoint> Keypoints(const cv::Mat& image) {
  cv::Mat mask(image.size(), CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(10, 10, 100, 100)).setTo(255);
  std::vector<cv::KeyPoint> kps = DenseGridKeypoints(mask, {});
  OrientKeypoints(KeypointOrientation::kRadial, cv::Mat(),
                  ComputeMaskGeometry(mask), kps);
  return kps;
}

TEST(LocalDescriptorsTest, LengthsAndNames) {
  const cv::Mat image = ColourfulImage();
  const auto kps = Keypoints(image);
  for (auto type :
       {DescriptorType::kGray, DescriptorType::kHsv, DescriptorType::kOpponent,
        DescriptorType::kLab, DescriptorType::kCyColor}) {
    const cv::Mat d = ComputeDescriptors(image, kps, type);
    EXPECT_EQ(d.rows, static_cast<int>(kps.size()));
    EXPECT_EQ(d.cols, DescriptorLength(type));
    EXPECT_EQ(d.type(), CV_32FC1);
    EXPECT_EQ(ParseDescriptorType(DescriptorTypeName(type)), type);
  }
  EXPECT_THROW(ParseDescriptorType("rgb"), Error);
}

TEST(LocalDescriptorsTest, RootSiftBlocksHaveNorm512AndHellingerDistance) {
  cv::Mat d(2, 256, CV_32FC1, cv::Scalar(0));
  cv::RNG rng(3);
  rng.fill(d.row(0), cv::RNG::UNIFORM, 0, 200);
  rng.fill(d.row(1).colRange(0, 128), cv::RNG::UNIFORM, 0, 200);
  const cv::Mat original = d.clone();
  ApplyRootSift(d);
  for (int b = 0; b < 256; b += 128)
    EXPECT_NEAR(cv::norm(d.row(0).colRange(b, b + 128)), 512.0, 1e-3);
  // An all-zero block stays zero.
  EXPECT_EQ(cv::norm(d.row(1).colRange(128, 256)), 0.0);
  // Squared L2 between RootSIFT blocks = 2 * 512^2 * (1 - sum sqrt(p q)),
  // the Hellinger form, with p, q the L1-normalised originals.
  const cv::Mat p = original.row(0).colRange(0, 128) /
                    cv::sum(original.row(0).colRange(0, 128))[0];
  const cv::Mat q = original.row(1).colRange(0, 128) /
                    cv::sum(original.row(1).colRange(0, 128))[0];
  cv::Mat pq;
  cv::sqrt(p.mul(q), pq);
  const double expected = 2.0 * 512.0 * 512.0 * (1.0 - cv::sum(pq)[0]);
  const double distance = cv::norm(d.row(0).colRange(0, 128),
                                   d.row(1).colRange(0, 128), cv::NORM_L2SQR);
  EXPECT_NEAR(distance, expected, 1e-3 * expected);
  cv::Mat wrong(1, 100, CV_32FC1);
  EXPECT_THROW(ApplyRootSift(wrong), Error);
}

TEST(LocalDescriptorsTest, OpponentChannelsFollowVanDeSande) {
  // B = 20, G = 100, R = 200.
  const cv::Mat pixel(1, 1, CV_8UC3, cv::Scalar(20, 100, 200));
  const std::vector<cv::Mat> o = SiftChannels(pixel, DescriptorType::kOpponent);
  ASSERT_EQ(o.size(), 3u);
  // O1 = (R-G)/sqrt2 mapped by 127.5 + O1 / sqrt2; O2 = (R+G-2B)/sqrt6 by
  // 127.5 + O2 * sqrt6 / 4; O3 = (R+G+B)/sqrt3 by O3 / sqrt3.
  EXPECT_EQ(o[0].at<uint8_t>(0, 0), 178);  // 127.5 + 50
  EXPECT_EQ(o[1].at<uint8_t>(0, 0), 192);  // 127.5 + 65
  EXPECT_EQ(o[2].at<uint8_t>(0, 0), 107);  // 320 / 3
}

TEST(LocalDescriptorsTest, CyColorMovesWithHueNotWithBrightness) {
  const cv::Mat image = ColourfulImage();
  const auto kps = Keypoints(image);
  const cv::Mat base = CyColorDescriptors(image, kps);

  // Value scaled by 0.6: H and S are unchanged up to 8-bit rounding.
  cv::Mat darker;
  image.convertTo(darker, CV_8UC3, 0.6);
  const cv::Mat dark = CyColorDescriptors(darker, kps);
  // Hue shifted by 60 degrees.
  cv::Mat hsv;
  cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);
  for (int y = 0; y < hsv.rows; ++y)
    for (int x = 0; x < hsv.cols; ++x) {
      auto& p = hsv.at<cv::Vec3b>(y, x);
      p[0] = static_cast<uint8_t>((p[0] + 30) % 180);
    }
  cv::Mat shifted_bgr;
  cv::cvtColor(hsv, shifted_bgr, cv::COLOR_HSV2BGR);
  const cv::Mat shifted = CyColorDescriptors(shifted_bgr, kps);

  double max_dark = 0, mean_shift = 0;
  int coloured = 0;
  for (int i = 0; i < base.rows; ++i) {
    max_dark =
        std::max(max_dark, cv::norm(base.row(i), dark.row(i), cv::NORM_INF));
    // Only keypoints on colour (the black background has no hue).
    if (base.at<float>(i, 2) < 0.5f) continue;
    const double a = std::atan2(base.at<float>(i, 0), base.at<float>(i, 1));
    const double b =
        std::atan2(shifted.at<float>(i, 0), shifted.at<float>(i, 1));
    double d = std::abs(a - b) * 180 / CV_PI;
    mean_shift += std::min(d, 360 - d);
    ++coloured;
  }
  ASSERT_GT(coloured, 50);
  mean_shift /= coloured;
  // 8-bit rounding of a colour with value >= 0.6 * 150 moves its hue by at
  // most about 0.5 / 90 of 60 degrees and its saturation by about 0.01.
  EXPECT_LT(max_dark, 0.03);
  // The mean hue of a keypoint moves by the shift (up to mixing of hues
  // in the disc of one keypoint and 8-bit rounding).
  EXPECT_NEAR(mean_shift, 60.0, 3.0);
}

// With SiftScale::kOctave OpenCV's SIFT builds as many octaves as the
// largest keypoint's, halving the image each time: a keypoint larger than a
// thin crop's narrow side asked for an image 0 pixels wide and failed in
// cv::resize (found with augmented copies squashed to a tenth of their
// width). Such a keypoint is described at the crop's top octave instead.
// Tiny images and keypoints below a pixel made OpenCV 4.6 write past a
// buffer (heap corruption: a 3 x 3 image, at either scale); they are padded
// and enlarged (before, glibc aborted this test: "double free or corruption").
TEST(LocalDescriptorsTest, ThinAndTinyCropsAndKeypointsAreDescribedSafely) {
  for (const cv::Size size :
       {cv::Size(9, 120), cv::Size(120, 9), cv::Size(1, 40), cv::Size(3, 3),
        cv::Size(1, 1), cv::Size(20, 20)}) {
    cv::Mat image(size, CV_8UC3);
    cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(255));
    std::vector<cv::KeyPoint> kps;
    for (float diameter : {0.3f, 0.9f, 4.0f, 30.0f, 100.0f, 400.0f})
      kps.emplace_back(cv::Point2f(size.width / 2.0f, size.height / 2.0f),
                       diameter, 0.0f);
    for (const auto& [type, scale] :
         {std::pair(DescriptorType::kGray, SiftScale::kOctave),
          std::pair(DescriptorType::kHsv, SiftScale::kOctave),
          std::pair(DescriptorType::kGray, SiftScale::kFullResolution)}) {
      cv::Mat out;
      ASSERT_NO_THROW(out = ComputeDescriptors(image, kps, type, scale))
          << size << " " << DescriptorTypeName(type);
      EXPECT_EQ(out.rows, static_cast<int>(kps.size()));
      EXPECT_TRUE(cv::checkRange(out));
    }
  }
  // Octaves the image has stay as they were. 120 x 120 has octaves 0 to 4
  // (octave 5 would be 3 x 3, a diagonal of 4); beyond, octave 4's layer 2.
  EXPECT_EQ(SiftOctaveCode(30.0f), 3 | (1 << 8));  // 3.2 * 2^(3 + 1/3) = 32.
  EXPECT_EQ(SiftOctaveCode(30.0f, {120, 120}), 3 | (1 << 8));
  EXPECT_EQ(SiftOctaveCode(100.0f), 5);  // 3.2 * 2^5 = 102.4.
  EXPECT_EQ(SiftOctaveCode(100.0f, {120, 120}), 4 | (2 << 8));
  EXPECT_EQ(SiftOctaveCode(400.0f), 7);
  // 9 x 120: octave 3 is 1 x 15, octave 4 would be 0 pixels wide.
  EXPECT_EQ(SiftOctaveCode(400.0f, {9, 120}), 3 | (2 << 8));
  EXPECT_EQ(SiftOctaveCode(400.0f, {1, 1}), 0 | (2 << 8));
  EXPECT_EQ(SiftOctaveCode(4.0f, {1, 1}), 0 | (1 << 8));
}

}  // namespace
}  // namespace objrec
