#include "objrec/io/frame_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include "objrec/core/error.h"
#include "objrec/io/camera_json.h"
#include "objrec/io/file_internal.h"
#include "objrec/io/image_io.h"
#include "objrec/io/output.h"

namespace objrec {
namespace {

namespace fs = std::filesystem;

constexpr char kFrameFolderFiles[] =
    "camera.json, color.png or color.jpg, and depth.png";
constexpr char kFrameFolderContents[] =
    "a frame folder holds camera.json, color.png or color.jpg, and depth.png";

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

bool IsFinitePoint(const PointCloudData& cloud, size_t i) {
  return std::isfinite(cloud.x[i]) && std::isfinite(cloud.y[i]) &&
         std::isfinite(cloud.z[i]);
}

// Least-squares line value = slope * t + offset; returns false when the t
// values do not spread enough to fit it.
bool FitLine(const std::vector<double>& t, const std::vector<double>& value,
             double& slope, double& offset, double& max_residual) {
  const size_t n = t.size();
  if (n < 2) return false;
  double mean_t = 0, mean_value = 0;
  for (size_t i = 0; i < n; ++i) {
    mean_t += t[i];
    mean_value += value[i];
  }
  mean_t /= n;
  mean_value /= n;
  double covariance = 0, variance = 0;
  for (size_t i = 0; i < n; ++i) {
    covariance += (t[i] - mean_t) * (value[i] - mean_value);
    variance += (t[i] - mean_t) * (t[i] - mean_t);
  }
  if (!(variance > 1e-12 * n)) return false;
  slope = covariance / variance;
  offset = mean_value - slope * mean_t;
  max_residual = 0;
  for (size_t i = 0; i < n; ++i)
    max_residual =
        std::max(max_residual, std::abs(slope * t[i] + offset - value[i]));
  return true;
}

Camera FitOrganizedCamera(const PointCloudData& cloud,
                          const std::string& source) {
  std::vector<double> a, u, b, v;
  size_t behind = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!IsFinitePoint(cloud, i)) continue;
    if (!(cloud.z[i] > 0)) {
      ++behind;
      continue;
    }
    a.push_back(static_cast<double>(cloud.x[i]) / cloud.z[i]);
    b.push_back(static_cast<double>(cloud.y[i]) / cloud.z[i]);
    u.push_back(static_cast<double>(i % cloud.width));
    v.push_back(static_cast<double>(i / cloud.width));
  }
  if (a.empty() && behind > 0)
    throw Error(source +
                ": every finite point has z <= 0; objrec needs clouds in the "
                "camera frame with z pointing forward");
  Camera camera;
  camera.width = cloud.width;
  camera.height = cloud.height;
  double residual_u = 0, residual_v = 0;
  if (!FitLine(a, u, camera.fx, camera.cx, residual_u) ||
      !FitLine(b, v, camera.fy, camera.cy, residual_v))
    throw Error(source +
                ": too few finite points spread over the image to fit the "
                "camera of the organized cloud");
  const double residual = std::max(residual_u, residual_v);
  if (residual <= 0.5 && (camera.fx < 0 || camera.fy < 0))
    throw Error(source + ": organized cloud is " +
                (camera.fx < 0 && camera.fy < 0 ? "rotated by 180 degrees"
                                                : "mirrored") +
                ": its camera fit has a negative focal length (fx " +
                std::to_string(camera.fx) + ", fy " +
                std::to_string(camera.fy) +
                " px); objrec needs x to grow to the right of the grid, y "
                "downwards and z forward");
  if (!(camera.fx > 0) || !(camera.fy > 0) || residual > 0.5)
    throw Error(source +
                ": organized cloud is not a pinhole projection of its grid "
                "(camera fit residual " +
                std::to_string(residual) +
                " px; was it transformed out of the camera frame?)");
  return camera;
}

Camera KnownCamera(double cx, double cy) {
  Camera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 525.0;
  camera.cx = cx;
  camera.cy = cy;
  return camera;
}

// The pixel index of every point of an unorganized cloud under `camera`
// (-1 for non-finite points), or an empty vector when some finite point does
// not land on its own integer pixel.
std::vector<int> ProjectOntoGrid(const PointCloudData& cloud,
                                 const Camera& camera) {
  constexpr double kTolerancePx = 0.02;
  std::vector<int> pixel_of_point(cloud.size(), -1);
  std::vector<bool> taken(static_cast<size_t>(camera.width) * camera.height);
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!IsFinitePoint(cloud, i)) continue;
    if (!(cloud.z[i] > 0)) return {};
    const double u = camera.fx * cloud.x[i] / cloud.z[i] + camera.cx;
    const double v = camera.fy * cloud.y[i] / cloud.z[i] + camera.cy;
    const double ui = std::round(u), vi = std::round(v);
    if (std::abs(u - ui) > kTolerancePx || std::abs(v - vi) > kTolerancePx)
      return {};
    if (ui < 0 || vi < 0 || ui >= camera.width || vi >= camera.height)
      return {};
    const int pixel =
        static_cast<int>(vi) * camera.width + static_cast<int>(ui);
    if (taken[pixel]) return {};
    taken[pixel] = true;
    pixel_of_point[i] = pixel;
  }
  return pixel_of_point;
}

