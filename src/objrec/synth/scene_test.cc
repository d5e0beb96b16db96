#include "objrec/synth/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "objrec/core/error.h"

namespace objrec {
namespace {

TEST(SceneTest, LookAtPointsTheOpticalAxisAtTheTarget) {
  const Eigen::Vector3d eye(0.3, -0.6, 0.7);
  const Eigen::Vector3d target(0.05, 0.02, 0.0);
  const Eigen::Isometry3d world_from_camera = LookAt(eye, target);
  EXPECT_TRUE(world_from_camera.linear().isUnitary(1e-12));
  EXPECT_NEAR(world_from_camera.linear().determinant(), 1.0, 1e-12);
  const Eigen::Vector3d in_camera = world_from_camera.inverse() * target;
  EXPECT_NEAR(in_camera.x(), 0.0, 1e-12);
  EXPECT_NEAR(in_camera.y(), 0.0, 1e-12);
  EXPECT_NEAR(in_camera.z(), (target - eye).norm(), 1e-12);
  // Zero roll: camera x stays horizontal, and up in the world is up (-y) in
  // the image.
  EXPECT_NEAR(world_from_camera.linear().col(0).z(), 0.0, 1e-12);
  EXPECT_LT(world_from_camera.linear().col(1).z(), 0.0);
  EXPECT_THROW(LookAt(eye, eye), Error);
  EXPECT_THROW(LookAt({0, 0, 1}, {0, 0, 0}), Error);
}

TEST(SceneTest, RandomSceneRespectsGapTableAndCameraRanges) {
  const std::vector<ObjectModel> catalog = MakeCatalog(8, 1);
  SceneOptions options;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const SceneSpec spec = RandomScene(catalog, 6, seed, options);
    ASSERT_EQ(spec.objects.size(), 6u);
    EXPECT_NO_THROW(spec.Check(static_cast<int>(catalog.size())));
    for (size_t i = 0; i < spec.objects.size(); ++i) {
      const Eigen::Isometry3d& pose = spec.objects[i].world_from_object;
      // Upright on the table.
      EXPECT_NEAR(pose.translation().z(), 0.0, 1e-12);
      EXPECT_NEAR((pose.linear() * Eigen::Vector3d::UnitZ()).z(), 1.0, 1e-12);
      EXPECT_LE(std::abs(pose.translation().x()),
                options.placement_half_extent_m.x());
      EXPECT_LE(std::abs(pose.translation().y()),
                options.placement_half_extent_m.y());
      for (size_t j = i + 1; j < spec.objects.size(); ++j) {
        const double distance =
            (pose.translation() -
             spec.objects[j].world_from_object.translation())
                .norm();
        EXPECT_GE(distance,
                  catalog[spec.objects[i].model].FootprintRadius() +
                      catalog[spec.objects[j].model].FootprintRadius() +
                      options.min_gap_m - 1e-12);
        EXPECT_NE(spec.objects[i].model, spec.objects[j].model);
      }
    }
    const Eigen::Vector3d eye = spec.world_from_depth_camera.translation();
    const double distance = eye.norm();  // The target is within 3 cm of 0.
    EXPECT_GT(distance, options.min_camera_distance_m - 0.05);
    EXPECT_LT(distance, options.max_camera_distance_m + 0.05);
    const double elevation_deg = std::asin(eye.z() / distance) * 180.0 / M_PI;
    EXPECT_GT(elevation_deg, options.min_elevation_deg - 3);
    EXPECT_LT(elevation_deg, options.max_elevation_deg + 3);
    EXPECT_FALSE(spec.color_camera.has_value());
    EXPECT_EQ(spec.depth_camera, KinectDepthCamera());
  }
}

TEST(SceneTest, RandomSceneIsDeterministicPerSeed) {
  const std::vector<ObjectModel> catalog = MakeCatalog(6, 1);
  const SceneSpec a = RandomScene(catalog, 4, 9);
  const SceneSpec b = RandomScene(catalog, 4, 9);
  const SceneSpec c = RandomScene(catalog, 4, 10);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].model, b.objects[i].model);
    EXPECT_TRUE(a.objects[i].world_from_object.isApprox(
        b.objects[i].world_from_object, 0));
  }
  EXPECT_TRUE(a.world_from_depth_camera.isApprox(b.world_from_depth_camera, 0));
  EXPECT_FALSE(
      a.world_from_depth_camera.isApprox(c.world_from_depth_camera, 1e-6));
}

