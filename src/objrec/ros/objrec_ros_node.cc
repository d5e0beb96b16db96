// objrec_ros: the ROS 1 node (docs/ros.md). Subscribes to synchronized
// colour + depth + camera_info (or an organized PointCloud2), recognizes
// each frame with a gallery's stored models and publishes the result as the
// recognize JSON, RViz markers and an annotated image; the `learn` service
// names the candidates of the last frame. A thin adapter: ROS messages
// become objrec::Frame (ros_conversions_internal.h) and the pipeline does
// the rest.

#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/synchronizer.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>

#include "objrec/cli/options.h"
#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/thread_pool.h"
#include "objrec/io/annotate.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/result_json.h"
#include "objrec/pipeline/learning.h"
#include "objrec/pipeline/recognition.h"
#include "objrec/ros/ros_conversions_internal.h"
#include "objrec_ros/Learn.h"

namespace objrec::ros1 {
namespace {

using sensor_msgs::CameraInfo;
using sensor_msgs::Image;

// The node's parameters: the names of `objrec recognize`'s options where
// the node has them (gallery, threshold, top, method and every segmentation
// option), plus the node's own.
struct NodeParameters {
  std::string gallery;
  std::optional<double> threshold;
  std::string method = SegmentationMethodName(SegmentationOptions().method);
  RecognitionOptions options;
  int threads = 0;
  uint64_t seed = 1;
  std::string log_level = "info";
  // Subscribe to `cloud` (PointCloud2) instead of the image topics.
  bool use_cloud = false;
  // Depth is not registered: subscribe to depth/camera_info too and take
  // color_from_depth from tf.
  bool use_depth_camera_info = false;
  // ApproximateTime: largest stamp difference within one frame, seconds.
  double max_skew_s = 0.02;
  int queue_size = 5;
};

std::string ParamText(const XmlRpc::XmlRpcValue& value) {
  XmlRpc::XmlRpcValue v = value;  // The accessors are not const.
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<bool>(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt:
      return std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble: {
      char text[32];
      std::snprintf(text, sizeof text, "%.17g", static_cast<double>(v));
      return text;
    }
    case XmlRpc::XmlRpcValue::TypeString:
      return static_cast<std::string>(v);
    default:
      throw Error("parameter of an unsupported type (a list or dictionary)");
  }
}

// Reads the node's private parameters into NodeParameters through the same
// CLI11 bindings as `objrec recognize`, so names, defaults and checks are
// the CLI's. Throws objrec::Error for an unknown parameter (listing the
// valid ones) or an invalid value.
NodeParameters ReadParameters(const ros::NodeHandle& private_nh) {
  NodeParameters p;
  CLI::App app("objrec_ros");
  app.add_option("--gallery", p.gallery)->required();
  app.add_option("--threshold", p.threshold);
  app.add_option("--top", p.options.top);
  cli::AddSegmentationOptions(&app, p.options.input.segmentation, p.method);
  app.add_option("--threads", p.threads);
  app.add_option("--seed", p.seed);
  app.add_option("--log_level", p.log_level);
  app.add_option("--use_cloud", p.use_cloud);
  app.add_option("--use_depth_camera_info", p.use_depth_camera_info);
  app.add_option("--max_skew_s", p.max_skew_s);
  app.add_option("--queue_size", p.queue_size);

  const std::string prefix = private_nh.getNamespace() + "/";
  std::vector<std::string> names, args;
  private_nh.getParamNames(names);
  for (const std::string& name : names) {
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string key = name.substr(prefix.size());
    if (key.find('/') != std::string::npos) continue;
    XmlRpc::XmlRpcValue value;
    private_nh.getParam(name, value);
    try {
      args.push_back("--" + key);
      args.push_back(ParamText(value));
    } catch (const Error& e) {
      throw Error(name + ": " + e.what());
    }
  }
  std::reverse(args.begin(), args.end());  // CLI11 parses from the back.
  try {
    app.parse(args);
  } catch (const CLI::ExtrasError& e) {
    std::string valid;
    for (const CLI::Option* o : app.get_options())
      if (o->get_name().rfind("--", 0) == 0)
        valid += (valid.empty() ? "" : " ") + o->get_name().substr(2);
    throw Error("unknown parameter(s) of " + private_nh.getNamespace() + ": " +
                e.what() + "; valid: " + valid);
  } catch (const CLI::ParseError& e) {
    throw Error(private_nh.getNamespace() + ": " + e.what());
  }
  cli::FinishSegmentationOptions(p.options.input.segmentation, p.method);
  p.options.threshold = p.threshold;
  p.options.Check();
  RequireInRange("max_skew_s", p.max_skew_s, 0.0, 10.0, Ends::kOpenLow);
  RequireInRange("queue_size", p.queue_size, 1, 1000);
  return p;
}

Eigen::Isometry3d IsometryOf(const geometry_msgs::Transform& t) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() =
      Eigen::Quaterniond(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z)
          .normalized()
          .toRotationMatrix();
  pose.translation() =
      Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z);
  return pose;
}

