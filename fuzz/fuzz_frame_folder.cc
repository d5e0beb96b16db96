// Frame folders: the input holds camera.json, color.png, depth.png and
// labels.png separated by kPartSeparator; the first byte's bits turn
// camera.json (1), color.png (2) or depth.png (4) into a symbolic link loop
// and drop labels.png (8). The files go to a scratch folder read by
// ReadFrame.

#include <cstdint>
#include <filesystem>

#include "fuzz/fuzz_util.h"
#include "objrec/io/frame_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static objrec::fuzz::ScratchFolder scratch("frame_folder");
  if (size == 0) return 0;
  const uint8_t flags = data[0];
  const auto parts =
      objrec::fuzz::SplitParts(objrec::fuzz::AsText(data + 1, size - 1), 4);
  const std::filesystem::path& dir = scratch.Fresh();
  const char* const kNames[] = {"camera.json", "color.png", "depth.png",
                                "labels.png"};
  for (size_t i = 0; i < parts.size(); ++i) {
    const std::filesystem::path file = dir / kNames[i];
    if (i < 3 && (flags >> i) & 1) {
      std::filesystem::create_symlink(file, file);
    } else if (i < 3 || !(flags & 8)) {
      objrec::fuzz::WriteFile(file, parts[i]);
    }
  }
  objrec::fuzz::ExpectCleanOutcome([&] { objrec::ReadFrame(dir.string()); });
  return 0;
}
