// objrec train --gallery FILE: trains every recognizer and the fusion on the
// gallery's views and stores them in it (pipeline/learning.h), learning only
// the new views where the models allow.

#include <cstdio>
#include <optional>
#include <string>

#include "objrec/cli/commands.h"
#include "objrec/cli/progress.h"
#include "objrec/core/error.h"
#include "objrec/core/thread_pool.h"
#include "objrec/io/output.h"
#include "objrec/io/text_file.h"
#include "objrec/pipeline/learning.h"
#include "objrec/pipeline/recognition_model.h"

namespace objrec::cli {
namespace {

struct TrainArgs {
  std::string gallery;
  std::vector<std::string> recognizers;
  std::string classifier;
  std::string features;
  std::optional<int> unknown_negatives;
  std::optional<int> failure_copies;
  std::optional<double> failure_probability;
  std::optional<int> failure_rank;
  std::optional<int> shortlist;
  std::optional<int> shortlist_each;
  std::optional<double> unknown_objects;
  std::optional<std::string> turned_views;
  std::string fusion_model;
  std::string save_fusion;
  bool own_fusion = false;
  bool full = false;
};

void Run(const TrainArgs& args, const GlobalOptions& global) {
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  for (const std::string& spec : args.recognizers) registry.Create(spec);
  // Parsed before the gallery is opened, so that a bad value touches nothing.
  std::optional<ClassifierOptions> classifier;
  if (!args.classifier.empty())
    classifier = ParseClassifierOptions(args.classifier);
  std::optional<FusionFeatures> features;
  if (!args.features.empty()) features = ParseFusionFeatures(args.features);
  std::optional<std::vector<uint8_t>> fusion_model;
  if (!args.fusion_model.empty())
    fusion_model = ReadBinaryFile(args.fusion_model);
  Gallery gallery = Gallery::Open(args.gallery, Gallery::Mode::kReadWrite);
  // What is not given is as the stored models were trained (else default).
  RecognitionTrainingOptions options = StoredTrainingOptions(gallery);
  if (!args.recognizers.empty()) options.recognizers = args.recognizers;
  if (classifier) options.fusion.classifier = *classifier;
  if (features) options.fusion.features = *features;
  if (args.unknown_negatives)
    options.fusion.unknown_negatives = *args.unknown_negatives;
  if (args.unknown_objects)
    options.stacking.unknown_objects = *args.unknown_objects;
  if (args.failure_copies) options.fusion.failure_copies = *args.failure_copies;
  if (args.failure_probability)
    options.fusion.failure_probability = *args.failure_probability;
  if (args.failure_rank) options.fusion.failure_rank = *args.failure_rank;
  if (args.shortlist) options.fusion.shortlist = *args.shortlist;
  if (args.shortlist_each) options.fusion.shortlist_each = *args.shortlist_each;
  if (args.turned_views)
    options.stacking.turned_views = ParseTurnedViews(*args.turned_views);
  if (fusion_model) options.fusion_model = std::move(fusion_model);
  // Asking how to learn a fusion is asking to learn one.
  if (args.own_fusion || classifier || features || args.unknown_negatives ||
      args.unknown_objects || args.failure_copies || args.failure_probability ||
      args.failure_rank || args.shortlist || args.shortlist_each)
    options.fusion_model.reset();
  options.Check();
  ThreadPool pool(global.threads);
  const GalleryTrainingReport report = TrainGallery(
      gallery, options, registry,
      TrainingContext(&pool, global.seed, TerminalProgress()), args.full);
  if (!args.save_fusion.empty()) {
    const std::vector<uint8_t> fusion = StoredFusion(gallery);
    WriteOutputFile(args.save_fusion, fusion);
    std::printf("wrote the fusion model %s\n", args.save_fusion.c_str());
  }
  if (report.num_new_views == 0 && report.incremental) {
    std::printf("%s: the models are up to date (revision %lld)\n",
                gallery.path().c_str(),
                static_cast<long long>(report.revision));
    return;
  }
  std::string recognizers;
  for (const std::string& spec : report.specs)
    recognizers += (recognizers.empty() ? "" : ", ") + spec;
  std::printf(
      "%s: %s training of %s and %s on %d views of %d objects "
      "(revision %lld)\n",
      gallery.path().c_str(), report.incremental ? "incremental" : "full",
      recognizers.c_str(),
      options.fusion_model ? "the given fusion" : "the fusion",
      report.num_views, report.num_objects,
      static_cast<long long>(report.revision));
  if (report.incremental)
    std::printf("  learned %d new views\n", report.num_new_views);
  else
    std::printf("  full because %s\n", report.full_reason.c_str());
  std::printf("  load %.2f s, train %.2f s, store %.2f s\n", report.load_s,
              report.train_s, report.store_s);
}

// An integer option of how the fusion is learned, which defaults to the
// stored models' value, else to `fallback`; its help says so.
CLI::Option* AddStoredInt(CLI::App* command, const std::string& name,
                          std::optional<int>& value, const std::string& help,
                          int fallback, int low, int high) {
  return command
      ->add_option(name, value,
                   help + " (default: the stored models', else " +
                       std::to_string(fallback) + ")")
      ->check(CLI::Range(low, high));
}

}  // namespace

void AddTrainCommand(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<TrainArgs>();
  auto* command = app.add_subcommand(
      "train",
      "train every recognizer and the fusion on a gallery's views and store "
      "them in it (incremental when only views were added)");
  command->add_option("--gallery", args->gallery, "the gallery file")
      ->required();
  command->add_option(
      "--recognizer", args->recognizers,
      "recognizer spec NAME[:key=value,...]; repeat for several (default: "
      "those of the stored models, else " +
          DefaultRecognizerSpecsText() +
          ", with grey NBNN too when every view is grey; those that cannot "
          "learn from the views are left out)");
  auto* classifier =
      command->add_option("--classifier", args->classifier,
                          "fusion classifier spec TYPE[:key=value,...], TYPE "
                          "svm, tree or mlp (svm:cost=0.3; docs/fusion.md) "
                          "(default: the stored models', else svm)");
  auto* features =
      command->add_option("--features", args->features,
                          "fusion features: object (works for any gallery, "
                          "allows incremental learning) or rank (paper A) "
                          "(default: the stored models', else object)");
  auto* unknown_negatives = AddStoredInt(
      command, "--unknown-negatives", args->unknown_negatives,
      "object features: negatives per training sample taken as an object the "
      "gallery lacks, so that the fusion learns to reject unknown objects "
      "(costs top-1 with few views)",
      FusionOptions().unknown_negatives, 0, 1000);
  auto* unknown_objects =
      command
          ->add_option(
              "--unknown-objects", args->unknown_objects,
              "hold this fraction of the objects out of one fold's "
              "recognizers as real unknowns, for the fusion to learn from "
              "and calibrate on (object features; default: the stored "
              "models', else 0)")
          ->check(CLI::Range(0.0, 0.5));
  auto* failure_copies = AddStoredInt(
      command, "--failure-copies", args->failure_copies,
      "the fusion also learns from this many copies of each sample of an "
      "object with a single view, in which some recognizers rank its object "
      "lower (0 = none)",
      FusionOptions().failure_copies, 0, 8);
  auto* failure_probability =
      command
          ->add_option("--failure-probability", args->failure_probability,
                       "in those copies, the chance that a recognizer fails "
                       "(default: the stored models', else " +
                           FormatNumber(FusionOptions().failure_probability) +
                           ")")
          ->check(CLI::Range(0.01, 0.99));
  auto* failure_rank = AddStoredInt(
      command, "--failure-rank", args->failure_rank,
      "a failing recognizer ranks the object lower, at most this low (1 is "
      "the best; 0 = it gets another object's scores instead)",
      FusionOptions().failure_rank, 0, 1000);
  auto* shortlist = AddStoredInt(
      command, "--shortlist", args->shortlist,
      "object features: the objects classified per candidate are the top "
      "this many of paper B's average (and those of --shortlist-each); "
      "others get confidence 0",
      FusionOptions().shortlist, 0, 1000);
  auto* shortlist_each =
      AddStoredInt(command, "--shortlist-each", args->shortlist_each,
                   "object features: also classify the top this many "
                   "objects of every single recognizer",
                   FusionOptions().shortlist_each, 0, 1000);
  command->add_option(
      "--turned-views", args->turned_views,
      "learn each view also squashed horizontally to these fractions of its "
      "width, as if turned about its vertical axis (comma list, or none; "
      "default: the stored models', else " +
          TurnedViewsText(StackingOptions().turned_views) + ")");
  // Options of how a fusion is learned: each also means "learn one".
  auto* fusion_model =
      command
          ->add_option(
              "--fusion-model", args->fusion_model,
              "use this trained fusion (from train --save-fusion or eval "
              "fusion --save-fusion; object features, the same recognizers) "
              "instead of learning one: the recognizers alone are trained; "
              "kept by later trainings until --own-fusion or an option of "
              "how to learn a fusion (default: the stored models', else "
              "learn one)")
          ->excludes(classifier)
          ->excludes(features)
          ->excludes(unknown_negatives)
          ->excludes(unknown_objects)
          ->excludes(failure_copies)
          ->excludes(failure_probability)
          ->excludes(failure_rank)
          ->excludes(shortlist)
          ->excludes(shortlist_each);
  command->add_option("--save-fusion", args->save_fusion,
                      "also write the gallery's fusion to this file, for "
                      "another gallery's --fusion-model");
  command
      ->add_flag("--own-fusion", args->own_fusion,
                 "learn the gallery's own fusion again after --fusion-model")
      ->excludes(fusion_model);
  command->add_flag("--full", args->full,
                    "retrain everything even when the new views could be "
                    "learned incrementally");
  command->callback([args, &global] {
    ApplyGlobalOptions(global);
    Run(*args, global);
  });
}

}  // namespace objrec::cli
