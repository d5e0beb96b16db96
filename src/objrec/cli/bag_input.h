#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "objrec/cli/options.h"
#include "objrec/io/input.h"

namespace objrec::cli {

// --bag FILE and its topic options (ros/bag_reader.h's BagTopics), shared by
// recognize and learn.
struct BagArgs {
  std::string path;
  std::string color_topic = "/camera/color/image_raw";
  std::string depth_topic = "/camera/depth/image_raw";
  std::string camera_info_topic = "/camera/color/camera_info";
  std::string depth_camera_info_topic;
  std::string cloud_topic;
  double max_skew_s = 0.02;
};

// Binds --bag, --color-topic, --depth-topic, --camera-info-topic,
// --depth-camera-info-topic, --cloud-topic and --max-skew-s.
void AddBagOptions(CLI::App* command, BagArgs& args);

// Throws the objrec::Error "--bag needs objrec built with ROS 1 ..." when
// args.path is set and objrec is built without ROS 1.
void RequireBagSupport(const BagArgs& args);

// The frames of the bag as inputs, in stamp order, named FILE@SEC.NSEC and
// read one at a time when used. Throws objrec::Error when objrec is built
// without ROS 1 (see RequireBagSupport), or as BagFrameReader.
std::vector<Input> BagInputs(const BagArgs& args);

// The frames a command reads: those of --bag when it is given (BagInputs),
// else INPUT... and the --color/--depth pairs (MakeInputs). Throws
// objrec::Error "`command`: give INPUT... (or --color/--depth pairs) or
// --bag FILE, not both" when both are given, and as the two functions do.
std::vector<Input> InputsOrBag(const std::string& command,
                               const InputArgs& inputs, const BagArgs& bag);

}  // namespace objrec::cli
