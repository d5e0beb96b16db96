#pragma once

// Shared by the libFuzzer harnesses (not installed): what a harness may see
// from the code under test, and throw-away folders for inputs that are files.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "objrec/core/error.h"

namespace objrec::fuzz {

// Runs `call`: returning normally or throwing objrec::Error is a clean
// outcome (the CLI prints one "objrec: error:" line). A failed OBJREC_CHECK
// (a bug) aborts with its message so that libFuzzer records a crash; any
// other exception escapes and libFuzzer reports it as uncaught.
template <typename Call>
void ExpectCleanOutcome(Call&& call) {
  try {
    call();
  } catch (const InternalError& e) {
    std::fprintf(stderr, "OBJREC_CHECK failed: %s\n", e.what());
    std::abort();
  } catch (const Error&) {
  }
}

// A folder of its own for this process under $TMPDIR (default /tmp), emptied
// on every call to Fresh(): harnesses of readers that take paths write the
// fuzz input there.
class ScratchFolder {
 public:
  explicit ScratchFolder(const std::string& name) {
    const char* tmp = std::getenv("TMPDIR");
    root_ = std::filesystem::path(tmp != nullptr && *tmp ? tmp : "/tmp") /
            ("objrec_fuzz_" + name + "_" + std::to_string(::getpid()));
  }
  ~ScratchFolder() {
    std::error_code error;
    std::filesystem::remove_all(root_, error);
  }
  // Removes everything in the folder and returns its path.
  const std::filesystem::path& Fresh() {
    std::error_code error;
    std::filesystem::remove_all(root_, error);
    std::filesystem::create_directories(root_);
    return root_;
  }

 private:
  std::filesystem::path root_;
};

// Writes `bytes` to `path`.
inline void WriteFile(const std::filesystem::path& path,
                      std::string_view bytes) {
  FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) std::abort();
  std::fwrite(bytes.data(), 1, bytes.size(), file);
  std::fclose(file);
}

// The separator of the parts of an input that holds several files.
inline constexpr std::string_view kPartSeparator = "\n--objrec-part--\n";

// Splits `data` at kPartSeparator into at most `max_parts` parts (the last
// part keeps any further separators).
inline std::vector<std::string_view> SplitParts(std::string_view data,
                                                size_t max_parts) {
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < max_parts) {
    const size_t at = data.find(kPartSeparator);
    if (at == std::string_view::npos) break;
    parts.push_back(data.substr(0, at));
    data.remove_prefix(at + kPartSeparator.size());
  }
  parts.push_back(data);
  return parts;
}

inline std::string_view AsText(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace objrec::fuzz
