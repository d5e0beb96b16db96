#include "objrec/fusion/fusion_model.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <string>

#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/random.h"

namespace objrec {
namespace {

// 2: trees and perceptrons in objrec's own form (ml_models.h), not
// OpenCV's YAML. 3: FusionOptions::unknown_negatives is stored (version 2
// models read as 0, which is how they were trained). 4: failure_copies and
// failure_probability are stored (older models read as 0 copies). 5:
// failure_rank is stored (version 4 models read as 0, the swap they were
// trained with). 6: the SVM's Platt folds are stored (older models read as
// 5, which they were trained with). 7: the shortlist is the average's top
// `shortlist` and every recognizer's top `shortlist_each` (older models
// read as shortlist_each = their stored depth, shortlist = 0).
constexpr uint32_t kVersion = 7;
constexpr uint32_t kOldestVersion = 2;
// Seed purposes (TrainingContext::Derive).
constexpr uint64_t kClassifierSeed = 0xc1a5;
constexpr uint64_t kNegativeSeed = 0x4e67;
constexpr uint64_t kCalibrationSeed = 0xca1b;
constexpr uint64_t kFailureSeed = 0xfa17;

void WriteOptions(BlobWriter& w, const FusionOptions& o) {
  w.Write<int32_t>(static_cast<int32_t>(o.features));
  w.Write<int32_t>(o.score_features.top_k);
  w.Write<uint8_t>(o.score_features.missing_indicators ? 1 : 0);
  const ClassifierOptions& c = o.classifier;
  w.Write<int32_t>(static_cast<int32_t>(c.type));
  w.Write(c.svm_gamma);
  w.Write(c.svm_cost);
  w.Write(c.svm_positive_weight);
  w.Write<int32_t>(c.tree_min_samples);
  w.Write<int32_t>(c.tree_max_depth);
  w.Write<int32_t>(c.mlp_hidden);
  w.Write<int32_t>(c.mlp_iterations);
  w.Write<uint8_t>(o.per_object ? 1 : 0);
  w.Write<int32_t>(o.shortlist);
  w.Write<int32_t>(o.max_negatives);
  w.Write(o.threshold);
  w.Write(o.target_false_accept);
  w.Write<int32_t>(o.calibration_folds);
  w.Write<int32_t>(o.unknown_negatives);
  w.Write<int32_t>(o.failure_copies);
  w.Write(o.failure_probability);
  w.Write<int32_t>(o.failure_rank);
  w.Write<int32_t>(c.svm_platt_folds);
  w.Write<int32_t>(o.shortlist_each);
}

FusionOptions ReadOptions(BlobReader& r) {
  FusionOptions o;
  o.unknown_negatives = 0;
  const int32_t features = r.Read<int32_t>();
  if (features != 0 && features != 1)
    throw Error("fusion model: unknown feature set");
  o.features = static_cast<FusionFeatures>(features);
  o.score_features.top_k = r.Read<int32_t>();
  o.score_features.missing_indicators = r.Read<uint8_t>() != 0;
  ClassifierOptions& c = o.classifier;
  const int32_t type = r.Read<int32_t>();
  if (type < 0 || type > 2) throw Error("fusion model: unknown classifier");
  c.type = static_cast<ClassifierType>(type);
  c.svm_gamma = r.Read<double>();
  c.svm_cost = r.Read<double>();
  c.svm_positive_weight = r.Read<double>();
  c.tree_min_samples = r.Read<int32_t>();
  c.tree_max_depth = r.Read<int32_t>();
  c.mlp_hidden = r.Read<int32_t>();
  c.mlp_iterations = r.Read<int32_t>();
  o.per_object = r.Read<uint8_t>() != 0;
  o.shortlist = r.Read<int32_t>();
  o.max_negatives = r.Read<int32_t>();
  o.threshold = r.Read<double>();
  o.target_false_accept = r.Read<double>();
  o.calibration_folds = r.Read<int32_t>();
  if (r.version() >= 3) o.unknown_negatives = r.Read<int32_t>();
  // Models of version 3 and older were trained without failure copies.
  o.failure_copies = 0;
  if (r.version() >= 4) {
    o.failure_copies = r.Read<int32_t>();
    o.failure_probability = r.Read<double>();
  }
  o.failure_rank = r.version() >= 5 ? r.Read<int32_t>() : 0;
  c.svm_platt_folds = r.version() >= 6 ? r.Read<int32_t>() : kLibsvmPlattFolds;
  if (r.version() >= 7) {
    o.shortlist_each = r.Read<int32_t>();
  } else {
    // The depth under every recognizer, as they were trained.
    o.shortlist_each = o.shortlist;
    o.shortlist = 0;
  }
  o.Check();
  return o;
}

void CheckFailureRank(int rank) {
  if (rank != 0 && (rank < 2 || rank > 1000))
    throw Error(
        "fusion: failure_rank must be 0 (another object's scores) "
        "or in [2, 1000], got " +
        std::to_string(rank));
}

// AddFailureCopies' demotion: moves `truth` in `s`'s ranking to a position
// drawn uniformly from those below its own, down to `rank` (1 is the
// best); the objects it passes move up one place each. The values stay in
// their ranked order: each place keeps its value, so only which object
// holds it changes. False (and `s` unchanged) when `truth` is not scored
// or already at `rank` or below.
bool Demote(Scores& s, ObjectId truth, int rank, std::mt19937_64& rng) {
  std::vector<ObjectId> ranking = s.Ranking();
  const int own = static_cast<int>(
      std::find(ranking.begin(), ranking.end(), truth) - ranking.begin());
  const int lowest = std::min(rank, static_cast<int>(ranking.size())) - 1;
  if (own >= lowest) return false;
  const int to = std::uniform_int_distribution<int>(own + 1, lowest)(rng);
  std::vector<double> ranked;
  for (ObjectId o : ranking) ranked.push_back(s.values[o]);
  ranking.erase(ranking.begin() + own);
  ranking.insert(ranking.begin() + to, truth);
  for (size_t k = 0; k < ranking.size(); ++k) s.values[ranking[k]] = ranked[k];
  return true;
}

// `scores` as if `object` were not in the gallery: no recognizer has a
// score for it, so ranks, gaps and the average are those of the other
// objects.
std::vector<Scores> WithoutObject(const std::vector<Scores>& scores,
                                  ObjectId object) {
  std::vector<Scores> without = scores;
  for (Scores& s : without) {
    s.valid[object] = false;
    if (!s.AnyValid() && s.abstention == Abstention::kNone)
      s.abstention = Abstention::kNoEvidence;
  }
  return without;
}

// True when some recognizer has a valid score for `object`: false for the
// samples of an object held out of the fold models (a real unknown).
bool Scored(const std::vector<Scores>& scores, ObjectId object) {
  for (const Scores& s : scores)
    if (s.valid[object]) return true;
  return false;
}

// Calibrate on the real unknowns alone when there are at least this many.
constexpr int kMinRealUnknowns = 10;

}  // namespace

std::string FusionFeaturesName(FusionFeatures features) {
  return features == FusionFeatures::kRank ? "rank" : "object";
}

FusionFeatures ParseFusionFeatures(const std::string& name) {
  if (name == "rank") return FusionFeatures::kRank;
  if (name == "object") return FusionFeatures::kObject;
  throw Error("unknown fusion features '" + name + "' (valid: rank, object)");
}

void FusionOptions::Check() const {
  score_features.Check();
  classifier.Check();
  RequireInRange("fusion: shortlist", shortlist, 0, 1000);
  RequireInRange("fusion: shortlist_each", shortlist_each, 0, 1000);
  if (shortlist == 0 && shortlist_each == 0)
    throw Error(
        "fusion: shortlist and shortlist_each are both 0 (nothing "
        "would be classified)");
  if (max_negatives < 0) throw Error("fusion: max_negatives must be >= 0");
  RequireInRange("fusion: unknown_negatives", unknown_negatives, 0, 1000);
  RequireInRange("fusion: threshold", threshold, 0.0, 1.0);
  RequireInRange("fusion: target false-accept rate", target_false_accept, 0.0,
                 1.0, Ends::kOpenHigh);
  RequireInRange("fusion: calibration folds", calibration_folds, 2, 20);
  RequireInRange("fusion: failure_copies", failure_copies, 0, 8);
  RequireInRange("fusion: failure_probability", failure_probability, 0.0, 1.0,
                 Ends::kOpen);
  CheckFailureRank(failure_rank);
}

std::string FusionOptions::Name() const {
  return "fusion:" + classifier.Spec() + "/" + FusionFeaturesName(features) +
         (features == FusionFeatures::kObject && per_object ? "-per-object"
                                                            : "");
}

void FusionSamples::Check() const {
  if (labels.size() < 2) throw Error("fusion: needs at least 2 objects");
  if (recognizers.empty()) throw Error("fusion: needs at least 1 recognizer");
  if (scores.size() != truth.size())
    throw Error("fusion: one true object per sample needed");
  if (!leaked.empty() && leaked.size() != scores.size())
    throw Error("fusion: one leak flag per sample needed");
  if (scores.empty()) throw Error("fusion: no training samples");
  for (size_t i = 0; i < scores.size(); ++i) {
    if (scores[i].size() != recognizers.size())
      throw Error("fusion: sample " + std::to_string(i) + " has " +
                  std::to_string(scores[i].size()) + " scores for " +
                  std::to_string(recognizers.size()) + " recognizers");
    for (const Scores& s : scores[i])
      if (s.size() != labels.size() ||
          s.valid.size() != static_cast<size_t>(labels.size()))
        throw Error("fusion: sample " + std::to_string(i) +
                    " is not scored over the " + std::to_string(labels.size()) +
                    " objects");
    if (truth[i] < 0 || truth[i] >= labels.size())
      throw Error("fusion: sample " + std::to_string(i) +
                  " has no valid true object");
  }
}

FusionSamples FusionSamples::Subset(const std::vector<int>& indices) const {
  FusionSamples out;
  out.labels = labels;
  out.recognizers = recognizers;
  for (int i : indices) {
    out.scores.push_back(scores.at(i));
    out.truth.push_back(truth.at(i));
    if (!leaked.empty()) out.leaked.push_back(leaked.at(i));
  }
  return out;
}

struct FusionModel::TrainingRows {
  std::vector<std::vector<float>> rows;
  std::vector<ObjectId> object;  // kObject: the row's object; kRank: -1.
  std::vector<ObjectId> truth;   // The true object of the row's sample.
};

FusionModel::FusionModel(const FusionOptions& options) : options_(options) {
  options_.Check();
}
FusionModel::~FusionModel() = default;
FusionModel::FusionModel(FusionModel&&) noexcept = default;
FusionModel& FusionModel::operator=(FusionModel&&) noexcept = default;

bool FusionModel::GalleryIndependent() const { return options_.Shared(); }

FusionModel::TrainingRows FusionModel::MakeRows(const FusionSamples& samples,
                                                const std::vector<int>& subset,
                                                uint64_t failure_seed) const {
  if (options_.failure_copies == 0 || samples.leaked.empty())
    return RowsOf(samples, subset);
  // The subset and its failure copies.
  const FusionSamples with_copies = AddFailureCopies(
      samples.Subset(subset), options_.failure_copies,
      options_.failure_probability, options_.failure_rank, failure_seed);
  std::vector<int> all(with_copies.scores.size());
  std::iota(all.begin(), all.end(), 0);
  return RowsOf(with_copies, all);
}

FusionModel::TrainingRows FusionModel::RowsOf(
    const FusionSamples& samples, const std::vector<int>& subset) const {
  TrainingRows out;
  for (int i : subset) {
    const std::vector<Scores>& scores = samples.scores[i];
    if (options_.features == FusionFeatures::kRank) {
      out.rows.push_back(RankFeatures(scores, options_.score_features));
      out.object.push_back(-1);
      out.truth.push_back(samples.truth[i]);
      continue;
    }
    // Only shortlisted pairs: recognition classifies no others, so a
    // true object outside the shortlist teaches nothing usable.
    for (ObjectId j :
         Shortlist(scores, options_.shortlist, options_.shortlist_each)) {
      out.rows.push_back(ObjectFeatures(scores, j, options_.score_features));
      out.object.push_back(j);
      out.truth.push_back(samples.truth[i]);
    }
    if (options_.unknown_negatives == 0 || !Scored(scores, samples.truth[i]))
      continue;
    // The sample as an unknown object: its best other objects, all
    // negatives.
    const std::vector<Scores> without = WithoutObject(scores, samples.truth[i]);
    const Scores average = AverageOfStandardizedScores(without);
    std::vector<ObjectId> best;
    for (ObjectId j = 0; j < average.size(); ++j)
      if (average.valid[j]) best.push_back(j);
    const size_t count =
        std::min(best.size(), static_cast<size_t>(options_.unknown_negatives));
    std::partial_sort(
        best.begin(), best.begin() + count, best.end(),
        [&](ObjectId a, ObjectId b) {
          return average.values[a] > average.values[b] ||
                 (average.values[a] == average.values[b] && a < b);
        });
    for (size_t r = 0; r < count; ++r) {
      out.rows.push_back(
          ObjectFeatures(without, best[r], options_.score_features));
      out.object.push_back(best[r]);
      out.truth.push_back(samples.truth[i]);
    }
  }
  return out;
}

void FusionModel::Fit(const TrainingRows& input, int num_objects,
                      const TrainingContext& context) {
  if (input.rows.empty())
    throw Error("fusion: no training rows (no recognizer scored a sample)");
  scaler_.Fit(input.rows);
  std::vector<std::vector<float>> rows = input.rows;
  for (auto& row : rows) scaler_.Apply(row);
  const bool one_per_object = !options_.Shared();
  const int count = one_per_object ? num_objects : 1;
  std::vector<std::unique_ptr<BinaryClassifier>> classifiers(count);
  context.ParallelFor(count, [&](int k) {
    std::vector<std::vector<float>> x;
    std::vector<int> y;
    std::vector<int> negatives;
    for (size_t r = 0; r < rows.size(); ++r) {
      if (!one_per_object) {
        x.push_back(rows[r]);
        y.push_back(input.object[r] == input.truth[r] ? 1 : 0);
      } else if (options_.features == FusionFeatures::kObject) {
        if (input.object[r] != k) continue;
        x.push_back(rows[r]);
        y.push_back(input.truth[r] == k ? 1 : 0);
      } else if (input.truth[r] == k) {
        x.push_back(rows[r]);
        y.push_back(1);
      } else {
        negatives.push_back(static_cast<int>(r));
      }
    }
    if (options_.max_negatives > 0 &&
        static_cast<int>(negatives.size()) > options_.max_negatives) {
      std::mt19937_64 rng(MixSeed(context.seed, kNegativeSeed, k));
      std::shuffle(negatives.begin(), negatives.end(), rng);
      negatives.resize(options_.max_negatives);
      std::sort(negatives.begin(), negatives.end());
    }
    for (int r : negatives) {
      x.push_back(rows[r]);
      y.push_back(0);
    }
    if (x.empty()) {
      // An object no sample shortlisted: never confident.
      x.push_back(std::vector<float>(scaler_.size(), 0.0f));
      y.push_back(0);
    }
    classifiers[k] = MakeClassifier(options_.classifier);
    classifiers[k]->Train(x, y, context.Derive(kClassifierSeed, k));
  });
  classifiers_ = std::move(classifiers);
}

FusionSamples AddFailureCopies(const FusionSamples& samples, int copies,
                               double probability, int rank, uint64_t seed) {
  samples.Check();
  RequireInRange("fusion: failure copies", copies, 0, 8);
  RequireInRange("fusion: failure probability", probability, 0.0, 1.0,
                 Ends::kOpen);
  CheckFailureRank(rank);
  FusionSamples out = samples;
  if (samples.leaked.empty()) return out;
  const int n = static_cast<int>(samples.scores.size());
  // Per object, its samples: a swap's partner is drawn from those of the
  // others.
  std::vector<std::vector<int>> by_object(samples.labels.size());
  for (int i = 0; i < n; ++i) by_object[samples.truth[i]].push_back(i);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int copy = 0; copy < copies; ++copy) {
    for (int i = 0; i < n; ++i) {
      const ObjectId truth = samples.truth[i];
      const int others = n - static_cast<int>(by_object[truth].size());
      if (!samples.leaked[i] || (rank == 0 && others == 0) ||
          !Scored(samples.scores[i], truth))
        continue;
      std::vector<Scores> scores = samples.scores[i];
      bool replaced = false;
      for (size_t r = 0; r < scores.size(); ++r) {
        if (unit(rng) >= probability) continue;
        if (rank > 0) {
          replaced |= Demote(scores[r], truth, rank, rng);
          continue;
        }
        // The k-th sample, in order, of an object other than `truth`: k
        // plus the samples of `truth` (ascending) at or before it.
        int partner = std::uniform_int_distribution<int>(0, others - 1)(rng);
        for (int own : by_object[truth]) {
          if (own > partner) break;
          ++partner;
        }
        scores[r] = samples.scores[partner][r];
        replaced = true;
      }
      if (!replaced) continue;
      out.scores.push_back(std::move(scores));
      out.truth.push_back(truth);
      out.leaked.push_back(true);
    }
  }
  return out;
}

