#include "objrec/core/frame.h"

#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <vector>

#include "objrec/core/error.h"

namespace objrec {

bool Frame::IsRegistered() const {
  return color_camera == depth_camera &&
         color_from_depth.matrix().isIdentity(1e-12);
}

namespace {

// One raw depth value in metres; 0 when it is no measurement.
template <typename T>
inline float Metres(T raw, double scale) {
  const float z = static_cast<float>(raw * scale);
  return std::isfinite(z) && z > 0.f ? z : 0.f;
}

// DepthAt for a whole row, without a call per pixel.
template <typename T>
void RowMetres(const T* raw, int cols, double scale, float* out) {
  for (int u = 0; u < cols; ++u) out[u] = Metres(raw[u], scale);
}

void RowMetres(const cv::Mat& depth, int v, double scale, float* out) {
  if (depth.type() == CV_16UC1)
    RowMetres(depth.ptr<uint16_t>(v), depth.cols, scale, out);
  else
    RowMetres(depth.ptr<float>(v), depth.cols, scale, out);
}

}  // namespace

float Frame::DepthAt(int u, int v) const {
  return depth.type() == CV_16UC1
             ? Metres(depth.at<uint16_t>(v, u), depth_scale_m)
             : Metres(depth.at<float>(v, u), depth_scale_m);
}

cv::Mat Frame::DepthMetres() const {
  cv::Mat metres(depth.size(), CV_32FC1, cv::Scalar(0));
  for (int v = 0; v < depth.rows; ++v)
    RowMetres(depth, v, depth_scale_m, metres.ptr<float>(v));
  return metres;
}

double Frame::ValidDepthRatio() const {
  if (depth.empty()) return 0.0;
  size_t valid = 0;
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) valid += DepthAt(u, v) > 0.f;
  }
  return static_cast<double>(valid) / depth.total();
}

cv::Mat Frame::DepthPoints() const {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat points(depth.size(), CV_32FC3, cv::Scalar(nan, nan, nan));
  if (depth.empty()) return points;
  if (depth_camera.HasDistortion()) {
    // Undistort the whole grid in one call: per-pixel calls are slow.
    std::vector<cv::Point2f> pixels;
    pixels.reserve(depth.total());
    for (int v = 0; v < depth.rows; ++v)
      for (int u = 0; u < depth.cols; ++u) pixels.emplace_back(u, v);
    std::vector<cv::Point2f> normalized;
    cv::undistortPoints(pixels, normalized, cv::Mat(depth_camera.K()),
                        depth_camera.distortion);
    for (int v = 0; v < depth.rows; ++v) {
      for (int u = 0; u < depth.cols; ++u) {
        const float z = DepthAt(u, v);
        if (z <= 0.f) continue;
        const cv::Point2f& n = normalized[v * depth.cols + u];
        points.at<cv::Vec3f>(v, u) = {n.x * z, n.y * z, z};
      }
    }
    return points;
  }
  const double fx = depth_camera.fx, fy = depth_camera.fy;
  const double cx = depth_camera.cx, cy = depth_camera.cy;
  std::vector<float> metres(depth.cols);
  for (int v = 0; v < depth.rows; ++v) {
    cv::Vec3f* row = points.ptr<cv::Vec3f>(v);
    RowMetres(depth, v, depth_scale_m, metres.data());
    for (int u = 0; u < depth.cols; ++u) {
      const float z = metres[u];
      if (z <= 0.f) continue;
      row[u] = {static_cast<float>((u - cx) * z / fx),
                static_cast<float>((v - cy) * z / fy), z};
    }
  }
  return points;
}

void Frame::Check() const {
  const std::string where = source.empty() ? "frame" : source;
  if (color.empty()) throw Error(where + ": no colour image");
  if (color.type() != CV_8UC3)
    throw Error(where + ": colour image must be 8-bit with 3 channels");
  if (!color_camera.IsValid())
    throw Error(where + ": colour camera has no valid size and focal length");
  if (color.cols != color_camera.width || color.rows != color_camera.height)
    throw Error(where + ": colour image is " + std::to_string(color.cols) +
                "x" + std::to_string(color.rows) + " but its camera says " +
                std::to_string(color_camera.width) + "x" +
                std::to_string(color_camera.height));
  if (depth.empty()) return;
  if (depth.type() != CV_16UC1 && depth.type() != CV_32FC1)
    throw Error(where +
                ": depth image must be 16-bit unsigned or 32-bit float");
  if (!depth_camera.IsValid())
    throw Error(where + ": depth camera has no valid size and focal length");
  if (depth.cols != depth_camera.width || depth.rows != depth_camera.height)
    throw Error(where + ": depth image is " + std::to_string(depth.cols) + "x" +
                std::to_string(depth.rows) + " but its camera says " +
                std::to_string(depth_camera.width) + "x" +
                std::to_string(depth_camera.height));
  if (!(depth_scale_m > 0))
    throw Error(where + ": depth scale must be positive metres per unit");
  if (!labels.empty() &&
      (labels.type() != CV_32SC1 || labels.size() != depth.size()))
    throw Error(where + ": label image must be 32-bit in the depth pixel grid");
}

}  // namespace objrec
