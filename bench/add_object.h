// Shared by the benchmarks that time RecognitionModel::Add.
#pragma once

#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "objrec/core/thread_pool.h"
#include "objrec/pipeline/recognition_model.h"

namespace objrec::bench {

// Trains the default model on `views` without those of `label`, then times
// adding that object's views to it incrementally (the model is reloaded
// from its blobs, untimed, before each iteration). Counts the views added.
inline void TimeAddingOneObject(benchmark::State& state,
                                const std::vector<View>& views,
                                const std::string& label) {
  std::vector<View> first, added;
  for (const View& v : views) (v.label == label ? added : first).push_back(v);
  ThreadPool pool(0);
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  const RecognitionTrainingOptions options;
  const auto parts =
      RecognitionModel::Train(first, options, registry, {&pool, 1}).Save();
  for (auto _ : state) {
    state.PauseTiming();
    auto model = RecognitionModel::Load(parts, registry);
    state.ResumeTiming();
    if (!model.Add(added, views, options.stacking.turned_views, {&pool, 1}))
      state.SkipWithError("the fusion is tied to its objects");
    benchmark::DoNotOptimize(model);
  }
  state.counters["views_added"] = static_cast<double>(added.size());
}

}  // namespace objrec::bench
