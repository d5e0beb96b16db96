#include "objrec/pipeline/views.h"

#include <atomic>
#include <chrono>

#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/training_context.h"
#include "objrec/io/frame_io.h"

namespace objrec {

void ViewLoadOptions::Check() const {
  crop.Check();
  segmentation.Check();
  if (log_every_views < 0)
    throw Error("log_every_views must be >= 0, got " +
                std::to_string(log_every_views));
}

namespace {

double MsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

InputCandidates CandidatesOfFrame(const Frame& frame,
                                  const ViewLoadOptions& options,
                                  cv::Mat* color) {
  InputCandidates result;
  result.input = frame.source;
  result.is_scene = true;
  const auto start = std::chrono::steady_clock::now();
  result.candidates = Segmenter(options.segmentation).Segment(frame).candidates;
  result.segment_ms = MsSince(start);
  if (color) *color = frame.color;
  return result;
}

InputCandidates CandidatesOf(const Input& input, const ViewLoadOptions& options,
                             cv::Mat* color) {
  const auto start = std::chrono::steady_clock::now();
  if (!input.IsFrame()) {
    InputCandidates result;
    result.input = input.name;
    result.candidates.push_back(ReadCrop(input.name, options.crop));
    result.read_ms = MsSince(start);
    if (color) *color = result.candidates[0].crop;
    return result;
  }
  const Frame frame = input.ReadFrame();
  const double read_ms = MsSince(start);
  InputCandidates result = CandidatesOfFrame(frame, options, color);
  result.input = input.name;
  result.read_ms = read_ms;
  return result;
}

std::vector<View> LoadViews(const Dataset& dataset,
                            const ViewLoadOptions& options, ThreadPool* pool) {
  options.Check();
  const int n = static_cast<int>(dataset.entries.size());
  std::vector<View> views(n);
  std::atomic<int> done{0};
  TrainingContext{pool, 0}.ParallelFor(n, [&](int i) {
    const DatasetEntry& entry = dataset.entries[i];
    InputCandidates input = CandidatesOf(entry.path, options);
    if (input.candidates.empty())
      throw Error(entry.path +
                  ": the segmentation found no object in this training frame");
    View& view = views[i];
    // Candidates come largest first.
    view.candidate = std::move(input.candidates[0]);
    view.label = entry.label;
    view.source = entry.path;
    view.view_name = entry.view_name;
    const int loaded = ++done;
    if (options.log_every_views > 0 &&
        (loaded % options.log_every_views == 0 || loaded == n))
      OBJREC_LOG_INFO("loaded {}/{} training views", loaded, n);
  });
  return views;
}

std::vector<Scores> ScoreCandidates(const Recognizer& recognizer,
                                    const std::vector<Candidate>& candidates,
                                    ThreadPool* pool) {
  std::vector<Scores> scores(candidates.size());
  auto score = [&](int i) { scores[i] = recognizer.Score(candidates[i]); };
  const int n = static_cast<int>(candidates.size());
  if (pool) {
    pool->ParallelFor(n, score);
  } else {
    for (int i = 0; i < n; ++i) score(i);
  }
  return scores;
}

}  // namespace objrec
