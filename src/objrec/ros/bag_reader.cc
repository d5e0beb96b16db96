#include "objrec/ros/bag_reader.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <optional>

#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/ros/ros_conversions_internal.h"

namespace objrec {
namespace {

constexpr char kImageType[] = "sensor_msgs/Image";
constexpr char kInfoType[] = "sensor_msgs/CameraInfo";
constexpr char kCloudType[] = "sensor_msgs/PointCloud2";

// A message of the bag with its header stamp.
struct Stamped {
  double stamp_s = 0;
  ros::Time stamp;
  std::shared_ptr<const rosbag::MessageInstance> message;
};

// The message of `list` (sorted by stamp) nearest to `t`, or -1.
int Nearest(const std::vector<Stamped>& list, double t) {
  const auto it = std::lower_bound(
      list.begin(), list.end(), t,
      [](const Stamped& s, double v) { return s.stamp_s < v; });
  int best = -1;
  if (it != list.end()) best = static_cast<int>(it - list.begin());
  if (it != list.begin()) {
    const int before = static_cast<int>(it - list.begin()) - 1;
    if (best < 0 || t - list[before].stamp_s <= list[best].stamp_s - t)
      best = before;
  }
  return best;
}

template <typename Message>
boost::shared_ptr<Message> Instantiate(const rosbag::MessageInstance& m,
                                       const std::string& path) {
  boost::shared_ptr<Message> message;
  try {
    message = m.instantiate<Message>();
  } catch (const std::exception& e) {
    throw Error(path + ": " + m.getTopic() + ": corrupt message: " + e.what());
  }
  if (!message)
    throw Error(path + ": " + m.getTopic() + ": a " + m.getDataType() +
                " message where " + ros::message_traits::datatype<Message>() +
                " was expected");
  return message;
}

}  // namespace

void BagTopics::Check() const {
  const auto valid = [](const std::string& t) {
    return !t.empty() && t.size() <= 256 &&
           std::all_of(t.begin(), t.end(), [](char c) {
             return std::isalnum(static_cast<unsigned char>(c)) || c == '/' ||
                    c == '_' || c == '~';
           });
  };
  const std::vector<std::pair<const char*, const std::string*>> named =
      cloud.empty()
          ? std::vector<std::pair<const char*,
                                  const std::string*>>{{"color topic", &color},
                                                       {"depth topic", &depth},
                                                       {"camera_info topic",
                                                        &camera_info}}
          : std::vector<std::pair<const char*, const std::string*>>{
                {"cloud topic", &cloud}};
  for (const auto& [what, topic] : named)
    if (!valid(*topic))
      throw Error("invalid bag " + std::string(what) + " '" + *topic +
                  "' (letters, digits, _ and /)");
  if (cloud.empty() && !depth_camera_info.empty() && !valid(depth_camera_info))
    throw Error("invalid bag depth camera_info topic '" + depth_camera_info +
                "'");
}

void BagReadOptions::Check() const {
  RequireInRange("max_skew_s", max_skew_s, 0.0, 10.0, Ends::kOpenLow);
}

struct BagFrameReader::Impl {
  std::string path;
  BagTopics topics;
  BagReadOptions options;
  std::unique_ptr<rosbag::Bag> bag;
  std::unique_ptr<rosbag::View> view;
  // Per frame: the colour image (or cloud), the depth image, the camera
  // infos (indices into the lists below).
  struct Entry {
    Stamped color;
    std::shared_ptr<const rosbag::MessageInstance> depth;
    int color_info = -1, depth_info = -1;
  };
  std::vector<Entry> frames;
  std::vector<Stamped> color_infos, depth_infos;
  std::vector<sensor_msgs::CameraInfo::ConstPtr> color_info_messages,
      depth_info_messages;
  mutable std::mutex mutex;
};

BagFrameReader::BagFrameReader(const std::string& path, const BagTopics& topics,
                               const BagReadOptions& options)
    : impl_(std::make_unique<Impl>()) {
  topics.Check();
  options.Check();
  Impl& s = *impl_;
  s.path = path;
  s.topics = topics;
  s.options = options;
  s.bag = std::make_unique<rosbag::Bag>();
  try {
    s.bag->open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw Error(path + ": cannot read the bag: " + e.what());
  }
  // Which topics the bag has, for the checks and their messages.
  std::map<std::string, std::string> types;
  {
    rosbag::View all(*s.bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections())
      types[c->topic] = c->datatype;
  }
  const auto listing = [&] {
    std::string text;
    for (const auto& [topic, type] : types)
      text += (text.empty() ? "" : ", ") + topic + " (" + type + ")";
    return text.empty() ? std::string("none") : text;
  };
  const bool cloud = !topics.cloud.empty();
  std::vector<std::pair<std::string, std::string>> wanted;
  if (cloud) {
    wanted = {{topics.cloud, kCloudType}};
  } else {
    wanted = {{topics.color, kImageType},
              {topics.depth, kImageType},
              {topics.camera_info, kInfoType}};
    if (!topics.depth_camera_info.empty())
      wanted.push_back({topics.depth_camera_info, kInfoType});
  }
  std::vector<std::string> query;
  for (const auto& [topic, type] : wanted) {
    const auto it = types.find(topic);
    if (it == types.end())
      throw Error(path + ": no topic " + topic + " in the bag; it has " +
                  listing());
    if (it->second != type)
      throw Error(path + ": topic " + topic + " holds " + it->second +
                  ", not " + type);
    query.push_back(topic);
  }

  // Index every message by its header stamp (messages are read once here,
  // and again when their frame is read; nothing is kept but camera_info).
  s.view = std::make_unique<rosbag::View>(*s.bag, rosbag::TopicQuery(query));
  std::vector<Stamped> colors, depths;
  try {
    for (const rosbag::MessageInstance& m : *s.view) {
      const std::string& topic = m.getTopic();
      Stamped st;
      st.message = std::make_shared<const rosbag::MessageInstance>(m);
      if (cloud) {
        st.stamp = Instantiate<sensor_msgs::PointCloud2>(m, path)->header.stamp;
        st.stamp_s = st.stamp.toSec();
        colors.push_back(st);
        continue;
      }
      if (topic == topics.camera_info || topic == topics.depth_camera_info) {
        const auto info = Instantiate<sensor_msgs::CameraInfo>(m, path);
        st.stamp = info->header.stamp;
        st.stamp_s = st.stamp.toSec();
        // The same topic may be both (registered depth named twice).
        if (topic == topics.camera_info) {
          s.color_infos.push_back(st);
          s.color_info_messages.push_back(info);
        }
        if (topic == topics.depth_camera_info) {
          s.depth_infos.push_back(st);
          s.depth_info_messages.push_back(info);
        }
        continue;
      }
      st.stamp = Instantiate<sensor_msgs::Image>(m, path)->header.stamp;
      st.stamp_s = st.stamp.toSec();
      if (topic == topics.color) colors.push_back(st);
      if (topic == topics.depth) depths.push_back(st);
    }
  } catch (const rosbag::BagException& e) {
    throw Error(path + ": corrupt bag: " + e.what());
  }
  const auto by_stamp = [](const Stamped& a, const Stamped& b) {
    return a.stamp_s < b.stamp_s;
  };
  const auto sort_with =
      [&](std::vector<Stamped>& list,
          std::vector<sensor_msgs::CameraInfo::ConstPtr>& messages) {
        std::vector<int> order(list.size());
        for (size_t i = 0; i < order.size(); ++i)
          order[i] = static_cast<int>(i);
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
          return list[a].stamp_s < list[b].stamp_s;
        });
        std::vector<Stamped> sorted_list;
        std::vector<sensor_msgs::CameraInfo::ConstPtr> sorted_messages;
        for (int i : order) {
          sorted_list.push_back(list[i]);
          sorted_messages.push_back(messages[i]);
        }
        list = std::move(sorted_list);
        messages = std::move(sorted_messages);
      };
  std::stable_sort(colors.begin(), colors.end(), by_stamp);
  std::stable_sort(depths.begin(), depths.end(), by_stamp);
  sort_with(s.color_infos, s.color_info_messages);
  sort_with(s.depth_infos, s.depth_info_messages);
  if (!cloud) {
    if (s.color_infos.empty())
      throw Error(path + ": no camera_info message on " + topics.camera_info);
    if (!topics.depth_camera_info.empty() && s.depth_infos.empty())
      throw Error(path + ": no camera_info message on " +
                  topics.depth_camera_info);
  }
  int skipped = 0;
  for (const Stamped& c : colors) {
    Impl::Entry entry;
    entry.color = c;
    if (!cloud) {
      const int d = Nearest(depths, c.stamp_s);
      if (d < 0 ||
          std::abs(depths[d].stamp_s - c.stamp_s) > options.max_skew_s) {
        ++skipped;
        continue;
      }
      entry.depth = depths[d].message;
      entry.color_info = Nearest(s.color_infos, c.stamp_s);
      if (!topics.depth_camera_info.empty())
        entry.depth_info = Nearest(s.depth_infos, c.stamp_s);
    }
    s.frames.push_back(std::move(entry));
  }
  if (skipped > 0)
    OBJREC_LOG_WARN(
        "{}: {} of {} colour images have no depth image within {} s", path,
        skipped, colors.size(), options.max_skew_s);
  if (s.frames.empty())
    throw Error(path + ": no frames: " + std::to_string(colors.size()) + " " +
                (cloud
                     ? "clouds on " + topics.cloud
                     : "colour images on " + topics.color + ", " +
                           std::to_string(depths.size()) + " depth images on " +
                           topics.depth + " (none within max_skew_s " +
                           std::to_string(options.max_skew_s) + " s)"));
}

