#include "objrec/features/local_descriptors.h"

#include <algorithm>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "objrec/core/error.h"

namespace objrec {

std::string DescriptorTypeName(DescriptorType type) {
  switch (type) {
    case DescriptorType::kGray:
      return "gray";
    case DescriptorType::kHsv:
      return "hsv";
    case DescriptorType::kOpponent:
      return "opponent";
    case DescriptorType::kLab:
      return "lab";
    case DescriptorType::kCyColor:
      return "cycolor";
  }
  return "?";
}

DescriptorType ParseDescriptorType(const std::string& name) {
  for (auto t :
       {DescriptorType::kGray, DescriptorType::kHsv, DescriptorType::kOpponent,
        DescriptorType::kLab, DescriptorType::kCyColor}) {
    if (DescriptorTypeName(t) == name) return t;
  }
  throw Error("unknown descriptor '" + name +
              "' (valid: gray, hsv, opponent, lab, cycolor)");
}

int DescriptorLength(DescriptorType type) {
  switch (type) {
    case DescriptorType::kGray:
      return 128;
    case DescriptorType::kCyColor:
      return 3;
    default:
      return 3 * 128;
  }
}

std::vector<cv::Mat> SiftChannels(const cv::Mat& bgr, DescriptorType type) {
  OBJREC_CHECK(bgr.type() == CV_8UC3, "SiftChannels needs a CV_8UC3 BGR image");
  std::vector<cv::Mat> channels;
  switch (type) {
    case DescriptorType::kGray: {
      cv::Mat gray;
      cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
      channels.push_back(gray);
      break;
    }
    case DescriptorType::kHsv: {
      cv::Mat hsv;
      cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV_FULL);
      cv::split(hsv, channels);
      break;
    }
    case DescriptorType::kLab: {
      cv::Mat lab;
      cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);
      cv::split(lab, channels);
      break;
    }
    case DescriptorType::kOpponent: {
      cv::Mat o1(bgr.size(), CV_8UC1), o2(bgr.size(), CV_8UC1),
          o3(bgr.size(), CV_8UC1);
      // (R-G)/sqrt2 spans +-255/sqrt2, (R+G-2B)/sqrt6 spans +-510/sqrt6 and
      // (R+G+B)/sqrt3 spans [0, 765/sqrt3]; each range maps onto 0..255, which
      // only rescales SIFT's gradients (the descriptor is normalised).
      for (int y = 0; y < bgr.rows; ++y) {
        const cv::Vec3b* in = bgr.ptr<cv::Vec3b>(y);
        uint8_t* p1 = o1.ptr<uint8_t>(y);
        uint8_t* p2 = o2.ptr<uint8_t>(y);
        uint8_t* p3 = o3.ptr<uint8_t>(y);
        for (int x = 0; x < bgr.cols; ++x) {
          const double b = in[x][0], g = in[x][1], r = in[x][2];
          p1[x] = cv::saturate_cast<uint8_t>(127.5 + (r - g) / 2.0);
          p2[x] = cv::saturate_cast<uint8_t>(127.5 + (r + g - 2.0 * b) / 4.0);
          p3[x] = cv::saturate_cast<uint8_t>((r + g + b) / 3.0);
        }
      }
      channels = {o1, o2, o3};
      break;
    }
    case DescriptorType::kCyColor:
      throw Error("CyColor is not a SIFT descriptor");
  }
  return channels;
}

cv::Mat CyColorDescriptors(const cv::Mat& bgr,
                           const std::vector<cv::KeyPoint>& keypoints) {
  OBJREC_CHECK(bgr.type() == CV_8UC3,
               "CyColorDescriptors needs a CV_8UC3 BGR image");
  cv::Mat bgr_float, hsv;
  bgr.convertTo(bgr_float, CV_32FC3, 1.0 / 255.0);
  // Float HSV: H in degrees [0, 360), S in [0, 1], exact functions of the
  // colour ratios (no 8-bit quantisation of H and S).
  cv::cvtColor(bgr_float, hsv, cv::COLOR_BGR2HSV);
  cv::Mat out(static_cast<int>(keypoints.size()), 3, CV_32FC1);
  for (size_t k = 0; k < keypoints.size(); ++k) {
    const cv::KeyPoint& kp = keypoints[k];
    const double radius = kp.size / 2.0;
    const int x0 = static_cast<int>(std::floor(kp.pt.x - radius));
    const int x1 = static_cast<int>(std::ceil(kp.pt.x + radius));
    const int y0 = static_cast<int>(std::floor(kp.pt.y - radius));
    const int y1 = static_cast<int>(std::ceil(kp.pt.y + radius));
    double sum_sin = 0, sum_cos = 0, sum_s = 0;
    int count = 0;
    auto add = [&](int x, int y) {
      const cv::Vec3f& p = hsv.at<cv::Vec3f>(y, x);
      const double h = p[0] * CV_PI / 180.0;  // 2 pi H with H in [0, 1].
      sum_sin += std::sin(h);
      sum_cos += std::cos(h);
      sum_s += p[1];
      ++count;
    };
    for (int y = std::max(0, y0); y <= std::min(hsv.rows - 1, y1); ++y) {
      for (int x = std::max(0, x0); x <= std::min(hsv.cols - 1, x1); ++x) {
        const double dx = x - kp.pt.x, dy = y - kp.pt.y;
        if (dx * dx + dy * dy <= radius * radius) add(x, y);
      }
    }
    if (count == 0) {
      const int x =
          std::clamp(static_cast<int>(std::lround(kp.pt.x)), 0, hsv.cols - 1);
      const int y =
          std::clamp(static_cast<int>(std::lround(kp.pt.y)), 0, hsv.rows - 1);
      add(x, y);
    }
    float* row = out.ptr<float>(static_cast<int>(k));
    row[0] = static_cast<float>(sum_sin / count);
    row[1] = static_cast<float>(sum_cos / count);
    row[2] = static_cast<float>(sum_s / count);
  }
  return out;
}

