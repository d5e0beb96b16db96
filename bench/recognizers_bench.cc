// Train and score-one-candidate times of every built-in recognizer on the
// COIL-100 4-view protocol (train on the 0/90/180/270 degree views of the 99
// objects, score the other views); training the default set, the whole
// fusion (ours and paper A's configuration) and adding one object (colour
// and grey views).

#include <benchmark/benchmark.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "bench/add_object.h"
#include "objrec/core/thread_pool.h"
#include "objrec/eval/views_eval.h"
#include "objrec/io/dataset.h"
#include "objrec/io/image_io.h"
#include "objrec/pipeline/recognition_model.h"
#include "objrec/recognizers/registry.h"

namespace {

struct Coil {
  std::vector<objrec::View> train;
  std::vector<objrec::Candidate> test;
};

const Coil& CoilData() {
  static const Coil coil = [] {
    Coil out;
    const std::string dir =
        std::string(OBJREC_SHARED_DATA_DIR) + "/coil100_15deg/images";
    if (!std::filesystem::is_directory(dir)) return out;
    const std::set<std::string> train_views = {"0", "90", "180", "270"};
    for (const objrec::DatasetEntry& e : objrec::ReadDataset(dir).entries) {
      objrec::Candidate c = objrec::ReadCrop(e.path);
      if (train_views.count(e.view_name)) {
        objrec::View v;
        v.candidate = std::move(c);
        v.label = e.label;
        v.source = e.path;
        out.train.push_back(std::move(v));
      } else {
        out.test.push_back(std::move(c));
      }
    }
    return out;
  }();
  return coil;
}

// The COIL-100 views, or nullptr after marking the benchmark skipped when
// ../shared/data is absent.
const Coil* CoilOrSkip(benchmark::State& state) {
  const Coil& coil = CoilData();
  if (!coil.train.empty()) return &coil;
  state.SkipWithError("../shared/data/coil100_15deg is absent");
  return nullptr;
}

void BM_Train(benchmark::State& state, const std::string& name) {
  const Coil* data = CoilOrSkip(state);
  if (!data) return;
  const Coil& coil = *data;
  const objrec::RecognizerRegistry registry =
      objrec::DefaultRecognizerRegistry();
  for (auto _ : state) {
    auto recognizer = registry.Create(name);
    recognizer->Train(coil.train);
    benchmark::DoNotOptimize(recognizer);
  }
  state.counters["views"] = static_cast<double>(coil.train.size());
}

// Training every default recognizer (pipeline's DefaultRecognizerSpecs(),
// without shape, which cannot learn from image crops) once on the 396 views,
// one after the other, each on a pool of all cores (issue 10: target
// <= 10 s). The out-of-fold training for the fusion is in pipeline_bench.
void BM_TrainDefaultSet(benchmark::State& state) {
  const Coil* data = CoilOrSkip(state);
  if (!data) return;
  const Coil& coil = *data;
  const objrec::RecognizerRegistry registry =
      objrec::DefaultRecognizerRegistry();
  objrec::ThreadPool pool(0);
  for (auto _ : state) {
    for (const std::string& spec : objrec::DefaultRecognizerSpecs()) {
      if (spec == "shape") continue;
      auto recognizer = registry.Create(spec);
      recognizer->Train(coil.train, {&pool, 1});
      benchmark::DoNotOptimize(recognizer);
    }
  }
  state.counters["views"] = static_cast<double>(coil.train.size());
}
BENCHMARK(BM_TrainDefaultSet)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

// The whole fusion training that `objrec train` runs on the 396 views
// (every default recognizer out of fold, 4 folds plus the final model, then
// the fusion classifier): objrec's default (object features, one shared
// SVM) against a faithful paper-A configuration (rank features, one RBF SVM
// per object on all negatives, paper A's gamma 5, C 10, Platt's sigmoid on
// libsvm's 5 folds as its `-b 1` fits it). Issue 9: target >= 50x faster at
// equal or better F-measure.
void BM_TrainFusion(benchmark::State& state, objrec::FusionFeatures features) {
  const Coil* data = CoilOrSkip(state);
  if (!data) return;
  const Coil& coil = *data;
  const objrec::RecognizerRegistry registry =
      objrec::DefaultRecognizerRegistry();
  objrec::RecognitionTrainingOptions options;
  options.fusion.features = features;
  if (features == objrec::FusionFeatures::kRank) {
    options.fusion.classifier.svm_gamma = 5;
    options.fusion.classifier.svm_cost = 10;
    options.fusion.classifier.svm_platt_folds = objrec::kLibsvmPlattFolds;
  }
  objrec::ThreadPool pool(0);
  for (auto _ : state) {
    auto model = objrec::RecognitionModel::Train(coil.train, options, registry,
                                                 {&pool, 1});
    benchmark::DoNotOptimize(model);
  }
}
BENCHMARK_CAPTURE(BM_TrainFusion, object_features,
                  objrec::FusionFeatures::kObject)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_TrainFusion, paper_a_rank_features,
                  objrec::FusionFeatures::kRank)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

