#include "objrec/core/camera.h"

#include <gtest/gtest.h>

namespace objrec {
namespace {

Camera Kinect() {
  Camera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 525.0;
  camera.cx = 319.5;
  camera.cy = 239.5;
  return camera;
}

TEST(CameraTest, ProjectInvertsUnproject) {
  const Camera camera = Kinect();
  const Eigen::Vector3d p = camera.Unproject(100.25, 400.5, 1.3);
  EXPECT_NEAR(p.z(), 1.3, 1e-12);
  const Eigen::Vector2d uv = camera.Project(p);
  EXPECT_NEAR(uv.x(), 100.25, 1e-9);
  EXPECT_NEAR(uv.y(), 400.5, 1e-9);
}

TEST(CameraTest, DistortionRoundTrip) {
  Camera camera = Kinect();
  camera.distortion = {0.1, -0.05, 0.001, -0.002, 0.01};
  ASSERT_TRUE(camera.HasDistortion());
  const Eigen::Vector3d p(0.2, -0.15, 1.0);
  const Eigen::Vector2d uv = camera.Project(p);
  // Distortion moves the pixel away from the pinhole projection...
  EXPECT_GT(std::abs(uv.x() - (525.0 * 0.2 + 319.5)), 0.3);
  // ...and Unproject undoes it.
  const Eigen::Vector3d back = camera.Unproject(uv.x(), uv.y(), 1.0);
  EXPECT_NEAR(back.x(), 0.2, 1e-5);
  EXPECT_NEAR(back.y(), -0.15, 1e-5);
}

TEST(CameraTest, ScaledKeepsRaysThroughPixelCentres) {
  const Camera camera = Kinect();
  const Camera big = camera.Scaled(2.0);
  EXPECT_EQ(big.width, 1280);
  EXPECT_EQ(big.height, 960);
  // The centre of low-res pixel (0,0) is the corner shared by 4 high-res
  // pixels, at (0.5, 0.5) in the high-res grid.
  const Eigen::Vector3d p = camera.Unproject(0, 0, 1.0);
  const Eigen::Vector2d uv = big.Project(p);
  EXPECT_NEAR(uv.x(), 0.5, 1e-9);
  EXPECT_NEAR(uv.y(), 0.5, 1e-9);
}

TEST(CameraTest, ContainsRoundsToPixels) {
  const Camera camera = Kinect();
  EXPECT_TRUE(camera.Contains({0, 0}));
  EXPECT_TRUE(camera.Contains({639.4, 479.4}));
  EXPECT_FALSE(camera.Contains({639.6, 10}));
  EXPECT_FALSE(camera.Contains({-0.6, 10}));
}

}  // namespace
}  // namespace objrec
