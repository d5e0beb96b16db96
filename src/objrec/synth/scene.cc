#include "objrec/synth/scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "objrec/core/error.h"
#include "objrec/core/random.h"

namespace objrec {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

std::mt19937 MakeRng(uint64_t seed, uint32_t stream) {
  std::seed_seq seq{static_cast<uint32_t>(seed),
                    static_cast<uint32_t>(seed >> 32), stream};
  return std::mt19937(seq);
}

template <typename Rng>
double Uniform(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

Lighting RandomLighting(std::mt19937& rng) {
  Lighting lighting;
  const double elevation = Uniform(rng, 30.0, 80.0) * kDegToRad;
  const double azimuth = Uniform(rng, 0.0, 360.0) * kDegToRad;
  lighting.direction = Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                       std::cos(elevation) * std::sin(azimuth),
                                       std::sin(elevation));
  lighting.ambient = Uniform(rng, 0.25, 0.45);
  lighting.diffuse = Uniform(rng, 0.5, 0.8);
  for (int c = 0; c < 3; ++c) lighting.color_bgr[c] = Uniform(rng, 0.95, 1.05);
  return lighting;
}

// Fills the cameras of `spec` for a view of `target` from a random
// distance, elevation and azimuth: from the ranges of `options` and
// [min_azimuth, max_azimuth), or of `room` when given (a head camera in
// front of the table, facing the back wall).
void PlaceCameras(const SceneOptions& options, const Eigen::Vector3d& target,
                  std::mt19937& rng, SceneSpec& spec, double min_azimuth = 0.0,
                  double max_azimuth = 2.0 * std::numbers::pi,
                  const RoomOptions* room = nullptr) {
  double min_distance = options.min_camera_distance_m;
  double max_distance = options.max_camera_distance_m;
  double min_elevation = options.min_elevation_deg;
  double max_elevation = options.max_elevation_deg;
  if (room) {
    min_distance = room->min_camera_distance_m;
    max_distance = room->max_camera_distance_m;
    min_elevation = room->min_elevation_deg;
    max_elevation = room->max_elevation_deg;
    min_azimuth = (-90.0 - room->max_azimuth_offset_deg) * kDegToRad;
    max_azimuth = (-90.0 + room->max_azimuth_offset_deg) * kDegToRad;
  }
  const double distance = Uniform(rng, min_distance, max_distance);
  const double elevation =
      Uniform(rng, min_elevation, max_elevation) * kDegToRad;
  const double azimuth = Uniform(rng, min_azimuth, max_azimuth);
  const Eigen::Vector3d eye =
      target +
      distance * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                 std::cos(elevation) * std::sin(azimuth),
                                 std::sin(elevation));
  spec.depth_camera = options.depth_camera;
  spec.world_from_depth_camera = LookAt(eye, target);
  spec.color_camera.reset();
  spec.color_from_depth = Eigen::Isometry3d::Identity();
  if (options.separate_color_camera) {
    spec.color_camera = options.depth_camera.Scaled(options.color_scale);
    const Eigen::Matrix3d rotation =
        Eigen::AngleAxisd(options.color_rotation_deg * kDegToRad,
                          Eigen::Vector3d(0.3, 1.0, 0.2).normalized())
            .toRotationMatrix();
    // color_from_depth maps the colour camera's centre (baseline along the
    // depth camera's x) to the origin.
    const Eigen::Vector3d centre_in_depth(options.color_baseline_m, 0, 0);
    spec.color_from_depth.linear() = rotation;
    spec.color_from_depth.translation() = -rotation * centre_in_depth;
  }
}

bool InImage(const Camera& camera, const Eigen::Isometry3d& camera_from_world,
             const Eigen::Vector3d& point_world, double margin_px) {
  const Eigen::Vector3d p = camera_from_world * point_world;
  if (p.z() <= 0.05) return false;
  const Eigen::Vector2d pixel = camera.Project(p);
  return pixel.x() >= margin_px && pixel.y() >= margin_px &&
         pixel.x() <= camera.width - 1 - margin_px &&
         pixel.y() <= camera.height - 1 - margin_px;
}