void FusionModel::Train(const FusionSamples& samples,
                        const TrainingContext& context) {
  samples.Check();
  std::vector<int> all(samples.scores.size());
  std::iota(all.begin(), all.end(), 0);
  FusionModel trained(options_);
  trained.labels_ = samples.labels;
  trained.recognizers_ = samples.recognizers;
  const TrainingRows rows =
      trained.MakeRows(samples, all, MixSeed(context.seed, kFailureSeed));
  OBJREC_LOG_DEBUG(
      "{}: {} training rows from {} samples ({:.1f} per sample)",
      options_.Name(), rows.rows.size(), samples.scores.size(),
      static_cast<double>(rows.rows.size()) / samples.scores.size());
  trained.Fit(rows, samples.labels.size(), context);
  if (options_.target_false_accept > 0)
    trained.options_.threshold = CalibrateThreshold(samples, context);
  *this = std::move(trained);
}

double FusionModel::CalibrateThreshold(const FusionSamples& samples,
                                       const TrainingContext& context) const {
  // Folds of whole objects, so that no sample is judged by a model that
  // learned another view of its object (a held-out object's views are
  // alike: learning one would make the others look known).
  const int n = static_cast<int>(samples.scores.size());
  const int m = samples.labels.size();
  std::vector<int> objects(m);
  std::iota(objects.begin(), objects.end(), 0);
  std::mt19937_64 rng(MixSeed(context.seed, kCalibrationSeed));
  std::shuffle(objects.begin(), objects.end(), rng);
  std::vector<int> object_fold(m);
  std::set<ObjectId> present(samples.truth.begin(), samples.truth.end());
  // Samples of one object alone leave no other object to learn from: keep
  // the fixed threshold.
  if (present.size() < 2) return options_.threshold;
  const int folds =
      std::min(options_.calibration_folds, static_cast<int>(present.size()));
  int next = 0;
  for (int o : objects)
    if (present.count(o)) object_fold[o] = next++ % folds;
  std::vector<double> unknown(n, 0.0);
  std::vector<bool> real(n);
  int num_real = 0;
  for (int i = 0; i < n; ++i) {
    real[i] = !Scored(samples.scores[i], samples.truth[i]);
    num_real += real[i];
  }
  context.ParallelFor(folds, [&](int f) {
    std::vector<int> train, test;
    for (int i = 0; i < n; ++i)
      (object_fold[samples.truth[i]] == f ? test : train).push_back(i);
    FusionOptions options = options_;
    options.target_false_accept = 0;
    FusionModel fold(options);
    fold.labels_ = samples.labels;
    fold.recognizers_ = samples.recognizers;
    fold.Fit(fold.MakeRows(samples, train,
                           MixSeed(context.seed, kCalibrationSeed, f)),
             samples.labels.size(), context.Derive(kCalibrationSeed, f));
    for (int i : test) {
      const std::vector<double> confidences =
          fold.Confidences(WithoutObject(samples.scores[i], samples.truth[i]));
      double best_other = 0;
      for (int j = 0; j < static_cast<int>(confidences.size()); ++j)
        if (j != samples.truth[i])
          best_other = std::max(best_other, confidences[j]);
      unknown[i] = best_other;
    }
  });
  // Real unknowns (objects held out of the fold models) when there are
  // enough of them; else every sample as a simulated one.
  if (num_real >= kMinRealUnknowns) {
    std::vector<double> kept;
    for (int i = 0; i < n; ++i)
      if (real[i]) kept.push_back(unknown[i]);
    unknown = std::move(kept);
  }
  const int count = static_cast<int>(unknown.size());
  // Accept (confidence >= threshold) at most target * count of the unknown
  // candidates.
  std::sort(unknown.begin(), unknown.end(), std::greater<double>());
  const int allowed =
      static_cast<int>(std::floor(options_.target_false_accept * count));
  const double above = unknown[std::min(allowed, count - 1)];
  return std::clamp(std::nextafter(above, 2.0), 0.0, 1.0);
}

