#include "objrec/io/camera_json.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "objrec/core/error.h"
#include "objrec/io/io_test_util.h"

namespace objrec {
namespace {

using test::ErrorOf;
using test::TestPath;
using test::WriteTestFile;

namespace fs = std::filesystem;

Frame FrameWithCameras() {
  Frame frame;
  frame.color_camera = {1280,
                        960,
                        1050.123456789,
                        1049.987654321,
                        639.25,
                        479.75,
                        {0.1, -0.2, 0.001, -0.002, 0.03}};
  frame.depth_camera = {640, 480, 575.8, 575.9, 319.6, 239.4, {}};
  frame.depth_scale_m = 0.000125;
  frame.color_from_depth =
      Eigen::Translation3d(0.025, -0.001, 0.0003) *
      Eigen::AngleAxisd(0.01, Eigen::Vector3d(0.3, 0.9, 0.1).normalized());
  frame.world_from_camera =
      Eigen::Translation3d(1.0, 2.0, 0.75) *
      Eigen::AngleAxisd(2.1, Eigen::Vector3d(1, -1, 0.5).normalized());
  return frame;
}

TEST(CameraJsonTest, RoundTripIsExact) {
  const Frame frame = FrameWithCameras();
  const std::string path = TestPath("round_trip.json");
  WriteCameraJson(frame, path);
  Frame read;
  ReadCameraJson(path, read);
  EXPECT_EQ(read.color_camera, frame.color_camera);
  EXPECT_EQ(read.depth_camera, frame.depth_camera);
  EXPECT_EQ(read.depth_scale_m, frame.depth_scale_m);
  EXPECT_EQ(read.color_from_depth.matrix(), frame.color_from_depth.matrix());
  ASSERT_TRUE(read.world_from_camera.has_value());
  EXPECT_EQ(read.world_from_camera->matrix(),
            frame.world_from_camera->matrix());
}

TEST(CameraJsonTest, DefaultsForOptionalFields) {
  const std::string path = WriteTestFile(
      "minimal.json",
      R"({"color": {"width": 640, "height": 480, "fx": 525, "fy": 525,
                    "cx": 319.5, "cy": 239.5}})");
  Frame frame;
  frame.world_from_camera = Eigen::Isometry3d::Identity();
  frame.depth_scale_m = 0.5;
  ReadCameraJson(path, frame);
  EXPECT_EQ(frame.depth_scale_m, 0.001);
  EXPECT_EQ(frame.color_camera.width, 640);
  EXPECT_EQ(frame.color_camera.cx, 319.5);
  EXPECT_TRUE(frame.color_camera.distortion.empty());
  EXPECT_EQ(frame.depth_camera, frame.color_camera);
  EXPECT_TRUE(frame.color_from_depth.matrix().isIdentity(0));
  EXPECT_FALSE(frame.world_from_camera.has_value());
  EXPECT_TRUE(frame.IsRegistered());
}

TEST(CameraJsonTest, RegisteredFrameOmitsDepthCamera) {
  Frame frame;
  frame.color_camera = frame.depth_camera = {64, 48, 50, 50, 31.5, 23.5, {}};
  const std::string path = TestPath("registered.json");
  WriteCameraJson(frame, path);
  std::ifstream stream(path);
  const std::string text((std::istreambuf_iterator<char>(stream)),
                         std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find("\"depth\""), std::string::npos) << text;
  Frame read;
  ReadCameraJson(path, read);
  EXPECT_EQ(read.depth_camera, frame.color_camera);
}

TEST(CameraJsonTest, MissingFieldNamesFieldAndFile) {
  const std::string path = WriteTestFile(
      "no_fy.json",
      R"({"version": 1, "color": {"width": 640, "height": 480, "fx": 525,
                                  "cx": 319.5, "cy": 239.5}})");
  Frame frame;
  const std::string message = ErrorOf([&] { ReadCameraJson(path, frame); });
  EXPECT_NE(message.find("no_fy.json"), std::string::npos) << message;
  EXPECT_NE(message.find("missing required field \"color.fy\""),
            std::string::npos)
      << message;

  const std::string no_color =
      WriteTestFile("no_color.json", R"({"version": 1})");
  EXPECT_NE(ErrorOf([&] {
              ReadCameraJson(no_color, frame);
            }).find("missing required field \"color\""),
            std::string::npos);

  const std::string depth_width = WriteTestFile(
      "depth_no_width.json",
      R"({"color": {"width": 4, "height": 3, "fx": 2, "fy": 2, "cx": 1, "cy": 1},
          "depth": {"height": 3, "fx": 2, "fy": 2, "cx": 1, "cy": 1}})");
  EXPECT_NE(ErrorOf([&] {
              ReadCameraJson(depth_width, frame);
            }).find("\"depth.width\""),
            std::string::npos);
}

