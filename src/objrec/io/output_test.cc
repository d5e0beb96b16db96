#include "objrec/io/output.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "objrec/core/error.h"
#include "objrec/io/io_test_util.h"

namespace objrec {
namespace {

namespace fs = std::filesystem;

using test::ErrorOf;

fs::path TmpDir(const std::string& name) { return test::FreshTestDir(name); }

TEST(CreateOutputFolder, CreatesMissingParentsAndAcceptsAnExistingFolder) {
  const fs::path dir = TmpDir("create") / "a" / "b";
  CreateOutputFolder(dir.string());
  EXPECT_TRUE(fs::is_directory(dir));
  CreateOutputFolder(dir.string());
}

TEST(CreateOutputFolder, RefusesFilesAndPathsUnderFiles) {
  const fs::path dir = TmpDir("refuse");
  std::ofstream(dir / "file") << "x";
  EXPECT_NE(ErrorOf([&] { CreateOutputFolder((dir / "file").string()); })
                .find("file: cannot create the output folder (a file of that "
                      "name exists)"),
            std::string::npos);
  const std::string under = (dir / "file" / "x").string();
  const std::string message = ErrorOf([&] { CreateOutputFolder(under); });
  EXPECT_EQ(message.rfind(under + ": cannot create the output folder (", 0), 0u)
      << message;
  EXPECT_NE(ErrorOf([] {
              CreateOutputFolder("/dev/null/x");
            }).find("/dev/null/x: cannot create the output folder"),
            std::string::npos);
  EXPECT_THROW(CreateOutputFolder(""), Error);
}

TEST(CreateOutputFolder, RefusesAFolderItCannotWriteTo) {
  if (::geteuid() == 0) GTEST_SKIP() << "root may write anywhere";
  const fs::path dir = TmpDir("readonly") / "ro";
  fs::create_directories(dir);
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_NE(
      ErrorOf([&] { CreateOutputFolder(dir.string()); }).find("not writable"),
      std::string::npos);
  fs::permissions(dir, fs::perms::owner_all);
}

TEST(WriteOutputFile, WritesAndReplaces) {
  const fs::path path = TmpDir("write") / "out.txt";
  WriteOutputFile(path.string(), "first, longer text");
  WriteOutputFile(path.string(), "second");
  std::ifstream stream(path);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(stream), {}), "second");
}

TEST(WriteOutputFile, ReportsAFullDiskAndAMissingFolder) {
  if (fs::exists("/dev/full")) {
    const std::string message =
        ErrorOf([] { WriteOutputFile("/dev/full", std::string(100000, 'x')); });
    EXPECT_EQ(message, "/dev/full: write error (No space left on device)");
  }
  const std::string missing = (TmpDir("missing") / "no" / "out.txt").string();
  EXPECT_EQ(ErrorOf([&] { WriteOutputFile(missing, "x"); }),
            missing +
                ": cannot open the file for writing (No such file or "
                "directory)");
}

}  // namespace
}  // namespace objrec
