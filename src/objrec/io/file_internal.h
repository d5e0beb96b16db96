#pragma once

// Helpers shared by the io module's .cc files; not installed.

#include <cstdint>
#include <string>
#include <vector>

namespace objrec::io_internal {

// The whole content of the file at `path`. Throws objrec::Error naming the
// file when it does not exist or cannot be read.
std::vector<uint8_t> ReadFileBytes(const std::string& path);

// Writes `text` to `path`, replacing the file. Throws objrec::Error naming the
// file when it cannot be written.
void WriteTextFile(const std::string& path, const std::string& text);

// The extension of `path` in lower case with its dot (".png"), or "".
std::string LowerExtension(const std::string& path);

// True for the extensions objrec reads as images: .png .jpg .jpeg .bmp .tif
// .tiff (any case).
bool IsImageExtension(const std::string& path);

}  // namespace objrec::io_internal
