#include "objrec/io/frame_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>

#include "objrec/core/error.h"
#include "objrec/io/camera_json.h"
#include "objrec/io/image_io.h"
#include "objrec/io/io_test_util.h"

namespace objrec {
namespace {

using test::ErrorOf;
using test::FreshTestDir;

namespace fs = std::filesystem;

const float kNan = std::numeric_limits<float>::quiet_NaN();

// A fresh folder under the test's scratch directory.
bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// Colour and depth from different cameras, with a world pose and labels.
Frame TwoCameraFrame() {
  Frame frame;
  frame.color_camera = {
      64, 48, 60.5, 61.25, 31.75, 23.5, {0.01, -0.02, 0.001, 0.002, 0.0003}};
  frame.depth_camera = {32, 24, 30.125, 30.0625, 15.5, 11.5, {}};
  frame.color_from_depth = Eigen::Translation3d(0.025, 0.0, -0.001) *
                           Eigen::AngleAxisd(0.02, Eigen::Vector3d(0, 1, 0));
  frame.world_from_camera =
      Eigen::Translation3d(0.5, -0.25, 1.125) *
      Eigen::AngleAxisd(1.0, Eigen::Vector3d(1, 2, 3).normalized());
  frame.color = cv::Mat(48, 64, CV_8UC3);
  cv::RNG(5).fill(frame.color, cv::RNG::UNIFORM, 0, 256);
  frame.depth = cv::Mat(24, 32, CV_16UC1);
  cv::RNG(6).fill(frame.depth, cv::RNG::UNIFORM, 0, 65536);
  frame.depth_scale_m = 0.00025;
  frame.labels = cv::Mat(24, 32, CV_32SC1, cv::Scalar(0));
  frame.labels(cv::Rect(4, 5, 6, 7)).setTo(21);
  frame.labels.at<int32_t>(0, 31) = 65535;
  return frame;
}

TEST(FrameIoTest, FrameFolderRoundTripIsExact) {
  const Frame frame = TwoCameraFrame();
  const std::string dir = FreshTestDir("round_trip") + "/frame";
  WriteFrameFolder(frame, dir);
  EXPECT_EQ(DetectInputKind(dir), InputKind::kFrameFolder);
  const Frame read = ReadFrame(dir);
  EXPECT_EQ(read.source, dir);
  EXPECT_EQ(read.color_camera, frame.color_camera);
  EXPECT_EQ(read.depth_camera, frame.depth_camera);
  EXPECT_EQ(read.depth_scale_m, frame.depth_scale_m);
  EXPECT_EQ(read.color_from_depth.matrix(), frame.color_from_depth.matrix());
  ASSERT_TRUE(read.world_from_camera.has_value());
  EXPECT_EQ(read.world_from_camera->matrix(),
            frame.world_from_camera->matrix());
  ASSERT_EQ(read.color.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(read.color, frame.color, cv::NORM_INF), 0.0);
  ASSERT_EQ(read.depth.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(read.depth, frame.depth, cv::NORM_INF), 0.0);
  ASSERT_EQ(read.labels.type(), CV_32SC1);
  EXPECT_EQ(cv::norm(read.labels, frame.labels, cv::NORM_INF), 0.0);
}

TEST(FrameIoTest, FloatDepthIsQuantised) {
  Frame frame;
  frame.color_camera = frame.depth_camera = {8, 6, 10, 10, 3.5, 2.5, {}};
  frame.color = cv::Mat(6, 8, CV_8UC3, cv::Scalar(1, 2, 3));
  frame.depth = cv::Mat(6, 8, CV_32FC1);
  cv::RNG(9).fill(frame.depth, cv::RNG::UNIFORM, 0.3, 6.4);
  frame.depth.at<float>(0, 0) = 0.f;
  frame.depth.at<float>(0, 1) = kNan;
  frame.depth.at<float>(0, 2) = 0.00001f;  // Rounds to 0 units: kept valid.
  frame.depth_scale_m = 1.0;
  const std::string near_dir = FreshTestDir("float_near");
  WriteFrameFolder(frame, near_dir);
  Frame read = ReadFrame(near_dir);
  EXPECT_EQ(read.depth_scale_m, 0.0001);
  cv::Mat metres = frame.DepthMetres();
  const cv::Mat read_metres = read.DepthMetres();
  metres.at<float>(0, 2) = 0.0001f;
  EXPECT_LE(cv::norm(read_metres, metres, cv::NORM_INF), 0.5e-4 + 1e-6);
  EXPECT_EQ(read.depth.at<uint16_t>(0, 0), 0);
  EXPECT_EQ(read.depth.at<uint16_t>(0, 1), 0);
  EXPECT_EQ(read.depth.at<uint16_t>(0, 2), 1);

  frame.depth.at<float>(3, 3) = 12.3456f;
  const std::string far_dir = FreshTestDir("float_far");
  WriteFrameFolder(frame, far_dir);
  read = ReadFrame(far_dir);
  EXPECT_EQ(read.depth_scale_m, 0.001);
  EXPECT_EQ(read.depth.at<uint16_t>(3, 3), 12346);
}

TEST(FrameIoTest, DetectInputKind) {
  const std::string dir = FreshTestDir("detect");
  std::ofstream(dir + "/cloud.pcd") << "";
  std::ofstream(dir + "/photo.JPEG") << "";
  std::ofstream(dir + "/scan.tiff") << "";
  std::ofstream(dir + "/notes.txt") << "";
  EXPECT_EQ(DetectInputKind(dir + "/cloud.pcd"), InputKind::kPcd);
  EXPECT_EQ(DetectInputKind(dir + "/photo.JPEG"), InputKind::kImage);
  EXPECT_EQ(DetectInputKind(dir + "/scan.tiff"), InputKind::kImage);
  EXPECT_TRUE(Contains(ErrorOf([&] { DetectInputKind(dir + "/notes.txt"); }),
                       "notes.txt: unknown input type"));
  EXPECT_TRUE(Contains(ErrorOf([&] { DetectInputKind(dir); }),
                       "folder has no camera.json (expected a frame folder"));
  EXPECT_TRUE(Contains(ErrorOf([&] { DetectInputKind(dir + "/absent"); }),
                       "absent: no such file or folder"));
  const std::string empty = FreshTestDir("empty");
  const std::string message = ErrorOf([&] { ReadFrame(empty); });
  EXPECT_TRUE(Contains(message, "empty: empty folder (expected a frame folder"))
      << message;
}

TEST(FrameIoTest, FrameFolderErrorsNameTheFiles) {
  Frame frame;
  frame.color_camera =
      frame.depth_camera = {640, 480, 525, 525, 319.5, 239.5, {}};
  frame.color = cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  frame.depth = cv::Mat(480, 640, CV_16UC1, cv::Scalar(0));
  const std::string dir = FreshTestDir("wrong_size");
  WriteFrameFolder(frame, dir);
  WriteImage(dir + "/depth.png", cv::Mat(240, 320, CV_16UC1, cv::Scalar(1)));
  std::string message = ErrorOf([&] { ReadFrame(dir); });
  EXPECT_TRUE(Contains(message,
                       "depth.png: depth image is 320x240 but "
                       "camera.json says 640x480"))
      << message;

  WriteImage(dir + "/color.png", cv::Mat(10, 10, CV_8UC3, cv::Scalar(0)));
  message = ErrorOf([&] { ReadFrame(dir); });
  EXPECT_TRUE(Contains(message,
                       "color.png: colour image is 10x10 but "
                       "camera.json says 640x480"))
      << message;

  fs::remove(dir + "/color.png");
  message = ErrorOf([&] { ReadFrame(dir); });
  EXPECT_TRUE(Contains(message, "no color.png or color.jpg")) << message;

  const std::string no_depth = FreshTestDir("no_depth");
  WriteFrameFolder(frame, no_depth);
  fs::remove(no_depth + "/depth.png");
  message = ErrorOf([&] { ReadFrame(no_depth); });
  EXPECT_TRUE(Contains(message, "no_depth: no depth.png")) << message;

  const std::string image = FreshTestDir("image") + "/photo.png";
  WriteImage(image, frame.color);
  message = ErrorOf([&] { ReadFrame(image); });
  EXPECT_TRUE(Contains(message, "photo.png: is an image, not an RGB-D frame"))
      << message;
}

// An organized cloud seen by `camera` with a tilted plane of depths, NaN
// holes, colours and labels.
PointCloudData SyntheticCloud(const Camera& camera) {
  PointCloudData cloud;
  cloud.width = camera.width;
  cloud.height = camera.height;
  cloud.organized = true;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const bool hole = (u * 7 + v * 3) % 11 == 0;
      const float z = 0.8f + 0.01f * u + 0.02f * v;
      cloud.x.push_back(
          hole ? kNan : static_cast<float>((u - camera.cx) * z / camera.fx));
      cloud.y.push_back(
          hole ? kNan : static_cast<float>((v - camera.cy) * z / camera.fy));
      cloud.z.push_back(hole ? kNan : z);
      cloud.r.push_back(static_cast<uint8_t>(u));
      cloud.g.push_back(static_cast<uint8_t>(v));
      cloud.b.push_back(200);
      cloud.label.push_back(1 + u % 3);
    }
  }
  return cloud;
}

