#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "objrec/core/camera.h"
#include "objrec/synth/object_model.h"

namespace objrec {

// A directional light plus ambient light. Shading of a surface with albedo a
// and unit normal n: a * color_bgr * (ambient + diffuse * max(0, n . l)),
// where l = `direction`, and the diffuse term is 0 in shadow.
struct Lighting {
  // Unit vector from the scene towards the light, world frame. Default: from
  // above, slightly to one side.
  Eigen::Vector3d direction = Eigen::Vector3d(0.3, 0.2, 0.93).normalized();
  // Ambient and diffuse intensities (default 0.35 and 0.65: a surface facing
  // the light shows its albedo).
  double ambient = 0.35;
  double diffuse = 0.65;
  // Per-channel (B, G, R) gain of the light, default white (1, 1, 1).
  Eigen::Vector3d color_bgr = Eigen::Vector3d::Ones();

  // Throws objrec::Error when the direction is not a unit vector or an
  // intensity is negative.
  void Check() const;
};

// The support surface: the table top is the rectangle |x| <= size_m.x()/2,
// |y| <= size_m.y()/2 of the world plane z = 0.
struct TableSpec {
  // Table top side lengths, metres (default 1.2 x 0.8).
  Eigen::Vector2d size_m = Eigen::Vector2d(1.2, 0.8);
  // Table albedo (BGR), a light neutral beige by default.
  cv::Vec3b color = cv::Vec3b(150, 172, 188);
  // Relative amplitude of the smooth procedural albedo variation (default
  // 0.08: +-8 %; blurry waves, few corners) and the seed of its pattern.
  double texture_contrast = 0.08;
  uint64_t texture_seed = 0;
  // Optional floor: the plane z = floor_z_m (default off, -0.72 m).
  bool floor = false;
  double floor_z_m = -0.72;
  cv::Vec3b floor_color = cv::Vec3b(70, 80, 90);
  // Colour where a ray meets nothing (default dark grey).
  cv::Vec3b background_color = cv::Vec3b(20, 20, 20);

  // Throws objrec::Error for a non-positive size or a floor above the table.
  void Check() const;
};

// One object instance in a scene.
struct PlacedObject {
  // Index of the object's model in the catalog.
  int model = 0;
  // Pose of the object frame (base centre, z up) in the world.
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
};

// What a ray-cast pixel shows (RenderedScene::surfaces). Only kTableTop
// and kObject pixels are labelled (kLabelTable and kLabelFirstObject + i);
// every other surface has label kLabelBackground.
enum class Surface : uint8_t {
  kNone = 0,       // No surface: the ray meets nothing.
  kTableTop = 1,   // The top of the table the objects stand on.
  kObject = 2,     // A scene object (SceneSpec::objects).
  kTableBody = 3,  // The table's edges, legs and front panel (room only).
  kFloor = 4,      // The floor (TableSpec::floor; always on in a room).
  kWall = 5,       // A wall of the room.
  kFurniture = 6,  // Background furniture: a second table or a shelf.
  // A box standing on the background furniture: not a scene object, so a
  // robot must not report it (label kLabelBackground).
  kFurnitureObject = 7,
};

// An oriented box of the room with a plain albedo, e.g. a table leg, a
// shelf board or a box on a shelf. Casts no shadows; receives the objects'.
struct RoomBox {
  // Pose of the box's centre (its axes along the side lengths) in the world.
  Eigen::Isometry3d world_from_box = Eigen::Isometry3d::Identity();
  // Side lengths along the box's x, y and z axes, metres.
  Eigen::Vector3d size_m = Eigen::Vector3d::Constant(0.1);
  cv::Vec3b color = cv::Vec3b(128, 128, 128);  // Albedo, BGR.
  Surface surface = Surface::kFurniture;
};

// A wall: the plane {p : normal . p = offset_m} of the world, seen from the
// side `normal` points to (the room). Casts no shadows.
struct RoomWall {
  Eigen::Vector3d normal = -Eigen::Vector3d::UnitY();  // Unit, into the room.
  double offset_m = -1.0;
  cv::Vec3b color = cv::Vec3b(200, 200, 200);  // Albedo, BGR.
};

// The room around the table: walls and boxes, all label kLabelBackground.
// Empty by default (a table floating in the dark, as before rooms existed).
// The floor is TableSpec::floor.
struct Room {
  std::vector<RoomWall> walls;
  std::vector<RoomBox> boxes;

  bool empty() const { return walls.empty() && boxes.empty(); }
  // Throws objrec::Error for a non-unit wall normal, a non-finite value or a
  // box side that is not positive.
  void Check() const;
};

// Everything Render needs to draw one scene.
struct SceneSpec {
  std::vector<PlacedObject> objects;
  TableSpec table;
  // Walls and furniture around the table (default none).
  Room room;
  // The depth camera: its pose in the world and intrinsics.
  Eigen::Isometry3d world_from_depth_camera = Eigen::Isometry3d::Identity();
  Camera depth_camera;
  // A separate colour camera; nullopt means colour is rendered by the depth
  // camera itself (registered; color_from_depth must then be identity).
  std::optional<Camera> color_camera;
  // Maps points from the depth camera's frame into the colour camera's.
  Eigen::Isometry3d color_from_depth = Eigen::Isometry3d::Identity();
  Lighting lighting;
  // Seed of the sensor noise (depth and colour) drawn by Render.
  uint64_t noise_seed = 0;

