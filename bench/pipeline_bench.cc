// End to end, as a robot runs it: one 640x480 RGB-D frame with 6 objects
// read from disk, segmented, every default recognizer, the fusion (issue 10:
// target <= 0.25 s per scene), on one thread and on all cores; and training
// the default recognizers and the fusion on synthetic views, plus adding one
// object to a trained model incrementally.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "bench/add_object.h"
#include "objrec/io/frame_io.h"
#include "objrec/pipeline/recognition.h"
#include "objrec/segmentation/segmenter.h"
#include "objrec/synth/object_model.h"
#include "objrec/synth/render.h"
#include "objrec/synth/scene.h"

namespace {

constexpr int kObjects = 8;  // In the gallery; 6 in each scene.

struct Setup {
  std::vector<objrec::ObjectModel> catalog;
  std::vector<objrec::View> views;  // 2 segmented views per object.
  std::vector<std::string> scenes;  // Frame folders of 6 objects each.
};

objrec::View Segmented(const std::vector<objrec::ObjectModel>& catalog,
                       int model, uint64_t seed) {
  const objrec::RenderedScene scene =
      objrec::RenderTrainingView(catalog, model, seed);
  objrec::View view;
  view.candidate = objrec::Segmenter().Segment(scene.frame).candidates.at(0);
  view.label = catalog[model].label;
  return view;
}

const Setup& GetSetup() {
  static const Setup setup = [] {
    Setup s;
    s.catalog = objrec::MakeCatalog(kObjects, 3);
    for (int k = 0; k < kObjects; ++k)
      for (uint64_t seed = 1; seed <= 2; ++seed)
        s.views.push_back(Segmented(s.catalog, k, 10 * k + seed));
    const std::string dir =
        (std::filesystem::temp_directory_path() / "objrec_pipeline_bench")
            .string();
    for (int i = 0; i < 4; ++i) {
      const objrec::SceneSpec spec = objrec::RandomScene(s.catalog, 6, 100 + i);
      const std::string path = dir + "/scene_" + std::to_string(i);
      objrec::WriteFrameFolder(objrec::Render(spec, s.catalog).frame, path);
      s.scenes.push_back(path);
    }
    return s;
  }();
  return setup;
}

const objrec::RecognitionModel& Model() {
  static const objrec::RecognitionModel model = [] {
    objrec::ThreadPool pool(0);
    return objrec::RecognitionModel::Train(
        GetSetup().views, {}, objrec::DefaultRecognizerRegistry(), {&pool, 1});
  }();
  return model;
}

// state.range(0): worker threads (0 = one per core).
void BM_SceneEndToEnd(benchmark::State& state) {
  const Setup& setup = GetSetup();
  const objrec::Recognition recognition(Model(), {});
  objrec::ThreadPool pool(static_cast<int>(state.range(0)));
  objrec::ThreadPool* use = state.range(0) == 1 ? nullptr : &pool;
  size_t i = 0, candidates = 0;
  // Where the time goes, ms per scene: reading, segmenting, recognizing,
  // and each recognizer's share (summed over the candidates; recognizers
  // run in parallel on all cores, so these add up to more than the wall
  // time there).
  std::map<std::string, double> ms;
  for (auto _ : state) {
    const objrec::InputResult result =
        recognition.Recognize(setup.scenes[i++ % setup.scenes.size()], use);
    candidates += result.candidates.size();
    ms["read_ms"] += result.read_ms;
    ms["segment_ms"] += result.segment_ms;
    ms["recognize_ms"] += result.recognize_ms;
    for (const objrec::CandidateResult& c : result.candidates)
      for (const auto& answer : c.recognizers)
        ms[answer.recognizer + "_ms"] += answer.time_ms;
    benchmark::DoNotOptimize(result);
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["candidates_per_scene"] = benchmark::Counter(candidates / n);
  for (const auto& [name, total] : ms)
    state.counters[name] = benchmark::Counter(total / n);
}
BENCHMARK(BM_SceneEndToEnd)
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(5.0)
    ->UseRealTime();

// Training the default recognizers and the fusion on 8 objects x 2 views.
void BM_TrainDefault(benchmark::State& state) {
  const Setup& setup = GetSetup();
  objrec::ThreadPool pool(0);
  for (auto _ : state) {
    auto model = objrec::RecognitionModel::Train(
        setup.views, {}, objrec::DefaultRecognizerRegistry(), {&pool, 1});
    benchmark::DoNotOptimize(model);
  }
}
BENCHMARK(BM_TrainDefault)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

// Adding one object (2 views) to a model of 7 objects, incrementally.
void BM_AddOneObject(benchmark::State& state) {
  const Setup& setup = GetSetup();
  objrec::bench::TimeAddingOneObject(state, setup.views,
                                     setup.catalog.back().label);
}
BENCHMARK(BM_AddOneObject)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