TEST(FrameIoTest, OrganizedCloudGivesFittedCamera) {
  const Camera truth{40, 30, 52.5, 53.0, 19.25, 15.75, {}};
  const PointCloudData cloud = SyntheticCloud(truth);
  const Frame frame = FrameFromPointCloud(cloud, "synthetic");
  EXPECT_EQ(frame.source, "synthetic");
  EXPECT_NO_THROW(frame.Check());
  EXPECT_TRUE(frame.IsRegistered());
  EXPECT_EQ(frame.depth_camera.width, 40);
  EXPECT_EQ(frame.depth_camera.height, 30);
  EXPECT_NEAR(frame.depth_camera.fx, truth.fx, 1e-4);
  EXPECT_NEAR(frame.depth_camera.fy, truth.fy, 1e-4);
  EXPECT_NEAR(frame.depth_camera.cx, truth.cx, 1e-4);
  EXPECT_NEAR(frame.depth_camera.cy, truth.cy, 1e-4);
  EXPECT_EQ(frame.depth_scale_m, 1.0);
  ASSERT_EQ(frame.depth.type(), CV_32FC1);
  EXPECT_EQ(frame.depth.at<float>(2, 5), cloud.z[2 * 40 + 5]);
  EXPECT_EQ(frame.depth.at<float>(0, 0), 0.f);  // A hole.
  EXPECT_EQ(frame.color.at<cv::Vec3b>(2, 5), cv::Vec3b(200, 2, 5));
  ASSERT_EQ(frame.labels.type(), CV_32SC1);
  EXPECT_EQ(frame.labels.at<int32_t>(2, 5), 1 + 5 % 3);
  EXPECT_EQ(frame.labels.at<int32_t>(0, 0), 0);

  // The frame's points reproduce the cloud.
  const cv::Mat points = frame.DepthPoints();
  const cv::Vec3f p = points.at<cv::Vec3f>(7, 9);
  EXPECT_NEAR(p[0], cloud.x[7 * 40 + 9], 1e-5);
  EXPECT_NEAR(p[1], cloud.y[7 * 40 + 9], 1e-5);
}

