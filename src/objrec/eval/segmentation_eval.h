#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "objrec/core/frame.h"
#include "objrec/core/thread_pool.h"
#include "objrec/segmentation/segmenter.h"

namespace objrec {

// Counts from comparing one frame's candidates with its ground-truth
// segments. Only pixels marked valid take part.
struct SegmentationCounts {
  int frames = 0;
  int segments = 0;    // Ground-truth segments.
  int candidates = 0;  // Predicted candidates.
  int matched = 0;  // Segments covered by one candidate with IoU >= threshold.
  // Segments split among two or more candidates that each lie mostly (>= 50%
  // of their pixels) inside the segment.
  int over_segmented = 0;
  // Segments of which one candidate holds >= 50% while holding >= 50% of
  // another segment too (the candidate merged them).
  int under_segmented = 0;
  double sum_iou = 0.0;  // Sum of the IoUs of the matches.
  double time_ms = 0.0;  // Sum of the segmentation times.

  SegmentationCounts& operator+=(const SegmentationCounts& other);
  double Precision() const {
    return candidates ? double(matched) / candidates : 0.0;
  }
  double Recall() const { return segments ? double(matched) / segments : 0.0; }
  double F1() const;
  double MeanIou() const { return matched ? sum_iou / matched : 0.0; }
};

// Compares `predicted` (CV_32SC1, 0 = background, k > 0 = candidate k-1) with
// `truth` (CV_32SC1, 0 = no segment, any other value = one segment) over the
// pixels where `valid` (CV_8UC1) is non-zero. A segment counts as found when
// one candidate covers it with IoU >= iou_threshold; a candidate matches at
// most one segment.
SegmentationCounts CompareSegmentation(const cv::Mat& predicted,
                                       const cv::Mat& truth,
                                       const cv::Mat& valid,
                                       double iou_threshold = 0.5);

// What became of one ground-truth segment.
enum class SegmentStatus {
  kFound,   // One candidate covers it with IoU >= the threshold.
  kMerged,  // A candidate holds >= 50% of it and >= 50% of another segment.
  kSplit,   // Two or more candidates each lie mostly inside it.
  kMissed,  // None of the above.
};

// "found", "merged", "split", "missed".
const char* SegmentStatusName(SegmentStatus status);

struct SegmentOutcome {
  int segment = 0;  // The segment's value in the truth image.
  SegmentStatus status = SegmentStatus::kMissed;
  double best_iou = 0.0;  // Best IoU with any candidate.
  // kMerged: the other segments held by the same candidate; kSplit: the
  // candidates (label values) mostly inside it.
  std::vector<int> others;
};

// CompareSegmentation and, per segment (ascending values), what became of
// it. Merged takes precedence over split, split over found.
struct SegmentationComparison {
  SegmentationCounts counts;
  std::vector<SegmentOutcome> outcomes;
};
SegmentationComparison CompareSegmentationInDetail(const cv::Mat& predicted,
                                                   const cv::Mat& truth,
                                                   const cv::Mat& valid,
                                                   double iou_threshold = 0.5);

// The colour image (CV_8UC3, same grid as the label images) with every
// candidate's outline in its own colour, and each segment that was not
// found outlined in white with its status written at its centre.
cv::Mat AnnotateSegmentation(const cv::Mat& color, const cv::Mat& predicted,
                             const cv::Mat& truth,
                             const std::vector<SegmentOutcome>& outcomes);

// Ground truth of one frame at two levels.
struct SegmentationTruth {
  cv::Mat parts;    // CV_32SC1: one id per geometrically disjoint piece.
  cv::Mat objects;  // CV_32SC1: one id per object.
  cv::Mat valid;    // CV_8UC1: pixels with a finite point.
};

// mOSD's label scheme (its SOURCE.md): 0 invalid, 1-9 table, 20-29 parts of
// object 1, 30-39 of object 2, ...; objects are label / 10. Non-finite points
// are dropped whatever their label.
SegmentationTruth MosdTruth(const Frame& frame);

// objrec's synthetic scenes: 0 nothing, 1 table, 2 + i object i; parts are
// the 8-connected visible pieces of each object's labels (the rule of
// objrec::VisiblePieces in synth/render.h: pieces below 20 pixels are no
// part), so that an object half hidden behind a nearer one has two parts.
SegmentationTruth SyntheticTruth(const Frame& frame);

// mOSD's scene category of file testN.pcd (boxes, stacked, occluded,
// cylinders, mixed, complex; any N past 54, however long, is complex), or
// "all" for other names. Never throws.
std::string MosdCategory(const std::string& path);

// Position of a category in mOSD's own order (boxes first), for tables;
// unknown categories sort last.
int MosdCategoryOrder(const std::string& category);

// Options of EvaluateSegmentationDataset.
struct SegmentationEvalOptions {
  // When not empty, an existing folder (see CreateOutputFolder): each frame
  // with a ground-truth object or part not found is written there as
  // <frame stem>.png (AnnotateSegmentation on the colour image, or on the
  // depth in grey when the colour is not in the depth grid). Default empty.
  std::string annotate_dir;
};

// What became of the ground-truth segments of one frame, at both levels.
struct SceneOutcomes {
  std::string frame;     // The frame's path.
  std::string category;  // MosdCategory of the path, or "synthetic".
  std::vector<SegmentOutcome> objects, parts;
};

// A frame of the data set that could not be evaluated.
struct FrameFailure {
  std::string input;  // The frame's path.
  std::string error;  // The objrec::Error message (it names the file).
};

// One row of the result table.
struct SegmentationEvalRow {
  std::string category;  // An mOSD category, "synthetic" or "all".
  std::string level;     // "part" or "object".
  SegmentationCounts counts;
};

// The result of EvaluateSegmentationDataset.
struct SegmentationEvaluation {
  std::string dataset;  // The data set folder, as given.
  std::string method;   // SegmentationMethodName of the options.
  int frames = 0;       // Frames found in the data set (evaluated or failed).
  // The "part" rows, then the "object" rows; in each the categories met in
  // MosdCategoryOrder, then "all" (every evaluated frame). counts.time_ms
  // sums the segmentation times.
  std::vector<SegmentationEvalRow> rows;
  // The evaluated frames, in data set order.
  std::vector<SceneOutcomes> scenes;
  // The frames that could not be evaluated, in data set order.
  std::vector<FrameFailure> failures;
};

// Segments every frame of `dataset_dir` with `options` and compares the
// candidates with the ground truth at the part and object levels (IoU >=
// 0.5). The frames are the .pcd files of the folder (mOSD's label scheme,
// MosdTruth, category from the name) or, when it has none, its frame folders
// with camera.json (objrec's synthetic scenes, SyntheticTruth, category
// "synthetic"), in natural order (test2 before test10).
//
// A frame that cannot be read, segmented or scored (an objrec::Error: a
// corrupt file, no valid depth, no ground-truth labels) is recorded in
// `failures` and the others are evaluated; an objrec::InternalError, and an
// annotation that cannot be written, stop the evaluation and are rethrown.
// Throws objrec::Error naming the folder when it is not a folder, cannot be
// listed or holds no frames. Frames are evaluated in parallel on `pool`;
// everything but the times is independent of its number of threads.
SegmentationEvaluation EvaluateSegmentationDataset(
    const std::string& dataset_dir, const SegmentationOptions& options,
    const SegmentationEvalOptions& eval_options, ThreadPool& pool);

// The table printed by `objrec eval segment`: one line per row (frames,
// segments, candidates, P, R, F1, mIoU, over, under, ms/frame), then the
// scenes with an object not found (merged | split | missed segment ids)
// and, when frames failed, how many.
std::string SegmentationEvalTable(const SegmentationEvaluation& evaluation);

// CSV of the rows: method,category,level,frames,segments,candidates,matched,
// precision,recall,f1,mean_iou,over_segmented,under_segmented,ms_per_frame.
std::string SegmentationEvalCsv(const SegmentationEvaluation& evaluation);

// CSV of every ground-truth segment of every evaluated frame:
// method,frame,category,level,segment,status,best_iou,others (others:
// space-separated ids, see SegmentOutcome).
std::string SegmentationEvalScenesCsv(const SegmentationEvaluation& evaluation);

// JSON text: {"dataset", "method", "rows": [{the CSV's columns}], "scenes":
// [{"frame", "category", "segments": {"object": [...], "part": [...]}}],
// "failures": [{"input", "error"}]}. Invalid UTF-8 becomes U+FFFD.
std::string SegmentationEvalJson(const SegmentationEvaluation& evaluation);

// Writes <out_dir>/segment_<method>.csv, segment_<method>_scenes.csv and
// segment_<method>.json (the three functions above) with checked writes
// into the existing folder `out_dir`. Throws objrec::Error naming a file
// that cannot be written.
void WriteSegmentationEvalOutputs(const std::string& out_dir,
                                  const SegmentationEvaluation& evaluation);

}  // namespace objrec