void FusionModel::CheckScores(const std::vector<Scores>& scores) const {
  if (!trained()) throw Error("fusion model is not trained");
  if (scores.size() != recognizers_.size())
    throw Error("fusion model expects the scores of " +
                std::to_string(recognizers_.size()) + " recognizers, got " +
                std::to_string(scores.size()));
  const int m = scores[0].size();
  for (const Scores& s : scores)
    if (s.size() != m || s.valid.size() != static_cast<size_t>(m))
      throw Error("fusion model: the recognizers score different objects");
  if (!GalleryIndependent() && m != labels_.size())
    throw Error("fusion model was trained on " +
                std::to_string(labels_.size()) +
                " objects and cannot score a gallery of " + std::to_string(m) +
                " (only shared object-feature models can)");
  if (m < 1) throw Error("fusion model: no objects to score");
}

std::vector<double> FusionModel::Confidences(
    const std::vector<Scores>& scores) const {
  CheckScores(scores);
  const int m = scores[0].size();
  std::vector<double> confidences(m, 0.0);
  if (options_.features == FusionFeatures::kRank) {
    std::vector<float> row = RankFeatures(scores, options_.score_features);
    scaler_.Apply(row);
    for (int j = 0; j < m; ++j)
      confidences[j] = classifiers_[j]->Probability(row);
    return confidences;
  }
  for (ObjectId j :
       Shortlist(scores, options_.shortlist, options_.shortlist_each)) {
    std::vector<float> row = ObjectFeatures(scores, j, options_.score_features);
    scaler_.Apply(row);
    confidences[j] =
        classifiers_[options_.per_object ? j : 0]->Probability(row);
  }
  return confidences;
}

