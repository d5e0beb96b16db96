#pragma once

// Helpers shared by the io tests (not installed). OBJREC_TEST_TMP_DIR is the
// test binary's own scratch folder (objrec_add_test).

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "objrec/core/error.h"

namespace objrec::test {

// The message of the objrec::Error that `call` throws, or "(no error)".
inline std::string ErrorOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// `name` in the test's scratch folder (created when missing).
inline std::string TestPath(const std::string& name) {
  std::filesystem::create_directories(OBJREC_TEST_TMP_DIR);
  return (std::filesystem::path(OBJREC_TEST_TMP_DIR) / name).string();
}

// Writes `bytes` to TestPath(name) and returns that path.
inline std::string WriteTestFile(const std::string& name,
                                 const std::string& bytes) {
  const std::string path = TestPath(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

// An empty folder `name` in the test's scratch folder.
inline std::string FreshTestDir(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(OBJREC_TEST_TMP_DIR) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace objrec::test
