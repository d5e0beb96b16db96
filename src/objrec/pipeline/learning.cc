#include "objrec/pipeline/learning.h"

#include <chrono>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/fusion/classifier.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/text_file.h"

namespace objrec {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Parts stored beside the model's own: which views it learned, and what it
// was asked to train.
const char kTrainedViewsPart[] = "trained-views";
const char kTrainingPart[] = "training";
// RecognitionModel::Save()'s part of the fusion.
const char kFusionPart[] = "fusion";

std::vector<uint8_t> ToBytes(const std::string& text) {
  return std::vector<uint8_t>(text.begin(), text.end());
}

std::string ToText(const std::vector<uint8_t>& bytes) {
  return std::string(bytes.begin(), bytes.end());
}

// "id object" lines.
std::string TrainedViewsText(const std::vector<GalleryViewInfo>& infos) {
  std::ostringstream out;
  for (const GalleryViewInfo& info : infos)
    out << info.id << ' ' << info.object << '\n';
  return out.str();
}

std::set<std::pair<int64_t, std::string>> ParseTrainedViews(
    const std::string& text) {
  std::set<std::pair<int64_t, std::string>> views;
  std::istringstream in(text);
  int64_t id;
  std::string object;
  while (in >> id >> object) views.emplace(id, object);
  return views;
}

// What a training was asked for: the fusion's configuration (parsed back
// by StoredTrainingOptions; its full name, with every parameter, makes
// two configurations differ) and the recognizer specs.
std::string TrainingText(const RecognitionTrainingOptions& options) {
  const FusionOptions& f = options.fusion;
  std::string text = "classifier " + f.classifier.Spec() + "\nfeatures " +
                     FusionFeaturesName(f.features) + "\nper_object " +
                     (f.per_object ? "1" : "0") + "\nfusion " + f.Name() + "\n";
  // Only when on, so that galleries trained before the option existed
  // still count as trained with the same options.
  if (f.unknown_negatives > 0)
    text += "unknown_negatives " + std::to_string(f.unknown_negatives) + "\n";
  if (options.stacking.unknown_objects > 0)
    text += "unknown_objects " +
            std::to_string(options.stacking.unknown_objects) + "\n";
  // Always, since it is on by default: galleries trained before it existed
  // (without turned views) count as trained with other options.
  text +=
      "turned_views " + TurnedViewsText(options.stacking.turned_views) + "\n";
  // The same for the simulated failures.
  text += "failure_copies " + std::to_string(f.failure_copies) +
          "\nfailure_probability " + FormatNumber(f.failure_probability) +
          "\nfailure_rank " + std::to_string(f.failure_rank) + "\n";
  // Always, as the turned views: galleries trained before it was stored
  // (all at depth 10) count as trained with other options.
  text += "shortlist " + std::to_string(f.shortlist) + "\n";
  // Galleries trained before it was stored shortlisted the top `shortlist`
  // of every recognizer (StoredTrainingOptions reads them so).
  text += "shortlist_each " + std::to_string(f.shortlist_each) + "\n";
  // A given fusion is the stored one (StoredTrainingOptions reads it back);
  // TrainGallery compares the blobs.
  if (options.fusion_model) text += "fusion_model given\n";
  for (const std::string& spec : options.recognizers)
    text += "recognizer " + spec + "\n";
  return text;
}

std::string TrainCommand(const Gallery& gallery) {
  return "objrec train --gallery " + gallery.path();
}

// The stored models of `gallery`; throws objrec::Error saying what to run
// when there are none or they are stale.
StoredModels CurrentModels(const Gallery& gallery) {
  std::optional<StoredModels> stored = gallery.Models();
  if (!stored)
    throw Error(gallery.path() +
                ": no trained models; run: " + TrainCommand(gallery));
  const int64_t revision = gallery.Revision();
  if (stored->revision != revision)
    throw Error(gallery.path() +
                ": the models are stale (trained on revision " +
                std::to_string(stored->revision) + ", the gallery is at " +
                std::to_string(revision) + "); run: " + TrainCommand(gallery));
  return std::move(*stored);
}

// A stored option's value in [low, high]. Stored by this objrec; a value
// that does not parse (the gallery's text was edited) gives nullopt, which
// keeps the default.
std::optional<int> StoredInteger(const std::string& value, int low, int high) {
  char* end = nullptr;
  const long n = std::strtol(value.c_str(), &end, 10);
  if (!end || *end != '\0' || n < low || n > high) return std::nullopt;
  return static_cast<int>(n);
}

std::optional<double> StoredNumber(const std::string& value, double low,
                                   double high) {
  char* end = nullptr;
  const double x = std::strtod(value.c_str(), &end);
  if (!end || *end != '\0' || !(x >= low && x <= high)) return std::nullopt;
  return x;
}

}  // namespace

