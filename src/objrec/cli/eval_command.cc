// objrec eval ...: the evaluation protocols.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "objrec/cli/commands.h"
#include "objrec/cli/options.h"
#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/thread_pool.h"
#include "objrec/eval/segmentation_eval.h"
#include "objrec/eval/views_eval.h"
#include "objrec/io/dataset.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/image_io.h"
#include "objrec/io/output.h"
#include "objrec/pipeline/views.h"
#include "objrec/recognizers/registry.h"
#include "objrec/segmentation/segmenter.h"

namespace fs = std::filesystem;

namespace objrec::cli {
namespace {

struct EvalSegmentArgs {
  std::string dataset;
  std::string method;
  SegmentationOptions options;
  std::string out_dir;
  std::string annotate_dir;
};

// What became of the ground-truth segments of one frame, at both levels.
struct SceneOutcomes {
  std::string frame;
  std::string category;
  std::vector<SegmentOutcome> objects, parts;
};

// "3 5" for the segments of `outcomes` with `status`, "-" for none.
std::string SegmentsWith(const std::vector<SegmentOutcome>& outcomes,
                         SegmentStatus status) {
  std::string out;
  for (const SegmentOutcome& o : outcomes)
    if (o.status == status)
      out += (out.empty() ? "" : " ") + std::to_string(o.segment);
  return out.empty() ? "-" : out;
}

bool AllFound(const std::vector<SegmentOutcome>& outcomes) {
  for (const SegmentOutcome& o : outcomes)
    if (o.status != SegmentStatus::kFound) return false;
  return true;
}

// The image to draw a frame's annotation on, in the depth grid.
cv::Mat AnnotationBase(const Frame& frame) {
  if (frame.color.size() == frame.labels.size() &&
      frame.color.type() == CV_8UC3)
    return frame.color;
  cv::Mat grey;
  frame.DepthMetres().convertTo(grey, CV_8UC1, 60.0);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// Frames of an evaluation data set: the PCD files of a folder (mOSD's label
// scheme) or its frame folders (objrec's synthetic scenes).
std::vector<std::string> ListEvalFrames(const std::string& dir, bool& mosd) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) throw Error(dir + ": not a folder");
  std::vector<std::string> pcds, folders;
  fs::directory_iterator it(dir, error);
  for (; !error && it != fs::directory_iterator(); it.increment(error)) {
    const fs::directory_entry& entry = *it;
    std::error_code entry_error;
    if (entry.path().extension() == ".pcd")
      pcds.push_back(entry.path().string());
    if (entry.is_directory(entry_error) &&
        fs::exists(entry.path() / "camera.json", entry_error))
      folders.push_back(entry.path().string());
  }
  if (error)
    throw Error(dir + ": cannot list the folder (" + error.message() + ")");
  mosd = !pcds.empty();
  auto& frames = mosd ? pcds : folders;
  if (frames.empty())
    throw Error(
        dir +
        ": no PCD files and no frame folders (with camera.json) to evaluate");
  std::sort(frames.begin(), frames.end(), NaturalLess);  // test2 before test10
  return frames;
}

void RunEvalSegment(EvalSegmentArgs& args, const GlobalOptions& global) {
  FinishSegmentationOptions(args.options, args.method);
  const Segmenter segmenter(args.options);
  // Refuse an output folder that cannot be made before any work is done.
  if (!args.out_dir.empty()) CreateOutputFolder(args.out_dir);
  if (!args.annotate_dir.empty()) CreateOutputFolder(args.annotate_dir);
  bool mosd = false;
  const std::vector<std::string> frames = ListEvalFrames(args.dataset, mosd);
  OBJREC_LOG_INFO("evaluating {} on {} frames of {}", args.method,
                  frames.size(), args.dataset);

  // (category, level) -> counts; "all" collects every frame.
  std::map<std::pair<std::string, std::string>, SegmentationCounts> table;
  std::vector<std::string> categories;
  std::vector<SceneOutcomes> scenes(frames.size());
  std::mutex mutex;
  ThreadPool pool(global.threads);
  int done = 0;
  pool.ParallelFor(static_cast<int>(frames.size()), [&](int i) {
    const Frame frame = ReadFrame(frames[i]);
    const auto start = std::chrono::steady_clock::now();
    const SegmentationResult result = segmenter.Segment(frame);
    const double ms = std::chrono::duration<double, std::milli>(
                          std::chrono::steady_clock::now() - start)
                          .count();
    const SegmentationTruth truth =
        mosd ? MosdTruth(frame) : SyntheticTruth(frame);
    const SegmentationComparison part_detail =
        CompareSegmentationInDetail(result.labels, truth.parts, truth.valid);
    const SegmentationComparison object_detail =
        CompareSegmentationInDetail(result.labels, truth.objects, truth.valid);
    SegmentationCounts parts = part_detail.counts;
    SegmentationCounts objects = object_detail.counts;
    parts.time_ms = objects.time_ms = ms;
    const std::string category = mosd ? MosdCategory(frames[i]) : "synthetic";
    scenes[i] = {frames[i], category, object_detail.outcomes,
                 part_detail.outcomes};
    if (!args.annotate_dir.empty() &&
        !(AllFound(object_detail.outcomes) && AllFound(part_detail.outcomes)))
      WriteImage(args.annotate_dir + "/" + FrameStem(frames[i]) + ".png",
                 AnnotateSegmentation(AnnotationBase(frame), result.labels,
                                      truth.objects, object_detail.outcomes));
    std::lock_guard<std::mutex> lock(mutex);
    if (std::find(categories.begin(), categories.end(), category) ==
        categories.end())
      categories.push_back(category);
    for (const std::string& c : {category, std::string("all")}) {
      table[{c, "part"}] += parts;
      table[{c, "object"}] += objects;
    }
    ++done;
    OBJREC_LOG_DEBUG(
        "{}/{} {}: {} segments, {} candidates, {} matched, F1 {:.3f}", done,
        frames.size(), frames[i], parts.segments, parts.candidates,
        parts.matched, parts.F1());
    if (done % 10 == 0) OBJREC_LOG_INFO("{}/{} frames", done, frames.size());
  });
  std::sort(categories.begin(), categories.end(),
            [&](const auto& a, const auto& b) {
              return MosdCategoryOrder(a) < MosdCategoryOrder(b);
            });
  categories.push_back("all");

  std::printf("method %s on %s (%zu frames, IoU >= 0.5)\n", args.method.c_str(),
              args.dataset.c_str(), frames.size());
  std::printf("%-10s %-6s %6s %5s %5s %6s %6s %6s %6s %5s %5s %9s\n",
              "category", "level", "frames", "segs", "cands", "P", "R", "F1",
              "mIoU", "over", "under", "ms/frame");
  nlohmann::json rows = nlohmann::json::array();
  std::string csv =
      "method,category,level,frames,segments,candidates,matched,precision,"
      "recall,"
      "f1,mean_iou,over_segmented,under_segmented,ms_per_frame\n";
  for (const std::string& level : {"part", "object"}) {
    for (const std::string& category : categories) {
      const SegmentationCounts& c = table[{category, level}];
      const double ms = c.frames ? c.time_ms / c.frames : 0.0;
      std::printf(
          "%-10s %-6s %6d %5d %5d %6.3f %6.3f %6.3f %6.3f %5d %5d %9.1f\n",
          category.c_str(), level.c_str(), c.frames, c.segments, c.candidates,
          c.Precision(), c.Recall(), c.F1(), c.MeanIou(), c.over_segmented,
          c.under_segmented, ms);
      rows.push_back({{"method", args.method},
                      {"category", category},
                      {"level", level},
                      {"frames", c.frames},
                      {"segments", c.segments},
                      {"candidates", c.candidates},
                      {"matched", c.matched},
                      {"precision", c.Precision()},
                      {"recall", c.Recall()},
                      {"f1", c.F1()},
                      {"mean_iou", c.MeanIou()},
                      {"over_segmented", c.over_segmented},
                      {"under_segmented", c.under_segmented},
                      {"ms_per_frame", ms}});
      char line[512];
      std::snprintf(line, sizeof line,
                    "%s,%s,%s,%d,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%d,%d,%.2f\n",
                    args.method.c_str(), category.c_str(), level.c_str(),
                    c.frames, c.segments, c.candidates, c.matched,
                    c.Precision(), c.Recall(), c.F1(), c.MeanIou(),
                    c.over_segmented, c.under_segmented, ms);
      csv += line;
    }
  }
  // Per scene: which ground-truth objects (and parts) were merged, split or
  // missed.
  std::string scene_csv =
      "method,frame,category,level,segment,status,best_iou,others\n";
  nlohmann::json scene_rows = nlohmann::json::array();
  std::printf(
      "\nscenes with objects not found (object level: merged | split "
      "| missed):\n");
  int failing = 0;
  for (const SceneOutcomes& scene : scenes) {
    nlohmann::json levels;
    for (const auto& [level, outcomes] :
         {std::pair<std::string, const std::vector<SegmentOutcome>*>{
              "object", &scene.objects},
          {"part", &scene.parts}}) {
      nlohmann::json list = nlohmann::json::array();
      for (const SegmentOutcome& o : *outcomes) {
        std::string others;
        for (int x : o.others)
          others += (others.empty() ? "" : " ") + std::to_string(x);
        char line[512];
        std::snprintf(line, sizeof line, "%s,%s,%s,%s,%d,%s,%.4f,%s\n",
                      args.method.c_str(), FrameStem(scene.frame).c_str(),
                      scene.category.c_str(), level.c_str(), o.segment,
                      SegmentStatusName(o.status), o.best_iou, others.c_str());
        scene_csv += line;
        list.push_back({{"segment", o.segment},
                        {"status", SegmentStatusName(o.status)},
                        {"best_iou", o.best_iou},
                        {"others", o.others}});
      }
      levels[level] = list;
    }
    scene_rows.push_back({{"frame", FrameStem(scene.frame)},
                          {"category", scene.category},
                          {"segments", levels}});
    if (!AllFound(scene.objects)) {
      ++failing;
      std::printf("  %-12s %-10s %s | %s | %s\n",
                  FrameStem(scene.frame).c_str(), scene.category.c_str(),
                  SegmentsWith(scene.objects, SegmentStatus::kMerged).c_str(),
                  SegmentsWith(scene.objects, SegmentStatus::kSplit).c_str(),
                  SegmentsWith(scene.objects, SegmentStatus::kMissed).c_str());
    }
  }
  std::printf("  %d of %zu scenes\n", failing, scenes.size());
  if (!args.out_dir.empty()) {
    const std::string base = args.out_dir + "/segment_" + args.method;
    WriteOutputFile(base + ".csv", csv);
    WriteOutputFile(base + "_scenes.csv", scene_csv);
    WriteOutputFile(base + ".json",
                    JsonText(nlohmann::json{{"dataset", args.dataset},
                                            {"method", args.method},
                                            {"rows", rows},
                                            {"scenes", scene_rows}}));
    std::printf("wrote %s.csv, %s_scenes.csv and %s.json\n", base.c_str(),
                base.c_str(), base.c_str());
  }
  if (!args.annotate_dir.empty())
    std::printf("wrote the annotated scenes with a segment not found to %s\n",
                args.annotate_dir.c_str());
}

struct EvalViewsArgs {
  std::string dataset;
  std::vector<int> train_views = {1, 2, 4, 8};
  std::vector<std::string> fixed_views;
  int runs = 5;
  std::optional<uint64_t> seed;
  std::vector<std::string> recognizers;
  bool rotate = false;
  bool grey = false;
  std::string out_dir;
  CropOptions crop;
  DatasetOptions dataset_options;
};

void RunEvalViews(EvalViewsArgs& args, const GlobalOptions& global) {
  args.crop.Check();
  ViewsProtocolOptions options;
  options.train_views = args.train_views;
  options.fixed_views = args.fixed_views;
  options.runs = args.runs;
  options.seed = args.seed.value_or(global.seed);
  options.rotate = args.rotate;
  options.Check();
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  // Fail on a bad spec or output folder before the data set is read.
  for (const std::string& spec : args.recognizers) registry.Create(spec);
  if (!args.out_dir.empty()) CreateOutputFolder(args.out_dir);

  ThreadPool pool(global.threads);
  ViewLoadOptions load;
  load.crop = args.crop;
  const std::vector<View> views = LoadProtocolViews(
      args.dataset, args.dataset_options, load, args.grey, "", pool);

  const std::vector<ViewsEvalResult> results =
      RunViewsEval(views, registry, args.recognizers, options, pool);
  const std::vector<ViewsEvalSummary> summary = SummarizeViewsEval(results);

  std::printf("%s", ViewsEvalTable(summary).c_str());
  if (!args.out_dir.empty()) {
    WriteViewsEvalOutputs(
        args.out_dir, "views", results,
        ProtocolTitle(args.dataset, args.grey, !args.fixed_views.empty()));
    std::printf(
        "wrote %s/views.csv, views_runs.csv, views_top1.png, views_f1.png\n",
        args.out_dir.c_str());
  }
}

}  // namespace

