#include "objrec/io/camera_preset.h"

#include <cmath>
#include <numeric>

#include "objrec/core/error.h"
#include "objrec/io/camera_json.h"
#include "objrec/io/file_internal.h"
#include "objrec/io/image_io.h"

namespace objrec {
namespace {

struct Preset {
  const char* name;
  int width, height;
  double fx, fy, cx, cy;
  double depth_scale_m;
};

// OpenNI's and ROS openni_launch's default Kinect v1 / Xtion calibration,
// and the calibrations the TUM RGB-D benchmark publishes for its three
// Kinects (depth PNGs in units of 1/5000 m).
constexpr Preset kPresets[] = {
    {"kinect", 640, 480, 525.0, 525.0, 319.5, 239.5, 0.001},
    {"xtion", 640, 480, 525.0, 525.0, 319.5, 239.5, 0.001},
    {"primesense", 640, 480, 525.0, 525.0, 319.5, 239.5, 0.001},
    {"openni", 640, 480, 525.0, 525.0, 319.5, 239.5, 0.001},
    {"tum_fr1", 640, 480, 517.3, 516.5, 318.6, 255.3, 0.0002},
    {"tum_fr2", 640, 480, 520.9, 521.0, 325.1, 249.7, 0.0002},
    {"tum_fr3", 640, 480, 535.4, 539.2, 320.1, 247.6, 0.0002},
};

const Preset* FindPreset(const std::string& name) {
  for (const Preset& preset : kPresets)
    if (name == preset.name) return &preset;
  return nullptr;
}

std::string SizeText(const cv::Size& size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

std::string PresetList() {
  std::string list;
  for (const std::string& name : CameraPresetNames())
    list += (list.empty() ? "" : ", ") + name;
  return list;
}

// One registered camera of `size` from a preset, scaled when the image has
// the preset's aspect ratio at another size.
Camera PresetCamera(const Preset& preset, const cv::Size& size) {
  Camera camera;
  camera.width = preset.width;
  camera.height = preset.height;
  camera.fx = preset.fx;
  camera.fy = preset.fy;
  camera.cx = preset.cx;
  camera.cy = preset.cy;
  if (size.width == preset.width && size.height == preset.height) return camera;
  // Same aspect ratio: width * preset.height == height * preset.width.
  if (static_cast<int64_t>(size.width) * preset.height !=
      static_cast<int64_t>(size.height) * preset.width)
    throw Error(std::string("camera preset ") + preset.name + " is for " +
                SizeText({preset.width, preset.height}) +
                " images (or the same aspect ratio); these are " +
                SizeText(size) + ": give --intrinsics fx,fy,cx,cy instead");
  Camera scaled = camera.Scaled(static_cast<double>(size.width) / preset.width);
  scaled.width = size.width;
  scaled.height = size.height;
  return scaled;
}

}  // namespace

std::vector<std::string> CameraPresetNames() {
  std::vector<std::string> names;
  for (const Preset& preset : kPresets) names.push_back(preset.name);
  return names;
}

bool IsCameraPreset(const std::string& name) {
  return FindPreset(name) != nullptr;
}

void PairCamera::Check() const {
  if (camera.empty() == intrinsics.empty())
    throw Error(
        "a colour + depth pair needs its camera: give either --camera (a "
        "preset: " +
        PresetList() +
        "; or a camera.json file) or --intrinsics "
        "fx,fy,cx,cy[,depth_scale_m], not both");
  if (!camera.empty()) {
    if (IsCameraPreset(camera)) return;
    const io_internal::PathState state = io_internal::StatPath(camera);
    if (state.kind != io_internal::PathKind::kFile)
      throw Error("--camera " + camera + ": neither a camera preset (" +
                  PresetList() + ") nor a camera.json file");
    return;
  }
  if (intrinsics.size() != 4 && intrinsics.size() != 5)
    throw Error(
        "--intrinsics needs 4 or 5 numbers: fx,fy,cx,cy[,depth_scale_m]");
  for (double value : intrinsics)
    if (!std::isfinite(value))
      throw Error("--intrinsics: every number must be finite");
  if (!(intrinsics[0] > 0 && intrinsics[0] <= 1e6 && intrinsics[1] > 0 &&
        intrinsics[1] <= 1e6))
    throw Error("--intrinsics: fx and fy must be in (0, 1e6] pixels");
  if (std::abs(intrinsics[2]) > 1e6 || std::abs(intrinsics[3]) > 1e6)
    throw Error("--intrinsics: |cx| and |cy| must be at most 1e6 pixels");
  if (intrinsics.size() == 5 && !(intrinsics[4] > 0 && intrinsics[4] <= 1))
    throw Error(
        "--intrinsics: depth_scale_m must be in (0, 1] metres per unit");
}

void ApplyPairCamera(const PairCamera& camera, const cv::Size& color_size,
                     const cv::Size& depth_size, Frame& frame) {
  camera.Check();
  if (!camera.camera.empty() && !IsCameraPreset(camera.camera)) {
    ReadCameraJson(camera.camera, frame);
    const auto fits = [](const Camera& c, const cv::Size& size) {
      return c.width == size.width && c.height == size.height;
    };
    if (!fits(frame.color_camera, color_size))
      throw Error(
          camera.camera + ": describes a " +
          SizeText({frame.color_camera.width, frame.color_camera.height}) +
          " colour camera but the colour image is " + SizeText(color_size));
    if (!fits(frame.depth_camera, depth_size))
      throw Error(
          camera.camera + ": describes a " +
          SizeText({frame.depth_camera.width, frame.depth_camera.height}) +
          " depth camera but the depth image is " + SizeText(depth_size));
    return;
  }
  if (color_size != depth_size)
    throw Error("the colour image is " + SizeText(color_size) +
                " but the depth image is " + SizeText(depth_size) +
                ": a preset or --intrinsics describes one registered camera "
                "(give a camera.json with both cameras for an unregistered "
                "pair)");
  Camera one;
  double depth_scale_m = 0.001;
  if (const Preset* preset = FindPreset(camera.camera)) {
    one = PresetCamera(*preset, color_size);
    depth_scale_m = preset->depth_scale_m;
  } else {
    one.width = color_size.width;
    one.height = color_size.height;
    one.fx = camera.intrinsics[0];
    one.fy = camera.intrinsics[1];
    one.cx = camera.intrinsics[2];
    one.cy = camera.intrinsics[3];
    if (camera.intrinsics.size() == 5) depth_scale_m = camera.intrinsics[4];
  }
  frame.color_camera = frame.depth_camera = one;
  frame.depth_scale_m = depth_scale_m;
  frame.color_from_depth = Eigen::Isometry3d::Identity();
  frame.world_from_camera.reset();
}

Frame ReadFramePair(const std::string& color_path,
                    const std::string& depth_path, const PairCamera& camera) {
  camera.Check();
  Frame frame;
  frame.source = color_path;
  frame.color = ReadColorImage(color_path);
  frame.depth = ReadDepthImage(depth_path);
  try {
    ApplyPairCamera(camera, frame.color.size(), frame.depth.size(), frame);
  } catch (const Error& e) {
    throw Error(color_path + " + " + depth_path + ": " + e.what());
  }
  frame.Check();
  return frame;
}

}  // namespace objrec
