#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "objrec/core/training_context.h"
#include "objrec/fusion/augment.h"
#include "objrec/fusion/fusion_model.h"
#include "objrec/recognizers/recognizer.h"

namespace objrec {

// How the fusion's training samples are made (paper A trains its
// classifiers on recognizer scores; here they are out-of-fold scores, so
// that the fusion learns from scores like those of views the recognizers
// never saw).
//
// What leaks and what does not:
//  * An object with several views: its views are spread over the folds;
//    the model of fold f learns every view outside fold f and scores the
//    views in f, so no sample is scored by a model that learned it.
//    Augmented copies of a view are scored by the model of the view's fold
//    (which did not learn the view either).
//  * An object with a single view: there is nothing to hold out. Its view
//    is learned by every fold model and only its augmented copies are
//    scored: those scores come from a model that learned the copy's source,
//    so they are better than a truly new view's would be (a leak).
//  * Turned views (turned_views) are learned in their view's fold: the
//    model that scores a view learned none of its turned views. A single
//    view's turned views are scored by a model that learned the view (the
//    leak above).
//  * Unsupervised parts of a recognizer (bow's vocabulary) are learned per
//    fold like the rest, so they do not leak either.
//  * An object held out as unknown (unknown_objects) has no positive
//    sample at all: its views are all scored by the one fold model that did
//    not learn it.
struct StackingOptions {
  // Folds of the out-of-fold scoring (default 4): each object's views are
  // dealt round robin over min(folds, most views of any object) folds in a
  // random order; 1 fold when no object has more than one view.
  int folds = 4;
  // Augmented copies scored per training view (default 1; on COIL-100 with
  // 4 views, 0 and 2 copies gave the same fusion top-1 within 0.001, at 1x
  // and 3x the scoring time), and per view of an object with a single view
  // (default 8: its only samples).
  int augmentations = 1;
  int single_view_augmentations = 8;
  AugmentOptions augment;
  // This fraction of the objects (rounded, at most all but 2; default 0) is
  // held out as unknowns: all views of such an object (and their copies)
  // go to one fold, whose model never learns the object, so its samples are
  // what a candidate of an object the gallery lacks really scores. They are
  // negatives only (the object has no valid score in them) and are the
  // samples FusionModel calibrates its threshold on. The final models learn
  // every object. In [0, 0.5]. When the fraction is above 0 but rounds to
  // no object, or there are only 2 objects, MakeStackingSet logs a warning
  // and holds none out.
  double unknown_objects = 0.0;
  // Turned training views (ours): per training view, one more training view
  // for each factor here, its crop squashed horizontally to that factor of
  // its width (SquashCandidate; 0.7 is what a flat face shows turned by 45
  // degrees, the most a test view is from the nearest of 4 training views
  // 90 degrees apart). They are learned like the view itself, in its fold,
  // so the fold that scores the view learns none of them. The turned views
  // of an object's single view go to the fold that scores the view's
  // augmented copies: that fold model learned the view but not its turned
  // views. With turned_view_samples (default on) their own out-of-fold
  // scores are fusion samples too. Chosen on COIL-100's objects 2-31
  // (factors 0.5 / 0.7 / 0.87 and 0.7 with 4 grey views: fusion top-1
  // 0.966 / 0.976 / 0.970, 0.956 without; bench/results.md, "Turned
  // views"). Default {0.7}; each factor in [0.2, 0.99], at most 4; empty is
  // off.
  std::vector<double> turned_views = {0.7};
  bool turned_view_samples = true;

  // Throws objrec::Error when a value is out of range.
  void Check() const;
};

// Throws objrec::Error when a fusion with `fusion`'s options cannot learn
// from the samples of `stacking`: objects held out as unknowns have no
// positive sample, which only a shared fusion (FusionOptions::Shared) can do
// without.
void CheckStackingFitsFusion(const StackingOptions& stacking,
                             const FusionOptions& fusion);

// The views of an out-of-fold training: the training views first, in
// order, then the augmented copies, then the turned views, with the fold
// plan.
struct StackingSet {
  std::vector<View> views;
  FoldPlan plan;
  // Per view: the index of the training view it is (or is a copy of).
  std::vector<int> source;
  // Per view: false for a view whose out-of-fold scores are no fusion
  // sample (a turned view without StackingOptions::turned_view_samples);
  // empty means every scored view is one.
  std::vector<bool> sample;
};

// Builds the stacking set of `train` (augmenting in parallel on `pool`).
// Deterministic given `seed`. Throws objrec::Error for no views or bad
// options.
StackingSet MakeStackingSet(const std::vector<View>& train,
                            const StackingOptions& options, uint64_t seed,
                            ThreadPool* pool = nullptr);

// The turned views of `views` (StackingOptions::turned_views): for each
// factor in order, each view squashed horizontally to it (SquashCandidate),
// with its label and a view name that says which factor. Throws
// objrec::Error for a factor out of (0, 1].
std::vector<View> TurnedViews(const std::vector<View>& views,
                              const std::vector<double>& factors);

// True when `view` has what `recognizer` needs to learn from it.
bool CanLearnFrom(const Recognizer& recognizer, const View& view);

// Trains every recognizer out of fold on `set` (Recognizer::TrainOutOfFold
// with `context`, so the final models are those of Train() with it) and
// returns the fusion's samples:
// every scored view of `set` that is a sample, with the scores of all
// recognizers mapped to the objects of the training views (`names` are the
// recognizers' specs, in order), each flagged as leaked
// (FusionSamples::leaked) when the model that scored it learned its source
// view. Afterwards each recognizer holds its final
// model, trained on the training views it can learn from; a recognizer that can
// learn from none is left untrained and scores nothing (CannotScore) in the
// samples. Throws objrec::Error like the recognizers' training.
FusionSamples TrainOutOfFold(const std::vector<Recognizer*>& recognizers,
                             const std::vector<std::string>& names,
                             const StackingSet& set,
                             const TrainingContext& context);

}  // namespace objrec