TEST(FrameIoTest, TransformedOrganizedCloudIsRejected) {
  PointCloudData cloud = SyntheticCloud({40, 30, 52.5, 53.0, 19.25, 15.75, {}});
  // Rotate about the optical axis: no longer a projection of its grid.
  for (size_t i = 0; i < cloud.size(); ++i) {
    const float x = cloud.x[i], y = cloud.y[i];
    cloud.x[i] = 0.8f * x - 0.6f * y;
    cloud.y[i] = 0.6f * x + 0.8f * y;
  }
  EXPECT_TRUE(Contains(ErrorOf([&] { FrameFromPointCloud(cloud, "rotated"); }),
                       "rotated: organized cloud is not a pinhole projection"));
}

TEST(FrameIoTest, CloudBehindTheCameraIsRejected) {
  PointCloudData cloud = SyntheticCloud({40, 30, 52.5, 53.0, 19.25, 15.75, {}});
  for (float& z : cloud.z) z = -z;
  EXPECT_TRUE(Contains(ErrorOf([&] { FrameFromPointCloud(cloud, "flipped"); }),
                       "flipped: every finite point has z <= 0"));
  PointCloudData empty = cloud;
  std::fill(empty.z.begin(), empty.z.end(), kNan);
  EXPECT_TRUE(Contains(ErrorOf([&] { FrameFromPointCloud(empty, "nan"); }),
                       "nan: point cloud has no finite points"));
}

