#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "objrec/core/candidate.h"
#include "objrec/core/thread_pool.h"
#include "objrec/core/training_context.h"
#include "objrec/pipeline/views.h"
#include "objrec/recognizers/registry.h"

namespace objrec {

// Classification metrics of one test set.
struct ClassificationMetrics {
  // Fraction of test images whose best-scored object is the true one.
  double top1 = 0;
  // Per-object F1 = 2PR / (P + R), averaged over the objects (an object
  // never predicted and never present counts as F1 = 0 only if present).
  double mean_f1 = 0;
  // Mean per-class recall: the diagonal of the row-normalised confusion
  // matrix, averaged over the objects that have test images.
  double mean_recall = 0;
  // Fraction of test images that got an answer at all (prediction >= 0);
  // an abstention counts as wrong in top1.
  double coverage = 0;
  int num_test = 0;
};

// Metrics from true and predicted object ids (both in [0, num_objects);
// a prediction of -1 = no answer (the recognizer abstained or the fusion
// rejected), always wrong).
ClassificationMetrics ComputeClassificationMetrics(
    const std::vector<int>& truth, const std::vector<int>& predicted,
    int num_objects);

// Paper B's few-views protocol (§4.1, §4.3).
struct ViewsProtocolOptions {
  // Numbers of training views per object; for each, `runs` random draws
  // per object, tested on all other views (default 1, 2, 4, 8). Ignored when
  // fixed_views is set.
  std::vector<int> train_views = {1, 2, 4, 8};
  // When not empty: one run training on exactly the views with these names
  // (e.g. "0", "90") of every object, testing on all others.
  std::vector<std::string> fixed_views;
  // With fixed_views (ours): every second object in label order (the 2nd,
  // 4th, ...) trains on the views with these names instead, so that one
  // gallery mixes objects with different numbers of views, as a robot's
  // does. Every object must have its views; the split's train_views is the
  // number of fixed views.
  std::vector<std::string> mixed_views;
  // Random draws per number of views (default 5; paper B used 20).
  int runs = 5;
  // Seed of the draws and of the rotation angles (default 1). Every
  // recognizer sees the same draws.
  uint64_t seed = 1;
  // Also test on copies of the test images rotated in-plane by a random
  // angle in [0, 360) (one angle per test image, the same for every run and
  // recognizer), reported as condition "rotated".
  bool rotate = false;

  // Throws objrec::Error when the options are out of range.
  void Check() const;
};

// The half (0 or 1) of the objects that the object of label id `object`
// falls in when a protocol deals the objects alternately in label order:
// mixed views train half 1 on other views (ViewsProtocolOptions::
// mixed_views), and each half gets a cross-object fusion of the other
// (FusionEvalOptions::cross_object_views).
inline int AlternateHalf(int object) { return object % 2; }

// One split of a protocol: indices into the views.
struct ViewsSplit {
  int train_views = 0;  // Per object (of the fixed views, with mixed views).
  int run = 0;
  // With mixed views: the number of them, which every object of odd id
  // trains on; else 0.
  int mixed_train_views = 0;
  std::vector<int> train, test;

