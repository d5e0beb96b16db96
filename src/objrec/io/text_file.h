#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "objrec/io/limits.h"

namespace objrec {

// The content of the text file at `path`: a regular file of at most
// `max_bytes` bytes holding UTF-8 text without NUL or other control
// characters than tab, line feed and carriage return; a leading UTF-8 byte
// order mark is dropped. Throws objrec::Error naming the file when it is
// missing, not a regular file (a folder, /dev/zero, a FIFO), larger than
// `max_bytes`, unreadable, or not such text (naming the offset of the first
// offending byte).
std::string ReadTextFile(const std::string& path,
                         int64_t max_bytes = limits::kMaxTextFileBytes);

// `text` without its leading and trailing spaces, tabs, carriage returns
// and line feeds.
std::string TrimWhitespace(const std::string& text);

// The comma-separated fields of one line of a CSV file without quoting,
// each trimmed (TrimWhitespace); a trailing comma gives an empty last field,
// an empty line no field.
std::vector<std::string> SplitCsvLine(const std::string& line);

// The bytes of the binary file at `path` (a saved model), at most
// `max_bytes`. Throws objrec::Error naming the file when it is missing, not
// a regular file, larger, or unreadable.
std::vector<uint8_t> ReadBinaryFile(
    const std::string& path, int64_t max_bytes = limits::kMaxModelFileBytes);

}  // namespace objrec
