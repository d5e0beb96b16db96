#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "objrec/core/recognition_result.h"
#include "objrec/core/thread_pool.h"
#include "objrec/pipeline/recognition_model.h"
#include "objrec/pipeline/views.h"

namespace objrec {

// Options of recognition with a trained model.
struct RecognitionOptions {
  // How inputs become candidates (crops: mask; frames: segmentation).
  ViewLoadOptions input;
  // Hypotheses per candidate in the ranking, and objects per recognizer in
  // its answer (default 5; 0 = all).
  int top = 5;
  // Replaces the fusion model's rejection threshold when set, in [0, 1].
  std::optional<double> threshold;

  // Throws objrec::Error when a value is out of range.
  void Check() const;
};

// One recognition path for a robot: input -> candidates -> every
// recognizer -> fusion -> named objects (paper A §IV-B, with paper B's
// candidate extraction). The model must outlive the Recognition.
// Thread-safe: several threads may recognize at once.
class Recognition {
 public:
  // Throws objrec::Error for invalid options or an untrained model.
  Recognition(const RecognitionModel& model, RecognitionOptions options);

  // The candidates of `input` (an image crop, a frame folder, PCD file or
  // produced frame; see CandidatesOf) recognized, candidates in parallel on
  // `pool`. Throws objrec::Error naming the input when it cannot be read (a
  // frame without valid depth is such an error; a frame with no candidates is
  // not: it gives an empty result). `color` receives the colour image the
  // candidates' boxes refer to (the frame's, or the crop) when given.
  InputResult Recognize(const Input& input, ThreadPool* pool = nullptr,
                        cv::Mat* color = nullptr) const;

  // The candidates of a frame in memory recognized (a frame from a sensor
  // driver); result.input = frame.source, read_ms = 0.
  InputResult RecognizeFrame(const Frame& frame,
                             ThreadPool* pool = nullptr) const;

  // The results of given candidates, in order, in parallel on `pool`.
  std::vector<CandidateResult> RecognizeCandidates(
      const std::vector<Candidate>& candidates,
      ThreadPool* pool = nullptr) const;

  // Called after each input of a batch with its result and its colour image.
  using ResultCallback =
      std::function<void(const InputResult& result, const cv::Mat& color)>;
  // Recognizes every input in order; an input that fails is recorded with
  // status "error" and its message, and the batch goes on. `on_result` (if
  // any) sees each result as soon as it is done.
  std::vector<InputResult> RecognizeAll(
      const std::vector<Input>& inputs, ThreadPool* pool = nullptr,
      const ResultCallback& on_result = {}) const;

  const RecognitionModel& model() const { return model_; }
  // The rejection threshold in use.
  double threshold() const;

 private:
  CandidateResult RecognizeOne(const Candidate& candidate,
                               ThreadPool* pool) const;
  InputResult RecognizeRead(const InputCandidates& read,
                            ThreadPool* pool) const;

  const RecognitionModel& model_;
  RecognitionOptions options_;
};

}  // namespace objrec
