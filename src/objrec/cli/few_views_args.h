#pragma once

// The arguments of paper B's few-views protocol, shared by `eval views` and
// `eval fusion` (eval/views_eval.h does the work).

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "objrec/core/thread_pool.h"
#include "objrec/eval/views_eval.h"
#include "objrec/io/dataset.h"
#include "objrec/io/image_io.h"

namespace objrec::cli {

struct FewViewsArgs {
  std::string dataset;
  std::vector<int> train_views = ViewsProtocolOptions().train_views;
  std::vector<std::string> fixed_views;
  std::vector<std::string> mixed_views;
  int runs = ViewsProtocolOptions().runs;
  std::optional<uint64_t> seed;  // Unset: the global --seed.
  bool rotate = false;
  bool grey = false;
  std::string objects;  // Empty: all objects.
  CropOptions crop;
  DatasetOptions dataset_options;
};

// Binds --dataset (required; described by `dataset_help`), --train-views,
// --fixed-views (excluding each other), --mixed-views (needing
// --fixed-views), --runs, --seed, --objects, --grey, --rotate,
// --allow-paths-outside and the crop options (AddCropOptions).
void AddFewViewsOptions(CLI::App* command, FewViewsArgs& args,
                        const std::string& dataset_help);

// The protocol options of `args`, the seed defaulting to `global_seed`.
// Throws objrec::Error when they, or the crop options, are out of range.
ViewsProtocolOptions FewViewsProtocol(const FewViewsArgs& args,
                                      uint64_t global_seed);

// The views of the protocol's data set (LoadProtocolViews on `pool`).
std::vector<View> LoadFewViews(const FewViewsArgs& args, ThreadPool& pool);

// The plots' title (ProtocolTitle).
std::string FewViewsTitle(const FewViewsArgs& args);

}  // namespace objrec::cli
