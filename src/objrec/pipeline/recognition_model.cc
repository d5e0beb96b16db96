#include "objrec/pipeline/recognition_model.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <opencv2/core.hpp>
#include <optional>

#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/io/text_file.h"

namespace objrec {
namespace {

constexpr uint64_t kStackingSeed = 0x57ac;
constexpr uint64_t kFusionSeed = 0xf05e;
const char kRecognizerPrefix[] = "recognizer:";
const char kFusionPart[] = "fusion";

// "a, b, c".
std::string JoinSpecs(const std::vector<std::string>& specs) {
  std::string text;
  for (const std::string& spec : specs) {
    if (!text.empty()) text += ", ";
    text += spec;
  }
  return text;
}

}  // namespace

// The default set (bench/results.md, "The 2026-12-22 default set"):
// hs_histogram with 4 value bins, which tell white from grey objects (top-1
// on COIL-100 with 1 view 0.932 against the hue-saturation histogram's
// 0.912); a grey-level histogram, the one colour cue left in grey images;
// paper B's Fused with each SIFT descriptor sampled at its keypoint's octave
// (on paper B's grid as accurate as at full resolution, 2.4x faster to train
// and 4.8x to score) on a denser grid, step ΔD/20 (top-1 with 4 views 0.983
// against 0.977 on paper B's grid of step ΔD/14); a grey-level
// auto-correlogram, the layout of grey levels (fusion with 4 grey views
// 0.904 against 0.887 without it, colour unchanged), since the twentieth
// session of three horizontal bands, which keep what lies at which height
// (bench/results.md, "A banded correlogram in the default set": on the
// tuning subset +1.2 points with 1 grey view, one test view more with 1
// colour view, one fewer with 2 grey views; on all of COIL-100 the fusion
// +0.18 and +0.23 points with 1 and 2 colour views, level with 4); and
// since the twenty-first session sift_match with a lower contrast
// threshold (0.01), a higher edge threshold (40), ratio 0.9, 3 px and 5
// inliers, which on COIL's 128 px crops names 0.70 of the test views with 4
// views instead of 0.32, still right 99.9 % of the time when it answers
// (bench/results.md, "sift_match for small crops"). Its own defaults stay
// those tuned for geometric accuracy.
std::vector<std::string> DefaultRecognizerSpecs() {
  return {"hs_histogram:v_bins=4",
          "hs_histogram:h_bins=1,s_bins=1,v_bins=16",
          "sift_match:contrast_threshold=0.01,min_inliers=5,ratio=0.9,"
          "edge_threshold=40,ransac_threshold_px=3",
          "bow_fused:sift_scale=octave,d_step=20",
          "silhouette",
          "correlogram:h_bins=1,s_bins=1,v_bins=16,bands=3",
          "shape"};
}

std::string DefaultRecognizerSpecsText() {
  return JoinSpecs(DefaultRecognizerSpecs());
}

// Grey NBNN (bench/results.md, "A default set for grey views" and "Grey
// NBNN with one keypoint size"): in grey on the tuning subset (COIL-100
// objects 2-31) it lifts the fusion with 1, 2 and 4 fixed views; in colour
// it is neutral there. One keypoint size, D / 32 (the second of paper B's
// four), scores about 12 times faster than all four and is more accurate
// alone with 2 and 4 views.
//
// The grey-level histogram of three horizontal bands (bench/results.md,
// "Banded histograms"): which grey levels lie at which height, kept when
// the object turns about its vertical axis. On the tuning subset it lifts
// the fusion in grey with 1, 2 and 4 fixed views; in colour, added to the
// default set, it cost one test view with 1 and with 2 views.
std::vector<std::string> GreyRecognizerSpecs() {
  std::vector<std::string> specs = DefaultRecognizerSpecs();
  specs.push_back(
      "bow:descriptor=gray,size_reference=moments,classifier=nbnn,root_sift="
      "true,d_step=20,num_sizes=1,size_divisor=32");
  specs.push_back("hs_histogram:h_bins=1,s_bins=1,v_bins=16,bands=3");
  return specs;
}

bool AllViewsGrey(const std::vector<View>& views) {
  for (const View& view : views) {
    const cv::Mat& crop = view.candidate.crop;
    if (crop.channels() != 3) continue;  // No colour to differ.
    cv::Mat channels[3];
    cv::split(crop, channels);
    if (cv::countNonZero(channels[0] != channels[1]) > 0 ||
        cv::countNonZero(channels[1] != channels[2]) > 0)
      return false;
  }
  return true;
}

std::vector<std::string> DefaultRecognizerSpecsFor(
    const std::vector<View>& views) {
  return AllViewsGrey(views) ? GreyRecognizerSpecs() : DefaultRecognizerSpecs();
}

namespace {

// Training depends on the order of the views (k-means samples, FLANN's
// trees, the folds). Each object's views go together, the objects in label
// order, each object's views in the order given: the model then does not
// depend on the order in which objects were added to a gallery. `given`
// itself when already in that order (eval's datasets come sorted), else a
// sorted copy in `sorted`.
const std::vector<View>& InTrainingOrder(const std::vector<View>& given,
                                         std::vector<View>& sorted) {
  if (given.empty()) throw Error("training: no views");
  const auto by_label = [](const View& a, const View& b) {
    return a.label < b.label;
  };
  if (std::is_sorted(given.begin(), given.end(), by_label)) return given;
  sorted = given;
  std::stable_sort(sorted.begin(), sorted.end(), by_label);
  return sorted;
}

// The untrained recognizers of `specs` that can learn from some view, with
// their specs; the others are left out (logged).
OutOfFoldTraining CreateLearners(const std::vector<View>& views,
                                 const std::vector<std::string>& specs,
                                 const RecognizerRegistry& registry) {
  if (specs.empty()) throw Error("training: no recognizers");
  OutOfFoldTraining out;
  for (const std::string& spec : specs) {
    std::unique_ptr<Recognizer> r = registry.Create(spec);
    const bool can = std::any_of(views.begin(), views.end(),
                                 [&](auto& v) { return CanLearnFrom(*r, v); });
    if (!can) {
      OBJREC_LOG_INFO("{}: no view has what it needs; left out", spec);
      continue;
    }
    out.specs.push_back(spec);
    out.recognizers.push_back(std::move(r));
  }
  if (out.recognizers.empty())
    throw Error("training: no recognizer can learn from these views");
  return out;
}

// `views` followed by their turned views (TurnedViews): what the final
// models of a training learn (the stacking set's training views, in its
// order; the augmented copies are only scored).
std::vector<View> WithTurnedViews(const std::vector<View>& views,
                                  const std::vector<double>& turned_views) {
  std::vector<View> out = views;
  std::vector<View> turned = TurnedViews(views, turned_views);
  out.insert(out.end(), std::make_move_iterator(turned.begin()),
             std::make_move_iterator(turned.end()));
  return out;
}

// The views of `views` that `recognizer` can learn from.
std::vector<View> LearnableViews(const Recognizer& recognizer,
                                 const std::vector<View>& views) {
  std::vector<View> out;
  for (const View& v : views)
    if (CanLearnFrom(recognizer, v)) out.push_back(v);
  return out;
}

// Trains each of `learners` on the views of `views` (in training order)
// and their turned views that it can learn from: the final models of a
// training, without out-of-fold scoring. Fills learners.train_s.
void TrainFinalModels(const std::vector<View>& views,
                      const std::vector<double>& turned_views,
                      const TrainingContext& context,
                      OutOfFoldTraining& learners) {
  const std::vector<View> all = WithTurnedViews(views, turned_views);
  const int n = static_cast<int>(learners.recognizers.size());
  for (int r = 0; r < n; ++r) {
    context.Report("training " + learners.specs[r], r, n);
    const auto start = std::chrono::steady_clock::now();
    const std::vector<View> learnable =
        LearnableViews(*learners.recognizers[r], all);
    learners.recognizers[r]->Train(learnable, context);
    learners.train_s.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count());
    OBJREC_LOG_INFO("{}: trained on {} views in {:.1f} s", learners.specs[r],
                    learnable.size(), learners.train_s.back());
  }
  context.Report("training recognizers", n, n);
}

}  // namespace

