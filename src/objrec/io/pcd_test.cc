#include "objrec/io/pcd.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "objrec/core/error.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/io_test_util.h"

namespace objrec {
namespace {

using test::ErrorOf;
using test::TestPath;
using test::WriteTestFile;

namespace fs = std::filesystem;

const float kNan = std::numeric_limits<float>::quiet_NaN();

std::string ReadBytes(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(stream),
          std::istreambuf_iterator<char>()};
}

template <typename T>
void Append(std::string& bytes, T value) {
  bytes.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

PointCloudData SmallCloud() {
  PointCloudData cloud;
  cloud.width = 3;
  cloud.height = 2;
  cloud.organized = true;
  cloud.x = {0.1f, -0.2f, kNan, 0.4f, 1e-7f, -3.5f};
  cloud.y = {0.5f, 0.25f, kNan, -0.125f, 2.f, 7.f};
  cloud.z = {1.f, 1.5f, kNan, 0.75f, 2.25f, 9.f};
  cloud.r = {255, 0, 10, 1, 2, 3};
  cloud.g = {0, 255, 20, 4, 5, 6};
  cloud.b = {128, 7, 30, 7, 8, 9};
  cloud.label = {0, 1, -5, 23, 100000, 7};
  return cloud;
}

void ExpectSameFloats(const std::vector<float>& a,
                      const std::vector<float>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::isnan(b[i])) {
      EXPECT_TRUE(std::isnan(a[i])) << i;
    } else {
      EXPECT_EQ(a[i], b[i]) << i;
    }
  }
}

TEST(PcdTest, WriteReadRoundTrip) {
  const PointCloudData cloud = SmallCloud();
  const std::string path = TestPath("round_trip.pcd");
  WritePcd(cloud, path);
  const PointCloudData read = ReadPcd(path);
  EXPECT_EQ(read.width, 3);
  EXPECT_EQ(read.height, 2);
  EXPECT_TRUE(read.organized);
  ExpectSameFloats(read.x, cloud.x);
  ExpectSameFloats(read.y, cloud.y);
  ExpectSameFloats(read.z, cloud.z);
  EXPECT_EQ(read.r, cloud.r);
  EXPECT_EQ(read.g, cloud.g);
  EXPECT_EQ(read.b, cloud.b);
  EXPECT_EQ(read.label, cloud.label);
}

TEST(PcdTest, RoundTripWithoutColourOrLabels) {
  PointCloudData cloud = SmallCloud();
  cloud.r.clear();
  cloud.g.clear();
  cloud.b.clear();
  cloud.label.clear();
  cloud.width = 6;
  cloud.height = 1;
  cloud.organized = false;
  const std::string path = TestPath("xyz_only.pcd");
  WritePcd(cloud, path);
  const PointCloudData read = ReadPcd(path);
  EXPECT_FALSE(read.organized);
  EXPECT_FALSE(read.HasColor());
  EXPECT_FALSE(read.HasLabels());
  ExpectSameFloats(read.z, cloud.z);
}

TEST(PcdTest, ReadsAsciiWithSkippedFieldsAndPackedRgb) {
  // rgb as a packed float: 0x00FF8040 -> r 255, g 128, b 64. The normal
  // field with COUNT 3 and the double curvature are skipped.
  const uint32_t packed = 0x00FF8040;
  float packed_float;
  std::memcpy(&packed_float, &packed, 4);
  char rgb_text[64];
  std::snprintf(rgb_text, sizeof(rgb_text), "%.9g", packed_float);
  const std::string text =
      std::string(
          "# comment\nVERSION .7\nFIELDS x y z normal rgb curvature "
          "label\nSIZE 4 4 4 4 4 8 2\nTYPE F F F F F F U\nCOUNT 1 1 1 3 "
          "1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
          "2\nDATA ascii\n") +
      "1.5 -2 3 0 0 1 " + rgb_text + " 0.5 42\n" +
      "nan nan nan 0 0 0 4278190335 0.1 65535\n";
  const PointCloudData cloud = ReadPcd(WriteTestFile("ascii.pcd", text));
  ASSERT_EQ(cloud.size(), 2u);
  EXPECT_EQ(cloud.x[0], 1.5f);
  EXPECT_EQ(cloud.y[0], -2.f);
  EXPECT_EQ(cloud.z[0], 3.f);
  EXPECT_TRUE(std::isnan(cloud.x[1]));
  EXPECT_EQ(cloud.r[0], 255);
  EXPECT_EQ(cloud.g[0], 128);
  EXPECT_EQ(cloud.b[0], 64);
  // 4278190335 = 0xFF0000FF written as an integer.
  EXPECT_EQ(cloud.r[1], 0);
  EXPECT_EQ(cloud.b[1], 255);
  EXPECT_EQ(cloud.label, (std::vector<int32_t>{42, 65535}));
}

