#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace objrec {

// A pinhole camera with OpenCV's distortion model. Pixel (u, v) = (0, 0) is
// the centre of the top-left pixel; x right, y down, z forward, metres.
struct Camera {
  int width = 0;          // Image width in pixels.
  int height = 0;         // Image height in pixels.
  double fx = 0, fy = 0;  // Focal lengths in pixels.
  double cx = 0, cy = 0;  // Principal point in pixels.
  // OpenCV distortion coefficients (k1, k2, p1, p2[, k3[, k4, k5, k6]]);
  // empty or all zero means no distortion.
  std::vector<double> distortion;

  // True when the size and focal lengths are positive.
  bool IsValid() const;
  bool HasDistortion() const;

  // Projects a point in this camera's frame to pixel coordinates, applying
  // the distortion. The point must have z > 0.
  Eigen::Vector2d Project(const Eigen::Vector3d& point) const;

  // The 3-D point at pixel (u, v) with depth z (along the optical axis),
  // undoing the distortion.
  Eigen::Vector3d Unproject(double u, double v, double z) const;

  // True when pixel (u, v), rounded to the nearest pixel, lies in the image.
  bool Contains(const Eigen::Vector2d& pixel) const;

  // The 3x3 intrinsic matrix.
  cv::Matx33d K() const;

  // This camera for an image scaled by `factor` in both directions.
  Camera Scaled(double factor) const;

  bool operator==(const Camera& other) const = default;
};

}  // namespace objrec
