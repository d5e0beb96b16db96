#include "objrec/io/output.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "objrec/core/error.h"
#include "objrec/io/file_internal.h"

namespace objrec {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void FailFolder(const std::string& dir, const std::string& why) {
  throw Error(dir + ": cannot create the output folder (" + why + ")");
}

}  // namespace

void CreateOutputFolder(const std::string& dir) {
  if (dir.empty()) throw Error("output folder: empty path");
  io_internal::PathState state = io_internal::StatPath(dir);
  if (state.kind == io_internal::PathKind::kMissing) {
    std::error_code error;
    fs::create_directories(dir, error);
    if (error) FailFolder(dir, error.message());
    state = io_internal::StatPath(dir);
  }
  switch (state.kind) {
    case io_internal::PathKind::kFolder:
      break;
    case io_internal::PathKind::kError:
      FailFolder(dir, state.error);
    case io_internal::PathKind::kMissing:
      FailFolder(dir, "it vanished after it was created");
    default:
      FailFolder(dir, "a file of that name exists");
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0)
    FailFolder(dir, std::string("not writable: ") + std::strerror(errno));
}

void WriteOutputFile(const std::string& path,
                     const std::vector<uint8_t>& bytes) {
  WriteOutputFile(path,
                  std::string_view(reinterpret_cast<const char*>(bytes.data()),
                                   bytes.size()));
}

void WriteOutputFile(const std::string& path, std::string_view bytes) {
  FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr)
    throw Error(path + ": cannot open the file for writing (" +
                std::strerror(errno) + ")");
  const bool written =
      std::fwrite(bytes.data(), 1, bytes.size(), file) == bytes.size() &&
      std::fflush(file) == 0;
  int error = written ? 0 : errno;
  if (std::fclose(file) != 0 && error == 0) error = errno;
  if (written && error == 0) return;
  // Keep no truncated result around; a device such as /dev/full stays.
  if (io_internal::StatPath(path).kind == io_internal::PathKind::kFile)
    std::remove(path.c_str());
  throw Error(path + ": write error (" +
              std::strerror(error != 0 ? error : EIO) + ")");
}

}  // namespace objrec
