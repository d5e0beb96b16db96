#include "objrec/features/dense_keypoints.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "objrec/core/error.h"

namespace objrec {
namespace {

constexpr int kOrientationBins = 36;

float WrapDegrees(double angle) {
  double a = std::fmod(angle, 360.0);
  if (a < 0) a += 360.0;
  // Values just below 360 round to 360.0f: keep the float in [0, 360).
  const float f = static_cast<float>(a);
  return f >= 360.0f ? 0.0f : f;
}

// The dominant orientation of one keypoint on a smoothed float image.
float DominantOrientation(const cv::Mat& smooth, const cv::KeyPoint& kp) {
  const double sigma = std::max(0.5, kp.size / 2.0);
  const double window_sigma = 1.5 * sigma;
  const int radius =
      std::max(1, static_cast<int>(std::lround(3.0 * window_sigma)));
  // The image is smoothed at `sigma`, so sampling every sigma/2 pixels loses
  // nothing and keeps large keypoints cheap.
  const int stride = std::max(1, static_cast<int>(sigma / 2.0));
  const int cx = static_cast<int>(std::lround(kp.pt.x));
  const int cy = static_cast<int>(std::lround(kp.pt.y));
  double hist[kOrientationBins] = {};
  const double inv_two_var = 1.0 / (2.0 * window_sigma * window_sigma);
  for (int dy = -radius; dy <= radius; dy += stride) {
    const int y = cy + dy;
    if (y < 1 || y >= smooth.rows - 1) continue;
    const float* row = smooth.ptr<float>(y);
    const float* up = smooth.ptr<float>(y - 1);
    const float* down = smooth.ptr<float>(y + 1);
    for (int dx = -radius; dx <= radius; dx += stride) {
      const int x = cx + dx;
      if (x < 1 || x >= smooth.cols - 1) continue;
      if (dx * dx + dy * dy > radius * radius) continue;
      const double gx = row[x + 1] - row[x - 1];
      const double gy = down[x] - up[x];  // y down: OpenCV's angle convention.
      const double magnitude = std::sqrt(gx * gx + gy * gy);
      if (magnitude <= 0) continue;
      const double weight = std::exp(-(dx * dx + dy * dy) * inv_two_var);
      double angle = std::atan2(gy, gx) * 180.0 / CV_PI;
      if (angle < 0) angle += 360.0;
      const double bin = angle * kOrientationBins / 360.0 - 0.5;
      const int b0 = static_cast<int>(std::floor(bin));
      const double frac = bin - b0;
      const int i0 = (b0 + kOrientationBins) % kOrientationBins;
      const int i1 = (b0 + 1 + kOrientationBins) % kOrientationBins;
      hist[i0] += (1.0 - frac) * weight * magnitude;
      hist[i1] += frac * weight * magnitude;
    }
  }
  // Smooth the circular histogram with [1 4 6 4 1] / 16.
  double smoothed[kOrientationBins];
  for (int i = 0; i < kOrientationBins; ++i) {
    auto at = [&](int k) {
      return hist[(i + k + kOrientationBins) % kOrientationBins];
    };
    smoothed[i] =
        (at(-2) + at(2) + 4.0 * (at(-1) + at(1)) + 6.0 * at(0)) / 16.0;
  }
  const int best = static_cast<int>(
      std::max_element(smoothed, smoothed + kOrientationBins) - smoothed);
  if (smoothed[best] <= 0) return 0.0f;
  const double left =
      smoothed[(best + kOrientationBins - 1) % kOrientationBins];
  const double right = smoothed[(best + 1) % kOrientationBins];
  const double denominator = left - 2.0 * smoothed[best] + right;
  const double offset =
      denominator != 0 ? 0.5 * (left - right) / denominator : 0.0;
  // Bin i covers [i, i+1) * 10 degrees around its centre (i + 0.5) * 10.
  return WrapDegrees((best + 0.5 + offset) * 360.0 / kOrientationBins);
}

}  // namespace

std::string KeypointOrientationName(KeypointOrientation orientation) {
  switch (orientation) {
    case KeypointOrientation::kFixed:
      return "fixed";
    case KeypointOrientation::kLocal:
      return "local";
    case KeypointOrientation::kRadial:
      return "radial";
  }
  return "?";
}

KeypointOrientation ParseKeypointOrientation(const std::string& name) {
  for (auto o : {KeypointOrientation::kFixed, KeypointOrientation::kLocal,
                 KeypointOrientation::kRadial}) {
    if (KeypointOrientationName(o) == name) return o;
  }
  throw Error("unknown keypoint orientation '" + name +
              "' (valid: fixed, local, radial)");
}

void DenseGridOptions::Check() const {
  // Upper bounds keep the grid finite: step = diagonal / d_step.
  RequireInRange("dense grid: d_step", d_step, 1.0, 200.0);
  RequireInRange("dense grid: size_divisor", size_divisor, 0.0, 10000.0,
                 Ends::kOpenLow);
  RequireInRange("dense grid: size_factor", size_factor, 1.0, 16.0);
  RequireInRange("dense grid: num_sizes", num_sizes, 1, 16);
  // A keypoint far larger than the object only costs time (and a size of
  // 1e20 pixels would overflow the integer arithmetic of SIFT's window).
  if (LargestSizeOverReference() > kMaxSizeOverReference)
    throw Error(
        "dense grid: the largest keypoint size, size_factor^(num_sizes"
        " - 1) / size_divisor of the mask's size, must be at most " +
        std::to_string(static_cast<int>(kMaxSizeOverReference)) + " (got " +
        std::to_string(LargestSizeOverReference()) + ")");
}

double DenseGridOptions::KeypointSize(double reference, int l) const {
  return reference / size_divisor * std::pow(size_factor, l);
}

std::vector<int> MaskRowBands(const cv::Mat& mask, int bands) {
  OBJREC_CHECK(bands >= 1, "bands must be at least 1");
  OBJREC_CHECK(mask.empty() || mask.type() == CV_8UC1,
               "expects a CV_8UC1 mask");
  std::vector<int64_t> row_pixels(mask.rows);
  int64_t total = 0;
  for (int y = 0; y < mask.rows; ++y) {
    row_pixels[y] = cv::countNonZero(mask.row(y));
    total += row_pixels[y];
  }
  std::vector<int> limits = {0};
  int64_t taken = 0;
  int y = 0;
  for (int b = 0; b < bands; ++b) {
    while (y < mask.rows && taken < total * (b + 1) / bands)
      taken += row_pixels[y++];
    limits.push_back(y);
  }
  return limits;
}

MaskGeometry ComputeMaskGeometry(const cv::Mat& mask) {
  OBJREC_CHECK(mask.type() == CV_8UC1, "mask must be CV_8UC1");
  MaskGeometry geometry;
  const cv::Moments m = cv::moments(mask, /*binaryImage=*/true);
  if (m.m00 <= 0) return geometry;
  geometry.area = static_cast<int>(std::lround(m.m00));
  geometry.centre = cv::Point2d(m.m10 / m.m00, m.m01 / m.m00);
  geometry.bbox = cv::boundingRect(mask);
  geometry.diagonal = std::hypot(geometry.bbox.width, geometry.bbox.height);
  geometry.moment_diagonal = std::sqrt(12.0 * (m.mu20 + m.mu02) / m.m00);
  return geometry;
}

std::vector<cv::KeyPoint> DenseGridKeypoints(const cv::Mat& mask,
                                             const DenseGridOptions& options) {
  options.Check();
  const MaskGeometry geometry = ComputeMaskGeometry(mask);
  std::vector<cv::KeyPoint> keypoints;
  if (geometry.area == 0) return keypoints;
  const double reference = options.size_reference == SizeReference::kMoments
                               ? geometry.moment_diagonal
                               : geometry.diagonal;
  const double step = reference / options.d_step;
  std::vector<float> sizes(options.num_sizes);
  for (int l = 0; l < options.num_sizes; ++l)
    sizes[l] = std::max(kMinKeypointSize,
                        static_cast<float>(options.KeypointSize(reference, l)));
  const cv::Rect& box = geometry.bbox;
  const int i_min =
      static_cast<int>(std::floor((box.x - geometry.centre.x) / step));
  const int i_max = static_cast<int>(
      std::ceil((box.x + box.width - geometry.centre.x) / step));
  const int j_min =
      static_cast<int>(std::floor((box.y - geometry.centre.y) / step));
  const int j_max = static_cast<int>(
      std::ceil((box.y + box.height - geometry.centre.y) / step));
  for (int j = j_min; j <= j_max; ++j) {
    for (int i = i_min; i <= i_max; ++i) {
      const double x = geometry.centre.x + i * step;
      const double y = geometry.centre.y + j * step;
      const int px = static_cast<int>(std::lround(x));
      const int py = static_cast<int>(std::lround(y));
      if (px < 0 || py < 0 || px >= mask.cols || py >= mask.rows) continue;
      if (!mask.at<uint8_t>(py, px)) continue;
      for (float size : sizes)
        keypoints.emplace_back(
            cv::Point2f(static_cast<float>(x), static_cast<float>(y)), size,
            0.0f);
    }
  }
  return keypoints;
}

float RadialAngleDeg(const cv::Point2d& centre, const cv::Point2f& point) {
  const double dx = point.x - centre.x;
  const double dy = point.y - centre.y;
  if (dx == 0 && dy == 0) return 0.0f;
  return WrapDegrees(std::atan2(dy, dx) * 180.0 / CV_PI);
}

std::vector<float> LocalOrientationsDeg(
    const cv::Mat& gray, const std::vector<cv::KeyPoint>& keypoints) {
  OBJREC_CHECK(gray.type() == CV_8UC1 || gray.type() == CV_32FC1,
               "LocalOrientationsDeg needs a CV_8UC1 or CV_32FC1 image");
  cv::Mat image;
  gray.convertTo(image, CV_32F);
  // One smoothed image per distinct keypoint size (the grid has 4).
  std::map<float, cv::Mat> smoothed;
  std::vector<float> angles(keypoints.size());
  for (size_t k = 0; k < keypoints.size(); ++k) {
    auto it = smoothed.find(keypoints[k].size);
    if (it == smoothed.end()) {
      const double sigma = std::max(0.5, keypoints[k].size / 2.0);
      cv::Mat blurred;
      cv::GaussianBlur(image, blurred, cv::Size(), sigma, sigma,
                       cv::BORDER_REPLICATE);
      it = smoothed.emplace(keypoints[k].size, blurred).first;
    }
    angles[k] = DominantOrientation(it->second, keypoints[k]);
  }
  return angles;
}

void OrientKeypoints(KeypointOrientation orientation, const cv::Mat& gray,
                     const MaskGeometry& geometry,
                     std::vector<cv::KeyPoint>& keypoints) {
  switch (orientation) {
    case KeypointOrientation::kFixed:
      for (auto& kp : keypoints) kp.angle = kFixedAngleDeg;
      break;
    case KeypointOrientation::kRadial:
      for (auto& kp : keypoints)
        kp.angle = RadialAngleDeg(geometry.centre, kp.pt);
      break;
    case KeypointOrientation::kLocal: {
      const std::vector<float> angles = LocalOrientationsDeg(gray, keypoints);
      for (size_t k = 0; k < keypoints.size(); ++k)
        keypoints[k].angle = angles[k];
      break;
    }
  }
}

}  // namespace objrec