  // The colour camera (color_camera, or depth_camera when registered).
  const Camera& ColorCamera() const {
    return color_camera ? *color_camera : depth_camera;
  }
  // Pose of the colour camera in the world.
  Eigen::Isometry3d WorldFromColorCamera() const {
    return world_from_depth_camera * color_from_depth.inverse();
  }

  // Throws objrec::Error when a camera is invalid, a model index is outside
  // [0, num_models), a registered spec has a non-identity
  // color_from_depth, the room is invalid or the depth camera stands
  // outside one of its walls.
  void Check(int num_models) const;
};

// The default depth camera: Kinect-like 640 x 480, fx = fy = 525,
// cx = 319.5, cy = 239.5, no distortion.
Camera KinectDepthCamera();

// Pose (world_from_camera) of a camera at `eye` looking at `target` with
// zero roll: camera z towards the target, x to the right, y down (world z
// up). Throws objrec::Error when eye == target or the view is vertical.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye,
                         const Eigen::Vector3d& target);

// A room around the table as a robot's head camera sees it (the scene
// generators' SceneOptions::room). The table (TableSpec) keeps its top at
// z = 0; the room adds, drawn from the scene's seed:
// * the table's body: a top of some thickness, four legs and sometimes a
//   solid front panel (Surface::kTableBody), standing on the floor;
// * the floor (TableSpec::floor) at minus the table's height;
// * a back wall parallel to the table's far edge (+y side), sometimes right
//   at that edge (the table pushed against the wall), and sometimes a side
//   wall;
// * one piece of background furniture against the back wall, beside or
//   behind the table and never touching it: a second table (sometimes at
//   exactly the same height as the main one) or a shelf, with plain boxes
//   on it (Surface::kFurnitureObject).
// Only the objects on the main table are scene objects: all of the room,
// the boxes on the background furniture included, has label
// kLabelBackground, which is what a robot should report there (nothing).
// The camera stands in front of the table (on its -y side, facing the back
// wall) at a head camera's distance and downward angle, so that the table's
// far edge and the wall behind it are in view.
struct RoomOptions {
  // Default off: scenes without a room are unchanged.
  bool enabled = false;
  // Camera distance to the look-at point (the table centre moved by
  // SceneOptions::target_jitter_m), metres (default 0.6 to 1.0), and angle
  // of the view below the horizontal, degrees (default 30 to 50). These
  // replace SceneOptions' camera ranges when the room is on. The camera's
  // azimuth is -90 (looking along +y) +- max_azimuth_offset_deg (default
  // 30).
  double min_camera_distance_m = 0.6;
  double max_camera_distance_m = 1.0;
  double min_elevation_deg = 30.0;
  double max_elevation_deg = 50.0;
  double max_azimuth_offset_deg = 30.0;
  // Height of the table top above the floor, metres (default 0.70 to 0.78)
  // and thickness of the top, metres (default 0.02 to 0.05).
  double min_table_height_m = 0.70;
  double max_table_height_m = 0.78;
  double min_top_thickness_m = 0.02;
  double max_top_thickness_m = 0.05;
  // Probability of a solid front panel between the front legs (default
  // 0.3).
  double solid_front_probability = 0.3;
  // Probability that the back wall touches the table's far edge (default
  // 0.4); otherwise the gap is min_wall_gap_m to max_wall_gap_m (default
  // 0.1 to 0.8 m).
  double wall_touch_probability = 0.4;
  double min_wall_gap_m = 0.1;
  double max_wall_gap_m = 0.8;
  // Probability of a side wall, 0.2 to 1.0 m beside the table or the
  // furniture (default 0.5).
  double side_wall_probability = 0.5;
  // Probability that the furniture is a shelf rather than a second table
  // (default 0.4), and that a second table is exactly as high as the main
  // one (default 0.3; otherwise 5 to 25 cm higher or lower).
  double shelf_probability = 0.4;
  double same_height_probability = 0.3;
  // Smallest horizontal gap between the furniture and the main table,
  // metres (default 0.1; > 0, they never touch).
  double min_furniture_gap_m = 0.1;
  // Boxes on the furniture: 1 to max_furniture_objects (default 2, at most
  // 10; 0 for none), fewer when they do not fit.
  int max_furniture_objects = 2;

  // Throws objrec::Error when a value is out of range or not finite.
  void Check() const;
};