std::string StampText(const ros::Time& t) {
  char text[32];
  std::snprintf(text, sizeof text, "%u.%09u", t.sec, t.nsec);
  return text;
}

class RecognitionNode {
 public:
  RecognitionNode(ros::NodeHandle nh, ros::NodeHandle private_nh)
      : nh_(nh),
        private_nh_(private_nh),
        params_(ReadParameters(private_nh)),
        registry_(DefaultRecognizerRegistry()),
        pool_(params_.threads) {
    SetLogLevel(params_.log_level);
    LoadModel();
    objects_pub_ = private_nh_.advertise<std_msgs::String>("objects", 5);
    markers_pub_ =
        private_nh_.advertise<visualization_msgs::MarkerArray>("markers", 5);
    annotated_pub_ = private_nh_.advertise<Image>("annotated", 2);
    learn_srv_ =
        private_nh_.advertiseService("learn", &RecognitionNode::OnLearn, this);
    const int q = params_.queue_size;
    if (params_.use_cloud) {
      cloud_sub_ = nh_.subscribe("cloud", q, &RecognitionNode::OnCloud, this);
      ROS_INFO("objrec_ros: recognizing clouds on %s",
               cloud_sub_.getTopic().c_str());
      return;
    }
    color_sub_.subscribe(nh_, "color/image_raw", q);
    depth_sub_.subscribe(nh_, "depth/image_raw", q);
    info_sub_.subscribe(nh_, "color/camera_info", q);
    if (params_.use_depth_camera_info) {
      tf_listener_ = std::make_unique<tf2_ros::TransformListener>(tf_buffer_);
      depth_info_sub_.subscribe(nh_, "depth/camera_info", q);
      sync4_ = std::make_unique<Sync4>(Policy4(q), color_sub_, depth_sub_,
                                       info_sub_, depth_info_sub_);
      sync4_->getPolicy()->setMaxIntervalDuration(
          ros::Duration(params_.max_skew_s));
      sync4_->registerCallback(&RecognitionNode::OnImages4, this);
    } else {
      sync3_ = std::make_unique<Sync3>(Policy3(q), color_sub_, depth_sub_,
                                       info_sub_);
      sync3_->getPolicy()->setMaxIntervalDuration(
          ros::Duration(params_.max_skew_s));
      sync3_->registerCallback(&RecognitionNode::OnImages3, this);
    }
    ROS_INFO("objrec_ros: recognizing %s + %s + %s%s",
             color_sub_.getTopic().c_str(), depth_sub_.getTopic().c_str(),
             info_sub_.getTopic().c_str(),
             params_.use_depth_camera_info
                 ? (" + " + depth_info_sub_.getTopic()).c_str()
                 : "");
  }

