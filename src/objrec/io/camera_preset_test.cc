#include "objrec/io/camera_preset.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "objrec/core/error.h"
#include "objrec/io/camera_json.h"
#include "objrec/io/io_test_util.h"

namespace objrec {
namespace {

using test::ErrorOf;
using test::TestPath;

// A colour and a 16-bit depth PNG of the given sizes; returns their paths.
std::pair<std::string, std::string> WritePair(const std::string& name,
                                              cv::Size color_size,
                                              cv::Size depth_size,
                                              uint16_t depth_value = 1000) {
  const std::string color = TestPath(name + "_color.png");
  const std::string depth = TestPath(name + "_depth.png");
  cv::imwrite(color, cv::Mat(color_size, CV_8UC3, cv::Scalar(10, 20, 30)));
  cv::imwrite(depth, cv::Mat(depth_size, CV_16UC1, cv::Scalar(depth_value)));
  return {color, depth};
}

TEST(CameraPresetTest, KinectPresetGivesTheOpenNiDefaults) {
  const auto [color, depth] = WritePair("kinect", {640, 480}, {640, 480});
  const Frame frame = ReadFramePair(color, depth, {"kinect", {}});
  EXPECT_EQ(frame.source, color);
  EXPECT_EQ(frame.color_camera.width, 640);
  EXPECT_EQ(frame.color_camera.height, 480);
  EXPECT_DOUBLE_EQ(frame.color_camera.fx, 525.0);
  EXPECT_DOUBLE_EQ(frame.color_camera.cy, 239.5);
  EXPECT_EQ(frame.depth_camera, frame.color_camera);
  EXPECT_DOUBLE_EQ(frame.depth_scale_m, 0.001);
  EXPECT_TRUE(frame.IsRegistered());
  // 1000 mm in the middle of the image is 1 m straight ahead.
  const cv::Mat metres = frame.DepthMetres();
  EXPECT_FLOAT_EQ(metres.at<float>(240, 320), 1.0f);
}

TEST(CameraPresetTest, TumPresetUsesItsDepthScale) {
  const auto [color, depth] = WritePair("tum", {640, 480}, {640, 480}, 5000);
  const Frame frame = ReadFramePair(color, depth, {"tum_fr1", {}});
  EXPECT_DOUBLE_EQ(frame.color_camera.fx, 517.3);
  EXPECT_FLOAT_EQ(frame.DepthMetres().at<float>(0, 0), 1.0f);
}

TEST(CameraPresetTest, PresetScalesToTheSameAspectRatio) {
  const auto [color, depth] = WritePair("scaled", {1280, 960}, {1280, 960});
  const Frame frame = ReadFramePair(color, depth, {"xtion", {}});
  EXPECT_EQ(frame.color_camera.width, 1280);
  EXPECT_DOUBLE_EQ(frame.color_camera.fx, 1050.0);
  // Pixel centres: (319.5 + 0.5) * 2 - 0.5.
  EXPECT_DOUBLE_EQ(frame.color_camera.cx, 639.5);
  const auto [wide, wide_depth] = WritePair("wide", {640, 360}, {640, 360});
  EXPECT_NE(ErrorOf([&] {
              ReadFramePair(wide, wide_depth, {"kinect", {}});
            }).find("camera preset kinect is for 640x480"),
            std::string::npos);
}

TEST(CameraPresetTest, IntrinsicsTakeTheImageSize) {
  const auto [color, depth] = WritePair("intr", {320, 240}, {320, 240}, 250);
  const Frame frame =
      ReadFramePair(color, depth, {"", {300.0, 301.0, 160.0, 120.0, 0.004}});
  EXPECT_EQ(frame.color_camera.width, 320);
  EXPECT_DOUBLE_EQ(frame.color_camera.fy, 301.0);
  EXPECT_DOUBLE_EQ(frame.depth_scale_m, 0.004);
  EXPECT_FLOAT_EQ(frame.DepthMetres().at<float>(5, 5), 1.0f);
}

TEST(CameraPresetTest, CameraJsonMustDescribeBothImages) {
  const auto [color, depth] = WritePair("json", {640, 480}, {320, 240});
  Frame cameras;
  cameras.color_camera = {640, 480, 525, 525, 319.5, 239.5, {}};
  cameras.depth_camera = {320, 240, 262.5, 262.5, 159.5, 119.5, {}};
  const std::string json = TestPath("pair_camera.json");
  WriteCameraJson(cameras, json);
  const Frame frame = ReadFramePair(color, depth, {json, {}});
  EXPECT_EQ(frame.depth_camera.width, 320);
  EXPECT_FALSE(frame.IsRegistered());
  // The same pair with a preset is not registered: refused.
  EXPECT_NE(ErrorOf([&] {
              ReadFramePair(color, depth, {"kinect", {}});
            }).find("depth image is 320x240"),
            std::string::npos);
}

TEST(CameraPresetTest, BadCamerasAreRefusedWithTheReason) {
  const auto [color, depth] = WritePair("bad", {64, 48}, {64, 48});
  EXPECT_NE(ErrorOf([&] {
              ReadFramePair(color, depth, {});
            }).find("needs its camera"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ReadFramePair(color, depth, {"kinect", {1, 1, 1, 1}});
            }).find("not both"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ReadFramePair(color, depth, {"kinnect", {}});
            }).find("neither a camera preset (kinect, xtion"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ReadFramePair(color, depth, {"", {1, 2, 3}});
            }).find("4 or 5 numbers"),
            std::string::npos);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const std::vector<double>& bad : {std::vector<double>{nan, 1, 1, 1},
                                         {-5, 1, 1, 1},
                                         {1, 1, 1e300, 1},
                                         {1, 1, 1, 1, 0},
                                         {1, 1, 1, 1, 2}}) {
    EXPECT_THROW(ReadFramePair(color, depth, {"", bad}), Error);
  }
  // Missing and broken images name the file.
  EXPECT_NE(ErrorOf([&] {
              ReadFramePair(TestPath("missing.png"), depth, {"kinect", {}});
            }).find("missing.png"),
            std::string::npos);
  const std::string not_depth = TestPath("not_depth.png");
  cv::imwrite(not_depth, cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_NE(ErrorOf([&] {
              ReadFramePair(color, not_depth, {"", {50, 50, 32, 24}});
            }).find("not_depth.png"),
            std::string::npos);
}

TEST(CameraPresetTest, PresetNamesAreListed) {
  const std::vector<std::string> names = CameraPresetNames();
  ASSERT_GE(names.size(), 5u);
  EXPECT_EQ(names[0], "kinect");
  for (const std::string& name : names) EXPECT_TRUE(IsCameraPreset(name));
  EXPECT_FALSE(IsCameraPreset("Kinect"));
}

}  // namespace
}  // namespace objrec
