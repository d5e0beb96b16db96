// objrec demo: the main job on built-in data. For now: render synthetic
// scenes, cut the objects out of them in 3-D and report what was found
// against the ground truth.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

#include "objrec/cli/commands.h"
#include "objrec/cli/synth_writer.h"
#include "objrec/core/error.h"
#include "objrec/eval/segmentation_eval.h"
#include "objrec/io/annotate.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/image_io.h"
#include "objrec/segmentation/segmenter.h"

namespace objrec::cli {
namespace {

void RunDemo(const std::string& out, uint64_t seed) {
  SynthDatasetOptions options;
  options.scenes = 3;
  options.objects = 5;
  options.views = 2;
  options.seed = seed;
  options.color_scale = 2.0;  // A high-resolution colour camera, as in paper B.
  std::printf(
      "1. rendering %d synthetic tabletop scenes with %d objects (seed %llu)\n",
      options.scenes, options.objects, static_cast<unsigned long long>(seed));
  const SynthDatasetSummary data = WriteSynthDataset(out + "/data", options);
  for (const ObjectModel& m : data.catalog) {
    std::printf("   %-24s %-8s %.0f x %.0f x %.0f mm, %s\n", m.label.c_str(),
                ShapeName(m.shape).c_str(), 1000 * m.size_m.x(),
                1000 * m.size_m.y(), 1000 * m.size_m.z(),
                TextureStyleName(m.texture_style).c_str());
  }

  std::printf(
      "2. cutting objects out in 3-D (support plane + clusters, masks "
      "projected into\n"
      "   the 1280x960 colour camera)\n");
  const Segmenter segmenter;
  SegmentationCounts total;
  std::filesystem::create_directories(out + "/annotated");
  for (size_t s = 0; s < data.scene_dirs.size(); ++s) {
    const Frame frame = ReadFrame(data.scene_dirs[s]);
    const SegmentationResult result = segmenter.Segment(frame);
    const SegmentationTruth truth = SyntheticTruth(frame);
    const SegmentationCounts counts =
        CompareSegmentation(result.labels, truth.parts, truth.valid);
    total += counts;
    std::printf(
        "   %s: %zu objects in view, %zu candidates, %d matched (IoU >= 0.5), "
        "%.0f ms\n",
        std::filesystem::path(data.scene_dirs[s]).filename().c_str(),
        data.scene_objects[s].size(), result.candidates.size(), counts.matched,
        result.time_ms);
    for (const Candidate& c : result.candidates) {
      // The ground-truth object under most of the candidate's pixels.
      std::map<int, int> votes;
      for (int v = 0; v < result.labels.rows; ++v)
        for (int u = 0; u < result.labels.cols; ++u)
          if (result.labels.at<int>(v, u) == c.id + 1)
            votes[frame.labels.at<int>(v, u)]++;
      const auto best = std::max_element(
          votes.begin(), votes.end(),
          [](auto& a, auto& b) { return a.second < b.second; });
      const int index = best == votes.end() ? -1 : best->first - 2;
      const std::string truth =
          index >= 0 && index < int(data.scene_objects[s].size())
              ? data.scene_objects[s][index].label
              : "table or background";
      std::printf(
          "     candidate %d: %-20s %6d mask px, centroid %6.3f %6.3f %6.3f m, "
          "extent %3.0f x %3.0f x %3.0f mm\n",
          c.id, truth.c_str(), c.MaskArea(), c.centroid->x(), c.centroid->y(),
          c.centroid->z(), 1000 * (*c.extent)[0], 1000 * (*c.extent)[1],
          1000 * (*c.extent)[2]);
    }
    WriteImage(
        out + "/annotated/" +
            std::filesystem::path(data.scene_dirs[s]).filename().string() +
            ".png",
        DrawCandidates(frame.color, result.candidates));
  }
  std::printf(
      "3. segmentation over all scenes: precision %.3f, recall %.3f, F1 %.3f, "
      "mean IoU %.3f\n",
      total.Precision(), total.Recall(), total.F1(), total.MeanIou());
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
    RunDemo(*out, global.seed);
  });
}

}  // namespace objrec::cli
