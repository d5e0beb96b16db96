#pragma once

#include <CLI/CLI.hpp>

#include "objrec/cli/option_checks.h"
#include "objrec/io/image_io.h"
#include "objrec/io/input.h"
#include "objrec/segmentation/segmenter.h"

namespace objrec::cli {

// Binds every field of SegmentationOptions to `command` under the field's
// own name (--voxel_size_m ...), so config files use the same keys, plus
// --method paper|organized|split.
void AddSegmentationOptions(CLI::App* command, SegmentationOptions& options,
                            std::string& method);

// Binds the fields of CropOptions (how an image without a mask file is cut
// out) to `command` under their own names: --mask_threshold,
// --clean_up_radius_px, --whole_image. ReadCrop's caller runs Check().
void AddCropOptions(CLI::App* command, CropOptions& options,
                    const std::string& group = "Views");

// The inputs of segment, recognize and learn: paths given as positional
// arguments, and colour + depth pairs with their camera.
struct InputArgs {
  std::vector<std::string> paths;
  std::vector<std::string> colors, depths;
  PairCamera camera;
};

// Binds the positional INPUT paths (described by `paths_help`) and --color,
// --depth, --camera, --intrinsics (group "Input").
void AddInputOptions(CLI::App* command, InputArgs& args,
                     const std::string& paths_help);

// The paths, then the pairs. Throws objrec::Error when there is no input at
// all, when --camera or --intrinsics come without --color/--depth, or when
// the pairs or their camera are invalid (PairInputs).
std::vector<Input> MakeInputs(const InputArgs& args);

// Applies --method to the options and checks them.
void FinishSegmentationOptions(SegmentationOptions& options,
                               const std::string& method);

// The JSON text of `root` (2-space indent, newline at the end). Invalid
// UTF-8 in strings (a file name or label in another encoding) becomes
// U+FFFD instead of an exception.
template <typename Json>
std::string JsonText(const Json& root) {
  return root.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

}  // namespace objrec::cli
