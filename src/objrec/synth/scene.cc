#include "objrec/synth/scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "objrec/core/error.h"

namespace objrec {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

std::mt19937 MakeRng(uint64_t seed, uint32_t stream) {
  std::seed_seq seq{static_cast<uint32_t>(seed),
                    static_cast<uint32_t>(seed >> 32), stream};
  return std::mt19937(seq);
}

double Uniform(std::mt19937& rng, double lo, double hi) {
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
// distance, elevation and azimuth.
void PlaceCameras(const SceneOptions& options, const Eigen::Vector3d& target,
                  std::mt19937& rng, SceneSpec& spec, double min_azimuth = 0.0,
                  double max_azimuth = 2.0 * std::numbers::pi) {
  const double distance = Uniform(rng, options.min_camera_distance_m,
                                  options.max_camera_distance_m);
  const double elevation =
      Uniform(rng, options.min_elevation_deg, options.max_elevation_deg) *
      kDegToRad;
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

}  // namespace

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
  if (!(texture_contrast >= 0 && texture_contrast < 1)) {
    throw Error("TableSpec: texture_contrast must be in [0, 1)");
  }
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
  PlaceCameras(options, target, rng, spec);
  spec.lighting = options.random_lighting ? RandomLighting(rng) : Lighting{};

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
  PlaceCameras(options, target, rng, spec, -125.0 * kDeg, -55.0 * kDeg);
  spec.lighting = options.random_lighting ? RandomLighting(rng) : Lighting{};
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