bool Exists(const fs::path& path) {
  return io_internal::PathExists(path.string());
}

Frame ReadFrameFolder(const std::string& dir) {
  const fs::path folder(dir);
  Frame frame;
  frame.source = dir;
  ReadCameraJson((folder / "camera.json").string(), frame);

  fs::path color_path = folder / "color.png";
  if (!Exists(color_path)) color_path = folder / "color.jpg";
  if (!Exists(color_path))
    throw Error(dir + ": no color.png or color.jpg (" +
                std::string(kFrameFolderContents) + ")");
  frame.color = ReadColorImage(color_path.string());
  if (frame.color.cols != frame.color_camera.width ||
      frame.color.rows != frame.color_camera.height)
    throw Error(color_path.string() + ": colour image is " +
                SizeText(frame.color.cols, frame.color.rows) +
                " but camera.json says " +
                SizeText(frame.color_camera.width, frame.color_camera.height));

  const fs::path depth_path = folder / "depth.png";
  if (!Exists(depth_path))
    throw Error(dir + ": no depth.png (" + std::string(kFrameFolderContents) +
                ")");
  frame.depth = ReadDepthImage(depth_path.string());
  if (frame.depth.cols != frame.depth_camera.width ||
      frame.depth.rows != frame.depth_camera.height)
    throw Error(depth_path.string() + ": depth image is " +
                SizeText(frame.depth.cols, frame.depth.rows) +
                " but camera.json says " +
                SizeText(frame.depth_camera.width, frame.depth_camera.height));

  const fs::path labels_path = folder / "labels.png";
  if (Exists(labels_path)) {
    frame.labels = ReadLabelImage(labels_path.string());
    if (frame.labels.size() != frame.depth.size())
      throw Error(labels_path.string() + ": label image is " +
                  SizeText(frame.labels.cols, frame.labels.rows) +
                  " but depth.png is " +
                  SizeText(frame.depth.cols, frame.depth.rows));
  }
  frame.Check();
  return frame;
}

}  // namespace

InputKind DetectInputKind(const std::string& path) {
  const io_internal::PathState state = io_internal::StatPath(path);
  if (state.kind == io_internal::PathKind::kMissing)
    throw Error(path +
                ": no such file or folder (expected a frame folder, a "
                ".pcd file or an image)");
  if (state.kind == io_internal::PathKind::kError)
    throw Error(path + ": cannot access it (" + state.error + ")");
  if (state.kind == io_internal::PathKind::kFolder) {
    // camera.json marks a frame folder even when it is broken (a loop, a
    // folder): ReadFrame then says what is wrong with it.
    if (Exists(fs::path(path) / "camera.json")) return InputKind::kFrameFolder;
    std::error_code error;
    if (fs::is_empty(path, error) && !error)
      throw Error(path + ": empty folder (expected a frame folder: " +
                  kFrameFolderFiles + ")");
    throw Error(path +
                ": folder has no camera.json (expected a frame folder: " +
                kFrameFolderFiles + ")");
  }
  if (state.kind == io_internal::PathKind::kOther)
    throw Error(path +
                ": is not a regular file (a device, FIFO or socket; expected "
                "a frame folder, a .pcd file or an image)");
  if (io_internal::LowerExtension(path) == ".pcd") return InputKind::kPcd;
  if (io_internal::IsImageExtension(path)) return InputKind::kImage;
  throw Error(path +
              ": unknown input type (expected a frame folder, a .pcd file or "
              "an image: .png .jpg .jpeg .bmp .tif .tiff)");
}

std::string FrameStem(const std::string& path) {
  // A bag frame, FILE@SEC.NSEC: the bag's stem and the whole stamp.
  const size_t at = path.rfind('@');
  if (at != std::string::npos && path.find('/', at) == std::string::npos) {
    std::string stamp = path.substr(at + 1);
    std::replace(stamp.begin(), stamp.end(), '.', '_');
    return FrameStem(path.substr(0, at)) + "_" + stamp;
  }
  fs::path p(path);
  while (!p.empty() && p.filename().empty())
    p = p.parent_path();  // Trailing '/'.
  std::error_code error;
  if (fs::is_directory(p, error)) return p.filename().string();
  return p.stem().string();
}

Frame ReadFrame(const std::string& path) {
  switch (DetectInputKind(path)) {
    case InputKind::kImage:
      throw Error(path + ": is an image, not an RGB-D frame (" +
                  kFrameFolderContents + "; or give a .pcd file)");
    case InputKind::kPcd:
      return FrameFromPointCloud(ReadPcd(path), path);
    case InputKind::kFrameFolder:
      break;
  }
  return ReadFrameFolder(path);
}

