// objrec_ros_tool: the helper program of the ROS adapter (docs/ros.md).
//   publish FRAME...     publishes frames (colour + depth + camera_info, or
//                        a PointCloud2) to a running objrec_ros node and
//                        prints the JSON it answers, one line per frame
//   learn NAME...        calls the node's learn service
//   write-bag FRAME...   writes frames into a bag (BagTopics' default topics)

#include <ros/ros.h>
#include <rosbag/bag.h>
#include <std_msgs/String.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include "objrec/core/error.h"
#include "objrec/io/frame_io.h"
#include "objrec/ros/bag_reader.h"
#include "objrec/ros/ros_conversions_internal.h"
#include "objrec_ros/Learn.h"

namespace objrec::ros1 {
namespace {

// Frame i's messages are stamped 1000 + i seconds (+ 1 ms for depth, so
// that synchronization by nearest stamp is exercised).
ros::Time StampOf(int i) { return ros::Time(1000 + i, 0); }

std_msgs::Header HeaderOf(int i, const std::string& frame_id) {
  std_msgs::Header header;
  header.stamp = StampOf(i);
  header.frame_id = frame_id;
  return header;
}

struct PublishArgs {
  std::vector<std::string> frames;
  bool cloud = false;
  std::string results_topic = "/objrec/objects";
  double timeout_s = 120;
};

int Publish(const PublishArgs& args) {
  ros::NodeHandle nh;
  ros::Publisher color = nh.advertise<sensor_msgs::Image>("color/image_raw", 2);
  ros::Publisher depth = nh.advertise<sensor_msgs::Image>("depth/image_raw", 2);
  ros::Publisher info =
      nh.advertise<sensor_msgs::CameraInfo>("color/camera_info", 2);
  ros::Publisher cloud = nh.advertise<sensor_msgs::PointCloud2>("cloud", 2);
  std::mutex mutex;
  std::vector<std::string> answers;
  ros::Subscriber results = nh.subscribe<std_msgs::String>(
      args.results_topic, 10, [&](const std_msgs::String::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        answers.push_back(m->data);
      });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  const ros::WallTime deadline =
      ros::WallTime::now() + ros::WallDuration(args.timeout_s);
  const auto wait_for = [&](const std::function<bool()>& done,
                            const std::string& what) {
    while (!done()) {
      if (ros::WallTime::now() > deadline || !ros::ok())
        throw Error("timed out waiting for " + what);
      ros::WallDuration(0.01).sleep();
    }
  };
  wait_for(
      [&] {
        const bool in = args.cloud ? cloud.getNumSubscribers() > 0
                                   : color.getNumSubscribers() > 0 &&
                                         depth.getNumSubscribers() > 0 &&
                                         info.getNumSubscribers() > 0;
        return in && results.getNumPublishers() > 0;
      },
      "the node's subscriptions and " + args.results_topic);
  for (size_t i = 0; i < args.frames.size(); ++i) {
    const Frame frame = ReadFrame(args.frames[i]);
    const std_msgs::Header header = HeaderOf(static_cast<int>(i), "camera");
    char stamp[40];
    std::snprintf(stamp, sizeof stamp, "@%u.%09u\"", header.stamp.sec,
                  header.stamp.nsec);
    // ApproximateTime emits a set once later messages show that no better
    // one can come: the frame is sent again, 50 ms later each time, until
    // the answer to its first stamp arrives; answers to the copies are
    // ignored.
    std::string answer;
    for (int copy = 0; answer.empty(); ++copy) {
      if (copy >= 19) throw Error("no answer to " + args.frames[i]);
      std_msgs::Header h = header;
      h.stamp += ros::Duration(0.05 * copy);
      if (args.cloud) {
        cloud.publish(CloudFromFrame(frame, h));
      } else {
        std_msgs::Header depth_header = h;
        depth_header.stamp += ros::Duration(0.001);
        info.publish(InfoFromCamera(frame.color_camera, h));
        depth.publish(ImageFromDepth(frame, depth_header));
        color.publish(ImageFromColor(frame.color, h));
      }
      const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(1.0);
      while (answer.empty() && ros::WallTime::now() < until) {
        if (ros::WallTime::now() > deadline || !ros::ok())
          throw Error("timed out waiting for the answer to " + args.frames[i]);
        ros::WallDuration(0.01).sleep();
        std::lock_guard<std::mutex> lock(mutex);
        for (const std::string& a : answers)
          if (a.find(stamp) != std::string::npos) answer = a;
      }
    }
    for (char& c : answer)
      if (c == '\n') c = ' ';
    std::printf("%s\n", answer.c_str());
    std::fflush(stdout);
  }
  return 0;
}

int Learn(const std::string& service, const std::vector<std::string>& names) {
  ros::NodeHandle nh;
  if (!ros::service::waitForService(service, ros::Duration(30)))
    throw Error("service " + service + " is not available");
  objrec_ros::Learn learn;
  learn.request.names = names;
  if (!ros::service::call(service, learn))
    throw Error("calling " + service + " failed");
  std::printf("%s: %s (revision %lld)\n",
              learn.response.success ? "ok" : "failed",
              learn.response.message.c_str(),
              static_cast<long long>(learn.response.revision));
  return learn.response.success ? 0 : 1;
}

int WriteBag(const std::string& out, const std::vector<std::string>& frames,
             bool with_cloud) {
  rosbag::Bag bag;
  bag.open(out, rosbag::bagmode::Write);
  const BagTopics topics;
  for (size_t i = 0; i < frames.size(); ++i) {
    const Frame frame = ReadFrame(frames[i]);
    const std_msgs::Header header = HeaderOf(static_cast<int>(i), "camera");
    std_msgs::Header depth_header = header;
    depth_header.stamp += ros::Duration(0.001);
    bag.write(topics.camera_info, header.stamp,
              InfoFromCamera(frame.color_camera, header));
    bag.write(topics.depth, depth_header.stamp,
              ImageFromDepth(frame, depth_header));
    bag.write(topics.color, header.stamp, ImageFromColor(frame.color, header));
    if (with_cloud)
      bag.write("/camera/depth/points", header.stamp,
                CloudFromFrame(frame, header));
  }
  bag.close();
  std::printf("wrote %zu frames to %s\n", frames.size(), out.c_str());
  return 0;
}

}  // namespace
}  // namespace objrec::ros1

