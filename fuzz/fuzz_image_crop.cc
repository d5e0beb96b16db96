// Image crops: the input holds an image and optionally its mask, separated
// by kPartSeparator. The first byte picks the image's extension (bits 0-1:
// .png .jpg .bmp .tif), whole_image (bit 2) and the mask threshold (bits
// 3-7, times 8). The files go to a scratch folder read by ReadCrop.

#include <cstdint>
#include <filesystem>
#include <string>

#include "fuzz/fuzz_util.h"
#include "objrec/io/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static objrec::fuzz::ScratchFolder scratch("image_crop");
  if (size == 0) return 0;
  const uint8_t flags = data[0];
  const auto parts =
      objrec::fuzz::SplitParts(objrec::fuzz::AsText(data + 1, size - 1), 2);
  const char* const kExtensions[] = {".png", ".jpg", ".bmp", ".tif"};
  const std::filesystem::path& dir = scratch.Fresh();
  const std::string image = (dir / "view").string() + kExtensions[flags & 3];
  objrec::fuzz::WriteFile(image, parts[0]);
  if (parts.size() > 1)
    objrec::fuzz::WriteFile(dir / "view_mask.png", parts[1]);
  objrec::CropOptions options;
  options.whole_image = (flags >> 2) & 1;
  options.mask_threshold = std::min(254, (flags >> 3) * 8);
  objrec::fuzz::ExpectCleanOutcome([&] { objrec::ReadCrop(image, options); });
  return 0;
}