OutOfFoldTraining TrainRecognizersOutOfFold(
    const std::vector<View>& given, const std::vector<std::string>& specs,
    const RecognizerRegistry& registry, const StackingOptions& stacking,
    const TrainingContext& context) {
  std::vector<View> sorted;
  const std::vector<View>& views = InTrainingOrder(given, sorted);
  OutOfFoldTraining out = CreateLearners(views, specs, registry);
  const StackingSet set = MakeStackingSet(
      views, stacking, MixSeed(context.seed, kStackingSeed), context.pool);
  const int n = static_cast<int>(out.recognizers.size());
  for (int r = 0; r < n; ++r) {
    context.Report("training " + out.specs[r], r, n);
    const auto start = std::chrono::steady_clock::now();
    FusionSamples one = TrainOutOfFold({out.recognizers[r].get()},
                                       {out.specs[r]}, set, context);
    out.train_s.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
            .count());
    OBJREC_LOG_INFO(
        "{}: trained out of fold on {} views ({} samples) in {:.1f} s",
        out.specs[r], views.size(), one.scores.size(), out.train_s.back());
    if (r == 0) {
      out.samples = std::move(one);
      out.samples.recognizers = out.specs;
      continue;
    }
    for (size_t i = 0; i < out.samples.scores.size(); ++i)
      out.samples.scores[i].push_back(std::move(one.scores[i][0]));
  }
  context.Report("training recognizers", n, n);
  return out;
}

