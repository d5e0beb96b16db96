#include "objrec/pipeline/recognition.h"

#include <chrono>
#include <cmath>

#include "objrec/core/error.h"

namespace objrec {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start)
      .count();
}

}  // namespace

void RecognitionOptions::Check() const {
  input.Check();
  RequireInRange("recognition: top", top, 0, 100000);
  if (threshold)
    RequireInRange("recognition: the threshold", *threshold, 0.0, 1.0);
}

Recognition::Recognition(const RecognitionModel& model,
                         RecognitionOptions options)
    : model_(model), options_(std::move(options)) {
  options_.Check();
  if (!model_.trained()) throw Error("recognition: the model is not trained");
}

double Recognition::threshold() const {
  return options_.threshold.value_or(model_.fusion().threshold());
}

CandidateResult Recognition::RecognizeOne(const Candidate& candidate,
                                          ThreadPool* pool) const {
  const auto start = Clock::now();
  CandidateResult result;
  result.id = candidate.id;
  result.bbox = candidate.bbox;
  result.mask = candidate.mask;
  result.centroid_m = candidate.centroid;
  result.centroid_world_m = candidate.centroid_world;
  result.extent_m = candidate.extent;

  std::vector<double> times;
  const std::vector<Scores> scores = model_.ScoreAll(candidate, pool, &times);
  const LabelSet& labels = model_.labels();
  const FusionDecision decision =
      FusionModel::DecideFrom(model_.fusion().Confidences(scores), threshold());
  if (decision.object >= 0) result.label = labels.Label(decision.object);
  result.confidence = decision.confidence;
  const size_t top = options_.top == 0 ? labels.size() : options_.top;
  for (size_t i = 0; i < decision.ranking.size() && i < top; ++i)
    result.ranking.push_back({labels.Label(decision.ranking[i].object),
                              decision.ranking[i].confidence});
  for (size_t r = 0; r < scores.size(); ++r) {
    const Scores& s = scores[r];
    CandidateResult::RecognizerAnswer answer;
    answer.recognizer = model_.specs()[r];
    answer.status = s.StatusName();
    const ObjectId named = s.Named();
    if (named >= 0) answer.named = labels.Label(named);
    answer.higher_is_better = s.HigherIsBetter();
    const std::vector<ObjectId> ranking = s.Ranking();
    for (size_t i = 0; i < ranking.size() && i < top; ++i)
      answer.top.emplace_back(labels.Label(ranking[i]), s.values[ranking[i]]);
    answer.time_ms = times[r];
    result.recognizers.push_back(std::move(answer));
    if (result.pose || decision.object < 0) continue;
    for (const ObjectPose& pose : s.poses) {
      if (pose.object != decision.object) continue;
      result.pose =
          CandidateResult::Pose{model_.specs()[r], pose.inliers,
                                pose.camera_from_object, pose.image_from_model};
      break;
    }
  }
  result.time_ms = MsSince(start);
  return result;
}

std::vector<CandidateResult> Recognition::RecognizeCandidates(
    const std::vector<Candidate>& candidates, ThreadPool* pool) const {
  std::vector<CandidateResult> results(candidates.size());
  TrainingContext{pool, 0}.ParallelFor(
      static_cast<int>(candidates.size()),
      [&](int i) { results[i] = RecognizeOne(candidates[i], pool); });
  return results;
}

InputResult Recognition::Recognize(const Input& input, ThreadPool* pool,
                                   cv::Mat* color) const {
  return RecognizeRead(CandidatesOf(input, options_.input, color), pool);
}

InputResult Recognition::RecognizeFrame(const Frame& frame,
                                        ThreadPool* pool) const {
  return RecognizeRead(CandidatesOfFrame(frame, options_.input), pool);
}

InputResult Recognition::RecognizeRead(const InputCandidates& read,
                                       ThreadPool* pool) const {
  InputResult result;
  result.input = read.input;
  result.is_scene = read.is_scene;
  result.read_ms = read.read_ms;
  result.segment_ms = read.segment_ms;
  const auto start = Clock::now();
  result.candidates = RecognizeCandidates(read.candidates, pool);
  result.recognize_ms = MsSince(start);
  return result;
}

std::vector<InputResult> Recognition::RecognizeAll(
    const std::vector<Input>& inputs, ThreadPool* pool,
    const ResultCallback& on_result) const {
  std::vector<InputResult> results;
  for (const Input& input : inputs) {
    cv::Mat color;
    InputResult result;
    try {
      result = Recognize(input, pool, &color);
    } catch (const InternalError&) {
      throw;  // A bug, not a bad input: stop.
    } catch (const Error& e) {
      result = InputResult();
      result.input = input.name;
      result.status = "error";
      result.error = e.what();
    }
    if (on_result) on_result(result, color);
    results.push_back(std::move(result));
  }
  return results;
}

}  // namespace objrec