// Purpose number of the room's random stream (MixSeed).
constexpr uint64_t kRoomSeed = 13;
// The table body's top lies this far below the table top, and a wall that
// touches the table this far behind its edge, so that the table top always
// wins the nearest-hit test and keeps its label (metres; far below a pixel).
constexpr double kContactGapM = 1e-6;

RoomBox MakeRoomBox(const Eigen::Vector3d& centre, const Eigen::Vector3d& size,
                    const cv::Vec3b& color, Surface surface, double yaw = 0) {
  RoomBox box;
  box.world_from_box.linear() =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  box.world_from_box.translation() = centre;
  box.size_m = size;
  box.color = color;
  box.surface = surface;
  return box;
}

// A colour of brightness in [lo, hi] with each channel moved by up to
// +-tint.
cv::Vec3b RandomColor(std::mt19937_64& rng, double lo, double hi, double tint) {
  const double base = Uniform(rng, lo, hi);
  cv::Vec3b color;
  for (int c = 0; c < 3; ++c)
    color[c] = cv::saturate_cast<uchar>(base + Uniform(rng, -tint, tint));
  return color;
}

cv::Vec3b Darker(const cv::Vec3b& color, double factor) {
  return cv::Vec3b(cv::saturate_cast<uchar>(color[0] * factor),
                   cv::saturate_cast<uchar>(color[1] * factor),
                   cv::saturate_cast<uchar>(color[2] * factor));
}

// Four square legs of side leg_m under the corners of the top centred at
// `centre` with side lengths `size`, from floor_z up to top_bottom_z.
void AddLegs(const Eigen::Vector2d& centre, const Eigen::Vector2d& size,
             double floor_z, double top_bottom_z, double leg_m,
             const cv::Vec3b& color, Surface surface, Room& room) {
  const double inset = 0.02 + 0.5 * leg_m;
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) {
      const Eigen::Vector3d c(centre.x() + sx * (0.5 * size.x() - inset),
                              centre.y() + sy * (0.5 * size.y() - inset),
                              0.5 * (floor_z + top_bottom_z));
      room.boxes.push_back(
          MakeRoomBox(c, Eigen::Vector3d(leg_m, leg_m, top_bottom_z - floor_z),
                      color, surface));
    }
  }
}

// Up to `count` plain boxes standing at height z on the rectangle
// [lo, hi], at most max_height_m tall, their footprint circles apart.
void AddFurnitureObjects(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                         double z, double max_height_m, int count,
                         double max_yaw, std::mt19937_64& rng, Room& room) {
  std::vector<std::pair<Eigen::Vector2d, double>> placed;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d size(
        Uniform(rng, 0.06, 0.25), Uniform(rng, 0.06, 0.2),
        Uniform(rng, 0.05, std::max(0.05, max_height_m)));
    const double yaw = Uniform(rng, -max_yaw, max_yaw);
    const double radius = 0.5 * size.head<2>().norm();
    const cv::Vec3b color(static_cast<uchar>(Uniform(rng, 30, 230)),
                          static_cast<uchar>(Uniform(rng, 30, 230)),
                          static_cast<uchar>(Uniform(rng, 30, 230)));
    if (hi.x() - lo.x() < 2 * radius || hi.y() - lo.y() < 2 * radius) continue;
    for (int attempt = 0; attempt < 20; ++attempt) {
      const Eigen::Vector2d c(Uniform(rng, lo.x() + radius, hi.x() - radius),
                              Uniform(rng, lo.y() + radius, hi.y() - radius));
      bool free = true;
      for (const auto& [other, other_radius] : placed)
        free = free && (c - other).norm() >= radius + other_radius + 0.01;
      if (!free) continue;
      room.boxes.push_back(
          MakeRoomBox(Eigen::Vector3d(c.x(), c.y(), z + 0.5 * size.z()), size,
                      color, Surface::kFurnitureObject, yaw));
      placed.emplace_back(c, radius);
      break;
    }
  }
}

// Where the furniture stands (the x of its centre) and a point on its front
// that should be in view.
struct FurniturePlace {
  double x_centre = 0;
  Eigen::Vector3d probe = Eigen::Vector3d::Zero();
};

