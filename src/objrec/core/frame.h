#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "objrec/core/camera.h"

namespace objrec {

// One RGB-D capture. Colour and depth may come from different cameras with
// different resolutions and poses (a Kinect's depth sensor plus a
// high-resolution colour camera, as in paper B).
struct Frame {
  // Colour image, CV_8UC3 in OpenCV's BGR order, color_camera.width x height.
  cv::Mat color;
  // Depth image in depth_camera's pixel grid: CV_16UC1 (raw sensor units) or
  // CV_32FC1; metres = value * depth_scale_m. 0 and non-finite values mean
  // "no measurement". May be empty for a colour-only frame.
  cv::Mat depth;
  // Metres per depth unit (0.001 for millimetre depth PNGs).
  double depth_scale_m = 0.001;
  Camera color_camera;
  Camera depth_camera;
  // Maps points from the depth camera's frame into the colour camera's frame.
  Eigen::Isometry3d color_from_depth = Eigen::Isometry3d::Identity();
  // Pose of the colour camera in a world frame (for example the robot's base),
  // when known.
  std::optional<Eigen::Isometry3d> world_from_camera;
  // Optional ground-truth labels in the depth pixel grid, CV_32SC1 (0 = none).
  // Filled by readers whose format carries labels (mOSD PCDs, synthetic
  // scenes); never used by recognition.
  cv::Mat labels;
  // Where the frame was read from, for messages; empty for generated frames.
  std::string source;

  bool HasDepth() const { return !depth.empty(); }

  // True when colour and depth share one camera and pixel grid.
  bool IsRegistered() const;

  // Depth in metres at depth pixel (u, v); 0 where there is no measurement.
  float DepthAt(int u, int v) const;

  // The depth image in metres as CV_32FC1, 0 where invalid.
  cv::Mat DepthMetres() const;

  // Fraction of depth pixels with a valid measurement (0 without depth).
  double ValidDepthRatio() const;

  // The organized point cloud of the depth image in the depth camera's frame:
  // CV_32FC3 of depth_camera's size, NaN where there is no measurement.
  cv::Mat DepthPoints() const;

  // Throws objrec::Error naming `source` when the images do not agree with
  // the cameras (sizes, types) or a camera is invalid.
  void Check() const;
};

}  // namespace objrec
