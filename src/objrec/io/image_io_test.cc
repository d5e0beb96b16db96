#include "objrec/io/image_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "objrec/core/error.h"
#include "objrec/io/io_test_util.h"

namespace objrec {
namespace {

using test::ErrorOf;
using test::TestPath;
using test::WriteTestFile;

namespace fs = std::filesystem;

std::string ReadBytes(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(stream),
          std::istreambuf_iterator<char>()};
}

// A noisy colour image, so that PNG and JPEG files are not tiny.
cv::Mat NoisyImage(int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  return image;
}

TEST(ImageIoTest, ColourPngRoundTripIsExact) {
  const cv::Mat image = NoisyImage(37, 23);
  const std::string path = TestPath("colour.png");
  WriteImage(path, image);
  const cv::Mat read = ReadColorImage(path);
  ASSERT_EQ(read.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(read, image, cv::NORM_INF), 0.0);
}

TEST(ImageIoTest, GreyImageIsExpandedToBgr) {
  cv::Mat grey(5, 6, CV_8UC1, cv::Scalar(77));
  const std::string path = TestPath("grey.png");
  WriteImage(path, grey);
  const cv::Mat read = ReadColorImage(path);
  ASSERT_EQ(read.type(), CV_8UC3);
  EXPECT_EQ(read.at<cv::Vec3b>(2, 3), cv::Vec3b(77, 77, 77));
}

TEST(ImageIoTest, DepthPngRoundTripIsExact) {
  cv::Mat depth(20, 30, CV_16UC1);
  cv::RNG(3).fill(depth, cv::RNG::UNIFORM, 0, 65536);
  const std::string path = TestPath("depth.png");
  WriteImage(path, depth);
  const cv::Mat read = ReadDepthImage(path);
  ASSERT_EQ(read.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(read, depth, cv::NORM_INF), 0.0);

  const std::string colour = TestPath("not_depth.png");
  WriteImage(colour, NoisyImage(4, 4));
  EXPECT_NE(ErrorOf([&] { ReadDepthImage(colour); })
                .find("depth image must be 16-bit single-channel, got 8-bit "
                      "with 3 channel(s)"),
            std::string::npos);
}

TEST(ImageIoTest, TruncatedPngIsAnError) {
  const std::string path = TestPath("whole.png");
  WriteImage(path, NoisyImage(64, 64));
  const std::string bytes = ReadBytes(path);
  const std::string cut =
      WriteTestFile("half.png", bytes.substr(0, bytes.size() / 2));
  const std::string message = ErrorOf([&] { ReadColorImage(cut); });
  EXPECT_NE(message.find("half.png: truncated PNG file"), std::string::npos)
      << message;
  // Only the IEND chunk missing.
  const std::string no_end =
      WriteTestFile("no_end.png", bytes.substr(0, bytes.size() - 12));
  EXPECT_NE(ErrorOf([&] { ReadColorImage(no_end); }).find("truncated PNG"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadDepthImage(cut); }).find("truncated PNG"),
            std::string::npos);
}

TEST(ImageIoTest, TruncatedJpegIsAnError) {
  const std::string path = TestPath("whole.jpg");
  WriteImage(path, NoisyImage(64, 64));
  EXPECT_NO_THROW(ReadColorImage(path));
  const std::string bytes = ReadBytes(path);
  const std::string cut =
      WriteTestFile("half.jpg", bytes.substr(0, bytes.size() / 2));
  const std::string message = ErrorOf([&] { ReadColorImage(cut); });
  EXPECT_NE(message.find("half.jpg: truncated JPEG file"), std::string::npos)
      << message;
}

TEST(ImageIoTest, UnreadableFilesNameTheFile) {
  EXPECT_NE(ErrorOf([&] {
              ReadColorImage(TestPath("absent.png"));
            }).find("absent.png: no such file"),
            std::string::npos);
  const std::string text = WriteTestFile("text.png", "this is not an image");
  EXPECT_NE(ErrorOf([&] {
              ReadColorImage(text);
            }).find("text.png: not a PNG, JPEG, BMP or TIFF image"),
            std::string::npos);
  const std::string empty = WriteTestFile("empty.png", "");
  EXPECT_NE(ErrorOf([&] { ReadColorImage(empty); }).find("empty file"),
            std::string::npos);
  const std::string message = ErrorOf(
      [&] { WriteImage(TestPath("no_such_folder/x.png"), NoisyImage(2, 2)); });
  EXPECT_NE(message.find("x.png: cannot open the file for writing (No such "
                         "file or directory)"),
            std::string::npos)
      << message;
}

TEST(ImageIoTest, LabelImageIsReadAs32Bit) {
  cv::Mat labels(3, 4, CV_16UC1, cv::Scalar(0));
  labels.at<uint16_t>(1, 2) = 40000;
  const std::string path = TestPath("labels.png");
  WriteImage(path, labels);
  const cv::Mat read = ReadLabelImage(path);
  ASSERT_EQ(read.type(), CV_32SC1);
  EXPECT_EQ(read.at<int32_t>(1, 2), 40000);
  EXPECT_EQ(read.at<int32_t>(0, 0), 0);
}

