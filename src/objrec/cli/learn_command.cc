// objrec learn --gallery FILE INPUT...: the robot cuts the objects out of
// each input itself, a person names them (--name, --names, --labels or
// --interactive), the views go into the gallery and the models are
// retrained incrementally (pipeline/learning.h).

#include <cstdio>
#include <iostream>

#include "objrec/cli/bag_input.h"
#include "objrec/cli/commands.h"
#include "objrec/cli/options.h"
#include "objrec/cli/progress.h"
#include "objrec/core/error.h"
#include "objrec/core/thread_pool.h"
#include "objrec/io/annotate.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/image_io.h"
#include "objrec/io/output.h"
#include "objrec/io/text_file.h"
#include "objrec/pipeline/learning.h"

namespace objrec::cli {
namespace {

struct LearnArgs {
  std::string gallery;
  InputArgs inputs;
  BagArgs bag;
  std::string name;
  std::vector<std::string> names;
  std::string labels_file;
  bool interactive = false;
  std::string annotate_dir;
  bool no_train = false;
  std::vector<std::string> recognizers;
  std::string method;  // Set from the options' default.
  LearnOptions options;
};

// How the candidates of each input get their names.
Namer MakeNamer(const LearnArgs& args) {
  if (!args.name.empty()) {
    // One object per input: its largest candidate.
    return [name = args.name](const InputCandidates& input, const cv::Mat&) {
      CandidateNames names(input.candidates.size());
      names[0] = name;
      return names;
    };
  }
  if (!args.names.empty()) {
    return [list = args.names](const InputCandidates& input, const cv::Mat&) {
      if (list.size() > input.candidates.size())
        throw Error(input.input + ": " + std::to_string(list.size()) +
                    " names for " + std::to_string(input.candidates.size()) +
                    " candidates");
      CandidateNames names(input.candidates.size());
      for (size_t i = 0; i < list.size(); ++i)
        if (list[i] != "-" && !list[i].empty()) names[i] = list[i];
      return names;
    };
  }
  if (!args.labels_file.empty()) return LabelsFileNamer(args.labels_file);
  // --interactive: one question per candidate on stderr, answers from
  // stdin (a terminal or a pipe). Empty: skip; "=": the previous name;
  // "q" or the end of input: skip the rest.
  auto previous = std::make_shared<std::string>();
  auto stopped = std::make_shared<bool>(false);
  return [previous, stopped](const InputCandidates& input, const cv::Mat&) {
    CandidateNames names(input.candidates.size());
    for (size_t i = 0; i < names.size() && !*stopped; ++i) {
      const Candidate& c = input.candidates[i];
      std::fprintf(stderr, "%s candidate %d (%dx%d px at %d,%d",
                   input.input.c_str(), c.id, c.bbox.width, c.bbox.height,
                   c.bbox.x, c.bbox.y);
      if (c.centroid) std::fprintf(stderr, ", %.2f m away", c.centroid->norm());
      std::fprintf(stderr, ") name? [Enter skips%s%s%s, q stops] ",
                   previous->empty() ? "" : ", = for ", previous->c_str(), "");
      std::fflush(stderr);
      std::string answer;
      if (!std::getline(std::cin, answer)) {
        *stopped = true;
        std::fputc('\n', stderr);
        break;
      }
      answer = TrimWhitespace(answer);
      if (answer == "q") {
        *stopped = true;
        break;
      }
      if (answer == "=") {
        if (previous->empty()) {
          std::fprintf(stderr, "  no name given before: skipped\n");
          continue;
        }
        answer = *previous;
      }
      if (answer.empty()) continue;
      if (!IsValidObjectName(answer)) {
        std::fprintf(stderr,
                     "  '%s' is not a valid name (1 to 64 of A-Z a-z 0-9 _ . "
                     "-): skipped\n",
                     answer.c_str());
        continue;
      }
      names[i] = answer;
      *previous = answer;
    }
    return names;
  };
}

void Run(LearnArgs& args, const GlobalOptions& global) {
  RequireBagSupport(args.bag);
  const int ways = !args.name.empty() + !args.names.empty() +
                   !args.labels_file.empty() + args.interactive;
  if (ways != 1)
    throw Error(
        "learn: give exactly one of --name, --names, --labels, --interactive");
  if (!args.name.empty() && !IsValidObjectName(args.name))
    throw Error("learn: invalid object name '" + args.name +
                "' (1 to 64 characters of A-Z a-z 0-9 _ . -)");
  FinishSegmentationOptions(args.options.input.segmentation, args.method);
  args.options.labelled_by = args.interactive            ? "interactive"
                             : !args.labels_file.empty() ? "labels-file"
                                                         : "cli";
  args.options.Check();
  const std::vector<Input> inputs = InputsOrBag("learn", args.inputs, args.bag);
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  for (const std::string& spec : args.recognizers) registry.Create(spec);
  if (!args.annotate_dir.empty()) CreateOutputFolder(args.annotate_dir);
  Gallery gallery = Gallery::Open(args.gallery, Gallery::Mode::kReadWrite);
  // Retrain as the stored models were trained, unless told otherwise.
  RecognitionTrainingOptions training = StoredTrainingOptions(gallery);
  if (!args.recognizers.empty()) training.recognizers = args.recognizers;

  // Write the numbered candidates before asking, so that a person sees them.
  const Namer ask = MakeNamer(args);
  const Namer namer = [&](const InputCandidates& input, const cv::Mat& color) {
    if (!args.annotate_dir.empty()) {
      const std::string path =
          args.annotate_dir + "/" + FrameStem(input.input) + "_candidates.png";
      WriteImage(path, DrawCandidates(color, input.candidates));
      if (args.interactive)
        std::fprintf(stderr, "candidates: %s\n", path.c_str());
    }
    return ask(input, color);
  };
  const std::vector<LearnedInput> learned =
      LearnFromInputs(gallery, inputs, namer, args.options);
  int stored = 0;
  for (const LearnedInput& l : learned) {
    std::printf("%s: %d candidates", l.input.c_str(), l.num_candidates);
    for (const auto& [id, name] : l.named)
      std::printf(", %d = %s", id, name.c_str());
    std::printf("\n");
    stored += static_cast<int>(l.named.size());
  }
  std::printf("stored %d views; gallery revision %lld\n", stored,
              static_cast<long long>(gallery.Revision()));
  if (args.no_train || stored == 0) return;
  if (gallery.Objects().size() < 2) {
    std::printf(
        "not training yet: the gallery has one object (teach another "
        "one, then run objrec train --gallery %s)\n",
        gallery.path().c_str());
    return;
  }
  ThreadPool pool(global.threads);
  const GalleryTrainingReport report =
      TrainGallery(gallery, training, registry,
                   TrainingContext(&pool, global.seed, TerminalProgress()));
  std::printf("%s training on %d views of %d objects in %.2f s%s%s\n",
              report.incremental ? "incremental" : "full", report.num_views,
              report.num_objects, report.train_s,
              report.incremental ? "" : ": ", report.full_reason.c_str());
}

}  // namespace

void AddLearnCommand(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<LearnArgs>();
  args->method =
      SegmentationMethodName(args->options.input.segmentation.method);
  auto* command = app.add_subcommand(
      "learn",
      "cut the objects out of scenes, have them named, store the views in a "
      "gallery and retrain");
  command
      ->add_option("--gallery", args->gallery,
                   "the gallery file (create it with objrec gallery init)")
      ->required();
  AddInputOptions(command, args->inputs,
                  "RGB-D frame folders, PCD files or image crops");
  AddBagOptions(command, args->bag);
  command->add_option("--name", args->name,
                      "the name of each input's largest candidate (one "
                      "object, shown in every input)");
  command
      ->add_option("--names", args->names,
                   "names of candidates 0, 1, ... of each input (comma "
                   "list; - skips one)")
      ->delimiter(',')
      ->allow_extra_args(false);
  command->add_option("--labels", args->labels_file,
                      "CSV file of input,candidate,name lines");
  command->add_flag("--interactive", args->interactive,
                    "ask for each candidate's name on the terminal (or read "
                    "the answers from stdin): Enter skips, = repeats the "
                    "previous name, q stops");
  command->add_option("--annotate", args->annotate_dir,
                      "write each input's numbered candidates to this folder "
                      "(before asking)");
  command->add_flag("--no-train", args->no_train,
                    "only store the views; train later with objrec train");
  command
      ->add_option("--recognizer", args->recognizers,
                   "recognizer specs to train (default: as objrec train)")
      ->allow_extra_args(false);
  AddCropOptions(command, args->options.input.crop);
  AddSegmentationOptions(command, args->options.input.segmentation,
                         args->method);
  command->callback([args, &global] {
    ApplyGlobalOptions(global);
    Run(*args, global);
  });
}

}  // namespace objrec::cli
