// objrec demo: the main job on built-in data. Renders synthetic scenes and
// training views, learns the objects from the views it cuts out itself, then
// cuts the objects out of the scenes and names them with every recognizer,
// scored against the ground truth.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

#include "objrec/cli/commands.h"
#include "objrec/cli/synth_writer.h"
#include "objrec/core/error.h"
#include "objrec/core/thread_pool.h"
#include "objrec/eval/segmentation_eval.h"
#include "objrec/io/annotate.h"
#include "objrec/io/dataset.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/image_io.h"
#include "objrec/pipeline/views.h"
#include "objrec/recognizers/registry.h"
#include "objrec/segmentation/segmenter.h"

namespace objrec::cli {
namespace {

// The ground-truth object under most of a candidate's depth pixels (index
// into the scene's objects), or -1 for the table or background.
int TrueObject(const SegmentationResult& result, const Frame& frame,
               const Candidate& c, int num_objects) {
  std::map<int, int> votes;
  for (int v = 0; v < result.labels.rows; ++v)
    for (int u = 0; u < result.labels.cols; ++u)
      if (result.labels.at<int>(v, u) == c.id + 1)
        votes[frame.labels.at<int>(v, u)]++;
  const auto best =
      std::max_element(votes.begin(), votes.end(),
                       [](auto& a, auto& b) { return a.second < b.second; });
  const int index = best == votes.end() ? -1 : best->first - 2;
  return index >= 0 && index < num_objects ? index : -1;
}

void RunDemo(const std::string& out, const GlobalOptions& global) {
  SynthDatasetOptions options;
  options.scenes = 3;
  options.objects = 5;
  options.views = 2;
  options.seed = global.seed;
  options.color_scale = 2.0;  // A high-resolution colour camera, as in paper B.
  std::printf(
      "1. rendering %d synthetic tabletop scenes with %d objects, and %d "
      "training\n"
      "   views per object (seed %llu)\n",
      options.scenes, options.objects, options.views,
      static_cast<unsigned long long>(options.seed));
  const SynthDatasetSummary data = WriteSynthDataset(out + "/data", options);
  for (const ObjectModel& m : data.catalog) {
    std::printf("   %-24s %-8s %.0f x %.0f x %.0f mm, %s\n", m.label.c_str(),
                ShapeName(m.shape).c_str(), 1000 * m.size_m.x(),
                1000 * m.size_m.y(), 1000 * m.size_m.z(),
                TextureStyleName(m.texture_style).c_str());
  }

  // Self-supervised learning: the robot cuts each training view's object out
  // itself; the only human input is the name (the view's label).
  std::printf(
      "2. learning: cutting the object out of each training view in 3-D and\n"
      "   training the recognizers on the named cut-outs\n");
  ViewLoadOptions view_options;
  view_options.log_every_views = 0;
  const std::vector<View> views =
      LoadViews(ReadDataset(data.view_frames_dir), view_options);
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  ThreadPool pool(global.threads);
  std::vector<std::unique_ptr<Recognizer>> recognizers;
  for (const std::string& name : registry.Names()) {
    auto recognizer = registry.Create(name);
    const auto start = std::chrono::steady_clock::now();
    recognizer->Train(views, {&pool, global.seed});
    const double ms = std::chrono::duration<double, std::milli>(
                          std::chrono::steady_clock::now() - start)
                          .count();
    std::printf("   %-14s trained on %zu views of %d objects in %.0f ms\n",
                name.c_str(), views.size(), recognizer->Labels().size(), ms);
    recognizers.push_back(std::move(recognizer));
  }

  std::printf(
      "3. recognizing: cutting the objects out of each scene (masks projected "
      "into\n"
      "   the 1280x960 colour camera) and naming each candidate\n");
  const Segmenter segmenter;
  SegmentationCounts total;
  std::vector<int> correct(recognizers.size(), 0),
      scored(recognizers.size(), 0);
  int candidates_on_objects = 0;
  std::filesystem::create_directories(out + "/annotated");
  for (size_t s = 0; s < data.scene_dirs.size(); ++s) {
    const Frame frame = ReadFrame(data.scene_dirs[s]);
    const SegmentationResult result = segmenter.Segment(frame);
    const SegmentationTruth truth = SyntheticTruth(frame);
    const SegmentationCounts counts =
        CompareSegmentation(result.labels, truth.parts, truth.valid);
    total += counts;
    const std::string name =
        std::filesystem::path(data.scene_dirs[s]).filename().string();
    std::printf(
        "   %s: %zu objects in view, %zu candidates, %d matched (IoU >= 0.5), "
        "%.0f ms\n",
        name.c_str(), data.scene_objects[s].size(), result.candidates.size(),
        counts.matched, result.time_ms);
    std::vector<std::vector<Scores>> scores;
    for (const auto& recognizer : recognizers)
      scores.push_back(ScoreCandidates(*recognizer, result.candidates, &pool));
    std::vector<std::string> captions;
    for (const Candidate& c : result.candidates) {
      const int index = TrueObject(
          result, frame, c, static_cast<int>(data.scene_objects[s].size()));
      const std::string truth_label = index >= 0
                                          ? data.scene_objects[s][index].label
                                          : "table or background";
      candidates_on_objects += index >= 0;
      std::printf(
          "     candidate %d: %-20s %6d mask px, centroid %6.3f %6.3f %6.3f "
          "m\n",
          c.id, truth_label.c_str(), c.MaskArea(), c.centroid->x(),
          c.centroid->y(), c.centroid->z());
      std::string line = "       named";
      std::string caption;
      for (size_t r = 0; r < recognizers.size(); ++r) {
        const Scores& sc = scores[r][c.id];
        const ObjectId id = sc.Named();
        const std::string named = id >= 0 ? recognizers[r]->Labels().Label(id)
                                          : "(" + sc.StatusName() + ")";
        line += " " + recognizers[r]->Name() + ": " + named +
                (named == truth_label ? " ok" : "") +
                (r + 1 < recognizers.size() ? "," : "");
        if (index >= 0 && id >= 0) {
          scored[r]++;
          correct[r] += named == truth_label;
        }
        if (r == 0) caption = std::to_string(c.id) + " " + named;
      }
      std::printf("%s\n", line.c_str());
      captions.push_back(caption);
    }
    WriteImage(out + "/annotated/" + name + ".png",
               DrawCandidates(frame.color, result.candidates, captions));
  }
  std::printf(
      "4. results\n   segmentation over all scenes: precision %.3f, recall "
      "%.3f, "
      "F1 %.3f, mean IoU %.3f\n",
      total.Precision(), total.Recall(), total.F1(), total.MeanIou());
  for (size_t r = 0; r < recognizers.size(); ++r) {
    std::printf(
        "   %-14s named %d of %d object candidates correctly (%d named at "
        "all)\n",
        recognizers[r]->Name().c_str(), correct[r], candidates_on_objects,
        scored[r]);
  }
  std::printf(
      "demo finished: %zu objects, data in %s/data, annotated images in "
      "%s/annotated\n",
      data.catalog.size(), out.c_str(), out.c_str());
}

}  // namespace

void AddDemoCommand(CLI::App& app, const GlobalOptions& global) {
  auto out = std::make_shared<std::string>("objrec_demo");
  auto* command = app.add_subcommand("demo",
                                     "render built-in synthetic scenes and cut "
                                     "their objects out (no data needed)");
  command->add_option("--out", *out, "output folder")->capture_default_str();
  command->callback([out, &global] {
    ApplyGlobalOptions(global);
    RunDemo(*out, global);
  });
}

}  // namespace objrec::cli