GalleryTrainingReport TrainGallery(Gallery& gallery,
                                   const RecognitionTrainingOptions& given,
                                   const RecognizerRegistry& registry,
                                   const TrainingContext& context, bool full) {
  given.Check();
  RecognitionTrainingOptions options = given;
  GalleryTrainingReport report;
  auto start = Clock::now();
  const int64_t revision = gallery.Revision();
  const std::vector<GalleryViewInfo> infos = gallery.ViewInfos();
  const std::vector<View> views = gallery.Views();
  if (gallery.Revision() != revision || infos.size() != views.size())
    throw Error(gallery.path() +
                ": the gallery changed while its views were read; run the "
                "training again");
  report.load_s = SecondsSince(start);
  report.revision = revision;
  report.num_views = static_cast<int>(views.size());
  report.num_objects = static_cast<int>(gallery.Objects().size());
  if (report.num_objects < 2)
    throw Error(gallery.path() + ": training needs at least 2 objects, the " +
                "gallery has " + std::to_string(report.num_objects) +
                " (teach more with objrec learn or objrec gallery add)");

  // The specs are stored by name: a gallery of grey views trained with the
  // default keeps its grey set until other specs are asked for.
  options.recognizers = options.SpecsFor(views);
  const std::optional<StoredModels> stored = gallery.Models();
  // A given fusion as the model would store it (Save() of the loaded blob,
  // which also refuses a corrupt one before anything is trained).
  if (options.fusion_model) {
    FusionModel given_fusion;
    given_fusion.Load(*options.fusion_model);
    options.fusion_model = given_fusion.Save();
  }
  const bool same_options =
      stored && stored->parts.count(kTrainingPart) &&
      ToText(stored->parts.at(kTrainingPart)) == TrainingText(options) &&
      (!options.fusion_model ||
       (stored->parts.count(kFusionPart) &&
        stored->parts.at(kFusionPart) == *options.fusion_model));
  if (stored && stored->revision == revision && same_options && !full) {
    // Current already: nothing to learn. The specs are in the stored parts'
    // names (in name order); no model needs loading.
    report.incremental = true;
    const std::string prefix = "recognizer:";
    for (const auto& [part, blob] : stored->parts)
      if (part.compare(0, prefix.size(), prefix) == 0)
        report.specs.push_back(part.substr(prefix.size()));
    return report;
  }

  start = Clock::now();
  RecognitionModel model;
  std::string& reason = report.full_reason;
  std::vector<View> new_views;
  if (full) {
    reason = "a full training was asked for";
  } else if (!stored) {
    reason = "no models were stored";
  } else if (!same_options || !stored->parts.count(kTrainedViewsPart)) {
    reason = "the stored models were trained with other options";
  } else {
    const auto trained =
        ParseTrainedViews(ToText(stored->parts.at(kTrainedViewsPart)));
    std::set<std::pair<int64_t, std::string>> current;
    for (size_t i = 0; i < infos.size(); ++i) {
      current.emplace(infos[i].id, infos[i].object);
      if (!trained.count({infos[i].id, infos[i].object}))
        new_views.push_back(views[i]);
    }
    bool all_present = true;
    for (const auto& view : trained) all_present &= current.count(view) > 0;
    if (!all_present) {
      reason = "views were renamed or removed since the last training";
    } else {
      try {
        model = RecognitionModel::Load(stored->parts, registry);
      } catch (const Error& e) {
        reason = std::string("the stored models cannot be loaded (") +
                 e.what() + ")";
      }
      if (reason.empty() &&
          !model.Add(new_views, views, options.stacking.turned_views, context))
        reason = "the fusion (" + model.fusion().options().Name() +
                 ") is tied to the objects it was trained on";
    }
  }
  if (reason.empty()) {
    report.incremental = true;
    report.num_new_views = static_cast<int>(new_views.size());
    OBJREC_LOG_INFO("learned {} new views incrementally", new_views.size());
  } else {
    OBJREC_LOG_INFO("full training: {}", reason);
    model = RecognitionModel::Train(views, options, registry, context);
    report.num_new_views = report.num_views;
  }
  report.train_s = SecondsSince(start);
  report.specs = model.specs();

  start = Clock::now();
  StoredModels models;
  models.parts = model.Save();
  models.parts[kTrainedViewsPart] = ToBytes(TrainedViewsText(infos));
  models.parts[kTrainingPart] = ToBytes(TrainingText(options));
  models.revision = revision;
  gallery.SaveModels(models);
  report.store_s = SecondsSince(start);
  return report;
}