BagFrameReader::~BagFrameReader() = default;
BagFrameReader::BagFrameReader(BagFrameReader&&) noexcept = default;
BagFrameReader& BagFrameReader::operator=(BagFrameReader&&) noexcept = default;

int BagFrameReader::size() const {
  return static_cast<int>(impl_->frames.size());
}

double BagFrameReader::Stamp(int i) const {
  OBJREC_CHECK(i >= 0 && i < size(), "frame " << i << " of " << size());
  return impl_->frames[i].color.stamp_s;
}

std::string BagFrameReader::Name(int i) const {
  OBJREC_CHECK(i >= 0 && i < size(), "frame " << i << " of " << size());
  const ros::Time& t = impl_->frames[i].color.stamp;
  char stamp[32];
  std::snprintf(stamp, sizeof stamp, "%u.%09u", t.sec, t.nsec);
  return impl_->path + "@" + stamp;
}

Frame BagFrameReader::Read(int i) const {
  OBJREC_CHECK(i >= 0 && i < size(), "frame " << i << " of " << size());
  const Impl& s = *impl_;
  const Impl::Entry& entry = s.frames[i];
  const std::string name = Name(i);
  std::lock_guard<std::mutex> lock(s.mutex);
  try {
    if (!s.topics.cloud.empty())
      return ros1::FrameFromCloud(
          *Instantiate<sensor_msgs::PointCloud2>(*entry.color.message, s.path),
          name + " " + s.topics.cloud);
    const auto color =
        Instantiate<sensor_msgs::Image>(*entry.color.message, s.path);
    const auto depth = Instantiate<sensor_msgs::Image>(*entry.depth, s.path);
    ros1::FrameSources names;
    names.color = name + " " + s.topics.color;
    names.depth = name + " " + s.topics.depth;
    names.color_info = name + " " + s.topics.camera_info;
    names.depth_info = name + " " + s.topics.depth_camera_info;
    return ros1::FrameFromImages(
        *color, *depth, *s.color_info_messages[entry.color_info],
        entry.depth_info >= 0 ? s.depth_info_messages[entry.depth_info].get()
                              : nullptr,
        entry.depth_info >= 0 ? s.options.color_from_depth
                              : Eigen::Isometry3d::Identity(),
        name, names);
  } catch (const rosbag::BagException& e) {
    throw Error(name + ": corrupt bag: " + e.what());
  }
}

}  // namespace objrec
