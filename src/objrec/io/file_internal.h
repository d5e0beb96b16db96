#pragma once

// Helpers shared by the io module's .cc files; not installed.

#include <cstdint>
#include <string>
#include <vector>

namespace objrec::io_internal {

// What is at a path, found with error codes (never throws): a symbolic
// link loop or a folder that cannot be searched is kError, not an exception.
enum class PathKind { kMissing, kFile, kFolder, kOther, kError };

struct PathState {
  PathKind kind = PathKind::kMissing;
  // Why the path cannot be examined (kError), e.g. "Too many levels of
  // symbolic links"; empty otherwise.
  std::string error;
};

// Follows symbolic links.
PathState StatPath(const std::string& path);

// True when something is at `path`, a broken link or a link loop included,
// so that a reader reports what is wrong with it instead of "missing".
bool PathExists(const std::string& path);

// Throws objrec::Error naming `path` unless it is a regular file: "no such
// file", "is a folder, not a file", "is not a regular file (a device, FIFO
// or socket)" or "cannot access the file (<reason>)".
void CheckRegularFile(const std::string& path);

// The whole content of the regular file at `path`, at most `max_bytes`
// bytes. Throws objrec::Error naming the file when CheckRegularFile fails,
// it is larger than `max_bytes` ("larger than the limit of N bytes") or it
// cannot be read. The size is checked before the content is read, and the
// read stops at max_bytes + 1 bytes should the file grow meanwhile.
std::vector<uint8_t> ReadFileBytes(const std::string& path, int64_t max_bytes);

// The extension of `path` in lower case with its dot (".png"), or "".
std::string LowerExtension(const std::string& path);

// True for the extensions objrec reads as images: .png .jpg .jpeg .bmp .tif
// .tiff (any case).
bool IsImageExtension(const std::string& path);

}  // namespace objrec::io_internal
