#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "objrec/core/scores.h"
#include "objrec/core/training_context.h"
#include "objrec/fusion/classifier.h"
#include "objrec/fusion/score_features.h"

namespace objrec {

// Which features the fusion classifiers see.
enum class FusionFeatures {
  // "rank": paper A's rank features of the whole candidate, (m + 2k - 1) n
  // long; one classifier per object; tied to the gallery it was trained on.
  kRank,
  // "object": ObjectFeatures of each (candidate, object) pair, of a fixed
  // length; one classifier shared by all objects (or one per object), so a
  // shared model works unchanged on another gallery.
  kObject,
};

// "rank", "object".
std::string FusionFeaturesName(FusionFeatures features);
// Throws objrec::Error listing the valid names.
FusionFeatures ParseFusionFeatures(const std::string& name);

// Options of the score fusion (paper A §IV). Defaults: see each field;
// bench/results.md has the measurements behind them.
struct FusionOptions {
  // Default kObject (our improvement; kRank is paper A).
  FusionFeatures features = FusionFeatures::kObject;
  ScoreFeatureOptions score_features;
  ClassifierOptions classifier;
  // kObject only: one classifier per object instead of one shared by all
  // (default false). kRank always trains one per object (paper A).
  bool per_object = false;
  // kObject: the pairs (candidate, object) that are classified, in training
  // and in recognition, are the candidate's Shortlist(): the top
  // `shortlist` objects of paper B's average (default 5) and the top
  // `shortlist_each` objects of every single recognizer (default 1: each
  // one's first answer). Other objects get confidence 0. Version 6 and
  // older models classified the top 5 of every recognizer (they read as
  // shortlist 0 and shortlist_each their stored depth): about 17 objects
  // per sample of COIL-100 with six recognizers, against about 5 now,
  // so the classifier trains about 4x faster, and on COIL-100's tuning
  // objects it named as many views or more. Without every recognizer's
  // first answer a recognizer that alone is right can lose its answer (3
  // points on fusion_model_test's samples). bench/results.md, "The
  // average's shortlist". Each in [0, 1000], not both 0.
  int shortlist = 5;
  int shortlist_each = 1;
  // kObject: per training sample, this many more negative pairs: the
  // sample's best objects once its own object is taken out of its scores
  // (as if that object were not in the gallery), best first by paper B's
  // average. They show the classifier what the best answer for an unknown
  // object looks like, which the sample's ordinary negatives (objects
  // ranked below its own) do not: for an open world, where objects the
  // gallery lacks must be rejected. They also make the classifier reject
  // known views with weak scores, which costs top-1 with few training
  // views (bench/results.md: with 4 COIL views AUROC of known vs unknown
  // 0.891 -> 0.976 at 2, closed-set top-1 -0.003; with 1 view top-1 -0.10).
  // Default 0 (off, as paper A).
  int unknown_negatives = 0;
  // Simulated recognizer failures (ours): Train() learns from
  // failure_copies more copies of every leaked sample (FusionSamples::leaked:
  // those of objects with a single view), in each of which every recognizer
  // fails with probability failure_probability (AddFailureCopies). With
  // one view per object the samples are copies of views the recognizers
  // learned (the leak of fusion/stacking.h), on which nearly every
  // recognizer is right: the fusion then follows whichever recognizer is
  // most sure, and a new side of an object fools it. The copies show it
  // views on which one recognizer is wrong and the others are right.
  // failure_rank says how a recognizer fails: its true object drops to a
  // rank drawn uniformly from those below its own down to failure_rank (1
  // is the best; the objects it passes move up), as on a side of the
  // object it never saw; 0 instead gives it the scores of a random sample
  // of another object, as if it had taken the view for that one (the
  // kind of version 4 models). Samples of objects with several views are
  // real held-out views and get no copies. Chosen on COIL-100's objects
  // 2-31 with the full gallery (bench/results.md, "Simulated recognizer
  // failures" and "Failures that demote the true object"). Default 1 copy
  // at 0.2, rank 4; failure_copies in [0, 8] (0 is off),
  // failure_probability in (0, 1), failure_rank 0 or [2, 1000].
  int failure_copies = 1;
  double failure_probability = 0.2;
  int failure_rank = 4;
  // kRank: each object's classifier learns from all its positives and at
  // most this many negatives, drawn at random (0 = all, paper A; default 0).
  int max_negatives = 0;
  // A hypothesis below this confidence is rejected: the answer is "unknown"
  // (default 0.02, paper A §V-B).
  double threshold = 0.02;
  // When > 0, Train() replaces `threshold` by the confidence that accepts
  // this fraction of unknown candidates (the false-accept rate), estimated
  // on the training samples: each sample's best confidence for any object
  // once its own object is taken out of its scores (as if that object were
  // not in the gallery), from classifiers cross-validated over
  // calibration_folds folds of whole objects. When at least 10 samples are
  // of objects held out of the stacking's fold models (real unknowns:
  // their own object has no valid score), only those are used.
  // Default 0 (keep `threshold`).
  double target_false_accept = 0.0;
  int calibration_folds = 5;