FusionDecision FusionModel::DecideFrom(const std::vector<double>& confidences,
                                       double threshold) {
  FusionDecision decision;
  std::vector<ObjectId> order;
  for (int j = 0; j < static_cast<int>(confidences.size()); ++j)
    if (confidences[j] > 0) order.push_back(j);
  std::stable_sort(order.begin(), order.end(), [&](ObjectId a, ObjectId b) {
    return confidences[a] > confidences[b];
  });
  for (size_t r = 0; r < order.size(); ++r)
    decision.ranking.push_back(
        {order[r], confidences[order[r]], static_cast<int>(r)});
  if (order.empty()) return decision;
  decision.confidence = confidences[order[0]];
  if (decision.confidence >= threshold) decision.object = order[0];
  return decision;
}

FusionDecision FusionModel::Decide(const std::vector<Scores>& scores) const {
  return DecideFrom(Confidences(scores), threshold());
}

std::vector<uint8_t> FusionModel::Save() const {
  if (!trained()) throw Error("fusion model is not trained: nothing to save");
  BlobWriter writer("fusion", kVersion);
  WriteOptions(writer, options_);
  writer.WriteStrings(labels_.labels());
  writer.WriteStrings(recognizers_);
  scaler_.Save(writer);
  writer.Write<uint64_t>(classifiers_.size());
  for (const auto& c : classifiers_) c->Save(writer);
  return writer.Finish();
}

