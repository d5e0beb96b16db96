#include "objrec/core/message.h"

#include <gtest/gtest.h>

#include <string>

namespace objrec {
namespace {

TEST(PrintableMessage, KeepsPlainTextAndValidUtf8) {
  EXPECT_EQ(PrintableMessage("a.pcd: corrupt header"), "a.pcd: corrupt header");
  EXPECT_EQ(PrintableMessage("caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80"),
            "caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80");
}

TEST(PrintableMessage, EscapesControlCharactersAndInvalidUtf8) {
  EXPECT_EQ(PrintableMessage(std::string("a\nb\rc\td\0e", 9)),
            "a\\nb\\rc\\td\\0e");
  EXPECT_EQ(PrintableMessage("x\x1B[31m"), "x\\x1B[31m");
  // A Latin-1 file name, a stray continuation byte, a cut-off sequence, an
  // overlong '/', a surrogate and a code point beyond U+10FFFF.
  EXPECT_EQ(PrintableMessage("caf\xE9.png"), "caf\\xE9.png");
  EXPECT_EQ(PrintableMessage("\x80"), "\\x80");
  EXPECT_EQ(PrintableMessage("\xE2\x82"), "\\xE2\\x82");
  EXPECT_EQ(PrintableMessage("\xC0\xAF"), "\\xC0\\xAF");
  EXPECT_EQ(PrintableMessage("\xED\xA0\x80"), "\\xED\\xA0\\x80");
  EXPECT_EQ(PrintableMessage("\xF4\x90\x80\x80"), "\\xF4\\x90\\x80\\x80");
}

TEST(PrintableMessage, ShortensLongWordsOnly) {
  const std::string path(10'000'000, 'a');
  const std::string message = PrintableMessage(path + ": no such file", 100);
  EXPECT_LT(message.size(), 200u);
  EXPECT_EQ(message.substr(0, 50), std::string(50, 'a'));
  EXPECT_NE(message.find("...(9999901 bytes)..."), std::string::npos);
  EXPECT_EQ(message.substr(message.size() - 14), ": no such file");
  EXPECT_EQ(message.find('\n'), std::string::npos);
}

TEST(PrintableMessage, CutsOnCharacterBoundaries) {
  std::string word;
  for (int i = 0; i < 100; ++i) word += "\xC3\xA9";  // 200 bytes of 'é'.
  const std::string message = PrintableMessage(word, 51);
  // No half character is left to be escaped.
  EXPECT_EQ(message.find("\\x"), std::string::npos) << message;
  EXPECT_NE(message.find("bytes)..."), std::string::npos);
}

TEST(Utf8SequenceLength, Lengths) {
  EXPECT_EQ(Utf8SequenceLength(""), 0u);
  EXPECT_EQ(Utf8SequenceLength("a"), 1u);
  EXPECT_EQ(Utf8SequenceLength("\xC3\xA9"), 2u);
  EXPECT_EQ(Utf8SequenceLength("\xE2\x82\xAC"), 3u);
  EXPECT_EQ(Utf8SequenceLength("\xF0\x9F\x98\x80"), 4u);
  EXPECT_EQ(Utf8SequenceLength("\xFF"), 0u);
}

}  // namespace
}  // namespace objrec
