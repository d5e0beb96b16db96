#include "objrec/core/frame.h"

#include <gtest/gtest.h>

#include "objrec/core/candidate.h"
#include "objrec/core/error.h"

namespace objrec {
namespace {

Frame SmallFrame() {
  Frame frame;
  Camera camera;
  camera.width = 4;
  camera.height = 3;
  camera.fx = camera.fy = 2.0;
  camera.cx = 1.5;
  camera.cy = 1.0;
  frame.color_camera = frame.depth_camera = camera;
  frame.color = cv::Mat(3, 4, CV_8UC3, cv::Scalar(10, 20, 30));
  frame.depth = cv::Mat(3, 4, CV_16UC1, cv::Scalar(1000));
  frame.depth.at<uint16_t>(0, 0) = 0;
  frame.depth_scale_m = 0.001;
  return frame;
}

TEST(FrameTest, DepthAndPoints) {
  const Frame frame = SmallFrame();
  EXPECT_NO_THROW(frame.Check());
  EXPECT_TRUE(frame.IsRegistered());
  EXPECT_FLOAT_EQ(frame.DepthAt(1, 1), 1.0f);
  EXPECT_FLOAT_EQ(frame.DepthAt(0, 0), 0.0f);
  EXPECT_DOUBLE_EQ(frame.ValidDepthRatio(), 11.0 / 12.0);
  const cv::Mat points = frame.DepthPoints();
  EXPECT_TRUE(std::isnan(points.at<cv::Vec3f>(0, 0)[0]));
  const cv::Vec3f p = points.at<cv::Vec3f>(2, 3);
  EXPECT_FLOAT_EQ(p[0], (3 - 1.5f) / 2.0f);
  EXPECT_FLOAT_EQ(p[1], (2 - 1.0f) / 2.0f);
  EXPECT_FLOAT_EQ(p[2], 1.0f);
}

TEST(FrameTest, FloatDepthAndNaN) {
  Frame frame = SmallFrame();
  frame.depth = cv::Mat(3, 4, CV_32FC1, cv::Scalar(0.75f));
  frame.depth.at<float>(1, 2) = std::numeric_limits<float>::quiet_NaN();
  frame.depth_scale_m = 1.0;
  EXPECT_FLOAT_EQ(frame.DepthAt(0, 0), 0.75f);
  EXPECT_FLOAT_EQ(frame.DepthAt(2, 1), 0.0f);
}

TEST(FrameTest, CheckRejectsSizeMismatch) {
  Frame frame = SmallFrame();
  frame.source = "scene7";
  frame.depth = cv::Mat(5, 4, CV_16UC1, cv::Scalar(1));
  try {
    frame.Check();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scene7"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("4x5"), std::string::npos);
  }
}

TEST(FrameTest, NotRegisteredWhenCamerasDiffer) {
  Frame frame = SmallFrame();
  frame.color_from_depth.translation() = Eigen::Vector3d(0.025, 0, 0);
  EXPECT_FALSE(frame.IsRegistered());
}

TEST(CandidateTest, ExtentOfABoxOfPoints) {
  Candidate candidate;
  // A 0.3 x 0.2 x 0.1 m grid of points.
  for (int i = 0; i <= 30; ++i)
    for (int j = 0; j <= 20; ++j)
      for (int k = 0; k <= 10; ++k)
        candidate.points.emplace_back(0.01f * i, 0.01f * j + 1.f,
                                      0.01f * k + 2.f);
  ComputeCentroidAndExtent(candidate);
  ASSERT_TRUE(candidate.extent.has_value());
  EXPECT_NEAR((*candidate.extent)[0], 0.3, 1e-5);
  EXPECT_NEAR((*candidate.extent)[1], 0.2, 1e-5);
  EXPECT_NEAR((*candidate.extent)[2], 0.1, 1e-5);
  EXPECT_NEAR((*candidate.centroid - Eigen::Vector3d(0.15, 1.1, 2.05)).norm(),
              0, 1e-5);
}

}  // namespace
}  // namespace objrec