// Builds a binary_compressed PCD of 4 points with fields x y z rgba: the
// field-major data is encoded with literal runs plus one back reference,
// as liblzf would for the repeated z values.
TEST(PcdTest, ReadsBinaryCompressed) {
  const std::vector<float> x = {0.f, 1.f, 2.f, 3.f};
  const std::vector<float> y = {-1.f, -2.f, -3.f, -4.f};
  const std::vector<float> z = {2.f, 2.f, 2.f, 2.f};
  const std::vector<uint32_t> rgba = {0xFF010203, 0xFF040506, 0xFF070809,
                                      0xFF0A0B0C};
  std::string raw;
  for (float v : x) Append(raw, v);
  for (float v : y) Append(raw, v);
  for (float v : z) Append(raw, v);
  for (uint32_t v : rgba) Append(raw, v);
  ASSERT_EQ(raw.size(), 64u);
  // Literal run of x, y and the first z (36 bytes: 32 + 4), then copy the
  // remaining 12 bytes of z from 4 bytes back (overlapping), then literal rgba.
  std::string lzf;
  lzf += static_cast<char>(31);
  lzf += raw.substr(0, 32);
  lzf += static_cast<char>(3);
  lzf += raw.substr(32, 4);
  // Back reference: length 12 = 7 + extra 3 + 2, distance 4 = 3 + 1.
  lzf += static_cast<char>((7 << 5) | 0);
  lzf += static_cast<char>(3);
  lzf += static_cast<char>(3);
  lzf += static_cast<char>(15);
  lzf += raw.substr(48, 16);
  std::string file =
      "VERSION 0.7\nFIELDS x y z rgba\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 "
      "1 1\nWIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA "
      "binary_compressed\n";
  Append(file, static_cast<uint32_t>(lzf.size()));
  Append(file, static_cast<uint32_t>(raw.size()));
  file += lzf;
  const PointCloudData cloud = ReadPcd(WriteTestFile("compressed.pcd", file));
  EXPECT_EQ(cloud.x, x);
  EXPECT_EQ(cloud.y, y);
  EXPECT_EQ(cloud.z, z);
  EXPECT_EQ(cloud.r, (std::vector<uint8_t>{1, 4, 7, 10}));
  EXPECT_EQ(cloud.g, (std::vector<uint8_t>{2, 5, 8, 11}));
  EXPECT_EQ(cloud.b, (std::vector<uint8_t>{3, 6, 9, 12}));

  // A back reference before the start of the data is corrupt.
  std::string corrupt = file;
  corrupt[corrupt.size() - lzf.size()] = static_cast<char>((1 << 5) | 1);
  EXPECT_NE(ErrorOf([&] {
              ReadPcd(WriteTestFile("corrupt_lzf.pcd", corrupt));
            }).find("corrupt LZF-compressed PCD data"),
            std::string::npos);
  // Cut inside the compressed block.
  const std::string cut = file.substr(0, file.size() - 5);
  const std::string message =
      ErrorOf([&] { ReadPcd(WriteTestFile("cut_lzf.pcd", cut)); });
  EXPECT_NE(message.find("cut_lzf.pcd: truncated compressed PCD data"),
            std::string::npos)
      << message;
}

TEST(PcdTest, CorruptHeaderNamesFileAndProblem) {
  const std::string header =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT "
      "1\nPOINTS 1\nDATA ascii\n1 2 3\n";
  std::string message =
      ErrorOf([&] { ReadPcd(WriteTestFile("bad_size.pcd", header)); });
  EXPECT_NE(message.find("bad_size.pcd: corrupt PCD header: SIZE has 2 values "
                         "for 3 FIELDS"),
            std::string::npos)
      << message;

  message = ErrorOf([&] {
    ReadPcd(
        WriteTestFile("garbage.pcd", std::string("\x89PNG\r\n\x1a\n...", 11)));
  });
  EXPECT_NE(message.find("garbage.pcd: corrupt PCD header"), std::string::npos)
      << message;

  message = ErrorOf([&] {
    ReadPcd(WriteTestFile(
        "points.pcd",
        "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nPOINTS "
        "5\nDATA binary\n"));
  });
  EXPECT_NE(message.find("POINTS 5 is not WIDTH x HEIGHT"), std::string::npos)
      << message;

  message = ErrorOf([&] {
    ReadPcd(
        WriteTestFile("no_z.pcd",
                      "FIELDS x y rgb\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS "
                      "1\nDATA ascii\n1 2 3\n"));
  });
  EXPECT_NE(message.find("no_z.pcd: PCD has no 'z' field"), std::string::npos)
      << message;

  message = ErrorOf([&] {
    ReadPcd(
        WriteTestFile("bad_data.pcd",
                      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS "
                      "1\nDATA zipped\n"));
  });
  EXPECT_NE(message.find("unknown DATA 'zipped'"), std::string::npos)
      << message;

  message = ErrorOf([&] {
    ReadPcd(
        WriteTestFile("bad_ascii.pcd",
                      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS "
                      "1\nDATA ascii\n1 two 3\n"));
  });
  EXPECT_NE(message.find("bad ascii value 'two' for field y"),
            std::string::npos)
      << message;
}