// The room of RoomOptions around spec.table, for the cameras of `spec`:
// fills spec.room and turns on the floor.
void AddRoom(const RoomOptions& options, uint64_t seed, SceneSpec& spec) {
  std::mt19937_64 rng(MixSeed(seed, kRoomSeed));
  auto chance = [&rng](double p) { return Uniform(rng, 0.0, 1.0) < p; };
  Room& room = spec.room;
  room = Room{};
  const double hx = 0.5 * spec.table.size_m.x();
  const double hy = 0.5 * spec.table.size_m.y();

  // The main table's body and the floor.
  const double height =
      Uniform(rng, options.min_table_height_m, options.max_table_height_m);
  const double thickness =
      Uniform(rng, options.min_top_thickness_m, options.max_top_thickness_m);
  const double floor_z = -height;
  spec.table.floor = true;
  spec.table.floor_z_m = floor_z;
  spec.table.floor_color = RandomColor(rng, 50, 140, 20);
  const cv::Vec3b body_color = Darker(spec.table.color, 0.85);
  room.boxes.push_back(
      MakeRoomBox(Eigen::Vector3d(0, 0, -0.5 * (thickness + kContactGapM)),
                  Eigen::Vector3d(2 * hx, 2 * hy, thickness - kContactGapM),
                  body_color, Surface::kTableBody));
  const double leg_m = Uniform(rng, 0.04, 0.06);
  const cv::Vec3b leg_color =
      chance(0.5) ? body_color : RandomColor(rng, 60, 160, 5);
  AddLegs(Eigen::Vector2d::Zero(), spec.table.size_m, floor_z, -thickness,
          leg_m, leg_color, Surface::kTableBody, room);
  if (chance(options.solid_front_probability)) {
    const double bottom = floor_z + Uniform(rng, 0.05, 0.3);
    room.boxes.push_back(
        MakeRoomBox(Eigen::Vector3d(0, -hy + 0.03, 0.5 * (bottom - thickness)),
                    Eigen::Vector3d(2 * hx - 0.04, 0.02, -thickness - bottom),
                    Darker(body_color, 0.9), Surface::kTableBody));
  }

  // The back wall.
  const double wall_gap =
      chance(options.wall_touch_probability)
          ? 0.0
          : Uniform(rng, options.min_wall_gap_m, options.max_wall_gap_m);
  const double wall_y = hy + wall_gap + kContactGapM;
  const cv::Vec3b wall_color = RandomColor(rng, 170, 235, 12);
  room.walls.push_back(
      RoomWall{-Eigen::Vector3d::UnitY(), -wall_y, wall_color});

  // The furniture against the back wall, beside or behind the table, tried
  // until its front is in view.
  const bool shelf = chance(options.shelf_probability);
  const double width = shelf ? Uniform(rng, 0.6, 1.0) : Uniform(rng, 0.6, 1.2);
  const double depth = shelf ? Uniform(rng, 0.28, 0.4) : Uniform(rng, 0.5, 0.8);
  const double shelf_height = Uniform(rng, 1.0, 1.8);
  double top_z = 0;  // Of a second table.
  if (!chance(options.same_height_probability)) {
    const double difference = Uniform(rng, 0.05, 0.25);
    const bool lower = chance(0.5) && height - difference >= 0.3;
    top_z = lower ? -difference : difference;
  }
  const Eigen::Isometry3d depth_from_world =
      spec.world_from_depth_camera.inverse();
  const double y_centre = wall_y - kContactGapM - 0.5 * depth;
  // Beside the table, mostly on the side the camera turns to.
  const double towards_view =
      spec.world_from_depth_camera.linear()(0, 2) >= 0 ? 1.0 : -1.0;
  FurniturePlace place;
  for (int attempt = 0; attempt < 50; ++attempt) {
    const bool behind =
        wall_gap >= depth + options.min_furniture_gap_m && chance(0.5);
    double inner_x = 0;  // The front corner nearest to the table's middle.
    if (behind) {
      place.x_centre = Uniform(rng, -hx, hx);
      inner_x = place.x_centre;
    } else {
      const double side = chance(0.75) ? towards_view : -towards_view;
      const double gap = Uniform(rng, options.min_furniture_gap_m,
                                 options.min_furniture_gap_m + 0.4);
      place.x_centre = side * (hx + gap + 0.5 * width);
      inner_x = side * (hx + gap + 0.05);
    }
    const double probe_z =
        shelf ? std::min(0.1, floor_z + shelf_height) : top_z;
    const double front_y = y_centre - 0.5 * depth + 0.01;
    place.probe = Eigen::Vector3d(place.x_centre, front_y, probe_z);
    if (InImage(spec.depth_camera, depth_from_world, place.probe, 20) ||
        InImage(spec.depth_camera, depth_from_world,
                Eigen::Vector3d(inner_x, front_y, probe_z), 20)) {
      break;
    }
  }
  const double x0 = place.x_centre - 0.5 * width;
  const double x1 = place.x_centre + 0.5 * width;
  const int max_objects = options.max_furniture_objects;
  const cv::Vec3b furniture_color = chance(0.5) ? RandomColor(rng, 60, 150, 30)
                                                : RandomColor(rng, 150, 220, 8);
  if (shelf) {
    const double panel = 0.02;
    for (double x : {x0 + 0.5 * panel, x1 - 0.5 * panel}) {
      room.boxes.push_back(MakeRoomBox(
          Eigen::Vector3d(x, y_centre, floor_z + 0.5 * shelf_height),
          Eigen::Vector3d(panel, depth, shelf_height), furniture_color,
          Surface::kFurniture));
    }
    std::vector<double> boards = {floor_z + 0.05};
    while (boards.back() + 0.35 < floor_z + shelf_height - panel)
      boards.push_back(boards.back() + Uniform(rng, 0.3, 0.4));
    boards.push_back(floor_z + shelf_height - 0.5 * panel);
    for (double z : boards) {
      room.boxes.push_back(
          MakeRoomBox(Eigen::Vector3d(place.x_centre, y_centre, z),
                      Eigen::Vector3d(width - 2 * panel, depth, panel),
                      furniture_color, Surface::kFurniture));
    }
    // Boxes on the board nearest to the table's height.
    size_t k = 0;
    for (size_t i = 1; i < boards.size(); ++i)
      if (std::abs(boards[i]) < std::abs(boards[k])) k = i;
    const double board_top = boards[k] + 0.5 * panel;
    const double room_above =
        k + 1 < boards.size() ? boards[k + 1] - 0.5 * panel - board_top - 0.02
                              : 0.3;
    const int count = std::uniform_int_distribution<int>(
        std::min(1, max_objects), max_objects)(rng);
    AddFurnitureObjects(Eigen::Vector2d(x0 + panel, y_centre - 0.5 * depth),
                        Eigen::Vector2d(x1 - panel, y_centre + 0.5 * depth),
                        board_top, std::min(0.3, room_above), count, 0.2, rng,
                        room);
  } else {
    const double top_thickness = Uniform(rng, 0.02, 0.04);
    room.boxes.push_back(MakeRoomBox(
        Eigen::Vector3d(place.x_centre, y_centre, top_z - 0.5 * top_thickness),
        Eigen::Vector3d(width, depth, top_thickness), furniture_color,
        Surface::kFurniture));
    AddLegs(Eigen::Vector2d(place.x_centre, y_centre),
            Eigen::Vector2d(width, depth), floor_z, top_z - top_thickness,
            Uniform(rng, 0.04, 0.06), Darker(furniture_color, 0.8),
            Surface::kFurniture, room);
    const int count = std::uniform_int_distribution<int>(
        std::min(1, max_objects), max_objects)(rng);
    AddFurnitureObjects(Eigen::Vector2d(x0, y_centre - 0.5 * depth),
                        Eigen::Vector2d(x1, y_centre + 0.5 * depth), top_z, 0.3,
                        count, std::numbers::pi, rng, room);
  }

  // A side wall beyond the table and the furniture on its side.
  if (chance(options.side_wall_probability)) {
    const double side = chance(0.5) ? 1.0 : -1.0;
    const double eye_x =
        std::abs(spec.world_from_depth_camera.translation().x());
    const double extent = std::max({hx, side * x0, side * x1, eye_x + 0.1});
    const double wall_x = extent + Uniform(rng, 0.2, 1.0);
    room.walls.push_back(RoomWall{Eigen::Vector3d(-side, 0, 0), -wall_x,
                                  Darker(wall_color, 0.95)});
  }
}

}  // namespace