// Options of RandomScene and TrainingViewScene.
struct SceneOptions {
  TableSpec table;
  // Objects are placed with their centres in |x| <= placement_half_extent_m.x,
  // |y| <= .y (default 0.35 x 0.22 m: inside the table and, from the default
  // camera ranges, inside the view).
  Eigen::Vector2d placement_half_extent_m = Eigen::Vector2d(0.35, 0.22);
  // Minimum gap between the footprint circles of two objects, metres
  // (default 0.03). Set 0 to allow touching.
  double min_gap_m = 0.03;
  // When true (and there are >= 2 objects), object 1 is put right behind
  // object 0 as seen from the camera (footprints 5 mm apart), so that object
  // 0 partially occludes it.
  bool occlusion = false;
  // Camera distance to the look-at point, metres (default 0.7 to 1.1), and
  // elevation above the table plane, degrees (default 35 to 60). The azimuth
  // is uniform in [0, 360).
  double min_camera_distance_m = 0.7;
  double max_camera_distance_m = 1.1;
  double min_elevation_deg = 35.0;
  double max_elevation_deg = 60.0;
  // The look-at point is the table centre moved by up to this much in x and
  // y, metres (default 0.03).
  double target_jitter_m = 0.03;
  // Random object yaw around the world z axis (default on).
  bool random_yaw = true;
  // Depth camera intrinsics (default KinectDepthCamera()).
  Camera depth_camera = KinectDepthCamera();
  // A separate colour camera (default off: registered colour). When on, its
  // intrinsics are depth_camera.Scaled(color_scale) (default 2.0: 1280 x
  // 960), its centre sits color_baseline_m (default 0.025) along the depth
  // camera's +x axis, and it is rotated by color_rotation_deg (default 1.5)
  // about a fixed oblique axis.
  bool separate_color_camera = false;
  double color_scale = 2.0;
  double color_baseline_m = 0.025;
  double color_rotation_deg = 1.5;
  // Random lighting (default on): light elevation 30 to 80 degrees, random
  // azimuth, ambient 0.25 to 0.45, diffuse 0.5 to 0.8, per-channel gain
  // 0.95 to 1.05. When off, Lighting{} is used.
  bool random_lighting = true;
  // Placement attempts per object (default 200); after that RandomScene
  // starts the whole placement over, up to 20 times, then gives up.
  int max_placement_attempts = 200;
  // A room around the table (default off; see RoomOptions). Used by
  // RandomScene and ArrangedScene, ignored by TrainingViewScene (training
  // views show the object alone).
  RoomOptions room;

  // Throws objrec::Error when a value is out of range.
  void Check() const;
};

// A random tabletop scene with `num_objects` instances of catalog models
// (distinct models while num_objects <= catalog size, chosen at random),
// upright at random yaw, footprint circles min_gap_m apart, each with its
// centre inside both cameras' images. Objects are ordered by decreasing
// footprint (so with `occlusion`, the larger one is in front). Deterministic
// per seed. Throws objrec::Error when the catalog is empty, the options are
// invalid, or the objects do not fit.
SceneSpec RandomScene(const std::vector<ObjectModel>& catalog, int num_objects,
                      uint64_t seed, const SceneOptions& options = {});

// RandomScene(catalog, num_objects, seed, options) with options.room.enabled
// set: the objects on a table in a room, seen by a robot's head camera.
// Everything but the objects has label kLabelBackground or kLabelTable (the
// main table's top); RenderedScene::surfaces tells walls, floor, table body
// and furniture apart. The same seed gives the same scene. Throws as
// RandomScene.
SceneSpec RoomScene(const std::vector<ObjectModel>& catalog, int num_objects,
                    uint64_t seed, SceneOptions options = {});

// Hand-made two-object arrangements that segmentation finds hard.
enum class Arrangement {
  // `first` and `second` side by side along the world x axis, touching
  // (boxes face to face; second shifted up to 2 cm along y, as boxes put down
  // by hand are), both unrotated.
  kSideBySide,
  // `second` standing on top of `first`, near its centre, turned by up to
  // +-17 degrees.
  kStacked,
  // `first` in front of `second` on the horizontal line from `second`'s
  // centre to the camera, their footprints 3 cm apart; `second` turns its x
  // side to the camera. When `second` is wider and lower and the camera low
  // enough, `first` hides its middle and leaves two visible pieces.
  kOccluded,
};

// A scene of `arrangement` with catalog models `first` and `second` near the
// table centre (scene objects 0 and 1), seen from the front half of the
// table (azimuth -90 +- 35 degrees around the world z axis, i.e. from -y),
// at a distance and elevation drawn from the options (RoomOptions' ranges
// when options.room is on, with the room around the table); lighting as in
// RandomScene. Deterministic per seed. Throws objrec::Error for a bad model
// index or invalid options.
SceneSpec ArrangedScene(const std::vector<ObjectModel>& catalog,
                        Arrangement arrangement, int first, int second,
                        uint64_t seed, const SceneOptions& options = {});

// A scene with catalog[model] alone at the table centre, at a random yaw,
// seen from a random azimuth, elevation and distance of the options.
// Deterministic per seed. Throws objrec::Error for a bad model index.
SceneSpec TrainingViewScene(const std::vector<ObjectModel>& catalog, int model,
                            uint64_t seed, const SceneOptions& options = {});

}  // namespace objrec
