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

// The file stem a frame's outputs are named after: test0 for test0.pcd, the
// folder's name for a frame folder.
std::string FrameStem(const std::string& path);

}  // namespace objrec::cli