void Room::Check() const {
  for (const RoomWall& wall : walls) {
    if (!wall.normal.allFinite() || std::abs(wall.normal.norm() - 1) > 1e-9 ||
        !std::isfinite(wall.offset_m)) {
      throw Error("Room: a wall needs a unit normal and a finite offset");
    }
  }
  for (const RoomBox& box : boxes) {
    if (!box.world_from_box.matrix().allFinite() ||
        !(box.size_m.minCoeff() > 0) || !box.size_m.allFinite()) {
      throw Error("Room: a box needs a finite pose and positive sides");
    }
  }
}

void RoomOptions::Check() const {
  auto range = [](double lo, double hi, double min, double max,
                  const char* name) {
    if (!(lo >= min && lo <= hi && hi <= max)) {
      throw Error(std::string("RoomOptions: need ") + std::to_string(min) +
                  " <= min_" + name + " <= max_" + name +
                  " <= " + std::to_string(max));
    }
  };
  range(min_camera_distance_m, max_camera_distance_m, 0.2, 5.0,
        "camera_distance_m");
  range(min_elevation_deg, max_elevation_deg, 1.0, 89.0, "elevation_deg");
  range(min_table_height_m, max_table_height_m, 0.4, 1.5, "table_height_m");
  range(min_top_thickness_m, max_top_thickness_m, 0.005, 0.2,
        "top_thickness_m");
  range(min_wall_gap_m, max_wall_gap_m, 0.0, 5.0, "wall_gap_m");
  // At most 80 degrees: the camera faces the back wall.
  RequireInRange("RoomOptions: max_azimuth_offset_deg", max_azimuth_offset_deg,
                 0.0, 80.0);
  for (double p :
       {solid_front_probability, wall_touch_probability, side_wall_probability,
        shelf_probability, same_height_probability})
    RequireInRange("RoomOptions: a probability", p, 0.0, 1.0);
  RequireInRange("RoomOptions: min_furniture_gap_m", min_furniture_gap_m, 0.0,
                 2.0, Ends::kOpenLow);
  RequireInRange("RoomOptions: max_furniture_objects", max_furniture_objects, 0,
                 10);
}