OutOfFoldTraining TrainRecognizers(const std::vector<View>& given,
                                   const std::vector<std::string>& specs,
                                   const RecognizerRegistry& registry,
                                   const std::vector<double>& turned_views,
                                   const TrainingContext& context) {
  std::vector<View> sorted;
  const std::vector<View>& views = InTrainingOrder(given, sorted);
  OutOfFoldTraining out = CreateLearners(views, specs, registry);
  TrainFinalModels(views, turned_views, context, out);
  return out;
}

std::string TurnedViewsText(const std::vector<double>& factors) {
  if (factors.empty()) return "none";
  std::string text;
  for (double f : factors) {
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%g", f);
    if (!text.empty()) text += ",";
    text += buffer;
  }
  return text;
}

std::vector<double> ParseTurnedViews(const std::string& text) {
  const std::string expected =
      "turned views: expected \"none\" or a comma list of at most 4 factors "
      "in [0.2, 0.99] (such as 0.7), got \"" +
      text + "\"";
  if (text == "none") return {};
  const std::vector<std::string> fields = SplitCsvLine(text);
  if (fields.empty()) throw Error(expected);
  StackingOptions check;
  check.turned_views.clear();
  for (const std::string& field : fields) {
    char* stop = nullptr;
    const double f = std::strtod(field.c_str(), &stop);
    if (field.empty() || !stop || *stop != '\0') throw Error(expected);
    check.turned_views.push_back(f);
  }
  try {
    check.Check();
  } catch (const Error&) {
    throw Error(expected);
  }
  return check.turned_views;
}

std::vector<std::string> RecognitionTrainingOptions::SpecsFor(
    const std::vector<View>& views) const {
  return recognizers.empty() ? DefaultRecognizerSpecsFor(views) : recognizers;
}

void RecognitionTrainingOptions::Check() const {
  stacking.Check();
  fusion.Check();
  CheckStackingFitsFusion(stacking, fusion);
}

RecognitionModel::RecognitionModel() = default;
RecognitionModel::~RecognitionModel() = default;
RecognitionModel::RecognitionModel(RecognitionModel&&) noexcept = default;
RecognitionModel& RecognitionModel::operator=(RecognitionModel&&) noexcept =
    default;

RecognitionModel RecognitionModel::Train(
    const std::vector<View>& views, const RecognitionTrainingOptions& options,
    const RecognizerRegistry& registry, const TrainingContext& context) {
  options.Check();
  RecognitionModel model;
  if (options.fusion_model) {
    model.fusion_.Load(*options.fusion_model);
    if (!model.fusion_.GalleryIndependent())
      throw Error("the given fusion model (" + model.fusion_.options().Name() +
                  ") is tied to the objects it was trained on; only a fusion "
                  "shared by all objects (object features) can be given");
    std::vector<View> sorted;
    const std::vector<View>& ordered = InTrainingOrder(views, sorted);
    OutOfFoldTraining trained =
        CreateLearners(ordered, options.SpecsFor(views), registry);
    // Checked before the (long) training.
    if (trained.specs != model.fusion_.recognizers())
      throw Error("the given fusion model fuses " +
                  JoinSpecs(model.fusion_.recognizers()) +
                  "; these views train " + JoinSpecs(trained.specs));
    TrainFinalModels(ordered, options.stacking.turned_views, context, trained);
    model.specs_ = std::move(trained.specs);
    model.recognizers_ = std::move(trained.recognizers);
    model.UpdateLabels();
    return model;
  }
  OutOfFoldTraining trained = TrainRecognizersOutOfFold(
      views, options.SpecsFor(views), registry, options.stacking, context);
  context.Report("training the fusion", 0, 1);
  const auto start = std::chrono::steady_clock::now();
  model.fusion_ = FusionModel(options.fusion);
  model.fusion_.Train(trained.samples, context.Derive(kFusionSeed));
  OBJREC_LOG_INFO(
      "{}: trained on {} samples in {:.2f} s", options.fusion.Name(),
      trained.samples.scores.size(),
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count());
  context.Report("training the fusion", 1, 1);
  model.specs_ = std::move(trained.specs);
  model.recognizers_ = std::move(trained.recognizers);
  model.UpdateLabels();
  return model;
}