 private:
  using Policy3 =
      message_filters::sync_policies::ApproximateTime<Image, Image, CameraInfo>;
  using Policy4 =
      message_filters::sync_policies::ApproximateTime<Image, Image, CameraInfo,
                                                      CameraInfo>;
  using Sync3 = message_filters::Synchronizer<Policy3>;
  using Sync4 = message_filters::Synchronizer<Policy4>;

  void LoadModel() {
    recognition_.reset();
    const Gallery gallery =
        Gallery::Open(params_.gallery, Gallery::Mode::kReadOnly);
    model_ = std::make_unique<RecognitionModel>(
        LoadGalleryModel(gallery, registry_));
    recognition_ = std::make_unique<Recognition>(*model_, params_.options);
    ROS_INFO("objrec_ros: gallery %s, revision %lld, %d objects",
             params_.gallery.c_str(),
             static_cast<long long>(gallery.Revision()),
             model_->labels().size());
  }

  void OnImages3(const Image::ConstPtr& color, const Image::ConstPtr& depth,
                 const CameraInfo::ConstPtr& info) {
    Handle(color->header, [&] {
      return FrameFromImages(
          *color, *depth, *info, nullptr, Eigen::Isometry3d::Identity(),
          InputName(color_sub_.getTopic(), color->header), Sources());
    });
  }

  void OnImages4(const Image::ConstPtr& color, const Image::ConstPtr& depth,
                 const CameraInfo::ConstPtr& info,
                 const CameraInfo::ConstPtr& depth_info) {
    Handle(color->header, [&] {
      Eigen::Isometry3d color_from_depth = Eigen::Isometry3d::Identity();
      if (depth->header.frame_id != color->header.frame_id) {
        try {
          color_from_depth =
              IsometryOf(tf_buffer_
                             .lookupTransform(
                                 color->header.frame_id, depth->header.frame_id,
                                 depth->header.stamp, ros::Duration(0.1))
                             .transform);
        } catch (const tf2::TransformException& e) {
          throw Error("no transform from " + depth->header.frame_id + " to " +
                      color->header.frame_id + ": " + e.what());
        }
      }
      return FrameFromImages(
          *color, *depth, *info, depth_info.get(), color_from_depth,
          InputName(color_sub_.getTopic(), color->header), Sources());
    });
  }

  void OnCloud(const sensor_msgs::PointCloud2::ConstPtr& cloud) {
    Handle(cloud->header, [&] {
      return FrameFromCloud(*cloud,
                            InputName(cloud_sub_.getTopic(), cloud->header));
    });
  }

  FrameSources Sources() const {
    FrameSources s;
    s.color = color_sub_.getTopic();
    s.depth = depth_sub_.getTopic();
    s.color_info = info_sub_.getTopic();
    s.depth_info = depth_info_sub_.getTopic();
    return s;
  }

  static std::string InputName(const std::string& topic,
                               const std_msgs::Header& header) {
    return topic + "@" + StampText(header.stamp);
  }

  // Converts, recognizes and publishes one frame; a frame that cannot be
  // converted or recognized is published with status "error".
  template <typename MakeFrame>
  void Handle(const std_msgs::Header& header, MakeFrame make_frame) {
    InputResult result;
    result.input = InputName("frame", header);
    cv::Mat color;
    try {
      const auto start = std::chrono::steady_clock::now();
      Frame frame = make_frame();
      result.input = frame.source;
      result.read_ms = std::chrono::duration<double, std::milli>(
                           std::chrono::steady_clock::now() - start)
                           .count();
      const double read_ms = result.read_ms;
      result = recognition_->RecognizeFrame(frame, &pool_);
      result.read_ms = read_ms;
      color = frame.color;
      last_frame_ = std::move(frame);
    } catch (const InternalError&) {
      throw;
    } catch (const Error& e) {
      result.status = "error";
      result.error = e.what();
      ROS_WARN("objrec_ros: %s", e.what());
    }
    std_msgs::String json;
    json.data = RecognitionResultsJson({result}, recognition_->threshold());
    objects_pub_.publish(json);
    markers_pub_.publish(MarkersOf(result, header));
    if (!color.empty() && annotated_pub_.getNumSubscribers() > 0)
      annotated_pub_.publish(
          ImageFromColor(DrawRecognition(color, result.candidates), header));
  }

