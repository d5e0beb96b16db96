#include "objrec/core/camera.h"

#include <cmath>
#include <opencv2/calib3d.hpp>

namespace objrec {

bool Camera::IsValid() const {
  return width > 0 && height > 0 && fx > 0 && fy > 0;
}

bool Camera::HasDistortion() const {
  for (double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& point) const {
  if (!HasDistortion()) {
    return {fx * point.x() / point.z() + cx, fy * point.y() / point.z() + cy};
  }
  std::vector<cv::Point3d> object = {{point.x(), point.y(), point.z()}};
  std::vector<cv::Point2d> image;
  cv::projectPoints(object, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                    cv::Mat(K()), distortion, image);
  return {image[0].x, image[0].y};
}

Eigen::Vector3d Camera::Unproject(double u, double v, double z) const {
  double xn = (u - cx) / fx;
  double yn = (v - cy) / fy;
  if (HasDistortion()) {
    std::vector<cv::Point2d> distorted = {{u, v}};
    std::vector<cv::Point2d> normalized;
    cv::undistortPoints(distorted, normalized, cv::Mat(K()), distortion);
    xn = normalized[0].x;
    yn = normalized[0].y;
  }
  return {xn * z, yn * z, z};
}

bool Camera::Contains(const Eigen::Vector2d& pixel) const {
  const double u = std::round(pixel.x());
  const double v = std::round(pixel.y());
  return u >= 0 && v >= 0 && u < width && v < height;
}

cv::Matx33d Camera::K() const { return {fx, 0, cx, 0, fy, cy, 0, 0, 1}; }

Camera Camera::Scaled(double factor) const {
  Camera scaled = *this;
  scaled.width = static_cast<int>(std::lround(width * factor));
  scaled.height = static_cast<int>(std::lround(height * factor));
  scaled.fx *= factor;
  scaled.fy *= factor;
  // Pixel centres sit at integer coordinates, so the principal point of a
  // scaled image moves by half a pixel of each grid.
  scaled.cx = (cx + 0.5) * factor - 0.5;
  scaled.cy = (cy + 0.5) * factor - 0.5;
  return scaled;
}

}  // namespace objrec