bool RecognitionModel::Add(const std::vector<View>& given,
                           const std::vector<View>& all_given,
                           const std::vector<double>& turned_views,
                           const TrainingContext& context) {
  if (!trained()) throw Error("recognition model is not trained");
  if (!fusion_.GalleryIndependent()) return false;
  // The final models of Train() learned every view and its turned views.
  const std::vector<View> views = WithTurnedViews(given, turned_views);
  // Every view and its turned views, made only when a recognizer cannot
  // add incrementally and must be retrained.
  std::optional<std::vector<View>> all_views;
  // New models first, so that a failure leaves this one as it was.
  std::vector<std::unique_ptr<Recognizer>> updated;
  for (size_t r = 0; r < recognizers_.size(); ++r) {
    const Recognizer& old = *recognizers_[r];
    const std::vector<View> learnable = LearnableViews(old, views);
    context.Report("adding to " + specs_[r], static_cast<int>(r),
                   static_cast<int>(recognizers_.size()));
    std::unique_ptr<Recognizer> next = old.NewUntrained();
    next->Load(old.Save());
    if (!learnable.empty() && !next->Add(learnable, context)) {
      if (!all_views) all_views = WithTurnedViews(all_given, turned_views);
      next = old.NewUntrained();
      next->Train(LearnableViews(old, *all_views), context);
    }
    updated.push_back(std::move(next));
  }
  context.Report("adding views", static_cast<int>(recognizers_.size()),
                 static_cast<int>(recognizers_.size()));
  recognizers_ = std::move(updated);
  UpdateLabels();
  return true;
}

void RecognitionModel::UpdateLabels() {
  // The recognizers' objects: a gallery-independent fusion may have been
  // trained on other objects.
  std::vector<std::string> names;
  for (const auto& r : recognizers_)
    for (const std::string& label : r->Labels().labels())
      names.push_back(label);
  labels_ = LabelSet(names);
}

std::vector<Scores> RecognitionModel::ScoreAll(
    const Candidate& candidate, ThreadPool* pool,
    std::vector<double>* times_ms) const {
  std::vector<Scores> scores(recognizers_.size());
  std::vector<double> ms(recognizers_.size());
  TrainingContext{pool, 0}.ParallelFor(
      static_cast<int>(recognizers_.size()), [&](int r) {
        const auto start = std::chrono::steady_clock::now();
        const Recognizer& recognizer = *recognizers_[r];
        scores[r] =
            recognizer.Labels().empty()
                ? Scores::CannotScore(labels_.size(), Polarity::kSimilarity)
                : MapScores(recognizer.Score(candidate), recognizer.Labels(),
                            labels_);
        ms[r] = std::chrono::duration<double, std::milli>(
                    std::chrono::steady_clock::now() - start)
                    .count();
      });
  if (times_ms) *times_ms = std::move(ms);
  return scores;
}

std::map<std::string, std::vector<uint8_t>> RecognitionModel::Save() const {
  if (!trained()) throw Error("recognition model is not trained");
  std::map<std::string, std::vector<uint8_t>> parts;
  for (size_t r = 0; r < recognizers_.size(); ++r)
    parts[kRecognizerPrefix + specs_[r]] = recognizers_[r]->Save();
  parts[kFusionPart] = fusion_.Save();
  return parts;
}

RecognitionModel RecognitionModel::Load(
    const std::map<std::string, std::vector<uint8_t>>& parts,
    const RecognizerRegistry& registry) {
  const auto fusion = parts.find(kFusionPart);
  if (fusion == parts.end())
    throw Error("recognition model: no fusion model stored");
  RecognitionModel model;
  model.fusion_.Load(fusion->second);
  for (const std::string& spec : model.fusion_.recognizers()) {
    const auto part = parts.find(kRecognizerPrefix + spec);
    if (part == parts.end())
      throw Error("recognition model: the fusion needs recognizer '" + spec +
                  "', which is not stored");
    std::unique_ptr<Recognizer> r = registry.Create(spec);
    r->Load(part->second);
    model.specs_.push_back(spec);
    model.recognizers_.push_back(std::move(r));
  }
  model.UpdateLabels();
  // A fusion with one classifier per object expects the scores of exactly
  // the objects it was trained on.
  if (!model.fusion_.GalleryIndependent() &&
      !(model.fusion_.labels() == model.labels_))
    throw Error(
        "recognition model: the fusion was trained on other objects than "
        "the recognizers know (" +
        std::to_string(model.fusion_.labels().size()) + " against " +
        std::to_string(model.labels_.size()) + "); retrain");
  return model;
}

}  // namespace objrec