TEST(FrameIoTest, UnorganizedCloudIsReorganized) {
  for (const double c : {0.0, 0.5}) {
    const Camera camera{640, 480, 525, 525, 319.5 + c, 239.5 + c, {}};
    PointCloudData cloud;
    std::vector<std::pair<int, int>> pixels;
    for (int i = 0; i < 500; ++i)
      pixels.emplace_back((i * 37) % 640, (i * 53) % 480);
    std::mt19937 rng(3);
    std::shuffle(pixels.begin(), pixels.end(), rng);
    for (const auto& [u, v] : pixels) {
      const float z = 1.0f + 0.001f * u;
      cloud.x.push_back(static_cast<float>((u - camera.cx) * z / camera.fx));
      cloud.y.push_back(static_cast<float>((v - camera.cy) * z / camera.fy));
      cloud.z.push_back(z);
      cloud.label.push_back(u + 1);
    }
    cloud.x.push_back(kNan);
    cloud.y.push_back(kNan);
    cloud.z.push_back(kNan);
    cloud.label.push_back(9);
    cloud.width = static_cast<int>(cloud.x.size());
    cloud.height = 1;
    const Frame frame = FrameFromPointCloud(cloud, "unorganized");
    EXPECT_EQ(frame.depth_camera, camera);
    EXPECT_EQ(cv::countNonZero(frame.depth), 500);
    EXPECT_EQ(cv::countNonZero(frame.labels), 500);
    const auto [u, v] = pixels[17];
    EXPECT_FLOAT_EQ(frame.depth.at<float>(v, u), 1.0f + 0.001f * u);
    EXPECT_EQ(frame.labels.at<int32_t>(v, u), u + 1);
    EXPECT_TRUE(frame.color.at<cv::Vec3b>(v, u) == cv::Vec3b(0, 0, 0));
  }
}

TEST(FrameIoTest, UnorganizedRandomCloudIsRejected) {
  PointCloudData cloud;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> uniform(-0.5f, 0.5f);
  for (int i = 0; i < 1000; ++i) {
    cloud.x.push_back(uniform(rng));
    cloud.y.push_back(uniform(rng));
    cloud.z.push_back(1.5f + uniform(rng));
  }
  cloud.width = 1000;
  cloud.height = 1;
  const std::string path = FreshTestDir("random") + "/random.pcd";
  WritePcd(cloud, path);
  EXPECT_EQ(DetectInputKind(path), InputKind::kPcd);
  const std::string message = ErrorOf([&] { ReadFrame(path); });
  EXPECT_TRUE(Contains(message,
                       "random.pcd: unorganized cloud that does not project "
                       "onto a pixel grid of a known camera"))
      << message;
}

