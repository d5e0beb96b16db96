// Time per 640x480 mOSD frame: the paper pipeline against the organized fast
// path, the split method and the object-level method, in one run (issue 11:
// objects >= 5x faster than paper).

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include "objrec/io/frame_io.h"
#include "objrec/segmentation/segmenter.h"

namespace {

const std::vector<objrec::Frame>& Frames() {
  static const std::vector<objrec::Frame> frames = [] {
    std::vector<objrec::Frame> out;
    // One frame per mOSD category.
    for (const char* name :
         {"test5", "test18", "test26", "test35", "test47", "test60"}) {
      const std::string path = std::string(OBJREC_SHARED_DATA_DIR) +
                               "/mosd_test/test/" + name + ".pcd";
      if (std::filesystem::exists(path)) out.push_back(objrec::ReadFrame(path));
    }
    return out;
  }();
  return frames;
}

void BM_Segment(benchmark::State& state, objrec::SegmentationMethod method) {
  const auto& frames = Frames();
  if (frames.empty()) {
    state.SkipWithError("../shared/data/mosd_test is absent");
    return;
  }
  objrec::SegmentationOptions options;
  options.method = method;
  const objrec::Segmenter segmenter(options);
  size_t i = 0, candidates = 0;
  for (auto _ : state) {
    auto result = segmenter.Segment(frames[i++ % frames.size()]);
    candidates += result.candidates.size();
    benchmark::DoNotOptimize(result);
  }
  state.counters["candidates_per_frame"] =
      benchmark::Counter(double(candidates) / state.iterations());
}

BENCHMARK_CAPTURE(BM_Segment, paper, objrec::SegmentationMethod::kPaper)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);
BENCHMARK_CAPTURE(BM_Segment, organized, objrec::SegmentationMethod::kOrganized)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);
BENCHMARK_CAPTURE(BM_Segment, split, objrec::SegmentationMethod::kSplit)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);
BENCHMARK_CAPTURE(BM_Segment, objects, objrec::SegmentationMethod::kObjects)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);

}  // namespace

BENCHMARK_MAIN();