void Lighting::Check() const {
  if (!direction.allFinite() || std::abs(direction.norm() - 1.0) > 1e-6) {
    throw Error("Lighting: direction must be a unit vector");
  }
  if (!(ambient >= 0) || !(diffuse >= 0) || !(color_bgr.minCoeff() >= 0)) {
    throw Error("Lighting: ambient, diffuse and color_bgr must be >= 0");
  }
}

void TableSpec::Check() const {
  if (!(size_m.minCoeff() > 0))
    throw Error("TableSpec: size_m must be positive");
  if (floor && !(floor_z_m < 0)) {
    throw Error("TableSpec: floor_z_m must be below the table (< 0)");
  }
  RequireInRange("TableSpec: texture_contrast", texture_contrast, 0.0, 1.0,
                 Ends::kOpenHigh);
}

void SceneSpec::Check(int num_models) const {
  if (!depth_camera.IsValid()) throw Error("SceneSpec: invalid depth camera");
  if (color_camera && !color_camera->IsValid()) {
    throw Error("SceneSpec: invalid colour camera");
  }
  if (!color_camera && !color_from_depth.matrix().isIdentity(1e-12)) {
    throw Error(
        "SceneSpec: color_from_depth must be identity without a colour camera");
  }
  for (size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].model < 0 || objects[i].model >= num_models) {
      throw Error("SceneSpec: object " + std::to_string(i) +
                  " has model index " + std::to_string(objects[i].model) +
                  " outside the catalog of " + std::to_string(num_models));
    }
  }
  table.Check();
  lighting.Check();
  room.Check();
  for (const RoomWall& wall : room.walls) {
    if (wall.normal.dot(world_from_depth_camera.translation()) <=
        wall.offset_m) {
      throw Error("SceneSpec: the depth camera stands outside a room wall");
    }
  }
}

