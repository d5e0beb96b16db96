#include "objrec/synth/scene.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace objrec
