#pragma once

#include <CLI/CLI.hpp>

#include "objrec/cli/option_checks.h"
#include "objrec/segmentation/segmenter.h"

namespace objrec::cli {

// Binds every field of SegmentationOptions to `command` under the field's
// own name (--voxel_size_m ...), so config files use the same keys, plus
// --method paper|organized|split.
void AddSegmentationOptions(CLI::App* command, SegmentationOptions& options,
                            std::string& method);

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

// The file stem a frame's outputs are named after: test0 for test0.pcd, the
// folder's name for a frame folder.
std::string FrameStem(const std::string& path);

}  // namespace objrec::cli