Camera KinectDepthCamera() {
  Camera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 525.0;
  camera.cx = 319.5;
  camera.cy = 239.5;
  return camera;
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye,
                         const Eigen::Vector3d& target) {
  const Eigen::Vector3d forward_raw = target - eye;
  if (forward_raw.norm() < 1e-12) throw Error("LookAt: eye equals target");
  const Eigen::Vector3d forward = forward_raw.normalized();
  const Eigen::Vector3d right_raw = forward.cross(Eigen::Vector3d::UnitZ());
  if (right_raw.norm() < 1e-9) throw Error("LookAt: vertical view direction");
  const Eigen::Vector3d right = right_raw.normalized();
  const Eigen::Vector3d down = forward.cross(right);
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  world_from_camera.linear().col(0) = right;
  world_from_camera.linear().col(1) = down;
  world_from_camera.linear().col(2) = forward;
  world_from_camera.translation() = eye;
  return world_from_camera;
}

void SceneOptions::Check() const {
  table.Check();
  room.Check();
  if (!(placement_half_extent_m.minCoeff() >= 0)) {
    throw Error("SceneOptions: placement_half_extent_m must be >= 0");
  }
  if (placement_half_extent_m.x() > 0.5 * table.size_m.x() ||
      placement_half_extent_m.y() > 0.5 * table.size_m.y()) {
    throw Error("SceneOptions: placement area larger than the table");
  }
  if (!(min_gap_m >= 0)) throw Error("SceneOptions: min_gap_m must be >= 0");
  if (!(min_camera_distance_m > 0) ||
      !(max_camera_distance_m >= min_camera_distance_m)) {
    throw Error(
        "SceneOptions: need 0 < min_camera_distance_m <= "
        "max_camera_distance_m");
  }
  if (!(min_elevation_deg > 0) || !(max_elevation_deg < 90) ||
      !(max_elevation_deg >= min_elevation_deg)) {
    throw Error(
        "SceneOptions: need 0 < min_elevation_deg <= max_elevation_deg < 90");
  }
  if (!(target_jitter_m >= 0)) throw Error("SceneOptions: target_jitter_m < 0");
  if (!depth_camera.IsValid())
    throw Error("SceneOptions: invalid depth_camera");
  if (separate_color_camera && !(color_scale > 0)) {
    throw Error("SceneOptions: color_scale must be > 0");
  }
  if (max_placement_attempts < 1) {
    throw Error("SceneOptions: max_placement_attempts must be >= 1");
  }
}

