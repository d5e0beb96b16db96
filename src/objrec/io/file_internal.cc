#include "objrec/io/file_internal.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <memory>

#include "objrec/core/error.h"

namespace objrec::io_internal {

namespace fs = std::filesystem;

PathState StatPath(const std::string& path) {
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  PathState state;
  if (status.type() == fs::file_type::not_found) return state;
  if (error) {
    state.kind = PathKind::kError;
    state.error = error.message();
    return state;
  }
  switch (status.type()) {
    case fs::file_type::regular:
      state.kind = PathKind::kFile;
      break;
    case fs::file_type::directory:
      state.kind = PathKind::kFolder;
      break;
    default:
      state.kind = PathKind::kOther;
      break;
  }
  return state;
}

bool PathExists(const std::string& path) {
  std::error_code error;
  return fs::symlink_status(path, error).type() != fs::file_type::not_found &&
         !error;
}

void CheckRegularFile(const std::string& path) {
  const PathState state = StatPath(path);
  switch (state.kind) {
    case PathKind::kFile:
      return;
    case PathKind::kMissing:
      throw Error(path + ": no such file");
    case PathKind::kFolder:
      throw Error(path + ": is a folder, not a file");
    case PathKind::kOther:
      throw Error(path +
                  ": is not a regular file (a device, FIFO or socket); "
                  "objrec reads regular files only");
    case PathKind::kError:
      throw Error(path + ": cannot access the file (" + state.error + ")");
  }
}

std::vector<uint8_t> ReadFileBytes(const std::string& path, int64_t max_bytes) {
  CheckRegularFile(path);
  std::error_code error;
  const uintmax_t size = fs::file_size(path, error);
  if (error)
    throw Error(path + ": cannot read the file size (" + error.message() + ")");
  const auto too_large = [&] {
    throw Error(path + ": file is larger than the limit of " +
                std::to_string(max_bytes) + " bytes (docs/limits.md)");
  };
  if (size > static_cast<uintmax_t>(max_bytes)) too_large();
  const std::unique_ptr<FILE, int (*)(FILE*)> file(
      std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file)
    throw Error(path + ": cannot open the file for reading (" +
                std::strerror(errno) + ")");
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  size_t read = std::fread(bytes.data(), 1, bytes.size(), file.get());
  if (read == bytes.size()) {
    // The file may have grown since its size was taken.
    uint8_t chunk[4096];
    size_t more = 0;
    while ((more = std::fread(chunk, 1, sizeof chunk, file.get())) > 0) {
      if (static_cast<int64_t>(bytes.size() + more) > max_bytes) too_large();
      bytes.insert(bytes.end(), chunk, chunk + more);
    }
    read = bytes.size();
  }
  if (std::ferror(file.get()))
    throw Error(path + ": read error (" + std::strerror(errno) + ")");
  bytes.resize(read);  // It may have shrunk, too.
  return bytes;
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
