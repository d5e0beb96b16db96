#pragma once

#include <memory>
#include <string>
#include <vector>

#include "objrec/core/frame.h"

namespace objrec {

// The topics of a ROS 1 bag that make up RGB-D frames: either colour +
// depth + camera_info (+ the depth camera's camera_info when depth is not
// registered to the colour camera), or one organized point cloud topic.
struct BagTopics {
  // sensor_msgs/Image, rgb8 / bgr8 / rgba8 / bgra8 / mono8.
  std::string color = "/camera/color/image_raw";
  // sensor_msgs/Image, 16UC1 millimetres or 32FC1 metres, registered to the
  // colour camera unless depth_camera_info is given.
  std::string depth = "/camera/depth/image_raw";
  // sensor_msgs/CameraInfo of the colour camera.
  std::string camera_info = "/camera/color/camera_info";
  // sensor_msgs/CameraInfo of the depth camera; empty (default) for
  // registered depth. With it, color_from_depth must come from
  // BagReadOptions (bags' /tf is not read).
  std::string depth_camera_info;
  // sensor_msgs/PointCloud2 with x, y, z (+ rgb); when set, the image topics
  // are not used.
  std::string cloud;

  // Throws objrec::Error when a topic name is invalid.
  void Check() const;
};

// How the messages of a bag pair up into frames.
struct BagReadOptions {
  // A colour image pairs with the depth image whose header stamp is nearest,
  // if they are at most this far apart, seconds (default 0.02, in (0, 10]);
  // colour images without such a depth image are skipped (and logged).
  double max_skew_s = 0.02;
  // Maps depth camera points into the colour camera's frame when
  // depth_camera_info is set (default identity).
  Eigen::Isometry3d color_from_depth = Eigen::Isometry3d::Identity();

  // Throws objrec::Error when a value is out of range.
  void Check() const;
};

// The RGB-D frames of a ROS 1 bag (rosbag's own C++ reader; no ROS master
// needed). Open indexes the bag's messages by header stamp once; Read
// decodes one frame at a time, so a long bag is never held in memory.
// Thread-safe: Read may be called from several threads (it serializes its
// reads of the file).
class BagFrameReader {
 public:
  // Opens `path` and pairs its messages (see BagReadOptions). Frame i is
  // the i-th colour image (or cloud) in stamp order that has a depth image
  // within max_skew_s; the camera_info nearest in stamp goes with it. Throws
  // objrec::Error naming the bag when it cannot be read, when a topic is
  // missing (the message lists the bag's topics and their types), has
  // another message type, or when no frame can be formed.
  BagFrameReader(const std::string& path, const BagTopics& topics,
                 const BagReadOptions& options = {});
  ~BagFrameReader();
  BagFrameReader(BagFrameReader&&) noexcept;
  BagFrameReader& operator=(BagFrameReader&&) noexcept;

  // Number of frames.
  int size() const;
  // A name for frame i, for results and messages: "PATH@SEC.NSEC" with the
  // colour image's (or cloud's) header stamp.
  std::string Name(int i) const;
  // Header stamp of frame i, seconds.
  double Stamp(int i) const;
  // Decodes frame i (frame.source = Name(i)). Throws objrec::Error naming
  // the frame and topic for an unsupported encoding, a camera_info that
  // disagrees with the image, or a corrupt message.
  Frame Read(int i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace objrec