SceneSpec RandomScene(const std::vector<ObjectModel>& catalog, int num_objects,
                      uint64_t seed, const SceneOptions& options) {
  options.Check();
  if (catalog.empty()) throw Error("RandomScene: the catalog is empty");
  if (num_objects < 0) throw Error("RandomScene: num_objects must be >= 0");
  std::mt19937 rng = MakeRng(seed, 1);

  SceneSpec spec;
  spec.table = options.table;
  spec.table.texture_seed = seed;
  spec.noise_seed = seed;
  const Eigen::Vector3d target(Uniform(rng, -1, 1) * options.target_jitter_m,
                               Uniform(rng, -1, 1) * options.target_jitter_m,
                               0);
  const RoomOptions* room = options.room.enabled ? &options.room : nullptr;
  PlaceCameras(options, target, rng, spec, 0.0, 2.0 * std::numbers::pi, room);
  spec.lighting = options.random_lighting ? RandomLighting(rng) : Lighting{};
  if (room) AddRoom(*room, seed, spec);

  // Models: a random permutation, repeated when more objects than models.
  std::vector<int> models;
  while (static_cast<int>(models.size()) < num_objects) {
    std::vector<int> cycle(catalog.size());
    for (size_t i = 0; i < cycle.size(); ++i) cycle[i] = static_cast<int>(i);
    std::shuffle(cycle.begin(), cycle.end(), rng);
    models.insert(models.end(), cycle.begin(), cycle.end());
  }
  models.resize(num_objects);

  const Eigen::Isometry3d depth_from_world =
      spec.world_from_depth_camera.inverse();
  const Eigen::Isometry3d color_from_world =
      spec.color_from_depth * depth_from_world;
  const Eigen::Vector3d eye = spec.world_from_depth_camera.translation();
  const Eigen::Vector2d view_xy =
      (target - eye).head<2>().normalized();  // Horizontal viewing direction.
  const Eigen::Vector2d half = options.placement_half_extent_m;

  // Large footprints first: they are the hard ones to fit.
  std::stable_sort(models.begin(), models.end(), [&](int a, int b) {
    return catalog[a].FootprintRadius() > catalog[b].FootprintRadius();
  });
  const int max_restarts = 20;
  for (int restart = 0; restart < max_restarts; ++restart) {
    spec.objects.clear();
    std::vector<Eigen::Vector2d> centres;
    std::vector<double> radii;
    bool all_placed = true;
    for (int i = 0; i < num_objects && all_placed; ++i) {
      const ObjectModel& model = catalog[models[i]];
      model.Check();
      const double radius = model.FootprintRadius();
      const double yaw =
          options.random_yaw ? Uniform(rng, 0.0, 2.0 * std::numbers::pi) : 0.0;
      bool placed = false;
      for (int attempt = 0; attempt < options.max_placement_attempts && !placed;
           ++attempt) {
        // The occluder stays near the middle so that its partner fits
        // behind it.
        const double shrink = options.occlusion && i == 0 ? 0.5 : 1.0;
        Eigen::Vector2d centre(Uniform(rng, -half.x(), half.x()) * shrink,
                               Uniform(rng, -half.y(), half.y()) * shrink);
        if (options.occlusion && i == 1) {
          // Directly behind object 0 along the viewing direction, with a
          // small sideways offset so that part of it stays visible.
          const Eigen::Vector2d side(-view_xy.y(), view_xy.x());
          centre = centres[0] + (radii[0] + radius + 0.005) * view_xy +
                   Uniform(rng, -0.5, 0.5) * radii[0] * side;
        }
        if (std::abs(centre.x()) + radius > 0.5 * spec.table.size_m.x() ||
            std::abs(centre.y()) + radius > 0.5 * spec.table.size_m.y()) {
          continue;
        }
        bool free = true;
        for (size_t j = 0; j < centres.size() && free; ++j) {
          const bool occlusion_pair = options.occlusion && i == 1 && j == 0;
          const double gap = occlusion_pair ? 0.0 : options.min_gap_m;
          free = (centre - centres[j]).norm() >= radii[j] + radius + gap;
        }
        if (!free) continue;
        const Eigen::Vector3d mid(centre.x(), centre.y(),
                                  0.5 * model.size_m.z());
        if (!InImage(spec.depth_camera, depth_from_world, mid, 10) ||
            !InImage(spec.ColorCamera(), color_from_world, mid, 10)) {
          continue;
        }
        PlacedObject object;
        object.model = models[i];
        object.world_from_object = Eigen::Isometry3d::Identity();
        object.world_from_object.linear() =
            Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        object.world_from_object.translation() =
            Eigen::Vector3d(centre.x(), centre.y(), 0.0);
        spec.objects.push_back(object);
        centres.push_back(centre);
        radii.push_back(radius);
        placed = true;
      }
      all_placed = placed;
    }
    if (all_placed) return spec;
  }
  throw Error("RandomScene: could not place " + std::to_string(num_objects) +
              " objects without overlap (" + std::to_string(max_restarts) +
              " tries); use fewer or smaller objects, a smaller min_gap_m or "
              "a larger placement_half_extent_m");
}

SceneSpec RoomScene(const std::vector<ObjectModel>& catalog, int num_objects,
                    uint64_t seed, SceneOptions options) {
  options.room.enabled = true;
  return RandomScene(catalog, num_objects, seed, options);
}