TEST(PcdTest, TruncatedBinaryData) {
  const std::string path = TestPath("full.pcd");
  WritePcd(SmallCloud(), path);
  const std::string bytes = ReadBytes(path);
  const std::string message = ErrorOf([&] {
    ReadPcd(WriteTestFile("truncated.pcd", bytes.substr(0, bytes.size() - 3)));
  });
  EXPECT_NE(message.find("truncated.pcd: truncated binary PCD data"),
            std::string::npos)
      << message;
}

TEST(PcdTest, WriteRejectsInconsistentArrays) {
  PointCloudData cloud = SmallCloud();
  cloud.label.pop_back();
  EXPECT_THROW(WritePcd(cloud, TestPath("bad.pcd")), Error);
}

TEST(PcdTest, ReadsRealCompressedCloud) {
  const fs::path path =
      fs::path(OBJREC_SHARED_DATA_DIR) / "mosd_test" / "test" / "test0.pcd";
  if (!fs::exists(path)) GTEST_SKIP() << "shared data not found: " << path;
  const PointCloudData cloud = ReadPcd(path.string());
  EXPECT_EQ(cloud.width, 640);
  EXPECT_EQ(cloud.height, 480);
  EXPECT_TRUE(cloud.HasColor());
  ASSERT_TRUE(cloud.HasLabels());
  size_t finite = 0, labelled = 0;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!std::isfinite(cloud.z[i])) continue;
    ++finite;
    labelled += cloud.label[i] > 0;
    // Tabletop scenes within a few metres of the sensor.
    ASSERT_GT(cloud.z[i], 0.2f);
    ASSERT_LT(cloud.z[i], 5.f);
  }
  EXPECT_GT(finite, 10000u);
  EXPECT_EQ(labelled, finite);
}

// A PCD header followed by `data`, for the hostile headers below.
std::string PcdText(const std::string& fields, const std::string& sizes,
                    const std::string& types, const std::string& counts,
                    int64_t width, int64_t height, const std::string& kind) {
  return "VERSION 0.7\nFIELDS " + fields + "\nSIZE " + sizes + "\nTYPE " +
         types + "\nCOUNT " + counts + "\nWIDTH " + std::to_string(width) +
         "\nHEIGHT " + std::to_string(height) + "\nPOINTS " +
         std::to_string(width * height) + "\nDATA " + kind + "\n";
}

std::string DecodeError(const std::string& bytes) {
  return ErrorOf([&] {
    DecodePcd(std::vector<uint8_t>(bytes.begin(), bytes.end()), "h.pcd");
  });
}

TEST(PcdHardeningTest, SizesOfTheHeaderAreBoundedBeforeAllocating) {
  // 64 fields of 800000 bytes: bytes per point x points was 2^64 = 0.
  std::string fields = "x y z", sizes = "4 4 4", types = "F F F",
              counts = "1 1 1";
  for (int i = 0; i < 64; ++i) {
    fields += " f" + std::to_string(i);
    sizes += " 8";
    types += " F";
    counts += " 100000";
  }
  for (const char* kind : {"binary", "binary_compressed"})
    EXPECT_NE(
        DecodeError(PcdText(fields, sizes, types, counts, 2147483647, 2, kind) +
                    std::string(64, '\0'))
            .find("h.pcd: corrupt PCD header: the FIELDS take more than "
                  "65536 bytes per point"),
        std::string::npos)
        << kind;
  EXPECT_NE(DecodeError(PcdText("x y z", "4 4 4", "F F F", "1 1 1", 2147483647,
                                2147483647, "binary"))
                .find("is more than the limit of 67108864 points"),
            std::string::npos);
  // 2^26 points of 64 bytes: within both limits alone, 4 GiB together.
  EXPECT_NE(DecodeError(PcdText("x y z p", "4 4 4 4", "F F F F", "1 1 1 13",
                                1 << 13, 1 << 13, "binary"))
                .find("67108864 points of 64 bytes are more than the "
                      "1073741824-byte limit"),
            std::string::npos);
}

