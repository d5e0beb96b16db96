#include "objrec/io/camera_json.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "objrec/core/error.h"
#include "objrec/io/file_internal.h"
#include "objrec/io/limits.h"
#include "objrec/io/output.h"

namespace objrec {
namespace {

using nlohmann::json;

// Bounds of the numbers in camera.json (docs/limits.md), so that every
// projection and transform stays finite in single precision.
constexpr double kMaxSidePx = 1e6;
constexpr double kMaxPixelValue = 1e6;  // |fx|, |fy|, |cx|, |cy|, pixels.
constexpr double kMaxDistortion = 1e6;
constexpr double kMaxTranslationM = 1e4;  // Of each transform, metres.
constexpr double kMaxDepthScaleM = 1.0;

// Reads the JSON fields of one camera.json, naming the file in every error.
class CameraJsonReader {
 public:
  explicit CameraJsonReader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void Fail(const std::string& problem) const {
    throw Error(path_ + ": " + problem);
  }

  double Number(const json& object, const std::string& key,
                const std::string& field) const {
    const auto it = object.find(key);
    if (it == object.end()) Fail("missing required field \"" + field + "\"");
    if (!it->is_number()) Fail("field \"" + field + "\" must be a number");
    return it->get<double>();
  }

  int Size(const json& object, const std::string& key,
           const std::string& field) const {
    const double value = Number(object, key, field);
    if (value != std::floor(value) || value <= 0 || value > kMaxSidePx)
      Fail("field \"" + field +
           "\" must be a whole number of pixels in [1, 1000000]");
    return static_cast<int>(value);
  }

  // A number in [-limit, limit].
  double Bounded(const json& object, const std::string& key,
                 const std::string& field, double limit) const {
    const double value = Number(object, key, field);
    if (!(std::abs(value) <= limit))
      Fail("field \"" + field + "\" must be in [-" + FormatNumber(limit) +
           ", " + FormatNumber(limit) + "], got " + FormatNumber(value));
    return value;
  }

  Camera ReadCamera(const json& object, const std::string& name) const {
    if (!object.is_object())
      Fail("field \"" + name +
           "\" must be an object with width, height, fx, "
           "fy, cx, cy");
    Camera camera;
    camera.width = Size(object, "width", name + ".width");
    camera.height = Size(object, "height", name + ".height");
    if (int64_t{camera.width} * camera.height > limits::kMaxImagePixels)
      Fail("\"" + name + "\" is " + std::to_string(camera.width) + "x" +
           std::to_string(camera.height) + " pixels, more than the limit of " +
           std::to_string(limits::kMaxImagePixels) + " (docs/limits.md)");
    camera.fx = Bounded(object, "fx", name + ".fx", kMaxPixelValue);
    camera.fy = Bounded(object, "fy", name + ".fy", kMaxPixelValue);
    camera.cx = Bounded(object, "cx", name + ".cx", kMaxPixelValue);
    camera.cy = Bounded(object, "cy", name + ".cy", kMaxPixelValue);
    if (!(camera.fx > 0) || !(camera.fy > 0))
      Fail("\"" + name + ".fx\" and \"" + name +
           ".fy\" must be positive (a negative focal length mirrors the "
           "image)");
    const auto it = object.find("distortion");
    if (it != object.end() && !it->is_null()) {
      const std::string field = name + ".distortion";
      if (!it->is_array()) Fail("field \"" + field + "\" must be an array");
      const size_t n = it->size();
      if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
        Fail("field \"" + field +
             "\" must have 4, 5, 8, 12 or 14 numbers, has " +
             std::to_string(n));
      for (const json& value : *it) {
        if (!value.is_number())
          Fail("field \"" + field + "\" must contain only numbers");
        const double k = value.get<double>();
        if (!(std::abs(k) <= kMaxDistortion))
          Fail("field \"" + field + "\" must contain numbers in [-" +
               FormatNumber(kMaxDistortion) + ", " +
               FormatNumber(kMaxDistortion) + "], got " + FormatNumber(k));
        camera.distortion.push_back(k);
      }
    }
    // Every pixel must unproject to a finite ray; the rational model's
    // denominator can vanish inside the image.
    for (const double u : {0.0, camera.width - 1.0})
      for (const double v : {0.0, camera.height - 1.0})
        if (!camera.Unproject(u, v, 1.0).allFinite())
          Fail("camera \"" + name +
               "\" does not map its image corners to finite rays (check "
               "fx, fy, cx, cy and distortion)");
    return camera;
  }

