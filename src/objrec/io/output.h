#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace objrec {

// Makes sure the output folder `dir` exists, creating it and its missing
// parents. Throws objrec::Error naming `dir` when it is empty, exists as
// something other than a folder, sits under a file (/dev/null/x), cannot be
// created (no permission, read-only file system) or is not writable.
void CreateOutputFolder(const std::string& dir);

// Writes `bytes` to `path`, replacing the file, and checks every step: open,
// write, flush and close. Throws objrec::Error naming the file and the
// system's reason (no such folder, permission denied, no space left on
// device) when any step fails, so that a result is never lost silently.
// A partly written file is removed.
void WriteOutputFile(const std::string& path, std::string_view bytes);
// The same for a blob (a saved model, an encoded image).
void WriteOutputFile(const std::string& path,
                     const std::vector<uint8_t>& bytes);

}  // namespace objrec