  // True for an object (id of the protocol's label set) that trains on the
  // mixed views.
  bool Mixed(int object) const {
    return mixed_train_views > 0 && AlternateHalf(object) == 1;
  }
};

// The splits of `options` (fixed views: one; else `runs` random draws per
// number of views, each object's training views drawn with its own seed
// from options.seed). `labels` are the views' objects. Throws objrec::Error
// for an unknown fixed view or an object with too few views.
std::vector<ViewsSplit> MakeViewsSplits(const std::vector<View>& views,
                                        const LabelSet& labels,
                                        const ViewsProtocolOptions& options);

// The in-plane rotated copy of each view that the "rotated" condition tests
// on (one random angle per view from options.seed), made in parallel.
std::vector<Candidate> RotatedTestCopies(const std::vector<View>& views,
                                         const ViewsProtocolOptions& options,
                                         ThreadPool& pool);

// One trained recognizer on one test condition.
struct ViewsEvalResult {
  std::string recognizer;  // The spec as given.
  // "upright" or "rotated"; with mixed views also "upright:fixed" and
  // "upright:mixed" (and so on) for the test views of each kind of object.
  std::string condition;
  int train_views = 0;  // Per object (of the row's kind of object).
  int run = 0;
  ClassificationMetrics metrics;
  double train_s = 0;   // Wall time of Train().
  double score_ms = 0;  // Mean wall time of one Score() call.
};

// The rows of one answer (`name`: a spec, "average", a fusion) on one
// split in one condition (0 upright, 1 rotated): the metrics of `predicted`
// (object ids in [0, num_objects), -1 for no answer) against `truth`, with
// the training and mean scoring times; logged at info level. One row of all
// test views; with mixed views (split.mixed_train_views > 0) then one of the
// views of the objects on the fixed views and one of those on the mixed
// views (conditions "<condition>:fixed" and "<condition>:mixed", each with
// its objects' number of training views).
std::vector<ViewsEvalResult> MakeViewsEvalRows(
    const std::string& name, int condition, const ViewsSplit& split,
    const std::vector<int>& truth, const std::vector<int>& predicted,
    int num_objects, double train_s, double score_ms);

// Mean and standard deviation over the runs of one (recognizer, condition,
// train_views).
struct ViewsEvalSummary {
  std::string recognizer, condition;
  int train_views = 0;
  int runs = 0;
  double top1_mean = 0, top1_std = 0;
  double f1_mean = 0, f1_std = 0;
  double recall_mean = 0, recall_std = 0;
  double coverage_mean = 0;
  double train_s = 0, score_ms = 0;
};

// Runs the protocol on `views` (every object needs more views than the
// largest train_views, or the fixed views plus one) for every recognizer
// spec (created from `registry`). Test images are scored in parallel on
// `pool`. Logs each run's results; tells `progress` (if set) how many test
// images of a run are scored. Throws objrec::Error for bad options, an
// unknown fixed view, or too few views.
std::vector<ViewsEvalResult> RunViewsEval(
    const std::vector<View>& views, const RecognizerRegistry& registry,
    const std::vector<std::string>& specs, const ViewsProtocolOptions& options,
    ThreadPool& pool, const ProgressCallback& progress = {});

// Groups results by (recognizer, condition, train_views), in first-seen
// order, with mean and (population) standard deviation over runs.
std::vector<ViewsEvalSummary> SummarizeViewsEval(
    const std::vector<ViewsEvalResult>& results);

// CSV with a header line: recognizer, condition, train_views, runs, the
// means and standard deviations of top1, f1 and recall, the mean coverage,
// train_s, score_ms.
std::string ViewsEvalCsv(const std::vector<ViewsEvalSummary>& summary);

// The per-run CSV: recognizer, condition, train_views, run, top1, f1,
// recall, coverage, test_images, train_s, score_ms.
std::string ViewsEvalRunsCsv(const std::vector<ViewsEvalResult>& results);

// The summary as an aligned text table (one line per row, with a header).
std::string ViewsEvalTable(const std::vector<ViewsEvalSummary>& summary);

// The plot title for a data set folder: "coil100_15deg/images" rather than
// "images", plus " grey" and " fixed views" when they apply.
std::string ProtocolTitle(const std::string& dataset_dir, bool grey,
                          bool fixed_views);

// Writes <out_dir>/<prefix>.csv (ViewsEvalCsv), <prefix>_runs.csv and the
// plots <prefix>_top1.png and <prefix>_f1.png titled `title`, creating
// out_dir. Throws objrec::Error naming a file that cannot be written.
void WriteViewsEvalOutputs(const std::string& out_dir,
                           const std::string& prefix,
                           const std::vector<ViewsEvalResult>& results,
                           const std::string& title);

// A plot of `metric` ("top1", "f1" or "recall") against training views per
// object: one line per recognizer (solid upright, dashed rotated), mean
// with +-1 std bars, a legend; drawn with OpenCV (CV_8UC3).
cv::Mat PlotViewsEval(const std::vector<ViewsEvalSummary>& summary,
                      const std::string& metric, const std::string& title);

// The views of a protocol's data set (a dataset folder, see ReadDataset),
// read in parallel on `pool` by LoadViews (images as crops, frames
// segmented), only the objects `objects` selects (SelectObjects; empty =
// all), made grey when `grey` (the classic grey COIL-100 protocol). Throws
// objrec::Error like ReadDataset and LoadViews.
std::vector<View> LoadProtocolViews(const std::string& dataset_dir,
                                    const DatasetOptions& dataset,
                                    const ViewLoadOptions& load, bool grey,
                                    const std::string& objects,
                                    ThreadPool& pool);

// The views of the objects `spec` names: a comma-separated list of labels
// and inclusive ranges "first..last" in natural order of the labels (e.g.
// "obj2..obj50,obj77"). Throws objrec::Error for a label no view has or an
// empty selection.
std::vector<View> SelectObjects(const std::vector<View>& views,
                                const std::string& spec);

// Turns a candidate's crop grey (all three channels equal), for the classic
// grey COIL-100 protocol.
void MakeGrey(Candidate& candidate);

}  // namespace objrec
