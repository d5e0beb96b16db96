// Paper B's timings (Table 1) on COIL-100: time to train Radial-Fused and
// Radial-Opponent on 99 objects x 4 views (0/90/180/270) and to score one
// candidate, in one run; also our grey-COIL configuration (Radial-Gray-SIFT
// with RootSIFT, a denser grid and NBNN instead of words and SVMs).

#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "objrec/core/thread_pool.h"
#include "objrec/io/dataset.h"
#include "objrec/io/image_io.h"
#include "objrec/recognizers/bow_recognizer.h"

namespace {

struct CoilSplit {
  std::vector<objrec::View> train;
  std::vector<objrec::Candidate> test;
};

const CoilSplit& Coil() {
  static const CoilSplit split = [] {
    CoilSplit s;
    const std::string dir =
        std::string(OBJREC_SHARED_DATA_DIR) + "/coil100_15deg/images";
    if (!std::filesystem::is_directory(dir)) return s;
    const objrec::Dataset dataset = objrec::ReadDataset(dir);
    for (const objrec::DatasetEntry& e : dataset.entries) {
      const bool train = e.view_name == "0" || e.view_name == "90" ||
                         e.view_name == "180" || e.view_name == "270";
      if (train) {
        objrec::View v;
        v.candidate = objrec::ReadCrop(e.path);
        v.label = e.label;
        v.source = e.path;
        v.view_name = e.view_name;
        s.train.push_back(v);
      } else if (e.view_name == "45") {
        s.test.push_back(objrec::ReadCrop(e.path));
      }
    }
    return s;
  }();
  return split;
}

std::unique_ptr<objrec::Recognizer> Make(const std::string& kind) {
  objrec::BowOptions options;  // Radial, paper B's defaults.
  if (kind == "bow_fused")
    return std::make_unique<objrec::FusedRecognizer>(options);
  if (kind == "gray_nbnn") {
    options.grid.size_reference = objrec::SizeReference::kMoments;
    options.grid.d_step = 20;
    options.root_sift = true;
    options.classifier = objrec::BowClassifier::kNbnn;
    return std::make_unique<objrec::BowRecognizer>(options);
  }
  options.descriptor = objrec::DescriptorType::kOpponent;
  return std::make_unique<objrec::BowRecognizer>(options);
}

void BM_Train(benchmark::State& state, const std::string& kind) {
  if (Coil().train.empty()) {
    state.SkipWithError("../shared/data/coil100_15deg is absent");
    return;
  }
  size_t model_bytes = 0;
  objrec::ThreadPool pool;  // One thread per core.
  for (auto _ : state) {
    auto recognizer = Make(kind);
    recognizer->Train(Coil().train, {&pool, 1});
    benchmark::DoNotOptimize(recognizer);
    state.PauseTiming();
    model_bytes = recognizer->Save().size();
    state.ResumeTiming();
  }
  state.counters["views"] = static_cast<double>(Coil().train.size());
  state.counters["model_MB"] = static_cast<double>(model_bytes) / 1e6;
}

void BM_Score(benchmark::State& state, const std::string& kind) {
  if (Coil().train.empty()) {
    state.SkipWithError("../shared/data/coil100_15deg is absent");
    return;
  }
  static std::map<std::string, std::unique_ptr<objrec::Recognizer>> trained;
  if (!trained.count(kind)) {
    trained[kind] = Make(kind);
    objrec::ThreadPool pool;
    trained[kind]->Train(Coil().train, {&pool, 1});
  }
  size_t i = 0;
  for (auto _ : state) {
    auto scores = trained[kind]->Score(Coil().test[i++ % Coil().test.size()]);
    benchmark::DoNotOptimize(scores);
  }
}

BENCHMARK_CAPTURE(BM_Train, radial_fused, std::string("bow_fused"))
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Train, radial_opponent, std::string("opponent"))
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Train, radial_gray_nbnn, std::string("gray_nbnn"))
    ->Unit(benchmark::kSecond)
    ->Iterations(1);
BENCHMARK_CAPTURE(BM_Score, radial_fused, std::string("bow_fused"))
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Score, radial_opponent, std::string("opponent"))
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Score, radial_gray_nbnn, std::string("gray_nbnn"))
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
