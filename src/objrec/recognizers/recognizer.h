#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "objrec/core/candidate.h"
#include "objrec/core/scores.h"
#include "objrec/core/training_context.h"

namespace objrec {

// What a recognizer needs from a candidate.
struct RecognizerInputs {
  bool color = true;    // The colour crop and mask.
  bool depth = false;   // Depth registered to the crop (crop_depth).
  bool points = false;  // The candidate's 3-D points.
};

// How the views of an out-of-fold training are split (stacking, see
// Recognizer::TrainOutOfFold). The model of fold f learns every training
// view whose fold is not f and scores every view whose fold is f; the final
// model learns every training view.
struct FoldPlan {
  int num_folds = 0;
  // Per view: the fold whose model scores it, in [0, num_folds), or -1 for
  // a view that no fold model scores (it is learned by all of them).
  std::vector<int> fold;
  // Per view: true for a training view; false for a view that is only
  // scored (for example an augmented copy of a training view).
  std::vector<bool> train;

  // Throws objrec::Error unless both vectors have `num_views` entries, folds
  // are in range and every fold scores at least one view.
  void Check(size_t num_views) const;
};

// One object recognizer (paper A: any algorithm that ranks the known objects
// with a score or a distance). Train() learns the objects of a set of views;
// Score() rates a candidate against every one of them.
//
// Thread safety: Train(), Add(), TrainOutOfFold() and Load() must not run
// concurrently with anything else on the same object (they may use
// context.pool inside); after them, Score() is const, thread-safe and
// deterministic. The trained model depends on the views, the options and
// context.seed only, never on the number of threads.
class Recognizer {
 public:
  virtual ~Recognizer() = default;

  // The registry name, e.g. "hs_histogram".
  virtual std::string Name() const = 0;
  virtual RecognizerInputs Inputs() const = 0;
  // A new, untrained recognizer with the same options.
  virtual std::unique_ptr<Recognizer> NewUntrained() const = 0;

  // Learns the objects of `views` from scratch (labels from View::label).
  // Throws objrec::Error when there are no views or a view lacks an input
  // the recognizer needs for training; the recognizer is then unchanged.
  void Train(const std::vector<View>& views,
             const TrainingContext& context = {});

  // Learns `views` (of new or known objects) in addition to what the
  // trained model knows, as far as the algorithm allows without the old
  // views (documented by each recognizer: close to, not always equal to,
  // Train() on all views). Returns false, and changes nothing, when the
  // recognizer cannot learn incrementally or is not trained; the caller
  // then retrains. Throws objrec::Error like Train().
  bool Add(const std::vector<View>& views, const TrainingContext& context = {});

  // Stacking (paper A's fusion must learn from scores of views the
  // recognizer was NOT trained on): trains the final model exactly as
  // Train(training views of `plan`, context) does, and returns, for every
  // view of `views`, its scores under the model of its fold (a model that
  // never learned that view), in the final model's object order (objects a
  // fold model does not know are not valid). Views of fold -1 get
  // Scores::CannotScore. The fold models use seeds derived from
  // context.seed. Recognizers that can share work between the folds (the
  // features of a view are the same in every fold) override the
  // implementation; the result is the same as training each fold from
  // scratch. Throws objrec::Error like Train() or for a plan that does not
  // fit `views`.
  std::vector<Scores> TrainOutOfFold(const std::vector<View>& views,
                                     const FoldPlan& plan,
                                     const TrainingContext& context = {});

  // The objects known after Train() or Load(); ObjectIds index into it.
  virtual const LabelSet& Labels() const = 0;

  // Scores of `candidate` against every known object. When the candidate
  // lacks what the recognizer needs (no texture, no 3-D points), returns
  // Scores::CannotScore(); when the recognizer finds nothing that points to
  // any object, Scores::NoEvidence(): never an invented number. Throws
  // objrec::Error when not trained.
  virtual Scores Score(const Candidate& candidate) const = 0;

  // The trained model as a byte blob that starts with the recognizer's name
  // and format version; Load() restores it exactly (Score() after Load()
  // equals Score() before Save()). Load() throws objrec::Error for a blob of
  // another recognizer or version, or a truncated one.
  virtual std::vector<uint8_t> Save() const = 0;
  virtual void Load(const std::vector<uint8_t>& blob) = 0;

 protected:
  // Train() after its common checks (views not empty).
  virtual void DoTrain(const std::vector<View>& views,
                       const TrainingContext& context) = 0;
  // Add() after its common checks (views not empty, trained); the default
  // returns false (no incremental learning).
  virtual bool DoAdd(const std::vector<View>& views,
                     const TrainingContext& context);
  // TrainOutOfFold() after the plan is checked. The default trains a
  // NewUntrained() recognizer per fold (in parallel on context.pool) and
  // the final model on this one.
  virtual std::vector<Scores> DoTrainOutOfFold(const std::vector<View>& views,
                                               const FoldPlan& plan,
                                               const TrainingContext& context);
};

// The seed purpose of fold models (TrainingContext::Derive(kFoldSeed, f)).
inline constexpr uint64_t kFoldSeed = 0xf01d;

// Maps scores of a model with labels `from` to the object order of `to`:
// objects of `to` that `from` does not know are not valid. The abstention
// and poses (object ids mapped, unknown ones dropped) are kept.
Scores MapScores(const Scores& scores, const LabelSet& from,
                 const LabelSet& to);

}  // namespace objrec