SceneSpec TrainingViewScene(const std::vector<ObjectModel>& catalog, int model,
                            uint64_t seed, const SceneOptions& options) {
  options.Check();
  if (model < 0 || model >= static_cast<int>(catalog.size())) {
    throw Error("TrainingViewScene: model index " + std::to_string(model) +
                " outside the catalog of " + std::to_string(catalog.size()));
  }
  catalog[model].Check();
  std::mt19937 rng = MakeRng(seed, 2);
  SceneSpec spec;
  spec.table = options.table;
  spec.table.texture_seed = seed;
  spec.noise_seed = seed;
  const Eigen::Vector3d target(0, 0, 0.5 * catalog[model].size_m.z());
  PlaceCameras(options, target, rng, spec);
  spec.lighting = options.random_lighting ? RandomLighting(rng) : Lighting{};
  PlacedObject object;
  object.model = model;
  const double yaw =
      options.random_yaw ? Uniform(rng, 0.0, 2.0 * std::numbers::pi) : 0.0;
  object.world_from_object.linear() =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  spec.objects.push_back(object);
  return spec;
}

SceneSpec ArrangedScene(const std::vector<ObjectModel>& catalog,
                        Arrangement arrangement, int first, int second,
                        uint64_t seed, const SceneOptions& options) {
  options.Check();
  for (int model : {first, second}) {
    if (model < 0 || model >= static_cast<int>(catalog.size()))
      throw Error("ArrangedScene: model index " + std::to_string(model) +
                  " outside the catalog of " + std::to_string(catalog.size()));
    catalog[model].Check();
  }
  std::mt19937 rng = MakeRng(seed, 3);
  SceneSpec spec;
  spec.table = options.table;
  spec.table.texture_seed = seed;
  spec.noise_seed = seed;
  const ObjectModel& a = catalog[first];
  const ObjectModel& b = catalog[second];
  const double height = arrangement == Arrangement::kStacked
                            ? a.size_m.z() + b.size_m.z()
                            : std::max(a.size_m.z(), b.size_m.z());
  const Eigen::Vector3d target(0, 0, 0.4 * height);
  constexpr double kDeg = std::numbers::pi / 180.0;
  const RoomOptions* room = options.room.enabled ? &options.room : nullptr;
  PlaceCameras(options, target, rng, spec, -125.0 * kDeg, -55.0 * kDeg, room);
  spec.lighting = options.random_lighting ? RandomLighting(rng) : Lighting{};
  if (room) AddRoom(*room, seed, spec);
  PlacedObject pa, pb;
  pa.model = first;
  pb.model = second;
  switch (arrangement) {
    case Arrangement::kSideBySide: {
      const double shift = a.shape == ObjectModel::Shape::kBox &&
                                   b.shape == ObjectModel::Shape::kBox
                               ? Uniform(rng, -0.02, 0.02)
                               : 0.0;
      pa.world_from_object.translation() =
          Eigen::Vector3d(-0.5 * a.size_m.x(), 0, 0);
      pb.world_from_object.translation() =
          Eigen::Vector3d(0.5 * b.size_m.x(), shift, 0);
      break;
    }
    case Arrangement::kStacked: {
      const double yaw = Uniform(rng, -0.3, 0.3);
      pb.world_from_object.linear() =
          Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      pb.world_from_object.translation() = Eigen::Vector3d(
          Uniform(rng, -0.01, 0.01), Uniform(rng, -0.01, 0.01), a.size_m.z());
      break;
    }
    case Arrangement::kOccluded: {
      const Eigen::Vector3d eye = spec.world_from_depth_camera.translation();
      const Eigen::Vector2d towards_camera = eye.head<2>().normalized();
      // The back object shows its x side, so a box is only half its y side
      // deep towards the camera.
      const double depth = b.shape == ObjectModel::Shape::kBox
                               ? 0.5 * b.size_m.y()
                               : b.FootprintRadius();
      const double distance = a.FootprintRadius() + depth + 0.03;
      pa.world_from_object.translation().head<2>() = distance * towards_camera;
      // The back object turns its x side (a box's long side) to the camera.
      const double yaw = std::atan2(towards_camera.y(), towards_camera.x()) +
                         0.5 * std::numbers::pi;
      pb.world_from_object.linear() =
          Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      break;
    }
  }
  spec.objects = {pa, pb};
  spec.Check(static_cast<int>(catalog.size()));
  return spec;
}

}  // namespace objrec
