#include "objrec/io/text_file.h"

#include <cstdio>
#include <sstream>
#include <string_view>
#include <vector>

#include "objrec/core/error.h"
#include "objrec/core/message.h"
#include "objrec/io/file_internal.h"

namespace objrec {

std::string TrimWhitespace(const std::string& text) {
  constexpr const char* kSpace = " \t\r\n";
  const size_t begin = text.find_first_not_of(kSpace);
  if (begin == std::string::npos) return "";
  return text.substr(begin, text.find_last_not_of(kSpace) - begin + 1);
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::istringstream stream(line);
  for (std::string field; std::getline(stream, field, ',');)
    fields.push_back(TrimWhitespace(field));
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

std::string ReadTextFile(const std::string& path, int64_t max_bytes) {
  const std::vector<uint8_t> bytes =
      io_internal::ReadFileBytes(path, max_bytes);
  std::string_view text(reinterpret_cast<const char*>(bytes.data()),
                        bytes.size());
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  for (size_t i = 0; i < text.size();) {
    const auto byte = static_cast<unsigned char>(text[i]);
    const size_t length = Utf8SequenceLength(text.substr(i));
    const bool control = byte == 0x7f || (byte < 0x20 && byte != '\t' &&
                                          byte != '\n' && byte != '\r');
    if (length == 0 || control) {
      char what[64];
      std::snprintf(what, sizeof what, "%s 0x%02X at byte %zu",
                    length == 0 ? "invalid UTF-8 byte" : "control character",
                    byte, i + (bytes.size() - text.size()));
      throw Error(path + ": not a text file (" + what + ")");
    }
    i += length;
  }
  return std::string(text);
}

std::vector<uint8_t> ReadBinaryFile(const std::string& path,
                                    int64_t max_bytes) {
  return io_internal::ReadFileBytes(path, max_bytes);
}

}  // namespace objrec
