// Datasets: the input is a labels.csv in a scratch folder that also holds
// a.png, b.pcd, a frame folder f/, a folder sub/ with c.png, a symbolic link
// loop "loop" and a dangling link "gone"; the first byte's bit 0 allows
// paths outside the folder. Bit 1 writes no labels.csv but uses the input's
// lines as file names (COIL naming).

#include <cstdint>
#include <filesystem>
#include <string>

#include "fuzz/fuzz_util.h"
#include "objrec/io/dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static objrec::fuzz::ScratchFolder scratch("dataset");
  if (size == 0) return 0;
  const uint8_t flags = data[0];
  const std::string_view text = objrec::fuzz::AsText(data + 1, size - 1);
  const std::filesystem::path& dir = scratch.Fresh();
  std::filesystem::create_directories(dir / "sub");
  std::filesystem::create_directories(dir / "f");
  for (const char* name : {"a.png", "b.pcd", "sub/c.png", "f/camera.json"})
    objrec::fuzz::WriteFile(dir / name, "x");
  std::filesystem::create_symlink(dir / "loop", dir / "loop");
  std::filesystem::create_symlink(dir / "nothing", dir / "gone");
  if (flags & 2) {
    size_t start = 0;
    for (int files = 0; start < text.size() && files < 16; ++files) {
      size_t end = text.find('\n', start);
      if (end == std::string_view::npos) end = text.size();
      const std::string name(text.substr(start, end - start));
      start = end + 1;
      if (name.empty() || name.find('/') != std::string::npos ||
          name.find('\0') != std::string::npos || name == "." || name == "..")
        continue;
      // Not over the links (a loop cannot be opened) or earlier files.
      std::error_code error;
      if (std::filesystem::symlink_status(dir / name, error).type() ==
          std::filesystem::file_type::not_found)
        objrec::fuzz::WriteFile(dir / name, "x");
    }
  } else {
    objrec::fuzz::WriteFile(dir / "labels.csv", text);
  }
  objrec::DatasetOptions options;
  options.allow_paths_outside = flags & 1;
  objrec::fuzz::ExpectCleanOutcome(
      [&] { objrec::ReadDataset(dir.string(), options); });
  return 0;
}