  Eigen::Isometry3d ReadTransform(const json& value,
                                  const std::string& field) const {
    if (!value.is_array() || value.size() != 16)
      Fail("field \"" + field +
           "\" must be an array of 16 numbers (row-major 4x4 matrix)");
    Eigen::Matrix4d matrix;
    for (int i = 0; i < 16; ++i) {
      if (!value[i].is_number())
        Fail("field \"" + field + "\" must contain only numbers");
      matrix(i / 4, i % 4) = value[i].get<double>();
    }
    if (!matrix.allFinite()) Fail("field \"" + field + "\" is not finite");
    if (!(matrix.col(3).head<3>().cwiseAbs().maxCoeff() <= kMaxTranslationM))
      Fail("field \"" + field + "\" has a translation beyond " +
           FormatNumber(kMaxTranslationM) + " m (got " +
           FormatNumber(matrix.col(3).head<3>().cwiseAbs().maxCoeff()) + ")");
    if (!matrix.row(3).isApprox(Eigen::RowVector4d(0, 0, 0, 1), 1e-9))
      Fail("field \"" + field + "\" must end with the row 0 0 0 1");
    const Eigen::Matrix3d rotation = matrix.topLeftCorner<3, 3>();
    if (!(rotation * rotation.transpose())
             .isApprox(Eigen::Matrix3d::Identity(), 1e-5) ||
        rotation.determinant() < 0)
      Fail("field \"" + field +
           "\" is not a rigid transform (its 3x3 block is not a rotation)");
    Eigen::Isometry3d transform;
    transform.matrix() = matrix;
    return transform;
  }

 private:
  std::string path_;
};

nlohmann::ordered_json CameraToJson(const Camera& camera) {
  nlohmann::ordered_json object = {
      {"width", camera.width}, {"height", camera.height}, {"fx", camera.fx},
      {"fy", camera.fy},       {"cx", camera.cx},         {"cy", camera.cy}};
  if (!camera.distortion.empty()) object["distortion"] = camera.distortion;
  return object;
}

nlohmann::ordered_json TransformToJson(const Eigen::Isometry3d& transform) {
  std::vector<double> values;
  for (int i = 0; i < 16; ++i)
    values.push_back(transform.matrix()(i / 4, i % 4));
  return values;
}

}  // namespace

void ReadCameraJson(const std::string& path, Frame& frame) {
  ParseCameraJson(io_internal::ReadFileBytes(path, limits::kMaxTextFileBytes),
                  path, frame);
}

void ParseCameraJson(const std::vector<uint8_t>& bytes, const std::string& path,
                     Frame& frame) {
  const CameraJsonReader reader(path);
  json root;
  try {
    root = json::parse(bytes.begin(), bytes.end());
  } catch (const json::exception& e) {
    // Syntax errors and numbers beyond double range (1e400); nlohmann's
    // message starts with its own prefix and keeps the position.
    reader.Fail(std::string("invalid JSON (") + e.what() + ")");
  }
  if (!root.is_object()) reader.Fail("must contain a JSON object");

  if (const auto it = root.find("version"); it != root.end()) {
    if (!it->is_number_integer() || *it != 1)
      reader.Fail("unsupported \"version\" " +
                  it->dump(-1, ' ', false, json::error_handler_t::replace)
                      .substr(0, 40) +
                  " (only 1 is known)");
  }
  double depth_scale_m = 0.001;
  if (root.contains("depth_scale_m")) {
    depth_scale_m = reader.Number(root, "depth_scale_m", "depth_scale_m");
    if (!(depth_scale_m > 0) || !(depth_scale_m <= kMaxDepthScaleM))
      reader.Fail(
          "\"depth_scale_m\" must be positive metres per depth unit, at "
          "most 1");
  }
  if (!root.contains("color"))
    reader.Fail("missing required field \"color\" (the colour camera)");
  const Camera color = reader.ReadCamera(root["color"], "color");
  const Camera depth = root.contains("depth")
                           ? reader.ReadCamera(root["depth"], "depth")
                           : color;
  Eigen::Isometry3d color_from_depth = Eigen::Isometry3d::Identity();
  if (root.contains("color_from_depth"))
    color_from_depth =
        reader.ReadTransform(root["color_from_depth"], "color_from_depth");
  std::optional<Eigen::Isometry3d> world_from_camera;
  if (root.contains("world_from_camera") &&
      !root["world_from_camera"].is_null())
    world_from_camera =
        reader.ReadTransform(root["world_from_camera"], "world_from_camera");

  frame.color_camera = color;
  frame.depth_camera = depth;
  frame.depth_scale_m = depth_scale_m;
  frame.color_from_depth = color_from_depth;
  frame.world_from_camera = world_from_camera;
}

void WriteCameraJson(const Frame& frame, const std::string& path) {
  // Keep the keys in the documented order.
  nlohmann::ordered_json root;
  root["version"] = 1;
  root["depth_scale_m"] = frame.depth_scale_m;
  root["color"] = CameraToJson(frame.color_camera);
  if (frame.depth_camera != frame.color_camera && frame.depth_camera.IsValid())
    root["depth"] = CameraToJson(frame.depth_camera);
  root["color_from_depth"] = TransformToJson(frame.color_from_depth);
  if (frame.world_from_camera)
    root["world_from_camera"] = TransformToJson(*frame.world_from_camera);
  WriteOutputFile(path, root.dump(2) + "\n");
}

}  // namespace objrec