TEST(CameraJsonTest, BadValuesAreRejected) {
  Frame frame;
  const std::string broken = WriteTestFile("broken.json", R"({"color": {)");
  EXPECT_NE(ErrorOf([&] {
              ReadCameraJson(broken, frame);
            }).find("broken.json: invalid JSON"),
            std::string::npos);
  const std::string text_width = WriteTestFile(
      "text_width.json",
      R"({"color": {"width": "640", "height": 480, "fx": 525, "fy": 525,
                    "cx": 319.5, "cy": 239.5}})");
  EXPECT_NE(ErrorOf([&] {
              ReadCameraJson(text_width, frame);
            }).find("\"color.width\" must be a number"),
            std::string::npos);
  const std::string not_rigid = WriteTestFile(
      "not_rigid.json",
      R"({"color": {"width": 4, "height": 3, "fx": 2, "fy": 2, "cx": 1, "cy": 1},
          "color_from_depth": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]})");
  EXPECT_NE(ErrorOf([&] {
              ReadCameraJson(not_rigid, frame);
            }).find("not a rigid transform"),
            std::string::npos);
  const std::string short_matrix = WriteTestFile(
      "short_matrix.json",
      R"({"color": {"width": 4, "height": 3, "fx": 2, "fy": 2, "cx": 1, "cy": 1},
          "world_from_camera": [1, 0, 0]})");
  EXPECT_NE(ErrorOf([&] {
              ReadCameraJson(short_matrix, frame);
            }).find("\"world_from_camera\" must be an array of 16 numbers"),
            std::string::npos);
  const std::string bad_scale = WriteTestFile("bad_scale.json",
                                              R"({"depth_scale_m": 0,
          "color": {"width": 4, "height": 3, "fx": 2, "fy": 2, "cx": 1, "cy": 1}})");
  EXPECT_NE(
      ErrorOf([&] { ReadCameraJson(bad_scale, frame); }).find("depth_scale_m"),
      std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              ReadCameraJson(TestPath("absent.json"), frame);
            }).find("absent.json: no such file"),
            std::string::npos);
}

TEST(CameraJsonTest, NumbersBeyondTheirBoundsAreRejected) {
  const auto error = [](const std::string& name, const std::string& json) {
    return ErrorOf([&] {
      Frame frame;
      ReadCameraJson(WriteTestFile(name, json), frame);
    });
  };
  const std::string color =
      R"("color": {"width": 4, "height": 3, "fx": 5, "fy": 5, "cx": 1, "cy": 1})";
  // Beyond double range: nlohmann's out_of_range, now with the file name.
  EXPECT_NE(error("big.json",
                  R"({"color": {"width": 4, "height": 3, "fx": 1e400,
                      "fy": 5, "cx": 1, "cy": 1}})")
                .find("big.json: invalid JSON ("),
            std::string::npos);
  EXPECT_NE(error("version.json", "{\"version\": 4294967297, " + color + "}")
                .find("version.json: unsupported \"version\" 4294967297"),
            std::string::npos);
  EXPECT_NE(error("version2.json", "{\"version\": 1.0, " + color + "}")
                .find("unsupported \"version\""),
            std::string::npos);
  EXPECT_NE(error("far.json", "{" + color +
                                  R"(, "color_from_depth": [1, 0, 0, 1e300,
                      0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]})")
                .find("far.json: field \"color_from_depth\" has a translation "
                      "beyond 10000 m"),
            std::string::npos);
  EXPECT_NE(error("focal.json",
                  R"({"color": {"width": 4, "height": 3, "fx": 1e300,
                      "fy": 5, "cx": 1, "cy": 1}})")
                .find("focal.json: field \"color.fx\" must be in [-1e+06, "
                      "1e+06]"),
            std::string::npos);
  EXPECT_NE(error("mirror.json",
                  R"({"color": {"width": 4, "height": 3, "fx": -5,
                      "fy": 5, "cx": 1, "cy": 1}})")
                .find("must be positive (a negative focal length mirrors"),
            std::string::npos);
  EXPECT_NE(error("pixels.json",
                  R"({"color": {"width": 100000, "height": 100000, "fx": 5,
                      "fy": 5, "cx": 1, "cy": 1}})")
                .find("is 100000x100000 pixels, more than the limit"),
            std::string::npos);
  EXPECT_NE(error("rational.json",
                  R"({"color": {"width": 4, "height": 3, "fx": 1e6, "fy": 1,
                      "cx": -1e6, "cy": 0,
                      "distortion": [0, 0, 0, 0, 0, 0, 0, 1]}})")
                .find("rational.json: camera \"color\" does not map its image "
                      "corners to finite rays"),
            std::string::npos);
  EXPECT_NE(error("scale.json", "{\"depth_scale_m\": 1e300, " + color + "}")
                .find("\"depth_scale_m\" must be positive"),
            std::string::npos);
}

}  // namespace
}  // namespace objrec
