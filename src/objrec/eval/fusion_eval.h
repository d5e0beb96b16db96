#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "objrec/core/candidate.h"
#include "objrec/core/thread_pool.h"
#include "objrec/core/training_context.h"
#include "objrec/eval/views_eval.h"
#include "objrec/fusion/fusion_model.h"
#include "objrec/fusion/stacking.h"
#include "objrec/pipeline/recognition_model.h"
#include "objrec/recognizers/registry.h"

namespace objrec {

// Paper B's few-views protocol with the fusion as the answer (objrec eval
// fusion): per split, the recognizers are trained out of fold on the
// training views (fusion/stacking.h), every fusion configuration learns
// from those scores, and the test views are named by each recognizer
// alone, by paper B's average of standardised scores and by each fusion.
struct FusionEvalOptions {
  ViewsProtocolOptions protocol;
  StackingOptions stacking;
  // The fusions to train and test on the same scores (default: one with
  // FusionOptions' defaults).
  std::vector<FusionOptions> fusions = {FusionOptions()};
  // This fraction of the objects (at least one when > 0, but never so many
  // that fewer than 2 known objects remain), drawn per split, is left out
  // of the gallery: never trained on, all their views tested as "unknown"
  // (open-set report). Default 0; at most 0.9. When > 0, RunFusionEval
  // throws objrec::Error for views of fewer than 3 objects.
  double unknown_fraction = 0.0;
  // A fusion model (FusionModel::Save blob) used unchanged in every split
  // instead of training one (gallery independence), reported as one more
  // fusion row named "<name> (pretrained)".
  std::optional<std::vector<uint8_t>> pretrained;
  // When not empty (ours): one more fusion row, "<name> (other objects,
  // views V)" for the first fusion configuration, which must be shared by
  // all objects (object features). The objects are dealt alternately, in
  // label order, into two halves. Once for all splits, each half gets a
  // fusion trained, out of fold like the others, only on the views with
  // these names of the other half's objects. In every split a test view
  // is named by the fusion of its object's half over the split's own
  // recognizers (the gallery, unchanged): no fusion names a view of an
  // object it learned from. A gallery with few views per object can so use
  // a fusion learned from objects with more views; its training samples are
  // then views the recognizers never learned, not augmented copies of
  // learned ones (bench/results.md, "A fusion learned on other objects").
  // Needs at least 4 objects, each with every named view.
  std::vector<std::string> cross_object_views;
  // > 0: paper A's Table I for the first split: k-fold cross-validation of
  // every fusion configuration with each classifier of cv_grid (default:
  // PaperAGrid of svm, tree and mlp) on the out-of-fold samples.
  int cv_folds = 0;
  std::vector<ClassifierOptions> cv_grid;