void FusionModel::Load(const std::vector<uint8_t>& blob) {
  BlobReader reader(blob, "fusion", kOldestVersion, kVersion);
  FusionModel loaded(ReadOptions(reader));
  loaded.labels_ = LabelSet(reader.ReadStrings());
  loaded.recognizers_ = reader.ReadStrings();
  loaded.scaler_.Load(reader);
  const uint64_t count = reader.Read<uint64_t>();
  const bool one_per_object = !loaded.options_.Shared();
  if (loaded.recognizers_.empty() || loaded.labels_.size() < 2 ||
      count !=
          static_cast<uint64_t>(one_per_object ? loaded.labels_.size() : 1))
    throw Error("fusion model: corrupt classifier count");
  const int expected =
      loaded.options_.features == FusionFeatures::kRank
          ? RankFeatureLength(loaded.labels_.size(),
                              static_cast<int>(loaded.recognizers_.size()),
                              loaded.options_.score_features)
          : ObjectFeatureLength(static_cast<int>(loaded.recognizers_.size()),
                                loaded.options_.score_features);
  if (loaded.scaler_.size() != expected)
    throw Error("fusion model: corrupt feature scaler");
  for (uint64_t k = 0; k < count; ++k) {
    auto classifier = MakeClassifier(loaded.options_.classifier);
    classifier->Load(reader);
    if (classifier->Dimension() != expected)
      throw Error("fusion model: corrupt classifier dimension");
    loaded.classifiers_.push_back(std::move(classifier));
  }
  reader.Finish();
  *this = std::move(loaded);
}

}  // namespace objrec
