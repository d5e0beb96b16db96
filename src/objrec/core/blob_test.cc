#include "objrec/core/blob.h"

#include <gtest/gtest.h>

#include "objrec/core/error.h"

namespace objrec {
namespace {

TEST(BlobTest, RoundTripIsExact) {
  BlobWriter writer("test_model", 3);
  writer.Write<double>(0.1);
  writer.WriteString("mug");
  writer.WriteVector<float>({1.5f, -2.25f});
  writer.WriteStrings({"a", "bc"});
  cv::Mat mat(3, 4, CV_32FC1);
  cv::randu(mat, -1, 1);
  writer.WriteMat(mat);
  const std::vector<uint8_t> bytes = writer.Finish();

  BlobReader reader(bytes, "test_model", 3);
  EXPECT_EQ(reader.Read<double>(), 0.1);
  EXPECT_EQ(reader.ReadString(), "mug");
  EXPECT_EQ(reader.ReadVector<float>(), (std::vector<float>{1.5f, -2.25f}));
  EXPECT_EQ(reader.ReadStrings(), (std::vector<std::string>{"a", "bc"}));
  const cv::Mat back = reader.ReadMat();
  EXPECT_EQ(cv::norm(back, mat, cv::NORM_INF), 0.0);
  EXPECT_NO_THROW(reader.Finish());
}

TEST(BlobTest, WrongKindVersionOrTruncationIsAnError) {
  BlobWriter writer("a", 1);
  writer.WriteString("some text");
  const std::vector<uint8_t> bytes = writer.Finish();
  EXPECT_THROW(BlobReader(bytes, "b", 1), Error);
  EXPECT_THROW(BlobReader(bytes, "a", 2), Error);
  std::vector<uint8_t> cut(bytes.begin(), bytes.end() - 3);
  BlobReader reader(cut, "a", 1);
  EXPECT_THROW(reader.ReadString(), Error);
  EXPECT_THROW(BlobReader(std::vector<uint8_t>{1, 2}, "a", 1), Error);
}

TEST(BlobTest, AVersionRangeAcceptsOnlyItsVersions) {
  BlobWriter writer("a", 3);
  writer.Write<int32_t>(7);
  const std::vector<uint8_t> bytes = writer.Finish();
  BlobReader reader(bytes, "a", 2, 3);
  EXPECT_EQ(reader.version(), 3u);
  EXPECT_EQ(reader.Read<int32_t>(), 7);
  EXPECT_EQ(BlobReader(bytes, "a", 3).version(), 3u);
  EXPECT_THROW(BlobReader(bytes, "a", 1, 2), Error);
  EXPECT_THROW(BlobReader(bytes, "a", 4, 5), Error);
  EXPECT_THROW(BlobReader(bytes, "b", 2, 3), Error);
}

}  // namespace
}  // namespace objrec
