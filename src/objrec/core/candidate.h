#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "objrec/core/camera.h"

namespace objrec {

// One object candidate: something that stands out of the scene (a 3-D
// cluster above the support plane), or an image crop with a mask. This is
// what every recognizer scores.
struct Candidate {
  // Index of the candidate within its frame, from 0.
  int id = 0;
  // Bounding box of the mask in the full colour image, pixels.
  cv::Rect bbox;
  // Colour crop of the colour image at `bbox`, CV_8UC3 BGR.
  cv::Mat crop;
  // Mask of the crop (same size as `crop`), CV_8UC1, 255 = object.
  cv::Mat mask;
  // Depth in metres registered to the crop's pixels (same size as `crop`),
  // CV_32FC1, 0 where unknown. Empty for image-only candidates.
  cv::Mat crop_depth;
  // The colour camera of the full image; `bbox` places the crop in it.
  // Invalid (width 0) for image-only candidates.
  Camera camera;

  // 3-D points of the candidate in the colour camera's frame, metres. Empty
  // for image-only candidates.
  std::vector<Eigen::Vector3f> points;
  // Colours of `points` (BGR), same length as `points` or empty.
  std::vector<cv::Vec3b> point_colors;
  // Centroid of `points` in the colour camera's frame, metres.
  std::optional<Eigen::Vector3d> centroid;
  // Centroid in the world frame, when the frame had world_from_camera.
  std::optional<Eigen::Vector3d> centroid_world;
  // Side lengths of the oriented bounding box, metres, longest first, and the
  // box's axes (columns) in the colour camera's frame.
  std::optional<Eigen::Vector3d> extent;
  std::optional<Eigen::Matrix3d> extent_axes;

  bool HasPoints() const { return !points.empty(); }
  bool HasDepth() const { return !crop_depth.empty(); }
  // Number of mask pixels.
  int MaskArea() const;
};

// A labelled training sample: a candidate with the name of the object it
// shows and where it came from.
struct View {
  Candidate candidate;
  // The object's label, e.g. "obj5" or "red_mug".
  std::string label;
  // The file or frame the view was cut from.
  std::string source;
  // Name of the view within its object, e.g. "90" for COIL's obj5__90.png.
  std::string view_name;
};

// Fills `extent`, `extent_axes` and `centroid` of a candidate from its points
// (principal axes of the points; the box is the points' range along them).
// Does nothing when there are fewer than 3 points.
void ComputeCentroidAndExtent(Candidate& candidate);

}  // namespace objrec