TEST(SceneTest, SeparateColourCameraHasScaledIntrinsicsAndBaseline) {
  const std::vector<ObjectModel> catalog = MakeCatalog(4, 1);
  SceneOptions options;
  options.separate_color_camera = true;
  const SceneSpec spec = RandomScene(catalog, 3, 5, options);
  ASSERT_TRUE(spec.color_camera.has_value());
  EXPECT_EQ(spec.color_camera->width, 1280);
  EXPECT_EQ(spec.color_camera->height, 960);
  EXPECT_DOUBLE_EQ(spec.color_camera->fx, 1050.0);
  // The colour camera's centre, in the depth frame, is 2.5 cm along x.
  const Eigen::Vector3d centre = spec.color_from_depth.inverse().translation();
  EXPECT_NEAR(centre.x(), 0.025, 1e-12);
  EXPECT_NEAR(centre.tail<2>().norm(), 0.0, 1e-12);
  const double angle_deg =
      Eigen::AngleAxisd(spec.color_from_depth.linear()).angle() * 180.0 / M_PI;
  EXPECT_NEAR(angle_deg, 1.5, 1e-9);
  EXPECT_TRUE(spec.WorldFromColorCamera().isApprox(
      spec.world_from_depth_camera * spec.color_from_depth.inverse()));
}

TEST(SceneTest, OcclusionPutsObjectOneBehindObjectZero) {
  const std::vector<ObjectModel> catalog = MakeCatalog(6, 2);
  SceneOptions options;
  options.occlusion = true;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const SceneSpec spec = RandomScene(catalog, 3, seed, options);
    ASSERT_EQ(spec.objects.size(), 3u);
    const Eigen::Vector3d eye = spec.world_from_depth_camera.translation();
    const Eigen::Vector3d front =
        spec.objects[0].world_from_object.translation();
    const Eigen::Vector3d back =
        spec.objects[1].world_from_object.translation();
    // Farther from the camera, roughly along the same horizontal line.
    const Eigen::Vector2d to_front = (front - eye).head<2>();
    const Eigen::Vector2d to_back = (back - eye).head<2>();
    EXPECT_GT(to_back.norm(), to_front.norm());
    EXPECT_GT(to_back.normalized().dot(to_front.normalized()), 0.95);
  }
}

TEST(SceneTest, TrainingViewHasOneObjectAtTheCentre) {
  const std::vector<ObjectModel> catalog = MakeCatalog(3, 4);
  const SceneSpec spec = TrainingViewScene(catalog, 2, 17);
  ASSERT_EQ(spec.objects.size(), 1u);
  EXPECT_EQ(spec.objects[0].model, 2);
  EXPECT_NEAR(spec.objects[0].world_from_object.translation().norm(), 0.0,
              1e-12);
  EXPECT_THROW(TrainingViewScene(catalog, 3, 17), Error);
}

TEST(SceneTest, ErrorsForImpossibleRequests) {
  const std::vector<ObjectModel> catalog = MakeCatalog(3, 4);
  EXPECT_THROW(RandomScene({}, 1, 0), Error);
  SceneOptions tiny;
  tiny.placement_half_extent_m = Eigen::Vector2d(0.01, 0.01);
  tiny.max_placement_attempts = 20;
  EXPECT_THROW(RandomScene(catalog, 3, 0, tiny), Error);
  SceneOptions bad;
  bad.max_elevation_deg = 95;
  EXPECT_THROW(RandomScene(catalog, 1, 0, bad), Error);
  SceneSpec spec = RandomScene(catalog, 2, 0);
  spec.objects[0].model = 7;
  EXPECT_THROW(spec.Check(3), Error);
}