void AddEvalCommand(CLI::App& app, const GlobalOptions& global) {
  auto* eval =
      app.add_subcommand("eval", "evaluation protocols on labelled data");
  eval->require_subcommand(1);

  auto args = std::make_shared<EvalSegmentArgs>();
  args->method = SegmentationMethodName(args->options.method);
  auto* segment =
      eval->add_subcommand("segment",
                           "score segmentation against per-pixel ground truth "
                           "(mOSD or synthetic scenes)");
  segment
      ->add_option(
          "--dataset", args->dataset,
          "folder of PCD files (mOSD labels) or of synthetic frame folders")
      ->required();
  segment->add_option("--out", args->out_dir,
                      "write segment_<method>.csv, _scenes.csv and .json here");
  segment->add_option(
      "--annotate", args->annotate_dir,
      "write the scenes with a segment not found as <frame>.png with the "
      "candidates drawn here");
  AddSegmentationOptions(segment, args->options, args->method);
  segment->callback([args, &global] {
    ApplyGlobalOptions(global);
    RunEvalSegment(*args, global);
  });

  auto views_args = std::make_shared<EvalViewsArgs>();
  auto* views = eval->add_subcommand("views",
                                     "paper B's few-views protocol: train on n "
                                     "views per object, test on the rest");
  views
      ->add_option(
          "--dataset", views_args->dataset,
          "folder of object images (COIL naming obj5__90.png or labels.csv)")
      ->required();
  auto* train_views =
      views
          ->add_option("--train-views", views_args->train_views,
                       "numbers of random training views per object")
          ->delimiter(',')
          ->capture_default_str();
  auto* fixed_views =
      views
          ->add_option(
              "--fixed-views", views_args->fixed_views,
              "train on exactly these view names of every object (one run)")
          ->delimiter(',');
  train_views->excludes(fixed_views);
  views
      ->add_option("--runs", views_args->runs,
                   "random draws per number of views")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  views->add_option("--seed", views_args->seed,
                    "seed of the draws (default: the global --seed)");
  views
      ->add_option("--recognizer", views_args->recognizers,
                   "recognizer spec NAME[:key=value,...]; repeat for several")
      ->required();
  views->add_flag("--rotate", views_args->rotate,
                  "also test on in-plane rotated copies (random angles) of the "
                  "test images");
  views->add_flag("--grey", views_args->grey, "turn every image grey first");
  views->add_flag("--allow-paths-outside",
                  views_args->dataset_options.allow_paths_outside,
                  "let labels.csv name files outside the dataset folder");
  views
      ->add_option("--mask_threshold", views_args->crop.mask_threshold,
                   "object = max(B,G,R) above this (images without mask files)")
      ->capture_default_str();
  views->add_option(
      "--out", views_args->out_dir,
      "write views.csv, views_runs.csv and views_{top1,f1}.png here");
  views->callback([views_args, &global] {
    ApplyGlobalOptions(global);
    RunEvalViews(*views_args, global);
  });

  AddEvalFusionCommand(eval, global);
}

}  // namespace objrec::cli