int main(int argc, char** argv) {
  CLI::App app(
      "objrec_ros_tool: publish frames to objrec_ros, call its learn "
      "service, write bags");
  app.require_subcommand(1);
  objrec::ros1::PublishArgs publish;
  auto* pub = app.add_subcommand(
      "publish",
      "publish frames to a running objrec_ros node and print its "
      "JSON answers, one line per frame");
  pub->add_option("FRAME", publish.frames, "frame folders or PCD files")
      ->required();
  pub->add_flag("--cloud", publish.cloud, "publish a PointCloud2 on `cloud`");
  pub->add_option("--results-topic", publish.results_topic,
                  "the node's JSON topic")
      ->capture_default_str();
  pub->add_option("--timeout-s", publish.timeout_s, "give up after, seconds")
      ->capture_default_str();
  std::string service = "/objrec/learn";
  std::vector<std::string> names;
  auto* learn = app.add_subcommand(
      "learn", "name the candidates of the node's last frame (- skips one)");
  learn->add_option("NAME", names, "one name per candidate")->required();
  learn->add_option("--service", service, "the learn service")
      ->capture_default_str();
  std::string out;
  std::vector<std::string> frames;
  bool with_cloud = false;
  auto* bag = app.add_subcommand(
      "write-bag", "write frames to a bag on BagTopics' default topics");
  bag->add_option("--out", out, "the bag file")->required();
  bag->add_option("FRAME", frames, "frame folders or PCD files")->required();
  bag->add_flag("--cloud", with_cloud,
                "also write a PointCloud2 per frame on /camera/depth/points");
  CLI11_PARSE(app, argc, argv);
  try {
    if (bag->parsed()) {
      ros::Time::init();
      return objrec::ros1::WriteBag(out, frames, with_cloud);
    }
    ros::init(
        argc, argv, "objrec_ros_tool",
        ros::init_options::AnonymousName | ros::init_options::NoSigintHandler);
    if (pub->parsed()) return objrec::ros1::Publish(publish);
    return objrec::ros1::Learn(service, names);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "objrec_ros_tool: error: %s\n", e.what());
    return 1;
  }
}