// A dark-grey noisy background (like COIL-100's) with a bright rectangle and
// one isolated bright noise pixel.
cv::Mat SceneWithObject() {
  cv::Mat image(60, 80, CV_8UC3);
  cv::RNG(11).fill(image, cv::RNG::UNIFORM, 15, 36);
  cv::rectangle(image, cv::Rect(20, 10, 30, 25), cv::Scalar(40, 180, 220),
                cv::FILLED);
  image.at<cv::Vec3b>(55, 5) = {200, 200, 200};
  return image;
}

TEST(ImageIoTest, CropByThreshold) {
  const std::string path = TestPath("scene.png");
  WriteImage(path, SceneWithObject());
  const Candidate crop = ReadCrop(path);
  EXPECT_EQ(crop.bbox, cv::Rect(20, 10, 30, 25));
  EXPECT_EQ(crop.MaskArea(), 30 * 25);
  ASSERT_EQ(crop.crop.type(), CV_8UC3);
  EXPECT_EQ(crop.crop.size(), crop.bbox.size());
  EXPECT_EQ(crop.crop.at<cv::Vec3b>(0, 0), cv::Vec3b(40, 180, 220));
  EXPECT_FALSE(crop.HasDepth());
  EXPECT_FALSE(crop.HasPoints());
  EXPECT_FALSE(crop.camera.IsValid());

  // Without the clean-up the noise pixel stretches the box.
  CropOptions raw;
  raw.clean_up_radius_px = 0;
  EXPECT_EQ(ReadCrop(path, raw).bbox, cv::Rect(5, 10, 45, 46));

  CropOptions whole;
  whole.whole_image = true;
  const Candidate all = ReadCrop(path, whole);
  EXPECT_EQ(all.bbox, cv::Rect(0, 0, 80, 60));
  EXPECT_EQ(all.MaskArea(), 80 * 60);

  CropOptions bad;
  bad.mask_threshold = 300;
  EXPECT_THROW(ReadCrop(path, bad), Error);
}

TEST(ImageIoTest, CropWithMaskFile) {
  fs::create_directories(TestPath("masked"));
  const std::string path = TestPath("masked/cup.png");
  WriteImage(path, SceneWithObject());
  cv::Mat mask(60, 80, CV_8UC1, cv::Scalar(0));
  cv::circle(mask, cv::Point(60, 40), 8, cv::Scalar(1), cv::FILLED);
  WriteImage(TestPath("masked/cup_mask.png"), mask);
  const Candidate crop = ReadCrop(path);
  EXPECT_EQ(crop.bbox, cv::Rect(52, 32, 17, 17));
  EXPECT_EQ(crop.MaskArea(), cv::countNonZero(mask));
  ASSERT_EQ(crop.mask.type(), CV_8UC1);
  EXPECT_EQ(crop.mask.at<uint8_t>(8, 8), 255);
  EXPECT_EQ(crop.mask.at<uint8_t>(0, 0), 0);

  WriteImage(TestPath("masked/cup_mask.png"),
             cv::Mat(30, 40, CV_8UC1, cv::Scalar(255)));
  std::string message = ErrorOf([&] { ReadCrop(path); });
  EXPECT_NE(message.find("cup_mask.png: mask is 40x30 but cup.png is 80x60"),
            std::string::npos)
      << message;

  WriteImage(TestPath("masked/cup_mask.png"),
             cv::Mat(60, 80, CV_8UC1, cv::Scalar(0)));
  message = ErrorOf([&] { ReadCrop(path); });
  EXPECT_NE(message.find("cup.png: no object pixels"), std::string::npos)
      << message;
}

TEST(ImageIoTest, DarkImageHasNoObjectPixels) {
  const std::string path = TestPath("dark.png");
  WriteImage(path, cv::Mat(10, 10, CV_8UC3, cv::Scalar(20, 25, 30)));
  EXPECT_NE(ErrorOf([&] { ReadCrop(path); }).find("no object pixels"),
            std::string::npos);
}

TEST(ImageIoTest, CoilCropsHavePlausibleMasks) {
  const fs::path dir =
      fs::path(OBJREC_SHARED_DATA_DIR) / "coil100_15deg" / "images";
  if (!fs::exists(dir)) GTEST_SKIP() << "shared data not found: " << dir;
  int checked = 0;
  for (int angle = 0; angle < 360; angle += 15) {
    const fs::path path = dir / ("obj5__" + std::to_string(angle) + ".png");
    if (!fs::exists(path)) continue;
    const Candidate crop = ReadCrop(path.string());
    const double area = crop.MaskArea() / (128.0 * 128.0);
    EXPECT_GT(area, 0.10) << path;
    EXPECT_LT(area, 0.95) << path;
    // The object (a pill bottle) is taller than wide and does not fill the
    // frame's width.
    EXPECT_GT(crop.bbox.height, crop.bbox.width) << path;
    EXPECT_LT(crop.bbox.width, 110) << path;
    ++checked;
  }
  EXPECT_EQ(checked, 24);
}

