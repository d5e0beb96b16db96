// objrec eval fusion: paper B's few-views protocol with paper A's score
// fusion as the answer, beside every single recognizer and paper B's
// average (eval/fusion_eval.h does the work).

#include <cstdio>
#include <cstdlib>

#include "objrec/cli/commands.h"
#include "objrec/cli/few_views_args.h"
#include "objrec/cli/progress.h"
#include "objrec/core/error.h"
#include "objrec/core/thread_pool.h"
#include "objrec/eval/fusion_eval.h"
#include "objrec/eval/paired_comparison.h"
#include "objrec/eval/views_eval.h"
#include "objrec/fusion/cross_validation.h"
#include "objrec/io/output.h"
#include "objrec/io/text_file.h"
#include "objrec/pipeline/recognition_model.h"

namespace objrec::cli {
namespace {

struct EvalFusionArgs {
  FewViewsArgs protocol;
  std::vector<std::string> recognizers;
  std::vector<std::string> classifiers = {"svm"};
  std::vector<std::string> features = {"object"};
  bool per_object = false;
  double unknown = 0.0;
  double threshold = FusionOptions().threshold;
  double target_false_accept = 0.0;
  int unknown_negatives = FusionOptions().unknown_negatives;
  int failure_copies = FusionOptions().failure_copies;
  double failure_probability = FusionOptions().failure_probability;
  int failure_rank = FusionOptions().failure_rank;
  int shortlist = FusionOptions().shortlist;
  int shortlist_each = FusionOptions().shortlist_each;
  StackingOptions stacking;
  std::string turned_views = TurnedViewsText(StackingOptions().turned_views);
  bool no_turned_view_samples = false;
  int cv_folds = 0;
  std::vector<std::string> cv_classifiers = {"svm", "tree", "mlp"};
  std::string save_fusion;
  std::string fusion_model;
  std::vector<std::string> cross_object_views;
  std::string out_dir;
};

void PrintOpenSet(const std::vector<OpenSetResult>& results) {
  std::printf("\nopen set (unknown objects left out of the gallery):\n");
  std::printf("%-34s %5s %4s %7s %7s %9s %9s %9s %9s %8s\n", "fusion", "views",
              "run", "known", "unknown", "threshold", "known_ok", "rejected",
              "named", "AUROC");
  for (const OpenSetResult& r : results)
    for (const OpenSetResult::AtThreshold& t : r.thresholds)
      std::printf("%-34s %5d %4d %7d %7d %9.4f %9.4f %9.4f %9.4f %8.4f\n",
                  r.name.c_str(), r.train_views, r.run, r.known, r.unknown,
                  t.threshold, t.known_top1, t.unknown_rejected,
                  t.unknown_named, r.auroc);
}

void Run(EvalFusionArgs& args, const GlobalOptions& global) {
  FusionEvalOptions options;
  options.protocol = FewViewsProtocol(args.protocol, global.seed);
  options.stacking = args.stacking;
  options.stacking.turned_views = ParseTurnedViews(args.turned_views);
  options.stacking.turned_view_samples = !args.no_turned_view_samples;
  options.unknown_fraction = args.unknown;
  options.cv_folds = args.cv_folds;
  options.cv_grid =
      CrossValidationGrid(JoinClassifierSpecs(args.cv_classifiers));
  options.fusions.clear();
  for (const std::string& spec : JoinClassifierSpecs(args.classifiers)) {
    const ClassifierOptions classifier = ParseClassifierOptions(spec);
    for (const std::string& features : args.features) {
      FusionOptions fusion;
      fusion.classifier = classifier;
      fusion.features = ParseFusionFeatures(features);
      fusion.per_object = args.per_object;
      fusion.threshold = args.threshold;
      fusion.target_false_accept = args.target_false_accept;
      fusion.unknown_negatives = args.unknown_negatives;
      fusion.failure_copies = args.failure_copies;
      fusion.failure_probability = args.failure_probability;
      fusion.failure_rank = args.failure_rank;
      fusion.shortlist = args.shortlist;
      fusion.shortlist_each = args.shortlist_each;
      options.fusions.push_back(fusion);
    }
  }
  if (!args.fusion_model.empty())
    options.pretrained = ReadBinaryFile(args.fusion_model);
  options.cross_object_views = args.cross_object_views;
  options.Check();
  if (!args.out_dir.empty()) CreateOutputFolder(args.out_dir);

  ThreadPool pool(global.threads);
  const std::vector<View> views = LoadFewViews(args.protocol, pool);
  const FusionEvalResults results =
      RunFusionEval(views, DefaultRecognizerRegistry(), args.recognizers,
                    options, pool, TerminalProgress());

  std::printf("%s", ViewsEvalTable(SummarizeViewsEval(results.rows)).c_str());
  const std::vector<PairedComparison> comparisons =
      CompareFusionsPaired(results);
  if (!comparisons.empty())
    std::printf("%s", PairedComparisonsTable(comparisons).c_str());
  if (!results.open_set.empty()) PrintOpenSet(results.open_set);
  if (!results.cross_validation.empty()) {
    std::printf("\ncross-validation (%d folds, paper A Table I):\n",
                args.cv_folds);
    for (const CrossValidationRow& row : results.cross_validation)
      std::printf("%-28s %-40s mean F %.4f top-1 %.4f (%.1f s)\n",
                  row.fusion.c_str(), row.classifier.c_str(), row.mean_f1,
                  row.top1, row.train_s);
  }
  if (!args.save_fusion.empty()) {
    if (results.fusion_models.empty())
      throw Error("--save-fusion: no fusion was trained");
    const std::vector<uint8_t>& model = results.fusion_models.front();
    WriteOutputFile(args.save_fusion, model);
    std::printf("wrote the fusion model %s\n", args.save_fusion.c_str());
  }
  if (args.out_dir.empty()) return;
  const std::string title = FewViewsTitle(args.protocol);
  WriteViewsEvalOutputs(args.out_dir, "fusion", results.rows, title);
  WriteOutputFile(args.out_dir + "/answers.csv", FusionAnswersCsv(results));
  if (!comparisons.empty())
    WriteOutputFile(args.out_dir + "/comparisons.csv",
                    PairedComparisonsCsv(comparisons));
  if (!results.open_set.empty()) {
    WriteOutputFile(args.out_dir + "/open_set.csv",
                    OpenSetCsv(results.open_set));
    WriteImage(args.out_dir + "/roc.png", PlotRoc(results.open_set, title));
  }
  if (!results.cross_validation.empty())
    WriteOutputFile(args.out_dir + "/cross_validation.csv",
                    CrossValidationCsv(results.cross_validation));
  std::printf(
      "wrote %s/fusion.csv, fusion_runs.csv, answers.csv, fusion_top1.png, "
      "fusion_f1.png%s%s%s\n",
      args.out_dir.c_str(), comparisons.empty() ? "" : ", comparisons.csv",
      results.open_set.empty() ? "" : ", open_set.csv, roc.png",
      results.cross_validation.empty() ? "" : ", cross_validation.csv");
}

}  // namespace

void AddEvalFusionCommand(CLI::App* eval, const GlobalOptions& global) {
  auto args = std::make_shared<EvalFusionArgs>();
  auto* command = eval->add_subcommand(
      "fusion",
      "paper B's few-views protocol with paper A's learned score fusion: "
      "every recognizer, their average and the fusion side by side");
  AddFewViewsOptions(command, args->protocol,
                     "folder of object images (COIL naming obj5__90.png or "
                     "labels.csv) or RGB-D frames");
  command->add_option(
      "--recognizer", args->recognizers,
      "recognizer spec NAME[:key=value,...]; repeat for several (default: " +
          DefaultRecognizerSpecsText() +
          "; with grey views also grey NBNN, see docs/fusion.md; those that "
          "cannot learn from the views are left out)");
  command
      ->add_option("--classifier", args->classifiers,
                   "fusion classifier specs TYPE[:key=value,...], TYPE svm, "
                   "tree or mlp (comma list: svm,tree or "
                   "svm:gamma=2,cost=0.3,mlp; docs/fusion.md)")
      ->delimiter(',')
      ->capture_default_str();
  command
      ->add_option("--features", args->features,
                   "fusion features: object (object-centric, ours), rank "
                   "(paper A) (comma list)")
      ->delimiter(',')
      ->capture_default_str();
  command->add_flag("--per-object", args->per_object,
                    "object features: one classifier per object instead of "
                    "one shared");
  command
      ->add_option("--threshold", args->threshold,
                   "reject hypotheses below this confidence (paper A: 0.02)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  command
      ->add_option("--target-far", args->target_false_accept,
                   "calibrate the threshold to this false-accept rate of "
                   "unknown objects (0 = keep --threshold)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.99));
  command
      ->add_option("--unknown-negatives", args->unknown_negatives,
                   "object features: negatives per training sample from the "
                   "sample with its own object taken out (as an unknown "
                   "object; 0 = none)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  command
      ->add_option("--failure-copies", args->failure_copies,
                   "the fusion also learns from this many copies of each "
                   "sample of a single-view object in which some recognizers "
                   "fail (simulated failures; 0 = none)")
      ->capture_default_str()
      ->check(CLI::Range(0, 8));
  command
      ->add_option("--failure-probability", args->failure_probability,
                   "in those copies, the chance that a recognizer fails")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 0.99));
  command
      ->add_option("--failure-rank", args->failure_rank,
                   "a failing recognizer ranks the true object lower, at "
                   "most this low (1 is the best; 0 = it gets another "
                   "object's scores instead)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  command
      ->add_option("--shortlist", args->shortlist,
                   "object features: the pairs classified per view are the "
                   "top this many objects of paper B's average (and those of "
                   "--shortlist-each); others get confidence 0 (fewer is "
                   "faster to train)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  command
      ->add_option("--shortlist-each", args->shortlist_each,
                   "object features: also classify the top this many objects "
                   "of every single recognizer")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  command
      ->add_option("--unknown-objects", args->stacking.unknown_objects,
                   "hold this fraction of the training objects out of one "
                   "fold's recognizers, as real unknowns for the fusion to "
                   "learn from and calibrate on (object features only)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.5));
  command
      ->add_option("--folds", args->stacking.folds,
                   "folds of the out-of-fold recognizer training")
      ->capture_default_str()
      ->check(CLI::Range(1, 20));
  command
      ->add_option("--augmentations", args->stacking.augmentations,
                   "augmented copies scored per training view")
      ->capture_default_str()
      ->check(CLI::Range(0, 64));
  command
      ->add_option("--single-view-augmentations",
                   args->stacking.single_view_augmentations,
                   "augmented copies per view of an object with one view")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  command
      ->add_option("--augment-squash", args->stacking.augment.max_squash,
                   "augmented copies: squash the upright crop horizontally by "
                   "up to this fraction (a stand-in for a turn of the object)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.9));
  command
      ->add_option("--augment-brightness",
                   args->stacking.augment.max_brightness,
                   "augmented copies: scale the brightness by a factor within "
                   "1 +- this fraction")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.9));
  command
      ->add_option("--augment-occlusion",
                   args->stacking.augment.occlusion_probability,
                   "augmented copies: the probability that a band of the "
                   "mask is cut off one side")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  command
      ->add_option("--turned-views", args->turned_views,
                   "learn each training view also squashed horizontally to "
                   "each of these fractions of its width, as if turned about "
                   "its vertical axis (comma list, or none)")
      ->capture_default_str();
  command->add_flag("--no-turned-view-samples", args->no_turned_view_samples,
                    "the turned views' own out-of-fold scores are no fusion "
                    "samples");
  command
      ->add_option("--unknown", args->unknown,
                   "leave this fraction of the objects out of the gallery and "
                   "report how their views are rejected (open set)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.9));
  command
      ->add_option("--cv-classifiers", args->cv_classifiers,
                   "with --cv: what is cross-validated, a comma list of "
                   "svm, tree, mlp (paper A's grid of each) and classifier "
                   "specs (svm:gamma=10,cost=10: that point alone)")
      ->delimiter(',')
      ->capture_default_str()
      ->allow_extra_args(false);
  command
      ->add_option("--cv", args->cv_folds,
                   "also cross-validate each fusion with paper A's Table I "
                   "classifier grid, this many folds (0 = off, else 2 to 50)")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](const std::string& text) -> std::string {
            const int folds = std::atoi(text.c_str());
            return folds == 0 || (folds >= 2 && folds <= 50)
                       ? ""
                       : "must be 0 (off) or in [2, 50]";
          },
          "0 or 2..50"));
  command->add_option("--save-fusion", args->save_fusion,
                      "write the first fusion trained on the last split here");
  command->add_option("--fusion-model", args->fusion_model,
                      "also test this trained fusion model, unchanged");
  command
      ->add_option("--cross-object-views", args->cross_object_views,
                   "also test the first fusion learned, per half of the "
                   "objects, from these views of the other half")
      ->delimiter(',');
  command->add_option(
      "--out", args->out_dir,
      "write fusion.csv, fusion_runs.csv, answers.csv, plots, open_set.csv, "
      "roc.png and cross_validation.csv here");
  command->callback([args, &global] {
    ApplyGlobalOptions(global);
    Run(*args, global);
  });
}

}  // namespace objrec::cli
