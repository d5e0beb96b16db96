// The `shape` recognizer: training on N segmented synthetic views and
// scoring one candidate, for each global descriptor.

#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "objrec/recognizers/shape_recognizer.h"
#include "objrec/segmentation/segmenter.h"
#include "objrec/synth/object_model.h"
#include "objrec/synth/render.h"
#include "objrec/synth/scene.h"

namespace {

using objrec::GlobalDescriptorType;

struct Data {
  // 30 views: 10 of each of a box, a cylinder and a sphere (same colour).
  std::vector<objrec::View> views;
  // A typical candidate (one object at 0.7 to 1.1 m in a 640 x 480 depth
  // image) and a dense one (1280 x 960 depth at 0.5 m).
  objrec::Candidate query;
  objrec::Candidate dense;
};

objrec::Candidate Largest(const objrec::RenderedScene& scene) {
  auto result = objrec::Segmenter().Segment(scene.frame);
  if (result.candidates.empty()) return {};
  return result.candidates.front();
}

const Data& GetData() {
  static const Data data = [] {
    const cv::Vec3b color(60, 120, 200);
    const std::vector<objrec::ObjectModel> catalog = {
        objrec::MakeBox("box", Eigen::Vector3d(0.10, 0.08, 0.12), color),
        objrec::MakeCylinder("cylinder", 0.09, 0.12, color),
        objrec::MakeSphere("sphere", 0.11, color)};
    Data out;
    for (uint64_t seed = 1; seed <= 10; ++seed) {
      for (int model = 0; model < 3; ++model) {
        objrec::View view;
        view.candidate =
            Largest(objrec::RenderTrainingView(catalog, model, seed));
        view.label = catalog[model].label;
        out.views.push_back(std::move(view));
      }
    }
    out.query = Largest(objrec::RenderTrainingView(catalog, 0, 1000));
    objrec::SceneOptions dense_options;
    dense_options.depth_camera = objrec::KinectDepthCamera().Scaled(2.0);
    dense_options.min_camera_distance_m = 0.5;
    dense_options.max_camera_distance_m = 0.5;
    out.dense =
        Largest(objrec::RenderTrainingView(catalog, 0, 1000, dense_options));
    return out;
  }();
  return data;
}

objrec::ShapeRecognizerOptions Options(GlobalDescriptorType type) {
  objrec::ShapeRecognizerOptions options;
  options.descriptor.type = type;
  return options;
}

void BM_Train(benchmark::State& state, GlobalDescriptorType type) {
  const std::vector<objrec::View> views(
      GetData().views.begin(), GetData().views.begin() + state.range(0));
  int descriptors = 0;
  for (auto _ : state) {
    objrec::ShapeRecognizer recognizer(Options(type));
    recognizer.Train(views);
    descriptors = recognizer.NumDescriptors();
  }
  state.counters["views"] = static_cast<double>(views.size());
  state.counters["descriptors"] = descriptors;
}

void BM_Score(benchmark::State& state, GlobalDescriptorType type, bool dense) {
  objrec::ShapeRecognizer recognizer(Options(type));
  recognizer.Train(GetData().views);
  const objrec::Candidate& candidate =
      dense ? GetData().dense : GetData().query;
  for (auto _ : state) {
    benchmark::DoNotOptimize(recognizer.Score(candidate));
  }
  state.counters["points"] = static_cast<double>(candidate.points.size());
  state.counters["trained_views"] = static_cast<double>(GetData().views.size());
}

BENCHMARK_CAPTURE(BM_Train, vfh, GlobalDescriptorType::kVfh)
    ->Arg(12)
    ->Arg(30)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Train, cvfh, GlobalDescriptorType::kCvfh)
    ->Arg(12)
    ->Arg(30)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Train, ourcvfh, GlobalDescriptorType::kOurCvfh)
    ->Arg(12)
    ->Arg(30)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Score, vfh, GlobalDescriptorType::kVfh, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Score, cvfh, GlobalDescriptorType::kCvfh, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Score, ourcvfh, GlobalDescriptorType::kOurCvfh, false)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Score, vfh_dense, GlobalDescriptorType::kVfh, true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Score, cvfh_dense, GlobalDescriptorType::kCvfh, true)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Score, ourcvfh_dense, GlobalDescriptorType::kOurCvfh, true)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