TEST(PcdHardeningTest, AnEmptyCloudReadsAsEmpty) {
  for (const char* kind : {"ascii", "binary"}) {
    const std::string text =
        PcdText("x y z rgb", "4 4 4 4", "F F F F", "1 1 1 1", 0, 2, kind);
    const PointCloudData cloud =
        DecodePcd(std::vector<uint8_t>(text.begin(), text.end()), "e.pcd");
    EXPECT_EQ(cloud.size(), 0u) << kind;
    EXPECT_EQ(ErrorOf([&] { FrameFromPointCloud(cloud, "e.pcd"); }),
              "e.pcd: point cloud has no finite points");
  }
}

TEST(PcdHardeningTest, CompressedSizeIsCheckedAgainstTheStream) {
  const std::string header = PcdText("x y z _", "4 4 4 4", "F F F F", "1 1 1 1",
                                     1 << 24, 1, "binary_compressed");
  std::string bytes = header;
  Append<uint32_t>(bytes, 20);
  Append<uint32_t>(bytes, 1u << 28);
  bytes += std::string(20, '\0');
  EXPECT_EQ(DecodeError(bytes),
            "h.pcd: corrupt compressed PCD data (20 compressed bytes cannot "
            "unpack to 268435456)");
  // A declared size that does not match the header.
  std::string wrong = header;
  Append<uint32_t>(wrong, 20);
  Append<uint32_t>(wrong, 0xFFFFFFF0u);
  EXPECT_NE(DecodeError(wrong + std::string(20, '\0'))
                .find("compressed PCD data unpacks to 4294967280 bytes"),
            std::string::npos);
}

TEST(PcdHardeningTest, AsciiValuesMustFitTheirField) {
  const auto error = [](const std::string& sizes, const std::string& types,
                        const std::string& point) {
    return DecodeError(
        PcdText("x y z label", sizes, types, "1 1 1 1", 1, 1, "ascii") + point +
        "\n");
  };
  const std::string f = "4 4 4 ", t = "F F F ";
  EXPECT_NE(error(f + "4", t + "I", "+ 0 1 1").find("'+' for field x"),
            std::string::npos);
  EXPECT_NE(error(f + "4", t + "I", "0 - 1 1").find("'-' for field y"),
            std::string::npos);
  EXPECT_NE(error(f + "4", t + "I", "0 0 1e39 1")
                .find("is out of range of a 4-byte float"),
            std::string::npos);
  EXPECT_NE(error(f + "4", t + "I", "0 0 1e400 1")
                .find("is out of range of an 8-byte float"),
            std::string::npos);
  EXPECT_NE(error(f + "8", t + "U", "0 0 1 18446744073709551616")
                .find("is out of range of a 64-bit integer"),
            std::string::npos);
  EXPECT_NE(error(f + "1", t + "U", "0 0 1 300")
                .find("does not fit in the field's 1-byte unsigned type"),
            std::string::npos);
  EXPECT_NE(error(f + "1", t + "I", "0 0 1 -129")
                .find("does not fit in the field's 1-byte signed type"),
            std::string::npos);
  EXPECT_NE(error(f + "2", t + "U", "0 0 1 -1").find("unsigned"),
            std::string::npos);
  EXPECT_NE(error(f + "4", t + "I", "0 0 1 +").find("is not an integer"),
            std::string::npos);
  // Within range, with the signs and the special floats PCD writers print.
  const std::string ok =
      PcdText("x y z label", "4 4 8 1", "F F F I", "1 1 1 1", 2, 1, "ascii") +
      "+0.5 nan -inf -128\n-1e-3 2 +1e300 +127\n";
  const PointCloudData cloud =
      DecodePcd(std::vector<uint8_t>(ok.begin(), ok.end()), "ok.pcd");
  EXPECT_FLOAT_EQ(cloud.x[0], 0.5f);
  EXPECT_TRUE(std::isnan(cloud.y[0]));
  EXPECT_EQ(cloud.label[0], -128);
  EXPECT_EQ(cloud.label[1], 127);
  EXPECT_TRUE(std::isinf(cloud.z[1]));  // 1e300 fits F8, not this float.
}

}  // namespace
}  // namespace objrec
