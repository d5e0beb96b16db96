#include "objrec/io/camera_json.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "objrec/core/error.h"
#include "objrec/io/file_internal.h"

namespace objrec {
namespace {

using nlohmann::json;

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
    if (value != std::floor(value) || value <= 0 || value > 1e6)
      Fail("field \"" + field + "\" must be a positive whole number of pixels");
    return static_cast<int>(value);
  }

  Camera ReadCamera(const json& object, const std::string& name) const {
    if (!object.is_object())
      Fail("field \"" + name +
           "\" must be an object with width, height, fx, "
           "fy, cx, cy");
    Camera camera;
    camera.width = Size(object, "width", name + ".width");
    camera.height = Size(object, "height", name + ".height");
    camera.fx = Number(object, "fx", name + ".fx");
    camera.fy = Number(object, "fy", name + ".fy");
    camera.cx = Number(object, "cx", name + ".cx");
    camera.cy = Number(object, "cy", name + ".cy");
    if (!(camera.fx > 0) || !(camera.fy > 0))
      Fail("\"" + name + ".fx\" and \"" + name + ".fy\" must be positive");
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
        camera.distortion.push_back(value.get<double>());
      }
    }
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
  const std::vector<uint8_t> bytes = io_internal::ReadFileBytes(path);
  const CameraJsonReader reader(path);
  json root;
  try {
    root = json::parse(bytes.begin(), bytes.end());
  } catch (const json::parse_error& e) {
    // nlohmann's message starts with its own prefix; keep the position part.
    reader.Fail(std::string("invalid JSON (") + e.what() + ")");
  }
  if (!root.is_object()) reader.Fail("must contain a JSON object");

  if (const auto it = root.find("version"); it != root.end()) {
    if (!it->is_number_integer() || it->get<int>() != 1)
      reader.Fail("unsupported \"version\" (only 1 is known)");
  }
  double depth_scale_m = 0.001;
  if (root.contains("depth_scale_m")) {
    depth_scale_m = reader.Number(root, "depth_scale_m", "depth_scale_m");
    if (!(depth_scale_m > 0) || !std::isfinite(depth_scale_m))
      reader.Fail("\"depth_scale_m\" must be positive metres per depth unit");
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
  io_internal::WriteTextFile(path, root.dump(2) + "\n");
}

}  // namespace objrec