// Horizontal gap between the axis-aligned footprint of `box` and the table
// rectangle |x| <= hx, |y| <= hy (0 when they overlap).
double GapToTable(const RoomBox& box, double hx, double hy) {
  const Eigen::Vector3d c = box.world_from_box.translation();
  const double dx = std::max(0.0, std::abs(c.x()) - 0.5 * box.size_m.x() - hx);
  const double dy = std::max(0.0, std::abs(c.y()) - 0.5 * box.size_m.y() - hy);
  return std::hypot(dx, dy);
}

TEST(SceneTest, RoomSceneHasAHeadCameraAndAVariedRoom) {
  const std::vector<ObjectModel> catalog = MakeCatalog(4, 4);
  const SceneOptions options;
  const RoomOptions& room = options.room;
  const double hx = 0.5 * options.table.size_m.x();
  const double hy = 0.5 * options.table.size_m.y();
  int touching = 0, side_walls = 0, shelves = 0, same_height = 0,
      solid_fronts = 0;
  const int num_seeds = 50;
  for (int seed = 0; seed < num_seeds; ++seed) {
    const SceneSpec spec = RoomScene(catalog, 4, seed);
    EXPECT_NO_THROW(spec.Check(4));
    ASSERT_EQ(spec.objects.size(), 4u);
    // The head camera: in front of the table, looking down along +y.
    const Eigen::Vector3d eye = spec.world_from_depth_camera.translation();
    const Eigen::Vector3d forward =
        spec.world_from_depth_camera.linear().col(2);
    const double jitter = std::sqrt(2.0) * options.target_jitter_m;
    EXPECT_GE(eye.norm(), room.min_camera_distance_m - jitter);
    EXPECT_LE(eye.norm(), room.max_camera_distance_m + jitter);
    const double down_deg = std::asin(-forward.z()) * 180 / std::numbers::pi;
    EXPECT_GE(down_deg, room.min_elevation_deg - 1e-9);
    EXPECT_LE(down_deg, room.max_elevation_deg + 1e-9);
    const double heading_deg =
        std::atan2(forward.y(), forward.x()) * 180 / std::numbers::pi;
    EXPECT_LE(std::abs(heading_deg - 90), room.max_azimuth_offset_deg + 1e-9);
    // The floor under the table.
    EXPECT_TRUE(spec.table.floor);
    EXPECT_GE(-spec.table.floor_z_m, room.min_table_height_m);
    EXPECT_LE(-spec.table.floor_z_m, room.max_table_height_m);
    // The back wall first, then maybe a side wall.
    ASSERT_GE(spec.room.walls.size(), 1u);
    ASSERT_LE(spec.room.walls.size(), 2u);
    EXPECT_EQ(spec.room.walls[0].normal, -Eigen::Vector3d::UnitY());
    const double gap = -spec.room.walls[0].offset_m - hy;
    EXPECT_GT(gap, 0);
    EXPECT_TRUE(gap < 1e-5 || (gap >= room.min_wall_gap_m &&
                               gap <= room.max_wall_gap_m + 1e-5));
    touching += gap < 1e-5;
    side_walls += spec.room.walls.size() == 2;
    bool shelf = false, same = false, front = false;
    for (const RoomBox& box : spec.room.boxes) {
      const Eigen::Vector3d c = box.world_from_box.translation();
      // Nothing of the room stands on the table top.
      EXPECT_TRUE(c.z() + 0.5 * box.size_m.z() <= 0 ||
                  GapToTable(box, hx, hy) > 0);
      if (box.surface == Surface::kTableBody) {
        front = front || (box.size_m.y() < 0.05 && box.size_m.x() > hx);
        continue;
      }
      // The furniture and what stands on it keep their distance from the
      // table (boxes on it at their centre: they may be turned).
      if (box.surface == Surface::kFurniture) {
        EXPECT_GE(GapToTable(box, hx, hy), room.min_furniture_gap_m - 1e-9)
            << "seed " << seed;
      } else {
        EXPECT_EQ(box.surface, Surface::kFurnitureObject);
        EXPECT_TRUE(std::abs(c.x()) > hx + room.min_furniture_gap_m ||
                    c.y() > hy + room.min_furniture_gap_m);
      }
      shelf = shelf || (box.size_m.x() < 0.03 && box.size_m.z() >= 1.0);
      // A second table's top exactly as high as the main table's.
      same = same ||
             (box.surface == Surface::kFurniture && box.size_m.z() < 0.05 &&
              box.size_m.x() >= 0.6 && c.z() + 0.5 * box.size_m.z() == 0.0);
    }
    shelves += shelf;
    same_height += same;
    solid_fronts += front;
  }
  // The variety the options promise (expected 20, 25, 20, 9 and 15 of 50).
  EXPECT_GE(touching, 10);
  EXPECT_GE(side_walls, 12);
  EXPECT_GE(shelves, 10);
  EXPECT_GE(same_height, 3);
  EXPECT_GE(solid_fronts, 6);
}