  // Names the candidates of the last frame (as `objrec learn --names`),
  // stores them, retrains as the stored models were trained and reloads the
  // models.
  bool OnLearn(objrec_ros::Learn::Request& request,
               objrec_ros::Learn::Response& response) {
    try {
      if (!last_frame_)
        throw Error("no frame has been recognized yet: nothing to learn");
      Gallery gallery =
          Gallery::Open(params_.gallery, Gallery::Mode::kReadWrite);
      const std::vector<std::string> list = request.names;
      const Namer namer = [&](const InputCandidates& input, const cv::Mat&) {
        if (list.size() > input.candidates.size())
          throw Error(std::to_string(list.size()) + " names for " +
                      std::to_string(input.candidates.size()) +
                      " candidates of the last frame");
        CandidateNames names(input.candidates.size());
        for (size_t i = 0; i < list.size(); ++i)
          if (list[i] != "-" && !list[i].empty()) names[i] = list[i];
        return names;
      };
      LearnOptions options;
      options.input = params_.options.input;
      options.labelled_by = "ros";
      const std::vector<LearnedInput> learned =
          LearnFromInputs(gallery,
                          {Input(last_frame_->source,
                                 [frame = *last_frame_] { return frame; })},
                          namer, options);
      std::string message;
      int stored = 0;
      for (const auto& [id, name] : learned.at(0).named) {
        message +=
            (message.empty() ? "" : ", ") + std::to_string(id) + " = " + name;
        ++stored;
      }
      message = "stored " + std::to_string(stored) + " views (" + message +
                "); gallery revision " + std::to_string(gallery.Revision());
      if (stored > 0 && gallery.Objects().size() >= 2) {
        const GalleryTrainingReport report =
            TrainGallery(gallery, StoredTrainingOptions(gallery), registry_,
                         TrainingContext(&pool_, params_.seed));
        message +=
            std::string("; ") + (report.incremental ? "incremental" : "full") +
            " training on " + std::to_string(report.num_views) + " views of " +
            std::to_string(report.num_objects) + " objects";
        LoadModel();
      }
      response.success = stored > 0;
      response.message = message;
      response.revision = gallery.Revision();
      ROS_INFO("objrec_ros: learn: %s", message.c_str());
    } catch (const InternalError&) {
      throw;
    } catch (const Error& e) {
      response.success = false;
      response.message = e.what();
      ROS_WARN("objrec_ros: learn: %s", e.what());
    }
    return true;
  }

  ros::NodeHandle nh_, private_nh_;
  NodeParameters params_;
  RecognizerRegistry registry_;
  ThreadPool pool_;
  std::unique_ptr<RecognitionModel> model_;
  std::unique_ptr<Recognition> recognition_;
  std::optional<Frame> last_frame_;

  ros::Publisher objects_pub_, markers_pub_, annotated_pub_;
  ros::ServiceServer learn_srv_;
  ros::Subscriber cloud_sub_;
  message_filters::Subscriber<Image> color_sub_, depth_sub_;
  message_filters::Subscriber<CameraInfo> info_sub_, depth_info_sub_;
  std::unique_ptr<Sync3> sync3_;
  std::unique_ptr<Sync4> sync4_;
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
};

}  // namespace
}  // namespace objrec::ros1

int main(int argc, char** argv) {
  ros::init(argc, argv, "objrec");
  try {
    objrec::ros1::RecognitionNode node(ros::NodeHandle(), ros::NodeHandle("~"));
    ros::spin();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "objrec_ros: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
