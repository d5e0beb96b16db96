#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "objrec/core/candidate.h"
#include "objrec/core/scores.h"
#include "objrec/core/training_context.h"
#include "objrec/fusion/fusion_model.h"
#include "objrec/fusion/stacking.h"
#include "objrec/recognizers/registry.h"

namespace objrec {

// The recognizers objrec fuses when none are named:
// hs_histogram:v_bins=4 (hue, saturation and 4 value bins),
// hs_histogram:h_bins=1,s_bins=1,v_bins=16 (a grey-level histogram),
// sift_match:contrast_threshold=0.01,min_inliers=5,ratio=0.9,
// edge_threshold=40,ransac_threshold_px=3 (more keypoints and matches on
// small crops), bow_fused:sift_scale=octave,d_step=20 (paper B's Fused, its
// SIFT descriptors sampled at each keypoint's octave, on a grid of step
// ΔD/20), silhouette, correlogram:h_bins=1,s_bins=1,v_bins=16,bands=3 (a
// grey-level auto-correlogram of three horizontal bands) and shape. Those that
// can learn from none of the training views (shape without depth) are left out.
std::vector<std::string> DefaultRecognizerSpecs();
// The same as one line for help texts: "hs_histogram, sift_match, ...".
std::string DefaultRecognizerSpecsText();

// The recognizers objrec fuses when none are named and every view is grey
// (a monochrome camera, the grey COIL-100 protocol): DefaultRecognizerSpecs()
// followed by grey NBNN,
// bow:descriptor=gray,size_reference=moments,classifier=nbnn,root_sift=true,
// d_step=20,num_sizes=1,size_divisor=32 (dense grey SIFT at full
// resolution, one keypoint size; each test descriptor votes through its
// nearest training descriptors), then the grey-level histogram of three
// horizontal bands, hs_histogram:h_bins=1,s_bins=1,v_bins=16,bands=3. In
// grey NBNN is the strongest single recognizer and the bands lift the
// fusion on the tuning subset; in colour neither helps the default set
// there, so colour keeps the default set.
std::vector<std::string> GreyRecognizerSpecs();
// Whether no view's crop has two channels that differ at some pixel (a
// crop that is not 3-channel counts as grey). True for no views.
bool AllViewsGrey(const std::vector<View>& views);
// The specs to use when none are named: GreyRecognizerSpecs() when
// AllViewsGrey(views), else DefaultRecognizerSpecs().
std::vector<std::string> DefaultRecognizerSpecsFor(
    const std::vector<View>& views);

// Recognizers trained out of fold on one set of views (fusion/stacking.h),
// with the samples the fusion learns from.
struct OutOfFoldTraining {
  // The recognizers that could learn from the views, in the order of the
  // specs asked for, each holding its final model (trained on all views).
  std::vector<std::string> specs;
  std::vector<std::unique_ptr<Recognizer>> recognizers;
  // Their out-of-fold scores (samples.recognizers == specs).
  FusionSamples samples;
  // Wall time of each recognizer's out-of-fold training, seconds.
  std::vector<double> train_s;
};

// Creates the recognizers of `specs` from `registry`, leaves out (logging
// it) those that can learn from none of `views`, builds the stacking set of
// `views` (grouped by object in label order, each object's views in the
// order given, so the result does not depend on the order of the objects)
// and trains each remaining recognizer out of fold on it, reporting
// progress per recognizer through context.progress. Throws objrec::Error
// for a bad spec, when no recognizer can learn from the views, or like the
// recognizers' training.
OutOfFoldTraining TrainRecognizersOutOfFold(
    const std::vector<View>& views, const std::vector<std::string>& specs,
    const RecognizerRegistry& registry, const StackingOptions& stacking,
    const TrainingContext& context);

// The final models of TrainRecognizersOutOfFold without its out-of-fold
// scoring: the same recognizers (those that can learn from `views`), each
// trained on the views and their turned views (`turned_views` factors) it
// can learn from, so each equals the final model TrainRecognizersOutOfFold
// gives with the same context. `samples` is empty; train_s is each
// recognizer's training time. Throws objrec::Error like
// TrainRecognizersOutOfFold.
OutOfFoldTraining TrainRecognizers(const std::vector<View>& views,
                                   const std::vector<std::string>& specs,
                                   const RecognizerRegistry& registry,
                                   const std::vector<double>& turned_views,
                                   const TrainingContext& context);

// What a recognition model is trained with.
struct RecognitionTrainingOptions {
  // Recognizer specs. Default empty: DefaultRecognizerSpecsFor(the training
  // views), so grey views also get the grey set.
  std::vector<std::string> recognizers;
  StackingOptions stacking;
  FusionOptions fusion;
  // A trained fusion to use instead of learning one (default none): a
  // FusionModel::Save blob, for example from `objrec eval fusion
  // --save-fusion` on objects with more views (ours; a single-view
  // gallery's own fusion learns from copies of views its recognizers
  // learned, docs/fusion.md). The recognizers then learn the views and
  // their turned views only (TrainRecognizers: no out-of-fold scoring), and
  // the fusion is this one, unchanged; `fusion` and the stacking options
  // but turned_views are unused. It must be shared by all objects
  // (FusionModel::GalleryIndependent) and fuse exactly the recognizers
  // that can learn from the views, in order; Train() throws objrec::Error
  // otherwise or when the blob is corrupt.
  std::optional<std::vector<uint8_t>> fusion_model;

