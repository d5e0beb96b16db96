// objrec recognize --recognizer NAME --train DATASET INPUT...: trains one
// recognizer on a dataset and ranks the known objects for every input.

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "objrec/cli/commands.h"
#include "objrec/cli/options.h"
#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/thread_pool.h"
#include "objrec/io/dataset.h"
#include "objrec/pipeline/views.h"
#include "objrec/recognizers/registry.h"

namespace objrec::cli {
namespace {

struct RecognizeArgs {
  std::string recognizer;
  std::string train;
  std::vector<std::string> inputs;
  std::string json_path;
  int top = 5;
  std::string method = "split";
  ViewLoadOptions load;
};

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

template <typename Matrix>
nlohmann::ordered_json Rows(const Matrix& m) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (int r = 0; r < m.rows(); ++r) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

// The JSON entry of one scored candidate (see docs/recognizers.md).
nlohmann::ordered_json Entry(const std::string& input,
                             const InputCandidates& in,
                             const Candidate& candidate, const Scores& scores,
                             const LabelSet& labels, int top) {
  nlohmann::ordered_json entry = {{"input", input}};
  if (in.is_scene) entry["candidate"] = candidate.id;
  entry["status"] = scores.StatusName();
  const ObjectId named = scores.Named();
  entry["named"] = named >= 0 ? nlohmann::ordered_json(labels.Label(named))
                              : nlohmann::ordered_json(nullptr);
  entry["higher_is_better"] = scores.HigherIsBetter();
  nlohmann::ordered_json ranking = nlohmann::ordered_json::array();
  const std::vector<ObjectId> order = scores.Ranking();
  for (size_t i = 0; i < order.size() && (top == 0 || int(i) < top); ++i)
    ranking.push_back({{"object", labels.Label(order[i])},
                       {"score", scores.values[order[i]]}});
  entry["ranking"] = ranking;
  if (!order.empty()) {
    for (const ObjectPose& pose : scores.poses) {
      if (pose.object != order[0]) continue;
      nlohmann::ordered_json pj = {{"object", labels.Label(pose.object)},
                                   {"inliers", pose.inliers}};
      if (pose.camera_from_object)
        pj["camera_from_object"] = Rows(pose.camera_from_object->matrix());
      if (pose.image_from_model)
        pj["image_from_model"] = Rows(*pose.image_from_model);
      entry["pose"] = pj;
    }
  }
  return entry;
}

void Run(RecognizeArgs& args, const GlobalOptions& global) {
  if (args.top < 0) throw Error("--top must be >= 0");
  FinishSegmentationOptions(args.load.segmentation, args.method);
  args.load.Check();
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  std::unique_ptr<Recognizer> recognizer = registry.Create(args.recognizer);

  auto start = std::chrono::steady_clock::now();
  const Dataset dataset = ReadDataset(args.train);
  const std::vector<View> views = LoadViews(dataset, args.load);
  OBJREC_LOG_INFO("loaded {} views of {} objects in {:.2f} s", views.size(),
                  dataset.Labels().size(), SecondsSince(start));
  start = std::chrono::steady_clock::now();
  ThreadPool pool(global.threads);
  recognizer->Train(views, {&pool, global.seed});
  std::printf("trained %s on %zu views of %d objects in %.2f s\n",
              recognizer->Name().c_str(), views.size(),
              recognizer->Labels().size(), SecondsSince(start));

  const LabelSet& labels = recognizer->Labels();
  nlohmann::ordered_json entries = nlohmann::ordered_json::array();
  size_t scored = 0;
  double score_seconds = 0;
  for (const std::string& input : args.inputs) {
    const InputCandidates in = CandidatesOf(input, args.load);
    start = std::chrono::steady_clock::now();
    const std::vector<Scores> all =
        ScoreCandidates(*recognizer, in.candidates, &pool);
    score_seconds += SecondsSince(start);
    scored += in.candidates.size();
    if (in.candidates.empty())
      std::printf("%s: no candidates\n", input.c_str());
    for (size_t i = 0; i < in.candidates.size(); ++i) {
      const Scores& scores = all[i];
      std::string line = input;
      if (in.is_scene)
        line += " [candidate " + std::to_string(in.candidates[i].id) + "]";
      line += ":";
      if (!scores.AnyValid()) {
        line += " " + scores.StatusName();
      } else {
        const std::vector<ObjectId> order = scores.Ranking();
        const size_t shown = args.top == 0 ? order.size() : args.top;
        for (size_t k = 0; k < order.size() && k < shown; ++k) {
          char text[64];
          std::snprintf(text, sizeof text, " %.4g", scores.values[order[k]]);
          line += " " + labels.Label(order[k]) + text;
        }
      }
      std::printf("%s\n", line.c_str());
      entries.push_back(
          Entry(input, in, in.candidates[i], scores, labels, args.top));
    }
  }
  if (scored)
    OBJREC_LOG_INFO(
        "scored {} candidates in {:.2f} s ({:.2f} ms each, {} threads)", scored,
        score_seconds, 1000 * score_seconds / scored, pool.NumThreads());
  if (!args.json_path.empty()) {
    std::ofstream out(args.json_path);
    if (!out) throw Error(args.json_path + ": cannot write the JSON output");
    out << entries.dump(2) << "\n";
    if (!out) throw Error(args.json_path + ": cannot write the JSON output");
  }
}

}  // namespace

void AddRecognizeCommand(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<RecognizeArgs>();
  args->method = SegmentationMethodName(args->load.segmentation.method);
  std::string names;
  for (const std::string& name : DefaultRecognizerRegistry().Names())
    names += (names.empty() ? "" : ", ") + name;
  auto* command = app.add_subcommand(
      "recognize",
      "train a recognizer on a dataset, then rank the known objects for "
      "images and RGB-D frames");
  command
      ->add_option("--recognizer", args->recognizer,
                   "NAME[:key=value,...], NAME one of " + names)
      ->required();
  command
      ->add_option("--train", args->train,
                   "dataset folder (labels.csv or <label>__<view>.png files)")
      ->required();
  command
      ->add_option("INPUT", args->inputs,
                   "images, frame folders or PCD files to recognize")
      ->required();
  command->add_option(
      "--json", args->json_path,
      "write one entry per input candidate as JSON to this file");
  command
      ->add_option("--top", args->top,
                   "objects per ranking, printed and in the JSON (0 = all)")
      ->capture_default_str();
  const std::string group = "Views";
  command
      ->add_option("--mask_threshold", args->load.crop.mask_threshold,
                   "images without a mask file: object where max(B,G,R) > this")
      ->capture_default_str()
      ->group(group);
  command
      ->add_option("--clean_up_radius_px", args->load.crop.clean_up_radius_px,
                   "images: radius of the mask's opening and closing")
      ->capture_default_str()
      ->group(group);
  command
      ->add_flag("--whole_image", args->load.crop.whole_image,
                 "images: the whole image is the object")
      ->group(group);
  command
      ->add_option("--log_every_views", args->load.log_every_views,
                   "log training progress every this many views (0 = never)")
      ->capture_default_str()
      ->group(group);
  AddSegmentationOptions(command, args->load.segmentation, args->method);
  command->callback([args, &global] {
    ApplyGlobalOptions(global);
    Run(*args, global);
  });
}

}  // namespace objrec::cli
