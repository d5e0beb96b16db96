#pragma once

#include <string>
#include <vector>

#include "objrec/core/frame.h"

namespace objrec {

// Cameras of an RGB-D frame that comes without a camera.json: a colour +
// depth image pair registered to one camera (the depth image already in
// the colour camera's grid, as OpenNI, the Kinect's ROS driver and most
// datasets deliver it).
//
// Named presets (docs/formats.md lists them with their sources):
//   kinect, xtion, primesense, openni  640x480, fx = fy = 525,
//                                      (cx, cy) = (319.5, 239.5), depth in mm
//                                      (the OpenNI / ROS openni_launch
//                                      defaults for Kinect v1 and Xtion)
//   tum_fr1, tum_fr2, tum_fr3          640x480, the TUM RGB-D benchmark's
//                                      calibrated Kinects, depth in 1/5000 m
// A preset fits images of its size and, with fx, fy, cx and cy scaled, of
// the same aspect ratio at another size (1280x960 for a 640x480 preset).
struct PairCamera {
  // A preset name or the path of a camera.json file; empty when
  // `intrinsics` is given.
  std::string camera;
  // fx, fy, cx, cy in pixels of the images, optionally followed by
  // depth_scale_m (metres per depth unit, default 0.001); empty when
  // `camera` is given.
  std::vector<double> intrinsics;

  bool empty() const { return camera.empty() && intrinsics.empty(); }
  // Throws objrec::Error when neither or both are given, `camera` is neither
  // a preset nor an existing file, or the intrinsics are not 4 or 5 finite
  // numbers with fx, fy > 0 and depth_scale_m in (0, 1].
  void Check() const;
};

// The preset names, in the order above.
std::vector<std::string> CameraPresetNames();

// True when `name` is a preset name (case-sensitive).
bool IsCameraPreset(const std::string& name);

// Sets the cameras, depth_scale_m, color_from_depth and world pose of
// `frame` from `camera` for a colour image of `color_size` and a depth image
// of `depth_size`. A preset or intrinsics describe one registered camera:
// color_camera = depth_camera, identity color_from_depth, no world pose,
// and the two sizes must be equal. A camera.json is read with
// ReadCameraJson and must describe both sizes. Throws objrec::Error saying
// what does not fit.
void ApplyPairCamera(const PairCamera& camera, const cv::Size& color_size,
                     const cv::Size& depth_size, Frame& frame);

// Reads a registered colour + depth pair (color: any image ReadColorImage
// reads; depth: 16-bit, see ReadDepthImage) with the cameras of `camera`;
// frame.source = color_path. The same checks as a frame folder: both
// images exist and decode, and the depth image has the colour image's size
// (the pair must be registered). Throws objrec::Error naming the file.
Frame ReadFramePair(const std::string& color_path,
                    const std::string& depth_path, const PairCamera& camera);

}  // namespace objrec