namespace {

// Whether OpenCV 4.6's SIFT describes keypoints safely in an image of w x h
// pixels (an octave image of it): not empty, and a diagonal of at least
// kMinSiftDiagonalPx (its window radius is clipped to the diagonal).
bool SiftCanDescribeIn(int w, int h) {
  return w >= 1 && h >= 1 &&
         std::hypot(double(w), double(h)) >= kMinSiftDiagonalPx;
}

}  // namespace

int SiftOctaveCode(float size, cv::Size image) {
  // SIFT's detector gives a keypoint of octave o and layer l (3 layers per
  // octave, base sigma 1.6) the diameter 2 * 1.6 * 2^(o + l / 3).
  const double exponent = std::log2(std::max(1e-6, size / 3.2));
  int octave = static_cast<int>(std::floor(exponent));
  int layer = static_cast<int>(std::lround((exponent - octave) * 3.0));
  if (layer == 3) {
    ++octave;
    layer = 0;
  }
  if (octave < 0) octave = layer = 0;
  if (image.empty()) return (octave & 255) | (layer << 8);
  // Octave o's image is image / 2^o pixels (rounded down at each halving).
  int top = 0;
  while (top < 30 &&
         SiftCanDescribeIn(image.width >> (top + 1), image.height >> (top + 1)))
    ++top;
  if (octave > top) {
    octave = top;
    layer = 2;
  }
  return (octave & 255) | (layer << 8);
}

cv::Mat ComputeDescriptors(const cv::Mat& bgr,
                           const std::vector<cv::KeyPoint>& keypoints,
                           DescriptorType type, SiftScale scale) {
  if (type == DescriptorType::kCyColor)
    return CyColorDescriptors(bgr, keypoints);
  const int n = static_cast<int>(keypoints.size());
  cv::Mat out(n, DescriptorLength(type), CV_32FC1);
  if (n == 0) return out;
  std::vector<cv::Mat> channels = SiftChannels(bgr, type);
  // OpenCV 4.6 writes past a buffer for an image of a diagonal below
  // kMinSiftDiagonalPx: such an image gets black rows and columns on the
  // right and bottom (the keypoints' coordinates stay).
  const cv::Size padded(std::max(bgr.cols, kMinSiftDiagonalPx),
                        std::max(bgr.rows, kMinSiftDiagonalPx));
  if (!SiftCanDescribeIn(bgr.cols, bgr.rows))
    for (cv::Mat& channel : channels)
      cv::copyMakeBorder(channel, channel, 0, padded.height - bgr.rows, 0,
                         padded.width - bgr.cols, cv::BORDER_CONSTANT, 0);
  // A new SIFT object per call keeps this function thread-safe.
  cv::Ptr<cv::SIFT> sift = cv::SIFT::create();
  std::vector<cv::KeyPoint> at_scale = keypoints;
  for (cv::KeyPoint& kp : at_scale) {
    // So it does for a keypoint below kMinSiftKeypointPx (at octave 0 under
    // either scale): it is described at that size.
    kp.size = std::max(kp.size, kMinSiftKeypointPx);
    kp.octave = scale == SiftScale::kOctave
                    ? SiftOctaveCode(kp.size, channels[0].size())
                    : 0;
  }
  for (size_t c = 0; c < channels.size(); ++c) {
    std::vector<cv::KeyPoint> kps = at_scale;
    cv::Mat descriptors;
    sift->compute(channels[c], kps, descriptors);
    if (descriptors.rows != n)
      throw Error("SIFT returned " + std::to_string(descriptors.rows) +
                  " descriptors for " + std::to_string(n) + " keypoints");
    descriptors.convertTo(
        out.colRange(static_cast<int>(c) * 128, static_cast<int>(c + 1) * 128),
        CV_32F);
  }
  return out;
}

void ApplyRootSift(cv::Mat& descriptors) {
  OBJREC_CHECK(descriptors.empty() || (descriptors.type() == CV_32FC1 &&
                                       descriptors.cols % 128 == 0),
               "RootSIFT needs CV_32FC1 rows of 128-value blocks");
  for (int i = 0; i < descriptors.rows; ++i) {
    float* row = descriptors.ptr<float>(i);
    for (int b = 0; b < descriptors.cols; b += 128) {
      double sum = 0;
      for (int j = 0; j < 128; ++j) sum += std::abs(row[b + j]);
      if (sum <= 0) continue;
      for (int j = 0; j < 128; ++j)
        row[b + j] =
            static_cast<float>(512.0 * std::sqrt(std::abs(row[b + j]) / sum));
    }
  }
}

}  // namespace objrec