  // Throws objrec::Error when a value is out of range.
  void Check() const;
  // "fusion:svm/object" and so on.
  std::string Name() const;
  // True for one classifier shared by all objects (kObject, not
  // per_object): the model scores any gallery and needs no positive sample
  // of every object.
  bool Shared() const {
    return features == FusionFeatures::kObject && !per_object;
  }
};

// What the fusion learns from: n recognizers' scores of training samples
// they were not trained on (out-of-fold, see fusion/stacking.h).
struct FusionSamples {
  // The gallery's objects; every Scores has one value per object.
  LabelSet labels;
  // The recognizers, in the order of each sample's scores (spec strings).
  std::vector<std::string> recognizers;
  // Per sample: one Scores per recognizer, over `labels`.
  std::vector<std::vector<Scores>> scores;
  // Per sample: the true object.
  std::vector<ObjectId> truth;
  // Per sample: true when the models that scored it had learned the view
  // it is a copy of (an augmented copy or turned view of an object's single
  // view: the leak of fusion/stacking.h). Empty means none did.
  std::vector<bool> leaked;

  // Throws objrec::Error unless the sizes agree and ids are in range.
  void Check() const;
  // The samples `indices` (in that order) with the same labels and
  // recognizers.
  FusionSamples Subset(const std::vector<int>& indices) const;
};

// `samples` followed by `copies` copies of each leaked sample whose own
// object some recognizer scored (FusionOptions::failure_copies), in order,
// in which each recognizer fails with probability `probability`. With
// `rank` >= 2 a failing recognizer's true object moves to a rank drawn
// uniformly from those below its own down to `rank` (1 is the best): the
// objects it passes move up one place each, and each place keeps its
// value; a recognizer that already ranks the true object at `rank` or
// below, or does not score it, is left alone. With `rank` 0 its scores
// are replaced by its scores of a random sample of another object. A copy
// in which no recognizer failed is left out; the copies count as leaked.
// Deterministic given `seed`. Throws objrec::Error for inconsistent samples
// or values out of range (see FusionOptions).
FusionSamples AddFailureCopies(const FusionSamples& samples, int copies,
                               double probability, int rank, uint64_t seed);

// The fused answer for one candidate.
struct FusionDecision {
  // The most confident object, or -1 ("unknown") when even it is below the
  // threshold or nothing could be scored.
  ObjectId object = -1;
  // The best confidence (also when rejected), in [0, 1].
  double confidence = 0;
  // Objects by confidence, best first (those the classifiers looked at;
  // the others have confidence 0 and are left out).
  std::vector<Hypothesis> ranking;
};

// Per-object binary classifiers over score features (paper A §IV-B): the
// confidence of object j for a candidate is classifier j's probability
// that the candidate shows j; the most confident object wins unless it is
// below the threshold. Thread safety: Train() and Load() alone; then
// Confidences() and Decide() are const and thread-safe.
class FusionModel {
 public:
  // Throws objrec::Error for invalid options.
  explicit FusionModel(const FusionOptions& options = {});
  ~FusionModel();
  FusionModel(FusionModel&&) noexcept;
  FusionModel& operator=(FusionModel&&) noexcept;

  // Learns from `samples` (out-of-fold scores). Per-object classifiers are
  // trained in parallel on context.pool; the model depends on the samples,
  // the options and context.seed only. Throws objrec::Error for inconsistent
  // samples or fewer than 2 objects.
  void Train(const FusionSamples& samples, const TrainingContext& context);

  bool trained() const { return !classifiers_.empty(); }
  const FusionOptions& options() const { return options_; }
  // The rejection threshold in use (options().threshold, or the calibrated
  // one).
  double threshold() const { return options_.threshold; }
  // The recognizers whose scores Confidences() expects, in order.
  const std::vector<std::string>& recognizers() const { return recognizers_; }
  // The objects it was trained on.
  const LabelSet& labels() const { return labels_; }
  // True for a shared object-feature model: it scores any gallery.
  bool GalleryIndependent() const;

  // The confidence of every object for one candidate, given the scores of
  // recognizers() in order, each over the same m objects (m must equal
  // labels().size() unless GalleryIndependent()). Throws objrec::Error when
  // not trained or the scores do not fit.
  std::vector<double> Confidences(const std::vector<Scores>& scores) const;
  // Confidences() turned into an answer (paper A §IV-B step 4).
  FusionDecision Decide(const std::vector<Scores>& scores) const;
  // The decision rule alone: the best of `confidences` unless below
  // `threshold`.
  static FusionDecision DecideFrom(const std::vector<double>& confidences,
                                   double threshold);

  // A versioned blob ("fusion"); Load() restores the model exactly (same
  // confidences). Load() throws objrec::Error for another kind or version
  // or a corrupt blob, and then leaves the model unchanged.
  std::vector<uint8_t> Save() const;
  void Load(const std::vector<uint8_t>& blob);

 private:
  struct TrainingRows;
  // Builds the classifiers' training rows of the samples of `subset`, with
  // their failure copies (options().failure_copies, drawn with
  // `failure_seed`).
  TrainingRows MakeRows(const FusionSamples& samples,
                        const std::vector<int>& subset,
                        uint64_t failure_seed) const;
  // The training rows of exactly the samples of `subset`.
  TrainingRows RowsOf(const FusionSamples& samples,
                      const std::vector<int>& subset) const;
  // Trains scaler and classifiers from rows.
  void Fit(const TrainingRows& rows, int num_objects,
           const TrainingContext& context);
  double CalibrateThreshold(const FusionSamples& samples,
                            const TrainingContext& context) const;
  void CheckScores(const std::vector<Scores>& scores) const;

  FusionOptions options_;
  LabelSet labels_;
  std::vector<std::string> recognizers_;
  FeatureScaler scaler_;
  // kRank and per_object: one per object; shared kObject: one.
  std::vector<std::unique_ptr<BinaryClassifier>> classifiers_;
};

}  // namespace objrec
