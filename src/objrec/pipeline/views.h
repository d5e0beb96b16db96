#pragma once

#include <string>
#include <vector>

#include "objrec/core/candidate.h"
#include "objrec/core/scores.h"
#include "objrec/core/thread_pool.h"
#include "objrec/io/dataset.h"
#include "objrec/io/image_io.h"
#include "objrec/io/input.h"
#include "objrec/recognizers/recognizer.h"
#include "objrec/segmentation/segmenter.h"

namespace objrec {

// How dataset entries and recognition inputs become candidates.
struct ViewLoadOptions {
  // Images: the object mask (mask file, threshold or whole image).
  CropOptions crop;
  // RGB-D frames (frame folders, PCD files): the segmentation.
  SegmentationOptions segmentation;
  // LoadViews logs its progress every this many views (default 50; 0 = no
  // progress messages).
  int log_every_views = 50;

  // Throws objrec::Error naming the first invalid option.
  void Check() const;
};

// The training views of a dataset, one per entry, in the dataset's order,
// with View::label, view_name and source (= the entry's path) set. An image
// entry becomes ReadCrop(path, options.crop); a frame entry (frame folder or
// PCD, see DetectInputKind) is segmented and its largest candidate is the
// view (with depth, points and the colour camera). Entries are read in
// parallel on `pool` when given. Throws objrec::Error naming the entry when
// it cannot be read or a frame has no candidate.
std::vector<View> LoadViews(const Dataset& dataset,
                            const ViewLoadOptions& options = {},
                            ThreadPool* pool = nullptr);

// What one recognition input holds.
struct InputCandidates {
  // The input's name (its path as given).
  std::string input;
  // True for an RGB-D frame (the candidates come from the segmenter, ids
  // 0..n-1, largest first); false for an image (one candidate, id 0, from
  // ReadCrop).
  bool is_scene = false;
  std::vector<Candidate> candidates;
  // Wall time of reading the input and of segmenting it (frames), ms.
  double read_ms = 0, segment_ms = 0;
};

// The candidates of `input`: an image gives one crop candidate, an RGB-D
// frame (a frame folder, PCD file or produced frame, see Input) the
// segmenter's candidates (possibly none). Throws objrec::Error naming the
// input when it is missing, of an unknown kind or unreadable. `color` (if
// given) receives the colour image the candidates' boxes refer to: the
// frame's, or the crop of an image.
InputCandidates CandidatesOf(const Input& input,
                             const ViewLoadOptions& options = {},
                             cv::Mat* color = nullptr);

// The segmenter's candidates of a frame that is already in memory;
// result.input = frame.source, read_ms = 0.
InputCandidates CandidatesOfFrame(const Frame& frame,
                                  const ViewLoadOptions& options = {},
                                  cv::Mat* color = nullptr);

// Scores of every candidate by `recognizer`, in candidate order, spread over
// `pool` (nullptr: on the calling thread). The results do not depend on the
// number of threads. Rethrows the first error of a Score() call.
std::vector<Scores> ScoreCandidates(const Recognizer& recognizer,
                                    const std::vector<Candidate>& candidates,
                                    ThreadPool* pool = nullptr);

}  // namespace objrec