RecognitionModel LoadGalleryModel(const Gallery& gallery,
                                  const RecognizerRegistry& registry) {
  const StoredModels stored = CurrentModels(gallery);
  try {
    return RecognitionModel::Load(stored.parts, registry);
  } catch (const Error& e) {
    throw Error(gallery.path() + ": " + e.what() +
                "; run: " + TrainCommand(gallery) + " --full");
  }
}

std::vector<uint8_t> StoredFusion(const Gallery& gallery) {
  StoredModels stored = CurrentModels(gallery);
  const auto fusion = stored.parts.find(kFusionPart);
  if (fusion == stored.parts.end())
    throw Error(gallery.path() + ": the stored models have no fusion; run: " +
                TrainCommand(gallery) + " --full");
  return std::move(fusion->second);
}

RecognitionTrainingOptions StoredTrainingOptions(const Gallery& gallery) {
  RecognitionTrainingOptions options;
  const std::optional<StoredModels> stored = gallery.Models();
  if (!stored || !stored->parts.count(kTrainingPart)) return options;
  std::istringstream in(ToText(stored->parts.at(kTrainingPart)));
  std::vector<std::string> recognizers;
  std::optional<int> shortlist, shortlist_each;
  std::string key, value;
  while (in >> key >> value) {
    if (key == "classifier") {
      options.fusion.classifier = ParseClassifierOptions(value);
    } else if (key == "features") {
      options.fusion.features = ParseFusionFeatures(value);
    } else if (key == "per_object") {
      options.fusion.per_object = value == "1";
    } else if (key == "unknown_negatives") {
      if (const auto n = StoredInteger(value, 0, 1000))
        options.fusion.unknown_negatives = *n;
    } else if (key == "unknown_objects") {
      if (const auto f = StoredNumber(value, 0, 0.5))
        options.stacking.unknown_objects = *f;
    } else if (key == "failure_copies") {
      if (const auto n = StoredInteger(value, 0, 8))
        options.fusion.failure_copies = *n;
    } else if (key == "failure_probability") {
      if (const auto p = StoredNumber(value, 0, 1); p && *p > 0 && *p < 1)
        options.fusion.failure_probability = *p;
    } else if (key == "failure_rank") {
      if (const auto n = StoredInteger(value, 0, 1000); n && *n != 1)
        options.fusion.failure_rank = *n;
    } else if (key == "shortlist") {
      shortlist = StoredInteger(value, 0, 1000);
    } else if (key == "shortlist_each") {
      shortlist_each = StoredInteger(value, 0, 1000);
    } else if (key == "turned_views") {
      // A list that does not parse (edited text) keeps the default.
      try {
        options.stacking.turned_views = ParseTurnedViews(value);
      } catch (const Error&) {
      }
    } else if (key == "recognizer") {
      recognizers.push_back(value);
    } else if (key == "fusion_model" && stored->parts.count(kFusionPart)) {
      options.fusion_model = stored->parts.at(kFusionPart);
    }
  }
  if (!recognizers.empty()) options.recognizers = recognizers;
  if (shortlist && !shortlist_each) {
    // Stored before shortlist_each existed: the depth under every
    // recognizer, none under the average.
    shortlist_each = *shortlist;
    shortlist = 0;
  }
  // A stored pair that lists nothing (edited text) keeps the defaults.
  if (shortlist.value_or(options.fusion.shortlist) > 0 ||
      shortlist_each.value_or(options.fusion.shortlist_each) > 0) {
    if (shortlist) options.fusion.shortlist = *shortlist;
    if (shortlist_each) options.fusion.shortlist_each = *shortlist_each;
  }
  return options;
}

