#include <sensor_msgs/image_encodings.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "objrec/core/error.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/pcd.h"
#include "objrec/ros/ros_conversions_internal.h"

namespace objrec::ros1 {
namespace {

namespace enc = sensor_msgs::image_encodings;

// A view of the message's pixels (no copy); checks endianness and sizes.
cv::Mat PixelsOf(const sensor_msgs::Image& image, int type,
                 const std::string& what) {
  if (image.is_bigendian)
    throw Error(what + ": big-endian " + image.encoding +
                " images are not supported");
  if (image.width == 0 || image.height == 0)
    throw Error(what + ": empty image");
  const size_t row = image.width * CV_ELEM_SIZE(type);
  if (image.step < row ||
      image.data.size() < static_cast<size_t>(image.step) * image.height)
    throw Error(what + ": " + std::to_string(image.data.size()) +
                " data bytes do not hold " + std::to_string(image.width) + "x" +
                std::to_string(image.height) + " " + image.encoding +
                " pixels with step " + std::to_string(image.step));
  return cv::Mat(static_cast<int>(image.height), static_cast<int>(image.width),
                 type, const_cast<uint8_t*>(image.data.data()), image.step);
}

}  // namespace

Camera CameraFromInfo(const sensor_msgs::CameraInfo& info,
                      const std::string& what) {
  if (info.binning_x > 1 || info.binning_y > 1)
    throw Error(what + ": binned camera_info is not supported");
  if (info.roi.width != 0 &&
      (info.roi.width != info.width || info.roi.height != info.height))
    throw Error(what +
                ": camera_info with a region of interest is not "
                "supported");
  Camera camera;
  camera.width = static_cast<int>(info.width);
  camera.height = static_cast<int>(info.height);
  camera.fx = info.K[0];
  camera.fy = info.K[4];
  camera.cx = info.K[2];
  camera.cy = info.K[5];
  const std::string& model = info.distortion_model;
  bool all_zero = true;
  for (double d : info.D) all_zero = all_zero && d == 0;
  if (model == "plumb_bob" || model == "rational_polynomial") {
    if (!all_zero) camera.distortion.assign(info.D.begin(), info.D.end());
  } else if (!all_zero) {
    throw Error(what + ": distortion model '" + model +
                "' is not supported (plumb_bob, rational_polynomial)");
  }
  if (!camera.IsValid() || !std::isfinite(camera.fx) ||
      !std::isfinite(camera.fy) || !std::isfinite(camera.cx) ||
      !std::isfinite(camera.cy))
    throw Error(what + ": invalid camera_info (size " +
                std::to_string(info.width) + "x" + std::to_string(info.height) +
                ", fx " + std::to_string(info.K[0]) + ", fy " +
                std::to_string(info.K[4]) + ")");
  return camera;
}

cv::Mat ColorFromImage(const sensor_msgs::Image& image,
                       const std::string& what) {
  const std::string& e = image.encoding;
  cv::Mat bgr;
  if (e == enc::BGR8) {
    PixelsOf(image, CV_8UC3, what).copyTo(bgr);
  } else if (e == enc::RGB8) {
    cv::cvtColor(PixelsOf(image, CV_8UC3, what), bgr, cv::COLOR_RGB2BGR);
  } else if (e == enc::BGRA8) {
    cv::cvtColor(PixelsOf(image, CV_8UC4, what), bgr, cv::COLOR_BGRA2BGR);
  } else if (e == enc::RGBA8) {
    cv::cvtColor(PixelsOf(image, CV_8UC4, what), bgr, cv::COLOR_RGBA2BGR);
  } else if (e == enc::MONO8) {
    cv::cvtColor(PixelsOf(image, CV_8UC1, what), bgr, cv::COLOR_GRAY2BGR);
  } else {
    throw Error(what + ": colour encoding '" + e +
                "' is not supported (rgb8, bgr8, rgba8, bgra8, mono8)");
  }
  return bgr;
}

cv::Mat DepthFromImage(const sensor_msgs::Image& image, const std::string& what,
                       double* depth_scale_m) {
  const std::string& e = image.encoding;
  cv::Mat depth;
  if (e == enc::TYPE_16UC1 || e == enc::MONO16) {
    PixelsOf(image, CV_16UC1, what).copyTo(depth);
    *depth_scale_m = 0.001;
  } else if (e == enc::TYPE_32FC1) {
    PixelsOf(image, CV_32FC1, what).copyTo(depth);
    *depth_scale_m = 1.0;
  } else {
    throw Error(what + ": depth encoding '" + e +
                "' is not supported (16UC1 millimetres, 32FC1 metres)");
  }
  return depth;
}

Frame FrameFromImages(const sensor_msgs::Image& color,
                      const sensor_msgs::Image& depth,
                      const sensor_msgs::CameraInfo& color_info,
                      const sensor_msgs::CameraInfo* depth_info,
                      const Eigen::Isometry3d& color_from_depth,
                      const std::string& source, const FrameSources& names) {
  Frame frame;
  frame.source = source;
  frame.color = ColorFromImage(color, names.color);
  frame.depth = DepthFromImage(depth, names.depth, &frame.depth_scale_m);
  frame.color_camera = CameraFromInfo(color_info, names.color_info);
  frame.depth_camera = depth_info
                           ? CameraFromInfo(*depth_info, names.depth_info)
                           : frame.color_camera;
  frame.color_from_depth = color_from_depth;
  const auto size_text = [](int w, int h) {
    return std::to_string(w) + "x" + std::to_string(h);
  };
  if (frame.color.cols != frame.color_camera.width ||
      frame.color.rows != frame.color_camera.height)
    throw Error(names.color + ": " +
                size_text(frame.color.cols, frame.color.rows) + " image, but " +
                names.color_info + " says " +
                size_text(frame.color_camera.width, frame.color_camera.height));
  if (frame.depth.cols != frame.depth_camera.width ||
      frame.depth.rows != frame.depth_camera.height)
    throw Error(names.depth + ": " +
                size_text(frame.depth.cols, frame.depth.rows) + " image, but " +
                (depth_info ? names.depth_info
                            : names.color_info +
                                  " (no depth camera_info: depth must be "
                                  "registered to the colour camera)") +
                " says " +
                size_text(frame.depth_camera.width, frame.depth_camera.height));
  frame.Check();
  return frame;
}

Frame FrameFromCloud(const sensor_msgs::PointCloud2& msg,
                     const std::string& source) {
  if (msg.is_bigendian)
    throw Error(source + ": big-endian point clouds are not supported");
  const size_t n = static_cast<size_t>(msg.width) * msg.height;
  if (n == 0) throw Error(source + ": empty point cloud");
  if (msg.point_step == 0 || msg.row_step < msg.width * msg.point_step ||
      msg.data.size() < static_cast<size_t>(msg.row_step) * msg.height)
    throw Error(source + ": " + std::to_string(msg.data.size()) +
                " data bytes do not hold " + std::to_string(msg.width) + "x" +
                std::to_string(msg.height) + " points of " +
                std::to_string(msg.point_step) + " bytes");
  struct Field {
    int offset = -1;
    uint8_t datatype = 0;
  };
  const auto find = [&](const char* name) {
    Field f;
    for (const sensor_msgs::PointField& pf : msg.fields)
      if (pf.name == name && pf.count >= 1) {
        f.offset = static_cast<int>(pf.offset);
        f.datatype = pf.datatype;
      }
    if (f.offset >= 0 &&
        f.offset + (f.datatype == sensor_msgs::PointField::FLOAT64 ? 8 : 4) >
            static_cast<int>(msg.point_step))
      throw Error(source + ": field '" + name + "' lies outside the point");
    return f;
  };
  const Field x = find("x"), y = find("y"), z = find("z");
  Field rgb = find("rgb");
  if (rgb.offset < 0) rgb = find("rgba");
  for (const auto& [name, f] : {std::pair{"x", x}, {"y", y}, {"z", z}})
    if (f.offset < 0 || (f.datatype != sensor_msgs::PointField::FLOAT32 &&
                         f.datatype != sensor_msgs::PointField::FLOAT64))
      throw Error(source + ": the cloud needs a FLOAT32 or FLOAT64 field '" +
                  name + "'");
  if (rgb.offset >= 0 && rgb.datatype != sensor_msgs::PointField::FLOAT32 &&
      rgb.datatype != sensor_msgs::PointField::UINT32)
    throw Error(source + ": the rgb field must be FLOAT32 or UINT32");
  PointCloudData cloud;
  cloud.width = static_cast<int>(msg.width);
  cloud.height = static_cast<int>(msg.height);
  cloud.organized = msg.height > 1;
  cloud.x.resize(n);
  cloud.y.resize(n);
  cloud.z.resize(n);
  if (rgb.offset >= 0) {
    cloud.r.resize(n);
    cloud.g.resize(n);
    cloud.b.resize(n);
  }
  const auto read = [](const uint8_t* p, uint8_t type) {
    if (type == sensor_msgs::PointField::FLOAT64) {
      double v;
      std::memcpy(&v, p, 8);
      return static_cast<float>(v);
    }
    float v;
    std::memcpy(&v, p, 4);
    return v;
  };
  for (size_t row = 0; row < msg.height; ++row)
    for (size_t col = 0; col < msg.width; ++col) {
      const uint8_t* p =
          msg.data.data() + row * msg.row_step + col * msg.point_step;
      const size_t i = row * msg.width + col;
      cloud.x[i] = read(p + x.offset, x.datatype);
      cloud.y[i] = read(p + y.offset, y.datatype);
      cloud.z[i] = read(p + z.offset, z.datatype);
      if (rgb.offset >= 0) {
        uint32_t packed;
        std::memcpy(&packed, p + rgb.offset, 4);
        cloud.r[i] = (packed >> 16) & 0xff;
        cloud.g[i] = (packed >> 8) & 0xff;
        cloud.b[i] = packed & 0xff;
      }
    }
  return FrameFromPointCloud(cloud, source);
}

sensor_msgs::Image ImageFromColor(const cv::Mat& bgr,
                                  const std_msgs::Header& header) {
  OBJREC_CHECK(bgr.type() == CV_8UC3, "colour must be CV_8UC3");
  sensor_msgs::Image image;
  image.header = header;
  image.encoding = enc::BGR8;
  image.width = bgr.cols;
  image.height = bgr.rows;
  image.step = bgr.cols * 3;
  image.data.resize(static_cast<size_t>(image.step) * bgr.rows);
  for (int r = 0; r < bgr.rows; ++r)
    std::memcpy(image.data.data() + r * image.step, bgr.ptr(r), image.step);
  return image;
}

sensor_msgs::Image ImageFromDepth(const Frame& frame,
                                  const std_msgs::Header& header) {
  OBJREC_CHECK(frame.HasDepth(), "the frame has no depth");
  cv::Mat depth;
  sensor_msgs::Image image;
  if (frame.depth.type() == CV_16UC1 && frame.depth_scale_m == 0.001) {
    depth = frame.depth;
    image.encoding = enc::TYPE_16UC1;
  } else {
    depth = frame.DepthMetres();
    image.encoding = enc::TYPE_32FC1;
  }
  image.header = header;
  image.width = depth.cols;
  image.height = depth.rows;
  image.step = depth.cols * depth.elemSize();
  image.data.resize(static_cast<size_t>(image.step) * depth.rows);
  for (int r = 0; r < depth.rows; ++r)
    std::memcpy(image.data.data() + r * image.step, depth.ptr(r), image.step);
  return image;
}

sensor_msgs::CameraInfo InfoFromCamera(const Camera& camera,
                                       const std_msgs::Header& header) {
  sensor_msgs::CameraInfo info;
  info.header = header;
  info.width = camera.width;
  info.height = camera.height;
  info.distortion_model =
      camera.distortion.size() > 5 ? "rational_polynomial" : "plumb_bob";
  info.D = camera.distortion;
  info.D.resize(info.D.size() > 5 ? 8 : 5, 0.0);
  info.K = {camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {camera.fx, 0, camera.cx, 0, 0, camera.fy, camera.cy, 0, 0, 0, 1, 0};
  return info;
}

sensor_msgs::PointCloud2 CloudFromFrame(const Frame& frame,
                                        const std_msgs::Header& header) {
  if (!frame.IsRegistered())
    throw Error(frame.source +
                ": a point cloud needs colour and depth in one camera");
  const cv::Mat points = frame.DepthPoints();
  sensor_msgs::PointCloud2 cloud;
  cloud.header = header;
  cloud.width = points.cols;
  cloud.height = points.rows;
  const char* names[] = {"x", "y", "z", "rgb"};
  for (int i = 0; i < 4; ++i) {
    sensor_msgs::PointField f;
    f.name = names[i];
    f.offset = 4 * i;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    cloud.fields.push_back(f);
  }
  cloud.point_step = 16;
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_dense = false;
  cloud.data.resize(static_cast<size_t>(cloud.row_step) * cloud.height);
  for (int r = 0; r < points.rows; ++r)
    for (int c = 0; c < points.cols; ++c) {
      uint8_t* p = cloud.data.data() + r * cloud.row_step + c * 16;
      const cv::Vec3f xyz = points.at<cv::Vec3f>(r, c);
      const cv::Vec3b bgr = frame.color.at<cv::Vec3b>(r, c);
      const uint32_t packed =
          (uint32_t{bgr[2]} << 16) | (uint32_t{bgr[1]} << 8) | uint32_t{bgr[0]};
      std::memcpy(p, &xyz[0], 12);
      std::memcpy(p + 12, &packed, 4);
    }
  return cloud;
}

visualization_msgs::MarkerArray MarkersOf(const InputResult& result,
                                          const std_msgs::Header& header) {
  visualization_msgs::MarkerArray markers;
  visualization_msgs::Marker clear;
  clear.header = header;
  clear.ns = "objrec";
  clear.action = visualization_msgs::Marker::DELETEALL;
  markers.markers.push_back(clear);
  for (const CandidateResult& c : result.candidates) {
    if (!c.centroid_m) continue;
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = "objrec";
    m.action = visualization_msgs::Marker::ADD;
    m.pose.position.x = c.centroid_m->x();
    m.pose.position.y = c.centroid_m->y();
    m.pose.position.z = c.centroid_m->z();
    m.pose.orientation.w = 1;
    const double size =
        c.extent_m ? std::max(0.02, c.extent_m->maxCoeff()) : 0.05;
    m.id = 2 * c.id;
    m.type = visualization_msgs::Marker::SPHERE;
    m.scale.x = m.scale.y = m.scale.z = size;
    m.color.a = 0.4f;
    m.color.r = c.label ? 0.1f : 0.6f;
    m.color.g = c.label ? 0.8f : 0.6f;
    m.color.b = c.label ? 0.2f : 0.6f;
    markers.markers.push_back(m);
    m.id = 2 * c.id + 1;
    m.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    // Above the object: -y is up in an optical frame.
    m.pose.position.y -= 0.5 * size + 0.03;
    m.scale.x = m.scale.y = 0;
    m.scale.z = 0.04;
    m.color.r = m.color.g = m.color.b = m.color.a = 1.0f;
    char confidence[16];
    std::snprintf(confidence, sizeof confidence, " %.2f", c.confidence);
    m.text = (c.label ? *c.label : "unknown") + confidence;
    markers.markers.push_back(m);
  }
  return markers;
}

}  // namespace objrec::ros1
