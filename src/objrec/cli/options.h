#pragma once

#include <CLI/CLI.hpp>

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

// A CLI11 check that the value is a whole number in [min, max]; its message
// names the range and `meaning` ("0 = one per core"), and, unlike CLI11's
// own range checks, holds no 309-digit bound and refuses huge values with
// the same message instead of a conversion error.
CLI::Validator IntegerInRange(int64_t min, int64_t max,
                              const std::string& meaning = "");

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
