// objrec eval ...: the evaluation protocols.

#include <cstdio>

#include "objrec/cli/commands.h"
#include "objrec/cli/few_views_args.h"
#include "objrec/cli/options.h"
#include "objrec/cli/progress.h"
#include "objrec/core/error.h"
#include "objrec/core/thread_pool.h"
#include "objrec/eval/segmentation_eval.h"
#include "objrec/eval/views_eval.h"
#include "objrec/io/output.h"
#include "objrec/pipeline/views.h"
#include "objrec/recognizers/registry.h"
#include "objrec/segmentation/segmenter.h"

namespace objrec::cli {
namespace {

struct EvalSegmentArgs {
  std::string dataset;
  std::string method;
  SegmentationOptions options;
  std::string out_dir;
  std::string annotate_dir;
};

void RunEvalSegment(EvalSegmentArgs& args, const GlobalOptions& global) {
  FinishSegmentationOptions(args.options, args.method);
  // Refuse an output folder that cannot be made before any work is done.
  if (!args.out_dir.empty()) CreateOutputFolder(args.out_dir);
  if (!args.annotate_dir.empty()) CreateOutputFolder(args.annotate_dir);
  SegmentationEvalOptions eval_options;
  eval_options.annotate_dir = args.annotate_dir;
  ThreadPool pool(global.threads);
  const SegmentationEvaluation evaluation = EvaluateSegmentationDataset(
      args.dataset, args.options, eval_options, pool);
  for (const FrameFailure& failure : evaluation.failures)
    ReportInputFailure(failure.error);
  std::printf("%s", SegmentationEvalTable(evaluation).c_str());
  if (!args.out_dir.empty()) {
    WriteSegmentationEvalOutputs(args.out_dir, evaluation);
    const std::string base = args.out_dir + "/segment_" + evaluation.method;
    std::printf("wrote %s.csv, %s_scenes.csv and %s.json\n", base.c_str(),
                base.c_str(), base.c_str());
  }
  if (!args.annotate_dir.empty())
    std::printf("wrote the annotated scenes with a segment not found to %s\n",
                args.annotate_dir.c_str());
  if (!evaluation.failures.empty()) throw FailuresReported();
}

struct EvalViewsArgs {
  FewViewsArgs protocol;
  std::vector<std::string> recognizers;
  std::string out_dir;
};

void RunEvalViews(EvalViewsArgs& args, const GlobalOptions& global) {
  const ViewsProtocolOptions options =
      FewViewsProtocol(args.protocol, global.seed);
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  // Fail on a bad spec or output folder before the data set is read.
  for (const std::string& spec : args.recognizers) registry.Create(spec);
  if (!args.out_dir.empty()) CreateOutputFolder(args.out_dir);

  ThreadPool pool(global.threads);
  const std::vector<View> views = LoadFewViews(args.protocol, pool);

  const std::vector<ViewsEvalResult> results = RunViewsEval(
      views, registry, args.recognizers, options, pool, TerminalProgress());
  const std::vector<ViewsEvalSummary> summary = SummarizeViewsEval(results);

  std::printf("%s", ViewsEvalTable(summary).c_str());
  if (!args.out_dir.empty()) {
    WriteViewsEvalOutputs(args.out_dir, "views", results,
                          FewViewsTitle(args.protocol));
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
  AddFewViewsOptions(
      views, views_args->protocol,
      "folder of object images (COIL naming obj5__90.png or labels.csv)");
  views
      ->add_option("--recognizer", views_args->recognizers,
                   "recognizer spec NAME[:key=value,...]; repeat for several")
      ->required();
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