  // The specs to train on `views`: `recognizers`, or when empty
  // DefaultRecognizerSpecsFor(views).
  std::vector<std::string> SpecsFor(const std::vector<View>& views) const;

  // Throws objrec::Error when a value is out of range.
  void Check() const;
};

// The text form of StackingOptions::turned_views, for the command line and
// a gallery's stored training options: "none" or a comma list ("0.7").
std::string TurnedViewsText(const std::vector<double>& factors);
// Parses TurnedViewsText's form (fields trimmed as SplitCsvLine does).
// Throws objrec::Error for anything else or for factors that
// StackingOptions::Check() refuses.
std::vector<double> ParseTurnedViews(const std::string& text);

// Trained recognizers and the fusion over them: everything recognition
// needs. Thread safety: Train/Add/Load alone; then the const methods are
// thread-safe.
class RecognitionModel {
 public:
  RecognitionModel();
  ~RecognitionModel();
  RecognitionModel(RecognitionModel&&) noexcept;
  RecognitionModel& operator=(RecognitionModel&&) noexcept;

  // Trains on `views`: every recognizer out of fold, then the fusion on
  // their out-of-fold scores; with options.fusion_model, the recognizers
  // alone, and that fusion. Throws objrec::Error like
  // TrainRecognizersOutOfFold and FusionModel::Train.
  static RecognitionModel Train(const std::vector<View>& views,
                                const RecognitionTrainingOptions& options,
                                const RecognizerRegistry& registry,
                                const TrainingContext& context);

  // Learns `views` incrementally: each recognizer Add()s them and their
  // turned views (`turned_views`, the factors of the stacking options the
  // model was trained with; see StackingOptions) or, when it cannot, is
  // retrained on `all_views` (which must contain every view the model knows
  // plus `views`) and theirs; a gallery-independent fusion is kept as it
  // is. Recognizers left out at Train() (nothing to learn from then) stay
  // out until the next Train(). Returns false, changing nothing, when the
  // fusion is tied to the old gallery (then retrain with Train()).
  bool Add(const std::vector<View>& views, const std::vector<View>& all_views,
           const std::vector<double>& turned_views,
           const TrainingContext& context);

  // The objects of the gallery: the union of the recognizers' objects.
  const LabelSet& labels() const { return labels_; }
  const std::vector<std::string>& specs() const { return specs_; }
  const Recognizer& recognizer(size_t i) const { return *recognizers_[i]; }
  size_t num_recognizers() const { return recognizers_.size(); }
  const FusionModel& fusion() const { return fusion_; }
  bool trained() const { return fusion_.trained(); }

  // Every recognizer's scores of `candidate`, mapped to labels(), in the
  // order of specs(), spread over `pool` (nullptr: this thread). The
  // per-recognizer wall times go to `times_ms` when given.
  std::vector<Scores> ScoreAll(const Candidate& candidate,
                               ThreadPool* pool = nullptr,
                               std::vector<double>* times_ms = nullptr) const;

  // The model as named blobs: "recognizer:<spec>" for each recognizer and
  // "fusion"; Load() restores it exactly. Load() throws objrec::Error for a
  // missing or corrupt part, or when the parts do not fit together (the
  // fusion expects other recognizers).
  std::map<std::string, std::vector<uint8_t>> Save() const;
  static RecognitionModel Load(
      const std::map<std::string, std::vector<uint8_t>>& parts,
      const RecognizerRegistry& registry);

 private:
  void UpdateLabels();

  std::vector<std::string> specs_;
  std::vector<std::unique_ptr<Recognizer>> recognizers_;
  FusionModel fusion_;
  LabelSet labels_;
};

}  // namespace objrec
