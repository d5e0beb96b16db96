#include "objrec/io/file_internal.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "objrec/core/error.h"

namespace objrec::io_internal {

std::vector<uint8_t> ReadFileBytes(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw Error(path + ": no such file");
  std::ifstream stream(path, std::ios::binary);
  if (!stream) throw Error(path + ": cannot open the file for reading");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(stream)),
                             std::istreambuf_iterator<char>());
  if (stream.bad()) throw Error(path + ": read error");
  return bytes;
}

void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream stream(path, std::ios::binary | std::ios::trunc);
  if (!stream) throw Error(path + ": cannot open the file for writing");
  stream << text;
  stream.close();
  if (!stream) throw Error(path + ": write error (disk full?)");
}

std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool IsImageExtension(const std::string& path) {
  static const char* const kExtensions[] = {".png", ".jpg", ".jpeg",
                                            ".bmp", ".tif", ".tiff"};
  const std::string ext = LowerExtension(path);
  return std::any_of(std::begin(kExtensions), std::end(kExtensions),
                     [&ext](const char* known) { return ext == known; });
}

}  // namespace objrec::io_internal