TEST(ImageIoTest, HeaderSizeOfEveryFormat) {
  const cv::Mat image = NoisyImage(37, 23);
  for (const char* ext : {".png", ".jpg", ".bmp", ".tif"}) {
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(cv::imencode(ext, image, bytes)) << ext;
    EXPECT_EQ(ReadImageSize(bytes, ext), cv::Size(37, 23)) << ext;
  }
  const std::string pgm = "P5\n2 2\n255\nabcd";
  EXPECT_EQ(ErrorOf([&] {
              ReadImageSize(std::vector<uint8_t>(pgm.begin(), pgm.end()),
                            "x.png");
            }),
            "x.png: not a PNG, JPEG, BMP or TIFF image");
}

// A PNG whose header declares width x height, with a tiny IDAT.
std::string DeclaredPng(uint32_t width, uint32_t height) {
  std::vector<uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(".png", NoisyImage(4, 4), bytes));
  for (int i = 0; i < 4; ++i) {
    bytes[16 + i] = static_cast<uint8_t>(width >> (24 - 8 * i));
    bytes[20 + i] = static_cast<uint8_t>(height >> (24 - 8 * i));
  }
  return std::string(bytes.begin(), bytes.end());
}

TEST(ImageIoTest, ImagesBeyondThePixelLimitAreRefusedBeforeDecoding) {
  const std::string huge = WriteTestFile("huge.png", DeclaredPng(18000, 18000));
  EXPECT_EQ(ErrorOf([&] { ReadColorImage(huge); }),
            huge +
                ": image is 18000x18000, more than the limit of 33554432 "
                "pixels (docs/limits.md)");
  EXPECT_NE(ErrorOf([&] { ReadCrop(huge); }).find("more than the limit"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadDepthImage(huge); }).find("more than the limit"),
            std::string::npos);
  // A mask beside a small image is checked the same way.
  const std::string small = TestPath("small.png");
  WriteImage(small, NoisyImage(4, 4));
  WriteTestFile("small_mask.png", DeclaredPng(1 << 20, 1 << 10));
  EXPECT_NE(ErrorOf([&] {
              ReadCrop(small);
            }).find("small_mask.png: image is 1048576x1024"),
            std::string::npos);
  const std::string zero = WriteTestFile("zero.png", DeclaredPng(0, 5));
  EXPECT_NE(ErrorOf([&] {
              ReadColorImage(zero);
            }).find("zero.png: corrupt PNG header (size 0x5)"),
            std::string::npos);
}

TEST(ImageIoTest, JpegAndTiffHeadersAreRead) {
  std::vector<uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", NoisyImage(8, 8), jpeg));
  // Patch the frame header's size to 60000 x 60000.
  for (size_t i = 2; i + 9 < jpeg.size(); ++i) {
    if (jpeg[i] == 0xFF && jpeg[i + 1] == 0xC0) {
      jpeg[i + 5] = jpeg[i + 7] = 0xEA;
      jpeg[i + 6] = jpeg[i + 8] = 0x60;
      break;
    }
  }
  EXPECT_NE(ErrorOf([&] {
              ReadImageSize(jpeg, "j.jpg");
            }).find("j.jpg: image is 60000x60000"),
            std::string::npos);
  std::vector<uint8_t> tiff;
  ASSERT_TRUE(cv::imencode(".tif", NoisyImage(8, 8), tiff));
  tiff.resize(8);  // The first directory now lies past the end.
  EXPECT_NE(ErrorOf([&] {
              ReadImageSize(tiff, "t.tif");
            }).find("t.tif: corrupt TIFF header"),
            std::string::npos);
  // A classic TIFF ending with a one-entry directory whose ImageWidth has
  // BigTIFF's 8-byte type LONG8 (16): read as 8 bytes it ran 4 past the end
  // (ASan, fuzz_image_crop). Classic TIFF has no LONG8: no valid size.
  const std::vector<uint8_t> long8 = {
      'I', 'I', 42, 0, 8, 0, 0, 0,  // header
      1,   0,                       // 1 entry
      0,   1,   16, 0, 1, 0, 0, 0,  // 256, LONG8
      7,   0,   0,  0};
  EXPECT_NE(ErrorOf([&] {
              ReadImageSize(long8, "l.tif");
            }).find("l.tif: corrupt TIFF header (no valid ImageWidth"),
            std::string::npos);
}

TEST(ImageIoTest, CropOptionsAreBounded) {
  CropOptions options;
  options.clean_up_radius_px = 1000000000;
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace objrec
