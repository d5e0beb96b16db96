// objrec recognize: names the objects of images and RGB-D frames with every
// recognizer and the fusion (pipeline/recognition.h): the models stored in
// a gallery (--gallery, trained with objrec train), or, for experiments,
// trained first on a dataset (--train).

#include <cstdio>
#include <optional>

#include "objrec/cli/bag_input.h"
#include "objrec/cli/commands.h"
#include "objrec/cli/options.h"
#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/thread_pool.h"
#include "objrec/io/annotate.h"
#include "objrec/io/dataset.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/image_io.h"
#include "objrec/io/output.h"
#include "objrec/io/result_json.h"
#include "objrec/pipeline/learning.h"
#include "objrec/pipeline/recognition.h"
#include "objrec/pipeline/recognition_model.h"

namespace objrec::cli {
namespace {

struct RecognizeArgs {
  std::vector<std::string> recognizers;
  std::string train;
  std::string gallery;
  InputArgs inputs;
  BagArgs bag;
  std::string json_path;
  std::string annotate_dir;
  std::optional<double> threshold;
  std::string method;  // Set from the options' default.
  RecognitionOptions options;
  DatasetOptions dataset_options;
};

// One line per candidate: id, name (or unknown), confidence, the runner-up
// hypotheses and the centroid.
void PrintResult(const InputResult& result) {
  if (result.status != "ok") {
    std::printf("%s: error: %s\n", result.input.c_str(), result.error.c_str());
    return;
  }
  if (result.is_scene)
    std::printf("%s: %zu candidates (segment %.0f ms, recognize %.0f ms)\n",
                result.input.c_str(), result.candidates.size(),
                result.segment_ms, result.recognize_ms);
  for (const CandidateResult& c : result.candidates) {
    std::string line = result.is_scene ? "  " + std::to_string(c.id) + "  "
                                       : result.input + ": ";
    char text[64];
    std::snprintf(text, sizeof text, " %.3f", c.confidence);
    line += (c.label ? *c.label : "unknown") + text;
    for (size_t i = c.label ? 1 : 0; i < c.ranking.size() && i < 3; ++i) {
      std::snprintf(text, sizeof text, " %.3f", c.ranking[i].confidence);
      line += (i == (c.label ? 1u : 0u) ? "   (" : ", ") + c.ranking[i].object +
              text;
      if (i + 1 == c.ranking.size() || i == 2) line += ")";
    }
    if (c.centroid_m) {
      std::snprintf(text, sizeof text, "   centroid %.3f %.3f %.3f m",
                    c.centroid_m->x(), c.centroid_m->y(), c.centroid_m->z());
      line += text;
    }
    std::printf("%s\n", line.c_str());
  }
}

void Run(RecognizeArgs& args, const GlobalOptions& global) {
  FinishSegmentationOptions(args.options.input.segmentation, args.method);
  args.options.threshold = args.threshold;
  args.options.Check();
  const std::vector<Input> inputs =
      InputsOrBag("recognize", args.inputs, args.bag);
  if (!args.annotate_dir.empty()) CreateOutputFolder(args.annotate_dir);
  if (args.gallery.empty() == args.train.empty())
    throw Error("recognize: give exactly one of --gallery and --train");
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  ThreadPool pool(global.threads);
  RecognitionModel model;
  if (!args.gallery.empty()) {
    if (!args.recognizers.empty())
      throw Error(
          "recognize: --recognizer goes with --train; a gallery's "
          "recognizers are chosen by objrec train");
    const Gallery gallery =
        Gallery::Open(args.gallery, Gallery::Mode::kReadOnly);
    model = LoadGalleryModel(gallery, registry);
  } else {
    RecognitionTrainingOptions training;
    if (!args.recognizers.empty()) training.recognizers = args.recognizers;
    // Fail on a bad spec before any data is read.
    for (const std::string& spec : training.recognizers) registry.Create(spec);
    const Dataset dataset = ReadDataset(args.train, args.dataset_options);
    const std::vector<View> views =
        LoadViews(dataset, args.options.input, &pool);
    model = RecognitionModel::Train(views, training, registry,
                                    {&pool, global.seed});
    std::printf(
        "trained %zu recognizers and the fusion on %zu views of %d "
        "objects\n",
        model.num_recognizers(), views.size(), model.labels().size());
  }

  const Recognition recognition(model, args.options);
  bool failed = false;
  const std::vector<InputResult> results = recognition.RecognizeAll(
      inputs, &pool, [&](const InputResult& result, const cv::Mat& color) {
        PrintResult(result);
        failed = failed || result.status != "ok";
        if (args.annotate_dir.empty() || result.status != "ok") return;
        WriteImage(args.annotate_dir + "/" + FrameStem(result.input) + ".png",
                   DrawRecognition(color, result.candidates));
      });
  if (!args.json_path.empty())
    WriteRecognitionResults(args.json_path, results, recognition.threshold());
  if (failed) throw Error("some inputs could not be recognized (see above)");
}

}  // namespace

void AddRecognizeCommand(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<RecognizeArgs>();
  args->method =
      SegmentationMethodName(args->options.input.segmentation.method);
  std::string names;
  for (const std::string& name : DefaultRecognizerRegistry().Names())
    names += (names.empty() ? "" : ", ") + name;
  auto* command = app.add_subcommand(
      "recognize",
      "name the objects of images and RGB-D frames with every recognizer and "
      "the learned fusion");
  command
      ->add_option("--recognizer", args->recognizers,
                   "recognizer spec NAME[:key=value,...] (one of " + names +
                       "); repeat for several (default: " +
                       DefaultRecognizerSpecsText() +
                       ", with grey NBNN too when every view is grey)")
      ->allow_extra_args(false);
  command->add_option("--gallery", args->gallery,
                      "recognize with the models stored in this gallery "
                      "(objrec train)");
  command->add_option("--train", args->train,
                      "instead of a gallery, train on this dataset first "
                      "(labels.csv or <label>__<view>.png files; for "
                      "experiments)");
  AddInputOptions(command, args->inputs,
                  "images, frame folders or PCD files to recognize");
  AddBagOptions(command, args->bag);
  command->add_option("--json", args->json_path,
                      "write the results as JSON to this file "
                      "(docs/formats.md)");
  command->add_option("--annotate", args->annotate_dir,
                      "write each input's image with masks, names and "
                      "confidences to this folder");
  command
      ->add_option("--top", args->options.top,
                   "hypotheses per candidate, and objects per recognizer, in "
                   "the JSON (0 = all)")
      ->capture_default_str();
  command->add_option("--threshold", args->threshold,
                      "reject hypotheses below this confidence (default: the "
                      "fusion's, 0.02 unless calibrated)");
  command->add_flag("--allow-paths-outside",
                    args->dataset_options.allow_paths_outside,
                    "let labels.csv name images outside the dataset folder");
  const std::string group = "Views";
  ViewLoadOptions& load = args->options.input;
  AddCropOptions(command, load.crop, group);
  command
      ->add_option("--log_every_views", load.log_every_views,
                   "log training progress every this many views (0 = never)")
      ->capture_default_str()
      ->group(group);
  AddSegmentationOptions(command, load.segmentation, args->method);
  command->callback([args, &global] {
    ApplyGlobalOptions(global);
    Run(*args, global);
  });
}

}  // namespace objrec::cli