  // Throws objrec::Error when a value is out of range.
  void Check() const;
};

// Open-set rejection of one fusion on one split (unknown_fraction > 0).
struct OpenSetResult {
  std::string name;  // The fusion row's name.
  int train_views = 0, run = 0;
  int known = 0, unknown = 0;  // Test views of each kind.
  // Per threshold: (threshold, fraction of known views named right,
  // fraction of known views answered, fraction of unknown views rejected,
  // fraction of unknown views named as a gallery object). Row 0 is the
  // default 0.02 (paper A), row 1 the model's own threshold (calibrated
  // when it was trained with a target false-accept rate).
  struct AtThreshold {
    double threshold = 0;
    double known_top1 = 0, known_coverage = 0;
    double unknown_rejected = 0, unknown_named = 0;
  };
  std::vector<AtThreshold> thresholds;
  // Area under the ROC curve of known-versus-unknown over the best
  // confidence, and the curve (false-accept rate of unknowns, accept rate
  // of knowns) at every distinct confidence.
  double auroc = 0;
  std::vector<std::pair<double, double>> roc;
};

// One row of paper A's Table I.
struct CrossValidationRow {
  std::string fusion;      // FusionOptions::Name().
  std::string classifier;  // ClassifierOptions::ToString().
  double mean_f1 = 0;      // Average per-object F-measure.
  double top1 = 0;
  double train_s = 0;  // Wall time of all folds.
};

// What every answer said of one test view (answers.csv): the views a
// fusion gets wrong, and which recognizers got them right.
struct ViewAnswers {
  int train_views = 0, run = 0;
  std::string condition;  // "upright" or "rotated".
  std::string source;     // View::source, else "<label>__<view_name>".
  std::string truth;      // The view's object.
  bool known = true;      // False: its object was left out of the gallery.
  // Per answer, in the order of FusionEvalResults::answer_names: the label
  // it named, "" for no answer.
  std::vector<std::string> named;
  // Per answer: the runner-up, the second of its ranking ("" when there is
  // none), also when it named nothing.
  std::vector<std::string> second;
  // Per answer: a fusion's best and second confidence (the best also when
  // it rejected; 0 without a runner-up), NaN for the recognizers and the
  // average.
  std::vector<double> confidence, second_confidence;
};

struct FusionEvalResults {
  // Per split and condition: one row per recognizer (its spec), "average",
  // and each fusion (FusionOptions::Name()), in that order. train_s is the
  // out-of-fold training time (recognizers: their own; fusions: all
  // recognizers' plus the fusion's), score_ms per test image (fusions: all
  // recognizers plus the fusion).
  std::vector<ViewsEvalResult> rows;
  std::vector<OpenSetResult> open_set;
  std::vector<CrossValidationRow> cross_validation;
  // Per fusion configuration: the model trained on the last split.
  std::vector<std::vector<uint8_t>> fusion_models;
  // The recognizers that took part (specs that could learn from the views).
  std::vector<std::string> recognizers;
  // With FusionEvalOptions::cross_object_views, per half of the objects:
  // the objects whose test views its fusion names and the objects whose
  // views it learned from (disjoint), in label order.
  struct CrossObjectHalf {
    std::vector<std::string> tested, learned;
  };
  std::vector<CrossObjectHalf> cross_object_halves;
  // Per test view of every split and condition (known views first, then
  // the unknown ones of an open-set split), what each answer named; the
  // columns are the row names (recognizers, "average", fusions).
  std::vector<std::string> answer_names;
  std::vector<ViewAnswers> answers;
};

// answers.csv: train_views, run, condition, view, truth, known (1 or 0),
// then per answer the label it named (empty: none) and its runner-up
// ("<name> second"), and after a fusion's also both confidences
// ("<name> confidence", "<name> second confidence"). Text fields are
// quoted.
std::string FusionAnswersCsv(const FusionEvalResults& results);

// open_set.csv: per open-set result, one line per threshold: fusion,
// train_views, run, known, unknown, threshold, known_top1, known_coverage,
// unknown_rejected, unknown_named, auroc (the name quoted).
std::string OpenSetCsv(const std::vector<OpenSetResult>& results);

// cross_validation.csv: fusion, classifier (both quoted), mean_f1, top1,
// train_s.
std::string CrossValidationCsv(const std::vector<CrossValidationRow>& rows);

// Runs the protocol on `views` with the recognizers of `specs` (empty:
// DefaultRecognizerSpecsFor(views), the grey set for grey views) created from
// `registry`, on `pool`. Logs each stage's results; tells `progress` (if
// set) how far the recognizers' training, the cross-validation folds and
// the scoring of the test views have come. Throws objrec::Error for bad
// options, too few views, or a pretrained or cross-object model that does
// not fit the recognizers.
FusionEvalResults RunFusionEval(const std::vector<View>& views,
                                const RecognizerRegistry& registry,
                                const std::vector<std::string>& specs,
                                const FusionEvalOptions& options,
                                ThreadPool& pool,
                                const ProgressCallback& progress = {});

// ROC curves of the open-set results (one per fusion, first run of each),
// with the AUROC in the legend; drawn with OpenCV (CV_8UC3).
cv::Mat PlotRoc(const std::vector<OpenSetResult>& results,
                const std::string& title);

// The area under a ROC curve of (false-accept, accept) points: the
// probability that a random known view's score is above a random unknown
// view's (ties count one half).
double Auroc(const std::vector<double>& known_scores,
             const std::vector<double>& unknown_scores);

}  // namespace objrec
