#include "objrec/io/text_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "objrec/core/error.h"
#include "objrec/io/io_test_util.h"

namespace objrec {
namespace {

namespace fs = std::filesystem;

using test::ErrorOf;
using test::WriteTestFile;

TEST(TextHelpers, TrimAndSplitCsvLines) {
  EXPECT_EQ(TrimWhitespace(" \t a b \r\n"), "a b");
  EXPECT_EQ(TrimWhitespace(" \t\r\n"), "");
  EXPECT_EQ(TrimWhitespace(""), "");
  EXPECT_EQ(SplitCsvLine(" a , b,c "),
            (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(SplitCsvLine("a,,b,"),
            (std::vector<std::string>{"a", "", "b", ""}));
  EXPECT_EQ(SplitCsvLine(","), (std::vector<std::string>{"", ""}));
  EXPECT_TRUE(SplitCsvLine("").empty());
}

TEST(ReadTextFile, ReadsUtf8TextAndDropsTheByteOrderMark) {
  EXPECT_EQ(ReadTextFile(
                WriteTestFile("ok.toml", "a = 1\r\n\tb = \"caf\xC3\xA9\"\n")),
            "a = 1\r\n\tb = \"caf\xC3\xA9\"\n");
  EXPECT_EQ(ReadTextFile(WriteTestFile("bom.toml", "\xEF\xBB\xBFx = 1\n")),
            "x = 1\n");
  EXPECT_EQ(ReadTextFile(WriteTestFile("empty.toml", "")), "");
}

TEST(ReadTextFile, RefusesBinaryContent) {
  const std::string nul =
      WriteTestFile("nul.toml", std::string("a = 1\n\0", 7));
  EXPECT_EQ(ErrorOf([&] { ReadTextFile(nul); }),
            nul + ": not a text file (control character 0x00 at byte 6)");
  const std::string latin1 = WriteTestFile("latin1.toml", "a = \"caf\xE9\"\n");
  EXPECT_EQ(ErrorOf([&] { ReadTextFile(latin1); }),
            latin1 + ": not a text file (invalid UTF-8 byte 0xE9 at byte 8)");
  EXPECT_NE(ErrorOf([&] {
              ReadTextFile(WriteTestFile("esc.toml", "\x1B[2J"));
            }).find("control character 0x1B at byte 0"),
            std::string::npos);
}

TEST(ReadTextFile, RefusesWhatIsNotARegularFileOfBoundedSize) {
  EXPECT_NE(ErrorOf([] {
              ReadTextFile("/nonexistent/x.toml");
            }).find("/nonexistent/x.toml: no such file"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] {
              ReadTextFile(OBJREC_TEST_TMP_DIR);
            }).find("is a folder, not a file"),
            std::string::npos);
  // /dev/zero never ends: it must be refused without reading it.
  EXPECT_NE(
      ErrorOf([] { ReadTextFile("/dev/zero"); }).find("not a regular file"),
      std::string::npos);
  const std::string big = WriteTestFile("big.toml", std::string(2000, 'a'));
  EXPECT_EQ(ErrorOf([&] { ReadTextFile(big, 1000); }),
            big +
                ": file is larger than the limit of 1000 bytes "
                "(docs/limits.md)");
  const std::string loop = (fs::path(OBJREC_TEST_TMP_DIR) / "loop").string();
  fs::remove(loop);
  fs::create_symlink(loop, loop);
  EXPECT_NE(ErrorOf([&] { ReadTextFile(loop); })
                .find("cannot access the file (Too many levels of symbolic "
                      "links)"),
            std::string::npos);
}

}  // namespace
}  // namespace objrec