// The same 396 views with a lent fusion (RecognitionTrainingOptions::
// fusion_model, `objrec train --fusion-model`): the recognizers' final
// models only, no out-of-fold scoring and no classifier. The fusion is
// learned beforehand, untimed, on the first 20 objects' views.
void BM_TrainWithLentFusion(benchmark::State& state) {
  const Coil* data = CoilOrSkip(state);
  if (!data) return;
  const Coil& coil = *data;
  const objrec::RecognizerRegistry registry =
      objrec::DefaultRecognizerRegistry();
  objrec::ThreadPool pool(0);
  std::vector<objrec::View> lender(coil.train.begin(), coil.train.begin() + 80);
  objrec::RecognitionTrainingOptions options;
  options.fusion_model =
      objrec::RecognitionModel::Train(lender, options, registry, {&pool, 1})
          .fusion()
          .Save();
  for (auto _ : state) {
    auto model = objrec::RecognitionModel::Train(coil.train, options, registry,
                                                 {&pool, 1});
    benchmark::DoNotOptimize(model);
  }
}
BENCHMARK(BM_TrainWithLentFusion)
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

// Adding one object (its 4 views) to a model of the other 98 with object
// features, incrementally (RecognitionModel::Add: every recognizer learns
// the views, the shared fusion is kept). Issue 9: target <= 2 s.
void BM_AddOneObject(benchmark::State& state) {
  const Coil* data = CoilOrSkip(state);
  if (!data) return;
  objrec::bench::TimeAddingOneObject(state, data->train,
                                     data->train.back().label);
}
BENCHMARK(BM_AddOneObject)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

// The same with grey views (eval's MakeGrey), so that the model holds the
// grey set (GreyRecognizerSpecs(): the default set plus grey NBNN and a
// banded grey-level histogram). NBNN keeps every dense descriptor of every
// view, which makes its share of the add the largest.
void BM_AddOneObjectGrey(benchmark::State& state) {
  const Coil* data = CoilOrSkip(state);
  if (!data) return;
  std::vector<objrec::View> grey = data->train;
  for (objrec::View& v : grey) objrec::MakeGrey(v.candidate);
  objrec::bench::TimeAddingOneObject(state, grey, grey.back().label);
}
BENCHMARK(BM_AddOneObjectGrey)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

void BM_ScoreOneCandidate(benchmark::State& state, const std::string& name) {
  const Coil* data = CoilOrSkip(state);
  if (!data) return;
  const Coil& coil = *data;
  auto recognizer = objrec::DefaultRecognizerRegistry().Create(name);
  recognizer->Train(coil.train);
  size_t i = 0;
  for (auto _ : state) {
    auto scores = recognizer->Score(coil.test[i++ % coil.test.size()]);
    benchmark::DoNotOptimize(scores);
  }
  state.counters["objects"] = recognizer->Labels().size();
}

BENCHMARK_CAPTURE(BM_Train, hs_histogram, std::string("hs_histogram"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Train, sift_match, std::string("sift_match"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ScoreOneCandidate, hs_histogram,
                  std::string("hs_histogram"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ScoreOneCandidate, sift_match, std::string("sift_match"))
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
