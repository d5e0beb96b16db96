#include "objrec/cli/bag_input.h"

#include <memory>

#include "objrec/core/error.h"
#ifdef OBJREC_WITH_ROS
#include "objrec/ros/bag_reader.h"
#endif

namespace objrec::cli {

void AddBagOptions(CLI::App* command, BagArgs& args) {
  const std::string group = "ROS bag";
  command
      ->add_option("--bag", args.path,
                   "read the frames of this ROS 1 bag (no ROS master needed)")
      ->group(group);
  command
      ->add_option("--color-topic", args.color_topic,
                   "bag: colour images (rgb8, bgr8, rgba8, bgra8, mono8)")
      ->capture_default_str()
      ->group(group);
  command
      ->add_option("--depth-topic", args.depth_topic,
                   "bag: depth images (16UC1 mm or 32FC1 m), registered to "
                   "the colour camera unless --depth-camera-info-topic")
      ->capture_default_str()
      ->group(group);
  command
      ->add_option("--camera-info-topic", args.camera_info_topic,
                   "bag: the colour camera's camera_info")
      ->capture_default_str()
      ->group(group);
  command
      ->add_option("--depth-camera-info-topic", args.depth_camera_info_topic,
                   "bag: the depth camera's camera_info (unregistered depth)")
      ->group(group);
  command
      ->add_option("--cloud-topic", args.cloud_topic,
                   "bag: read PointCloud2 frames from this topic instead of "
                   "the image topics")
      ->group(group);
  command
      ->add_option("--max-skew-s", args.max_skew_s,
                   "bag: largest colour-depth stamp difference, seconds")
      ->capture_default_str()
      ->group(group);
}

void RequireBagSupport(const BagArgs& args) {
#ifndef OBJREC_WITH_ROS
  if (!args.path.empty())
    throw Error(
        "--bag needs objrec built with ROS 1 (scripts/install-deps.sh --ros, "
        "then rebuild)");
#endif
}

std::vector<Input> BagInputs(const BagArgs& args) {
  RequireBagSupport(args);
  std::vector<Input> inputs;
#ifdef OBJREC_WITH_ROS
  BagTopics topics;
  topics.color = args.color_topic;
  topics.depth = args.depth_topic;
  topics.camera_info = args.camera_info_topic;
  topics.depth_camera_info = args.depth_camera_info_topic;
  topics.cloud = args.cloud_topic;
  BagReadOptions options;
  options.max_skew_s = args.max_skew_s;
  const auto reader =
      std::make_shared<const BagFrameReader>(args.path, topics, options);
  for (int i = 0; i < reader->size(); ++i)
    inputs.emplace_back(reader->Name(i),
                        [reader, i] { return reader->Read(i); });
#endif
  return inputs;
}

std::vector<Input> InputsOrBag(const std::string& command,
                               const InputArgs& inputs, const BagArgs& bag) {
  if (bag.path.empty()) return MakeInputs(inputs);
  if (!inputs.paths.empty() || !inputs.colors.empty())
    throw Error(command +
                ": give INPUT... (or --color/--depth pairs) or --bag FILE, "
                "not both");
  return BagInputs(bag);
}

}  // namespace objrec::cli
