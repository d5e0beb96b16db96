#pragma once

// Conversions between ROS 1 messages and objrec types. ROS types stop here:
// the pipeline below sees objrec::Frame and objrec::InputResult only (so
// that a ROS 2 adapter can replace this file).

#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>

#include "objrec/core/camera.h"
#include "objrec/core/frame.h"
#include "objrec/core/recognition_result.h"

namespace objrec::ros1 {

// The pinhole camera of a CameraInfo: K's focal lengths and principal point,
// the image size, and D for the "plumb_bob" and "rational_polynomial" models
// (OpenCV's coefficient order) or no distortion ("" or "equidistant" with
// all-zero D). Throws objrec::Error naming `what` (a topic) for another
// distortion model, binning or a region of interest, or an invalid camera.
Camera CameraFromInfo(const sensor_msgs::CameraInfo& info,
                      const std::string& what);

// The colour image of a message as CV_8UC3 BGR (a copy): encodings rgb8,
// bgr8, rgba8, bgra8 and mono8. Throws objrec::Error naming `what` for
// another encoding, big-endian data or a data size that disagrees with
// width, height and step.
cv::Mat ColorFromImage(const sensor_msgs::Image& image,
                       const std::string& what);

// The depth image of a message (a copy) and its metres per unit: 16UC1 (and
// mono16) in millimetres -> CV_16UC1, 0.001; 32FC1 in metres -> CV_32FC1, 1.
// Throws objrec::Error naming `what` for another encoding, big-endian data
// or an inconsistent size.
cv::Mat DepthFromImage(const sensor_msgs::Image& image, const std::string& what,
                       double* depth_scale_m);

// Topic (or other) names for the messages of one frame, for error messages.
struct FrameSources {
  std::string color = "colour image", depth = "depth image",
              color_info = "colour camera_info",
              depth_info = "depth camera_info";
};

// An RGB-D frame from a colour image, a depth image and the colour camera's
// CameraInfo. `depth_info` is the depth camera's, or nullptr when depth is
// registered to the colour camera (the same camera and pixel grid);
// `color_from_depth` maps depth camera points into the colour camera's frame
// (identity when registered). frame.source = `source`. Throws objrec::Error
// naming the offending message when a conversion fails or the frame fails
// Frame::Check (sizes that disagree with the camera_info).
Frame FrameFromImages(const sensor_msgs::Image& color,
                      const sensor_msgs::Image& depth,
                      const sensor_msgs::CameraInfo& color_info,
                      const sensor_msgs::CameraInfo* depth_info,
                      const Eigen::Isometry3d& color_from_depth,
                      const std::string& source,
                      const FrameSources& names = {});

// An RGB-D frame from a point cloud with float x, y, z (FLOAT32 or FLOAT64)
// and optional rgb / rgba (packed FLOAT32 or UINT32, 0x00RRGGBB), as
// FrameFromPointCloud (io/frame_io.h) makes it from a PCD: organized clouds
// get a fitted camera. Throws objrec::Error naming `source` when a field is
// missing or of another type, the data is inconsistent, or the cloud fits no
// camera.
Frame FrameFromCloud(const sensor_msgs::PointCloud2& cloud,
                     const std::string& source);

// Messages for a frame: colour (bgr8), depth (16UC1 millimetres when the
// frame's depth is CV_16UC1 with depth_scale_m 0.001, else 32FC1 metres)
// and both cameras' CameraInfo (plumb_bob with the frame's distortion,
// padded with zeros to 5), with `header` on each.
sensor_msgs::Image ImageFromColor(const cv::Mat& bgr,
                                  const std_msgs::Header& header);
sensor_msgs::Image ImageFromDepth(const Frame& frame,
                                  const std_msgs::Header& header);
sensor_msgs::CameraInfo InfoFromCamera(const Camera& camera,
                                       const std_msgs::Header& header);
// An organized PointCloud2 (x, y, z, rgb as FLOAT32; NaN where there is no
// depth) of a registered frame, in the camera's frame. Throws objrec::Error
// when the frame is not registered.
sensor_msgs::PointCloud2 CloudFromFrame(const Frame& frame,
                                        const std_msgs::Header& header);

// RViz markers for one recognized input: a DELETEALL marker (so that the
// markers of the previous frame vanish), then per candidate with a centroid
// a sphere at the centroid sized by its extent and a text marker above it
// with the name (or "unknown") and confidence, in `header`'s frame (the
// colour camera's optical frame), namespace "objrec", ids 2i and 2i + 1.
visualization_msgs::MarkerArray MarkersOf(const InputResult& result,
                                          const std_msgs::Header& header);

}  // namespace objrec::ros1