TEST(SceneTest, RoomSceneIsDeterministicPerSeed) {
  const std::vector<ObjectModel> catalog = MakeCatalog(4, 4);
  auto summary = [&](uint64_t seed) {
    const SceneSpec spec = RoomScene(catalog, 3, seed);
    std::vector<double> values;
    for (const RoomBox& box : spec.room.boxes) {
      for (int i = 0; i < 16; ++i)
        values.push_back(box.world_from_box.matrix()(i));
      for (int i = 0; i < 3; ++i) values.push_back(box.size_m[i]);
      for (int i = 0; i < 3; ++i) values.push_back(box.color[i]);
    }
    for (const RoomWall& wall : spec.room.walls)
      values.push_back(wall.offset_m);
    for (int i = 0; i < 16; ++i)
      values.push_back(spec.world_from_depth_camera.matrix()(i));
    return values;
  };
  EXPECT_EQ(summary(8), summary(8));
  EXPECT_NE(summary(8), summary(9));
}

TEST(SceneTest, RoomChecksRefuseBadValues) {
  const std::vector<ObjectModel> catalog = MakeCatalog(3, 4);
  const auto refused = [&](auto change) {
    SceneOptions options;
    change(options.room);
    EXPECT_THROW(options.room.Check(), Error);
    EXPECT_THROW(RoomScene(catalog, 1, 0, options), Error);
  };
  refused([](RoomOptions& r) { r.min_camera_distance_m = std::nan(""); });
  refused([](RoomOptions& r) { r.max_camera_distance_m = 0.5; });
  refused([](RoomOptions& r) { r.max_elevation_deg = 90; });
  refused([](RoomOptions& r) { r.max_azimuth_offset_deg = 100; });
  refused([](RoomOptions& r) { r.min_table_height_m = 0.1; });
  refused([](RoomOptions& r) { r.max_top_thickness_m = 0.5; });
  refused([](RoomOptions& r) { r.wall_touch_probability = 1.5; });
  refused([](RoomOptions& r) { r.shelf_probability = std::nan(""); });
  refused([](RoomOptions& r) { r.min_wall_gap_m = -0.1; });
  refused([](RoomOptions& r) { r.min_furniture_gap_m = 0; });
  refused([](RoomOptions& r) { r.max_furniture_objects = 11; });
  // Bad room geometry in a spec.
  SceneSpec spec = RoomScene(catalog, 1, 0);
  EXPECT_NO_THROW(spec.Check(3));
  SceneSpec bent = spec;
  bent.room.walls[0].normal = Eigen::Vector3d(0, -2, 0);
  EXPECT_THROW(bent.Check(3), Error);
  SceneSpec flat = spec;
  flat.room.boxes[0].size_m.z() = 0;
  EXPECT_THROW(flat.Check(3), Error);
  SceneSpec outside = spec;
  outside.room.walls[0].offset_m =
      -outside.world_from_depth_camera.translation().y() + 0.1;
  EXPECT_THROW(outside.Check(3), Error);
}

}  // namespace
}  // namespace objrec