void WriteFrameFolder(const Frame& frame, const std::string& dir) {
  frame.Check();
  if (!frame.HasDepth())
    throw Error(dir + ": cannot write a frame folder without a depth image");
  CreateOutputFolder(dir);
  const fs::path folder(dir);

  Frame written = frame;
  if (frame.depth.type() == CV_32FC1) {
    const cv::Mat metres = frame.DepthMetres();
    double max_m = 0;
    cv::minMaxLoc(metres, nullptr, &max_m);
    written.depth_scale_m = max_m < 6.5 ? 0.0001 : 0.001;
    if (max_m / written.depth_scale_m > 65535.0)
      throw Error(dir + ": depth up to " + std::to_string(max_m) +
                  " m does not fit a 16-bit depth.png at 1 mm per unit");
    written.depth = cv::Mat(metres.size(), CV_16UC1, cv::Scalar(0));
    for (int v = 0; v < metres.rows; ++v) {
      const float* in = metres.ptr<float>(v);
      uint16_t* out = written.depth.ptr<uint16_t>(v);
      for (int u = 0; u < metres.cols; ++u) {
        if (in[u] <= 0.f) continue;
        out[u] = static_cast<uint16_t>(
            std::max<long>(1, std::lround(in[u] / written.depth_scale_m)));
      }
    }
  }
  WriteImage((folder / "color.png").string(), frame.color);
  WriteImage((folder / "depth.png").string(), written.depth);
  if (!frame.labels.empty()) {
    double min_label = 0, max_label = 0;
    cv::minMaxLoc(frame.labels, &min_label, &max_label);
    if (min_label < 0 || max_label > 65535)
      throw Error(dir +
                  ": labels must be in [0, 65535] for a 16-bit "
                  "labels.png, got " +
                  std::to_string(static_cast<long>(min_label)) + ".." +
                  std::to_string(static_cast<long>(max_label)));
    cv::Mat labels16;
    frame.labels.convertTo(labels16, CV_16UC1);
    WriteImage((folder / "labels.png").string(), labels16);
  }
  WriteCameraJson(written, (folder / "camera.json").string());
}

Frame FrameFromPointCloud(const PointCloudData& cloud,
                          const std::string& source) {
  const size_t n = cloud.size();
  OBJREC_CHECK(cloud.y.size() == n && cloud.z.size() == n &&
                   n == static_cast<size_t>(cloud.width) * cloud.height,
               "inconsistent PointCloudData sizes");
  size_t finite = 0;
  for (size_t i = 0; i < n; ++i) finite += IsFinitePoint(cloud, i);
  if (finite == 0) throw Error(source + ": point cloud has no finite points");

  Camera camera;
  // pixel_of_point[i] = pixel index of point i, -1 when it has none.
  std::vector<int> pixel_of_point;
  if (cloud.organized) {
    camera = FitOrganizedCamera(cloud, source);
    pixel_of_point.resize(n);
    for (size_t i = 0; i < n; ++i) pixel_of_point[i] = static_cast<int>(i);
  } else {
    for (const Camera& known :
         {KnownCamera(319.5, 239.5), KnownCamera(320.0, 240.0)}) {
      pixel_of_point = ProjectOntoGrid(cloud, known);
      if (!pixel_of_point.empty()) {
        camera = known;
        break;
      }
    }
    if (pixel_of_point.empty())
      throw Error(source +
                  ": unorganized cloud that does not project onto a pixel "
                  "grid of a known camera (tried 640x480, fx = fy = 525, "
                  "cx,cy = 319.5,239.5 and 320,240)");
  }

  Frame frame;
  frame.source = source;
  frame.color_camera = frame.depth_camera = camera;
  frame.depth_scale_m = 1.0;
  const cv::Size size(camera.width, camera.height);
  frame.color = cv::Mat(size, CV_8UC3, cv::Scalar(0, 0, 0));
  frame.depth = cv::Mat(size, CV_32FC1, cv::Scalar(0));
  if (cloud.HasLabels()) frame.labels = cv::Mat(size, CV_32SC1, cv::Scalar(0));
  auto* color = frame.color.ptr<cv::Vec3b>();
  auto* depth = frame.depth.ptr<float>();
  auto* labels = cloud.HasLabels() ? frame.labels.ptr<int32_t>() : nullptr;
  for (size_t i = 0; i < n; ++i) {
    const int pixel = pixel_of_point[i];
    if (pixel < 0) continue;
    if (cloud.HasColor()) color[pixel] = {cloud.b[i], cloud.g[i], cloud.r[i]};
    if (!IsFinitePoint(cloud, i) || !(cloud.z[i] > 0)) continue;
    depth[pixel] = cloud.z[i];
    if (labels != nullptr) labels[pixel] = cloud.label[i];
  }
  return frame;
}

}  // namespace objrec