TEST(FrameIoTest, PcdFileReadsAsFrame) {
  const Camera truth{40, 30, 52.5, 53.0, 19.25, 15.75, {}};
  const std::string path = FreshTestDir("pcd") + "/cloud.pcd";
  WritePcd(SyntheticCloud(truth), path);
  const Frame frame = ReadFrame(path);
  EXPECT_EQ(frame.source, path);
  EXPECT_NEAR(frame.depth_camera.fx, truth.fx, 1e-4);
  // A PCD frame can be saved as a frame folder and read back.
  const std::string dir = FreshTestDir("pcd_folder");
  WriteFrameFolder(frame, dir);
  const Frame again = ReadFrame(dir);
  EXPECT_EQ(again.depth_scale_m, 0.0001);
  EXPECT_LE(cv::norm(again.DepthMetres(), frame.DepthMetres(), cv::NORM_INF),
            0.5e-4 + 1e-6);
  EXPECT_EQ(cv::norm(again.labels, frame.labels, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(again.color, frame.color, cv::NORM_INF), 0.0);
}

// Real data (a): raw Kinect depth TIFFs and the PCDs PCL's grabber made of
// the same captures.
TEST(FrameIoTest, KinectDepthTiffsMatchTheirPcds) {
  const fs::path root = fs::path(OBJREC_SHARED_DATA_DIR) /
                        "pcl_kinect_samples" / "grabber_sequence";
  if (!fs::exists(root)) GTEST_SKIP() << "shared data not found: " << root;
  int frames = 0;
  for (const fs::directory_entry& item :
       fs::directory_iterator(root / "tiff")) {
    const std::string name = item.path().filename().string();
    if (!name.ends_with("_depth.tiff")) continue;
    const std::string stamp = name.substr(0, name.size() - 11);
    const fs::path pcd = root / "pcd" / (stamp + ".pcd");
    ASSERT_TRUE(fs::exists(pcd)) << pcd;
    Frame frame;
    frame.color_camera =
        frame.depth_camera = {640, 480, 525, 525, 320, 240, {}};
    frame.depth_scale_m = 0.001;
    frame.depth = ReadDepthImage(item.path().string());
    frame.color =
        ReadColorImage((root / "tiff" / (stamp + "_rgb.tiff")).string());
    ASSERT_NO_THROW(frame.Check());
    const cv::Mat points = frame.DepthPoints();
    const PointCloudData cloud = ReadPcd(pcd.string());
    ASSERT_EQ(cloud.width, 640);
    ASSERT_EQ(cloud.height, 480);
    int both_valid = 0, disagree = 0;
    double worst = 0;
    for (int v = 0; v < 480; ++v) {
      for (int u = 0; u < 640; ++u) {
        const size_t i = static_cast<size_t>(v) * 640 + u;
        const cv::Vec3f p = points.at<cv::Vec3f>(v, u);
        const bool tiff_valid = std::isfinite(p[2]);
        const bool pcd_valid = std::isfinite(cloud.z[i]);
        if (tiff_valid != pcd_valid) {
          ++disagree;
          continue;
        }
        if (!tiff_valid) continue;
        ++both_valid;
        worst = std::max({worst, std::abs(p[0] - double{cloud.x[i]}),
                          std::abs(p[1] - double{cloud.y[i]}),
                          std::abs(p[2] - double{cloud.z[i]})});
      }
    }
    EXPECT_EQ(disagree, 0) << name;
    EXPECT_GT(both_valid, 100000) << name;
    EXPECT_LE(worst, 1e-5) << name;
    char text[32];
    std::snprintf(text, sizeof(text), "%.3g", worst);
    RecordProperty("worst_error_m_" + std::to_string(frames), text);
    ++frames;
  }
  EXPECT_EQ(frames, 3);
}

// Real data (b): every mOSD test scene loads as a labelled 640x480 frame.
TEST(FrameIoTest, AllMosdScenesLoad) {
  const fs::path dir = fs::path(OBJREC_SHARED_DATA_DIR) / "mosd_test" / "test";
  if (!fs::exists(dir)) GTEST_SKIP() << "shared data not found: " << dir;
  int files = 0, unorganized = 0;
  for (int i = 0; i < 65; ++i) {
    const fs::path path = dir / ("test" + std::to_string(i) + ".pcd");
    SCOPED_TRACE(path.string());
    const Frame frame = ReadFrame(path.string());
    ASSERT_NO_THROW(frame.Check());
    EXPECT_EQ(frame.depth.size(), cv::Size(640, 480));
    ASSERT_EQ(frame.labels.type(), CV_32SC1);
    EXPECT_GT(cv::countNonZero(frame.labels), 10000);
    EXPECT_GT(cv::countNonZero(frame.depth), 10000);
    // Every measured pixel carries a label, and no label without depth.
    EXPECT_EQ(cv::countNonZero(frame.labels), cv::countNonZero(frame.depth));
    const bool is_unorganized = i == 43 || i == 56 || i == 58;
    unorganized += is_unorganized;
    const Camera& camera = frame.depth_camera;
    EXPECT_NEAR(camera.fx, 525.0, 1e-3);
    EXPECT_NEAR(camera.fy, 525.0, 1e-3);
    EXPECT_NEAR(camera.cx, 319.5, 1e-3);
    EXPECT_NEAR(camera.cy, 239.5, 1e-3);
    if (i == 0) {
      // Object 1 (label 20) in the image centre on the table (label 1).
      EXPECT_EQ(frame.labels.at<int32_t>(240, 320), 20);
      EXPECT_EQ(frame.labels.at<int32_t>(400, 320), 1);
      EXPECT_EQ(frame.labels.at<int32_t>(300, 100), 1);
    }
    if (i == 63) {
      EXPECT_EQ(frame.labels.at<int32_t>(240, 320), 90);
      EXPECT_EQ(frame.labels.at<int32_t>(300, 500), 131);
    }
    if (i == 43) {
      EXPECT_EQ(frame.labels.at<int32_t>(300, 100), 30);
    }
    ++files;
  }
  EXPECT_EQ(files, 65);
  EXPECT_EQ(unorganized, 3);
}

TEST(FrameIoTest, LinkLoopsAreErrorsNamingTheFile) {
  const Frame frame = TwoCameraFrame();
  for (const char* name :
       {"camera.json", "color.png", "depth.png", "labels.png"}) {
    const std::string dir = FreshTestDir(std::string("loop_") + name);
    WriteFrameFolder(frame, dir);
    const fs::path file = fs::path(dir) / name;
    fs::remove(file);
    fs::create_symlink(name, file);
    const std::string message = ErrorOf([&] { ReadFrame(dir); });
    EXPECT_EQ(message, file.string() +
                           ": cannot access the file (Too many levels of "
                           "symbolic links)")
        << name;
  }
  const std::string loop = FreshTestDir("loop_input") + "/x.pcd";
  fs::create_symlink("x.pcd", loop);
  EXPECT_EQ(ErrorOf([&] { ReadFrame(loop); }),
            loop + ": cannot access it (Too many levels of symbolic links)");
}

TEST(FrameIoTest, MirroredOrganizedCloudIsNamedSo) {
  PointCloudData cloud;
  cloud.width = 8;
  cloud.height = 6;
  cloud.organized = true;
  for (int v = 0; v < 6; ++v) {
    for (int u = 0; u < 8; ++u) {
      cloud.x.push_back(-(u - 3.5f) / 525.f);
      cloud.y.push_back((v - 2.5f) / 525.f);
      cloud.z.push_back(1.f);
    }
  }
  EXPECT_NE(ErrorOf([&] { FrameFromPointCloud(cloud, "m.pcd"); })
                .find("m.pcd: organized cloud is mirrored: its camera fit has "
                      "a negative focal length (fx -52"),
            std::string::npos);
  for (float& y : cloud.y) y = -y;
  EXPECT_NE(ErrorOf([&] {
              FrameFromPointCloud(cloud, "r.pcd");
            }).find("r.pcd: organized cloud is rotated by 180 degrees"),
            std::string::npos);
}

}  // namespace
}  // namespace objrec