void LearnOptions::Check() const {
  input.Check();
  if (labelled_by.empty() || labelled_by.size() > 64)
    throw Error("learning: labelled_by must have 1 to 64 characters");
}

Namer LabelsFileNamer(const std::string& path) {
  auto labels =
      std::make_shared<std::map<std::pair<std::string, int>, std::string>>();
  std::istringstream in(ReadTextFile(path));
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    line = TrimWhitespace(line);
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> fields = SplitCsvLine(line);
    if (number == 1 && fields.size() == 3 && fields[1] == "candidate") continue;
    int candidate = -1;
    if (fields.size() == 3) {
      try {
        size_t used = 0;
        candidate = std::stoi(fields[1], &used);
        if (used != fields[1].size()) candidate = -1;
      } catch (const std::exception&) {
        candidate = -1;
      }
    }
    if (candidate < 0)
      throw Error(path + ":" + std::to_string(number) +
                  ": expected input,candidate,name");
    (*labels)[{fields[0], candidate}] = fields[2];
  }
  return [labels](const InputCandidates& input, const cv::Mat&) {
    CandidateNames names(input.candidates.size());
    for (size_t i = 0; i < names.size(); ++i) {
      const int id = input.candidates[i].id;
      for (const std::string& key : {input.input, FrameStem(input.input)}) {
        const auto it = labels->find({key, id});
        if (it != labels->end()) names[i] = it->second;
      }
    }
    return names;
  };
}

std::vector<LearnedInput> LearnFromInputs(Gallery& gallery,
                                          const std::vector<Input>& input_list,
                                          const Namer& namer,
                                          const LearnOptions& options) {
  options.Check();
  std::vector<LearnedInput> learned;
  for (const Input& in : input_list) {
    const std::string& input = in.name;
    cv::Mat color;
    InputCandidates read = CandidatesOf(in, options.input, &color);
    LearnedInput result;
    result.input = input;
    result.num_candidates = static_cast<int>(read.candidates.size());
    if (read.candidates.empty()) {
      learned.push_back(std::move(result));
      continue;
    }
    const CandidateNames names = namer(read, color);
    if (names.size() != read.candidates.size())
      throw Error(input + ": " + std::to_string(names.size()) + " names for " +
                  std::to_string(read.candidates.size()) + " candidates");
    std::vector<View> views;
    for (size_t i = 0; i < names.size(); ++i) {
      if (!names[i]) continue;
      if (!IsValidObjectName(*names[i]))
        throw Error(input + ": invalid object name '" + *names[i] +
                    "' (1 to 64 characters of A-Z a-z 0-9 _ . -)");
      View view;
      view.candidate = std::move(read.candidates[i]);
      view.label = *names[i];
      view.source = input;
      view.view_name = "candidate" + std::to_string(view.candidate.id);
      result.named.emplace_back(view.candidate.id, view.label);
      views.push_back(std::move(view));
    }
    result.view_ids = gallery.AddViews(views, options.labelled_by);
    learned.push_back(std::move(result));
  }
  return learned;
}

}  // namespace objrec
