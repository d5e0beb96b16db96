#include "objrec/features/dense_keypoints.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <set>

#include "objrec/core/error.h"

namespace objrec {
namespace {

cv::Mat RectMask(cv::Size image, cv::Rect rect) {
  cv::Mat mask(image, CV_8UC1, cv::Scalar(0));
  mask(rect).setTo(255);
  return mask;
}

TEST(DenseKeypointsTest, GridAndSizesFollowPaperFormulas) {
  const cv::Rect rect(30, 20, 141, 101);
  const cv::Mat mask = RectMask({220, 160}, rect);
  const DenseGridOptions options;
  const MaskGeometry geometry = ComputeMaskGeometry(mask);
  EXPECT_EQ(geometry.bbox, rect);
  const double diagonal = std::hypot(141.0, 101.0);
  EXPECT_DOUBLE_EQ(geometry.diagonal, diagonal);
  EXPECT_NEAR(geometry.centre.x, 30 + 70.0, 1e-9);
  EXPECT_NEAR(geometry.centre.y, 20 + 50.0, 1e-9);

  const std::vector<cv::KeyPoint> kps = DenseGridKeypoints(mask, options);
  ASSERT_EQ(kps.size() % 4, 0u);
  const double step = diagonal / 14.0;
  std::set<long> xs, ys;
  for (size_t i = 0; i < kps.size(); ++i) {
    const int l = static_cast<int>(i % 4);
    EXPECT_NEAR(kps[i].size, diagonal / 80.0 * std::pow(2.5, l), 1e-4);
    EXPECT_EQ(kps[i].pt, kps[i - l].pt);
    // On the lattice centre + (i, j) * step.
    const double gi = (kps[i].pt.x - geometry.centre.x) / step;
    const double gj = (kps[i].pt.y - geometry.centre.y) / step;
    EXPECT_NEAR(gi, std::round(gi), 1e-4);
    EXPECT_NEAR(gj, std::round(gj), 1e-4);
    xs.insert(std::lround(gi));
    ys.insert(std::lround(gj));
    EXPECT_TRUE(rect.contains(
        cv::Point(std::lround(kps[i].pt.x), std::lround(kps[i].pt.y))));
  }
  // Step 173.4 / 14 = 12.39 px from the centre (100, 70): x = 100 + 12.39 i
  // stays in the box's pixels 30..170 for i = -5..5, y = 70 + 12.39 j in
  // 20..120 for j = -4..4 (the last ones round to the box's edge rows).
  EXPECT_EQ(xs.size(), 11u);
  EXPECT_EQ(ys.size(), 9u);
  EXPECT_EQ(kps.size(), 11u * 9u * 4u);
}

// The moment diagonal equals the box diagonal of an upright rectangle and
// does not change when the rectangle turns (up to 2% from rasterising the
// turned polygon, measured 1.05%); the box diagonal does.
TEST(DenseKeypointsTest, MomentDiagonalIsRotationInvariant) {
  const MaskGeometry upright =
      ComputeMaskGeometry(RectMask({300, 300}, {80, 100, 141, 101}));
  EXPECT_NEAR(upright.moment_diagonal, upright.diagonal,
              0.01 * upright.diagonal);
  cv::Mat turned(300, 300, CV_8UC1, cv::Scalar(0));
  const cv::RotatedRect box({150, 150}, {141, 101}, 45);
  cv::Point2f corners[4];
  box.points(corners);
  std::vector<cv::Point> polygon(corners, corners + 4);
  cv::fillConvexPoly(turned, polygon, cv::Scalar(255));
  const MaskGeometry rotated = ComputeMaskGeometry(turned);
  EXPECT_NEAR(rotated.moment_diagonal, upright.moment_diagonal,
              0.02 * upright.moment_diagonal);
  EXPECT_GT(rotated.diagonal, 1.2 * upright.diagonal);
  DenseGridOptions options;
  options.size_reference = SizeReference::kMoments;
  const std::vector<cv::KeyPoint> kps = DenseGridKeypoints(turned, options);
  ASSERT_FALSE(kps.empty());
  EXPECT_NEAR(kps[0].size, rotated.moment_diagonal / 80.0, 1e-3);
}

TEST(MaskRowBandsTest, BandsHoldEqualPixelCountsOfWholeRows) {
  // Rows 2-7 of 10 are object: three bands of two rows each, the empty rows
  // above in the first band, those below in none.
  cv::Mat mask = cv::Mat::zeros(10, 5, CV_8UC1);
  mask.rowRange(2, 8) = 255;
  EXPECT_EQ(MaskRowBands(mask, 3), (std::vector<int>{0, 4, 6, 8}));
  EXPECT_EQ(MaskRowBands(mask, 1), (std::vector<int>{0, 8}));
  // A wider row weighs more: it fills the first band alone.
  cv::Mat uneven = cv::Mat::zeros(4, 10, CV_8UC1);
  uneven.row(0) = 255;
  uneven(cv::Rect(0, 1, 2, 3)) = 255;
  EXPECT_EQ(MaskRowBands(uneven, 2), (std::vector<int>{0, 1, 4}));
  // Two rows cannot fill four bands; an empty mask fills none.
  cv::Mat thin = cv::Mat::zeros(10, 5, CV_8UC1);
  thin.rowRange(3, 5) = 255;
  EXPECT_EQ(MaskRowBands(thin, 4), (std::vector<int>{0, 4, 4, 5, 5}));
  EXPECT_EQ(MaskRowBands(cv::Mat::zeros(6, 3, CV_8UC1), 2),
            (std::vector<int>{0, 0, 0}));
  EXPECT_THROW(MaskRowBands(mask, 0), Error);
}

TEST(DenseKeypointsTest, OptionsAreChecked) {
  DenseGridOptions options;
  options.d_step = 0;
  EXPECT_THROW(options.Check(), Error);
  // Values that would make the grid endless or absurd.
  for (double d_step : {std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::quiet_NaN(), 1e9, 0.5}) {
    options = DenseGridOptions();
    options.d_step = d_step;
    EXPECT_THROW(options.Check(), Error) << d_step;
  }
  options = DenseGridOptions();
  options.size_factor = std::numeric_limits<double>::infinity();
  EXPECT_THROW(options.Check(), Error);
  options = DenseGridOptions();
  options.d_step = 200;
  EXPECT_NO_THROW(options.Check());
  options = DenseGridOptions();
  options.num_sizes = 0;
  EXPECT_THROW(options.Check(), Error);
  // Sizes each in range whose largest keypoint would dwarf the object.
  options = DenseGridOptions();
  options.size_divisor = 1e-6;
  EXPECT_THROW(options.Check(), Error);
  options = DenseGridOptions();
  options.size_factor = 16;
  options.num_sizes = 16;
  EXPECT_THROW(options.Check(), Error);
  options.size_divisor = 10000;  // 16^15 / 1e4 is still far too large.
  EXPECT_THROW(options.Check(), Error);
  options = DenseGridOptions();
  options.num_sizes = 1;
  options.size_divisor = 0.25;  // One keypoint of 4 D: the largest allowed.
  EXPECT_NO_THROW(options.Check());
  EXPECT_TRUE(
      DenseGridKeypoints(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), {}).empty());
  EXPECT_THROW(ParseKeypointOrientation("diagonal"), Error);
  EXPECT_EQ(ParseKeypointOrientation("radial"), KeypointOrientation::kRadial);
}

TEST(DenseKeypointsTest, RadialPointsAwayFromCentre) {
  cv::Mat mask(200, 200, CV_8UC1, cv::Scalar(0));
  cv::ellipse(mask, {95, 110}, {70, 40}, 30, 0, 360, cv::Scalar(255),
              cv::FILLED);
  const MaskGeometry geometry = ComputeMaskGeometry(mask);
  std::vector<cv::KeyPoint> kps = DenseGridKeypoints(mask, {});
  ASSERT_GT(kps.size(), 100u);
  OrientKeypoints(KeypointOrientation::kRadial, cv::Mat(), geometry, kps);
  int checked = 0;
  for (const cv::KeyPoint& kp : kps) {
    const cv::Point2d away(kp.pt.x - geometry.centre.x,
                           kp.pt.y - geometry.centre.y);
    const double r = std::hypot(away.x, away.y);
    if (r < 1e-6) continue;
    const double a = kp.angle * CV_PI / 180.0;
    EXPECT_GE(kp.angle, 0.0f);
    EXPECT_LT(kp.angle, 360.0f);
    EXPECT_NEAR((std::cos(a) * away.x + std::sin(a) * away.y) / r, 1.0, 1e-6);
    ++checked;
  }
  EXPECT_GT(checked, 100);
  // Convention: right of the centre 0, below 90, left 180, above 270.
  EXPECT_FLOAT_EQ(RadialAngleDeg({10, 10}, {20, 10}), 0.0f);
  EXPECT_FLOAT_EQ(RadialAngleDeg({10, 10}, {10, 20}), 90.0f);
  EXPECT_FLOAT_EQ(RadialAngleDeg({10, 10}, {0, 10}), 180.0f);
  EXPECT_FLOAT_EQ(RadialAngleDeg({10, 10}, {10, 0}), 270.0f);
  OrientKeypoints(KeypointOrientation::kFixed, cv::Mat(), geometry, kps);
  for (const cv::KeyPoint& kp : kps) EXPECT_EQ(kp.angle, 270.0f);
}

double AngleDifference(double a, double b) {
  double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

// On a linear ramp the dominant gradient is the ramp's direction everywhere.
TEST(DenseKeypointsTest, LocalOrientationFollowsGradient) {
  for (double phi : {0.0, 37.0, 123.0, 250.0, 301.0}) {
    cv::Mat ramp(160, 160, CV_32FC1);
    const double c = std::cos(phi * CV_PI / 180),
                 s = std::sin(phi * CV_PI / 180);
    for (int y = 0; y < ramp.rows; ++y)
      for (int x = 0; x < ramp.cols; ++x)
        ramp.at<float>(y, x) = float(x * c + y * s);
    std::vector<cv::KeyPoint> kps;
    for (float size : {2.0f, 5.0f, 12.0f})
      kps.emplace_back(cv::Point2f(80, 80), size, 0.0f);
    const std::vector<float> angles = LocalOrientationsDeg(ramp, kps);
    for (float angle : angles)
      EXPECT_LT(AngleDifference(angle, phi), 1.0) << phi;
  }
}

// Local orientations turn with the image: rotating a textured image by 37
// degrees counter-clockwise on screen subtracts 37 from OpenCV's clockwise
// angle at the corresponding point.
TEST(DenseKeypointsTest, LocalOrientationRotatesWithImage) {
  cv::Mat image(241, 241, CV_8UC1, cv::Scalar(0));
  cv::RNG rng(7);
  for (int i = 0; i < 60; ++i)
    cv::circle(image, {rng.uniform(40, 200), rng.uniform(40, 200)},
               rng.uniform(3, 15), cv::Scalar(rng.uniform(40, 255)), cv::FILLED,
               cv::LINE_AA);
  const double rotation = 37.0;
  const cv::Point2f centre(120, 120);
  const cv::Mat m = cv::getRotationMatrix2D(centre, rotation, 1.0);
  cv::Mat rotated;
  cv::warpAffine(image, rotated, m, image.size(), cv::INTER_LINEAR);
  std::vector<cv::KeyPoint> kps, rotated_kps;
  for (int y = 90; y <= 150; y += 12) {
    for (int x = 90; x <= 150; x += 12) {
      const cv::Point2f p(x, y);
      const cv::Point2f q(
          m.at<double>(0, 0) * x + m.at<double>(0, 1) * y + m.at<double>(0, 2),
          m.at<double>(1, 0) * x + m.at<double>(1, 1) * y + m.at<double>(1, 2));
      kps.emplace_back(p, 8.0f, 0.0f);
      rotated_kps.emplace_back(q, 8.0f, 0.0f);
    }
  }
  const std::vector<float> a = LocalOrientationsDeg(image, kps);
  const std::vector<float> b = LocalOrientationsDeg(rotated, rotated_kps);
  int close = 0;
  for (size_t i = 0; i < a.size(); ++i)
    close += AngleDifference(b[i], a[i] - rotation) < 10.0;
  // A few keypoints have two near-equal peaks and may flip between them.
  EXPECT_GE(close, static_cast<int>(0.85 * a.size()));
}

}  // namespace
}  // namespace objrec
