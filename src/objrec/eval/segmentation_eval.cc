#include "objrec/eval/segmentation_eval.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <regex>
#include <set>
#include <tuple>

#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/io/dataset.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/image_io.h"
#include "objrec/io/output.h"

namespace objrec {

SegmentationCounts& SegmentationCounts::operator+=(
    const SegmentationCounts& o) {
  frames += o.frames;
  segments += o.segments;
  candidates += o.candidates;
  matched += o.matched;
  over_segmented += o.over_segmented;
  under_segmented += o.under_segmented;
  sum_iou += o.sum_iou;
  time_ms += o.time_ms;
  return *this;
}

double SegmentationCounts::F1() const {
  const double p = Precision(), r = Recall();
  return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
}

const char* SegmentStatusName(SegmentStatus status) {
  switch (status) {
    case SegmentStatus::kFound:
      return "found";
    case SegmentStatus::kMerged:
      return "merged";
    case SegmentStatus::kSplit:
      return "split";
    case SegmentStatus::kMissed:
      return "missed";
  }
  return "?";
}

SegmentationComparison CompareSegmentationInDetail(const cv::Mat& predicted,
                                                   const cv::Mat& truth,
                                                   const cv::Mat& valid,
                                                   double iou_threshold) {
  if (predicted.size() != truth.size() || valid.size() != truth.size() ||
      predicted.type() != CV_32SC1 || truth.type() != CV_32SC1 ||
      valid.type() != CV_8UC1)
    throw Error("segmentation comparison needs label images of one size");
  std::map<int, int> seg_size, cand_size;
  std::map<std::pair<int, int>, int>
      overlap;  // (segment, candidate) -> pixels.
  for (int v = 0; v < truth.rows; ++v) {
    for (int u = 0; u < truth.cols; ++u) {
      if (!valid.at<uint8_t>(v, u)) continue;
      const int s = truth.at<int>(v, u), c = predicted.at<int>(v, u);
      if (s) seg_size[s]++;
      if (c) cand_size[c]++;
      if (s && c) overlap[{s, c}]++;
    }
  }
  SegmentationComparison result;
  SegmentationCounts& counts = result.counts;
  counts.frames = 1;
  counts.segments = static_cast<int>(seg_size.size());
  counts.candidates = static_cast<int>(cand_size.size());
  std::map<int, std::vector<int>> pieces;  // segment -> candidates inside it
  std::map<int, std::vector<int>>
      holds;  // candidate -> segments it holds >= 50% of
  std::map<int, double> best_iou;
  std::vector<std::tuple<double, int, int>> pairs;  // (IoU, segment, candidate)
  for (const auto& [key, n] : overlap) {
    const auto [s, c] = key;
    const double iou = double(n) / (seg_size[s] + cand_size[c] - n);
    best_iou[s] = std::max(best_iou[s], iou);
    if (iou >= iou_threshold) pairs.emplace_back(iou, s, c);
    if (2 * n >= cand_size[c]) pieces[s].push_back(c);
    if (2 * n >= seg_size[s]) holds[c].push_back(s);
  }
  // Best IoU first; each segment and each candidate is matched at most once.
  std::sort(pairs.begin(), pairs.end(), std::greater<>());
  std::set<int> used_segments, used_candidates;
  for (const auto& [iou, s, c] : pairs) {
    if (used_segments.count(s) || used_candidates.count(c)) continue;
    used_segments.insert(s);
    used_candidates.insert(c);
    counts.matched++;
    counts.sum_iou += iou;
  }
  for (const auto& [s, inside] : pieces)
    counts.over_segmented += inside.size() >= 2;
  std::map<int, std::set<int>> merged;  // segment -> segments merged with it
  for (const auto& [c, segments] : holds)
    if (segments.size() >= 2)
      for (int s : segments)
        for (int other : segments)
          if (other != s) merged[s].insert(other);
  counts.under_segmented = static_cast<int>(merged.size());
  for (const auto& [s, size] : seg_size) {
    SegmentOutcome outcome;
    outcome.segment = s;
    outcome.best_iou = best_iou[s];
    if (merged.count(s)) {
      outcome.status = SegmentStatus::kMerged;
      outcome.others.assign(merged[s].begin(), merged[s].end());
    } else if (pieces[s].size() >= 2) {
      outcome.status = SegmentStatus::kSplit;
      outcome.others = pieces[s];
    } else if (used_segments.count(s)) {
      outcome.status = SegmentStatus::kFound;
    }
    result.outcomes.push_back(outcome);
  }
  return result;
}

SegmentationCounts CompareSegmentation(const cv::Mat& predicted,
                                       const cv::Mat& truth,
                                       const cv::Mat& valid,
                                       double iou_threshold) {
  return CompareSegmentationInDetail(predicted, truth, valid, iou_threshold)
      .counts;
}

cv::Mat AnnotateSegmentation(const cv::Mat& color, const cv::Mat& predicted,
                             const cv::Mat& truth,
                             const std::vector<SegmentOutcome>& outcomes) {
  if (color.type() != CV_8UC3 || color.size() != predicted.size() ||
      truth.size() != predicted.size())
    throw Error("segmentation annotation needs images of one size");
  cv::Mat out = color.clone();
  double max_label = 0;
  cv::minMaxLoc(predicted, nullptr, &max_label);
  for (int c = 1; c <= static_cast<int>(max_label); ++c) {
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(predicted == c, contours, cv::RETR_EXTERNAL,
                     cv::CHAIN_APPROX_SIMPLE);
    // Well-separated hues, one per candidate.
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((c * 47) % 180, 255, 255)), bgr;
    cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
    const cv::Vec3b col = bgr.at<cv::Vec3b>(0, 0);
    cv::drawContours(out, contours, -1, cv::Scalar(col[0], col[1], col[2]), 2);
  }
  for (const SegmentOutcome& outcome : outcomes) {
    if (outcome.status == SegmentStatus::kFound) continue;
    const cv::Mat mask = truth == outcome.segment;
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL,
                     cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(out, contours, -1, cv::Scalar(255, 255, 255), 1);
    const cv::Moments m = cv::moments(mask, true);
    if (m.m00 <= 0) continue;
    const cv::Point centre(static_cast<int>(m.m10 / m.m00),
                           static_cast<int>(m.m01 / m.m00));
    const std::string text = std::to_string(outcome.segment) + " " +
                             SegmentStatusName(outcome.status);
    cv::putText(out, text, centre, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 3);
    cv::putText(out, text, centre, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(255, 255, 255), 1);
  }
  return out;
}

namespace {

cv::Mat ValidPixels(const Frame& frame) {
  cv::Mat valid = frame.DepthMetres() > 0.f;
  return valid / 255;  // 0/1, like the other masks of this file.
}

void RequireLabels(const Frame& frame) {
  if (frame.labels.empty())
    throw Error((frame.source.empty() ? std::string("frame") : frame.source) +
                ": no ground-truth labels to score against");
}

}  // namespace

SegmentationTruth MosdTruth(const Frame& frame) {
  RequireLabels(frame);
  SegmentationTruth truth;
  truth.valid = ValidPixels(frame);
  truth.parts = cv::Mat::zeros(frame.labels.size(), CV_32SC1);
  truth.objects = cv::Mat::zeros(frame.labels.size(), CV_32SC1);
  for (int v = 0; v < frame.labels.rows; ++v) {
    for (int u = 0; u < frame.labels.cols; ++u) {
      const int label = frame.labels.at<int>(v, u);
      if (!truth.valid.at<uint8_t>(v, u) || label < 20) continue;
      truth.parts.at<int>(v, u) = label;
      truth.objects.at<int>(v, u) = label / 10;
    }
  }
  return truth;
}

SegmentationTruth SyntheticTruth(const Frame& frame) {
  RequireLabels(frame);
  SegmentationTruth truth;
  truth.valid = ValidPixels(frame);
  truth.objects = cv::Mat::zeros(frame.labels.size(), CV_32SC1);
  truth.parts = cv::Mat::zeros(frame.labels.size(), CV_32SC1);
  double max_label = 0;
  cv::minMaxLoc(frame.labels, nullptr, &max_label);
  for (int label = 2; label <= static_cast<int>(max_label); ++label) {
    // Pieces from the full label image (before dropping pixels without
    // depth): they are the pieces the renderer's ray cast sees.
    cv::Mat pieces, stats, centroids;
    const int n = cv::connectedComponentsWithStats(
        frame.labels == label, pieces, stats, centroids, 8, CV_32S);
    for (int v = 0; v < frame.labels.rows; ++v)
      for (int u = 0; u < frame.labels.cols; ++u) {
        const int k = pieces.at<int>(v, u);
        if (k == 0 || !truth.valid.at<uint8_t>(v, u)) continue;
        truth.objects.at<int>(v, u) = label;
        if (stats.at<int>(k, cv::CC_STAT_AREA) >= 20)
          truth.parts.at<int>(v, u) = 10000 * label + k;
      }
    (void)n;
  }
  return truth;
}

std::string MosdCategory(const std::string& path) {
  static const std::regex kName(R"(test0*(\d+)\.pcd)");
  std::smatch match;
  const std::string name = std::filesystem::path(path).filename().string();
  if (!std::regex_match(name, match, kName)) return "all";
  // Any number past mOSD's 65 scenes is "complex"; long ones would overflow.
  if (match[1].length() > 6) return "complex";
  const int n = std::stoi(match[1]);
  if (n <= 15) return "boxes";
  if (n <= 23) return "stacked";
  if (n <= 30) return "occluded";
  if (n <= 42) return "cylinders";
  if (n <= 54) return "mixed";
  return "complex";
}

int MosdCategoryOrder(const std::string& category) {
  static const char* kOrder[] = {"boxes",     "stacked", "occluded",
                                 "cylinders", "mixed",   "complex"};
  for (int i = 0; i < 6; ++i)
    if (category == kOrder[i]) return i;
  return 6;
}

namespace {

namespace fs = std::filesystem;

bool AllFound(const std::vector<SegmentOutcome>& outcomes) {
  for (const SegmentOutcome& o : outcomes)
    if (o.status != SegmentStatus::kFound) return false;
  return true;
}

// "3 5" for the segments of `outcomes` with `status`, "-" for none.
std::string SegmentsWith(const std::vector<SegmentOutcome>& outcomes,
                         SegmentStatus status) {
  std::string out;
  for (const SegmentOutcome& o : outcomes)
    if (o.status == status)
      out += (out.empty() ? "" : " ") + std::to_string(o.segment);
  return out.empty() ? "-" : out;
}

// The image to draw a frame's annotation on, in the depth grid.
cv::Mat AnnotationBase(const Frame& frame) {
  if (frame.color.size() == frame.labels.size() &&
      frame.color.type() == CV_8UC3)
    return frame.color;
  cv::Mat grey;
  frame.DepthMetres().convertTo(grey, CV_8UC1, 60.0);
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

// Frames of an evaluation data set: the PCD files of a folder (mOSD's label
// scheme) or its frame folders (objrec's synthetic scenes).
std::vector<std::string> ListEvalFrames(const std::string& dir, bool& mosd) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) throw Error(dir + ": not a folder");
  std::vector<std::string> pcds, folders;
  fs::directory_iterator it(dir, error);
  for (; !error && it != fs::directory_iterator(); it.increment(error)) {
    const fs::directory_entry& entry = *it;
    std::error_code entry_error;
    if (entry.path().extension() == ".pcd")
      pcds.push_back(entry.path().string());
    if (entry.is_directory(entry_error) &&
        fs::exists(entry.path() / "camera.json", entry_error))
      folders.push_back(entry.path().string());
  }
  if (error)
    throw Error(dir + ": cannot list the folder (" + error.message() + ")");
  mosd = !pcds.empty();
  auto& frames = mosd ? pcds : folders;
  if (frames.empty())
    throw Error(
        dir +
        ": no PCD files and no frame folders (with camera.json) to evaluate");
  std::sort(frames.begin(), frames.end(), NaturalLess);  // test2 before test10
  return frames;
}

// The outcome of one frame: its scene and counts, or its failure.
struct FrameEvaluation {
  std::optional<SceneOutcomes> scene;
  SegmentationCounts parts, objects;
  std::optional<FrameFailure> failure;
};

// Reads, segments and scores one frame; an objrec::Error of the input
// becomes the failure (an InternalError is rethrown). Writes the annotation
// (outside the input's try: an output error would hit every frame).
FrameEvaluation EvaluateFrame(const std::string& path, bool mosd,
                              const Segmenter& segmenter,
                              const SegmentationEvalOptions& eval_options) {
  FrameEvaluation out;
  Frame frame;
  SegmentationResult result;
  SegmentationTruth truth;
  SegmentationComparison part_detail, object_detail;
  try {
    frame = ReadFrame(path);
    const auto start = std::chrono::steady_clock::now();
    result = segmenter.Segment(frame);
    const double ms = std::chrono::duration<double, std::milli>(
                          std::chrono::steady_clock::now() - start)
                          .count();
    truth = mosd ? MosdTruth(frame) : SyntheticTruth(frame);
    part_detail =
        CompareSegmentationInDetail(result.labels, truth.parts, truth.valid);
    object_detail =
        CompareSegmentationInDetail(result.labels, truth.objects, truth.valid);
    out.parts = part_detail.counts;
    out.objects = object_detail.counts;
    out.parts.time_ms = out.objects.time_ms = ms;
  } catch (const InternalError&) {
    throw;
  } catch (const Error& e) {
    std::string message = e.what();
    // Errors of the comparison do not name the frame; the readers' do.
    if (message.find(path) == std::string::npos)
      message = path + ": " + message;
    out.failure = FrameFailure{path, message};
    return out;
  }
  out.scene = SceneOutcomes{path, mosd ? MosdCategory(path) : "synthetic",
                            object_detail.outcomes, part_detail.outcomes};
  if (!eval_options.annotate_dir.empty() &&
      !(AllFound(object_detail.outcomes) && AllFound(part_detail.outcomes)))
    WriteImage(eval_options.annotate_dir + "/" + FrameStem(path) + ".png",
               AnnotateSegmentation(AnnotationBase(frame), result.labels,
                                    truth.objects, object_detail.outcomes));
  return out;
}

}  // namespace

SegmentationEvaluation EvaluateSegmentationDataset(
    const std::string& dataset_dir, const SegmentationOptions& options,
    const SegmentationEvalOptions& eval_options, ThreadPool& pool) {
  const Segmenter segmenter(options);
  bool mosd = false;
  const std::vector<std::string> frames = ListEvalFrames(dataset_dir, mosd);
  SegmentationEvaluation evaluation;
  evaluation.dataset = dataset_dir;
  evaluation.method = SegmentationMethodName(options.method);
  evaluation.frames = static_cast<int>(frames.size());
  OBJREC_LOG_INFO("evaluating {} on {} frames of {}", evaluation.method,
                  frames.size(), dataset_dir);

  std::vector<FrameEvaluation> results(frames.size());
  std::mutex mutex;
  int done = 0;
  pool.ParallelFor(static_cast<int>(frames.size()), [&](int i) {
    results[i] = EvaluateFrame(frames[i], mosd, segmenter, eval_options);
    std::lock_guard<std::mutex> lock(mutex);
    ++done;
    if (results[i].failure)
      OBJREC_LOG_DEBUG("{}/{} {}: failed", done, frames.size(), frames[i]);
    else
      OBJREC_LOG_DEBUG(
          "{}/{} {}: {} segments, {} candidates, {} matched, F1 {:.3f}", done,
          frames.size(), frames[i], results[i].parts.segments,
          results[i].parts.candidates, results[i].parts.matched,
          results[i].parts.F1());
    if (done % 10 == 0) OBJREC_LOG_INFO("{}/{} frames", done, frames.size());
  });

  // Summed in data set order, so that the sums do not depend on the threads.
  std::map<std::pair<std::string, std::string>, SegmentationCounts> table;
  std::vector<std::string> categories;
  for (FrameEvaluation& result : results) {
    if (result.failure) {
      evaluation.failures.push_back(std::move(*result.failure));
      continue;
    }
    const std::string category = result.scene->category;
    // MosdCategory says "all" for a PCD not named testN: count it once.
    if (category != "all" && std::find(categories.begin(), categories.end(),
                                       category) == categories.end())
      categories.push_back(category);
    for (const std::string& c : {category, std::string("all")}) {
      table[{c, "part"}] += result.parts;
      table[{c, "object"}] += result.objects;
      if (c == "all") break;
    }
    evaluation.scenes.push_back(std::move(*result.scene));
  }
  std::stable_sort(categories.begin(), categories.end(),
                   [&](const auto& a, const auto& b) {
                     return MosdCategoryOrder(a) < MosdCategoryOrder(b);
                   });
  categories.push_back("all");
  for (const std::string level : {"part", "object"})
    for (const std::string& category : categories)
      evaluation.rows.push_back({category, level, table[{category, level}]});
  return evaluation;
}

std::string SegmentationEvalTable(const SegmentationEvaluation& evaluation) {
  // `text` left-aligned in `width` columns, as printf's %-*s.
  const auto pad = [](const std::string& text, size_t width) {
    return text.size() < width ? text + std::string(width - text.size(), ' ')
                               : text;
  };
  std::string out =
      "method " + evaluation.method + " on " + evaluation.dataset + " (" +
      std::to_string(evaluation.frames) + " frames, IoU >= 0.5)\n";
  char line[256];
  std::snprintf(line, sizeof line,
                "%-10s %-6s %6s %5s %5s %6s %6s %6s %6s %5s %5s %9s\n",
                "category", "level", "frames", "segs", "cands", "P", "R", "F1",
                "mIoU", "over", "under", "ms/frame");
  out += line;
  for (const SegmentationEvalRow& row : evaluation.rows) {
    const SegmentationCounts& c = row.counts;
    const double ms = c.frames ? c.time_ms / c.frames : 0.0;
    std::snprintf(line, sizeof line,
                  " %6d %5d %5d %6.3f %6.3f %6.3f %6.3f %5d %5d %9.1f\n",
                  c.frames, c.segments, c.candidates, c.Precision(), c.Recall(),
                  c.F1(), c.MeanIou(), c.over_segmented, c.under_segmented, ms);
    out += pad(row.category, 10) + " " + pad(row.level, 6) + line;
  }
  out +=
      "\nscenes with objects not found (object level: merged | split "
      "| missed):\n";
  int failing = 0;
  for (const SceneOutcomes& scene : evaluation.scenes) {
    if (AllFound(scene.objects)) continue;
    ++failing;
    out += "  " + pad(FrameStem(scene.frame), 12) + " " +
           pad(scene.category, 10) + " " +
           SegmentsWith(scene.objects, SegmentStatus::kMerged) + " | " +
           SegmentsWith(scene.objects, SegmentStatus::kSplit) + " | " +
           SegmentsWith(scene.objects, SegmentStatus::kMissed) + "\n";
  }
  out += "  " + std::to_string(failing) + " of " +
         std::to_string(evaluation.scenes.size()) + " scenes\n";
  if (!evaluation.failures.empty())
    out += std::to_string(evaluation.failures.size()) + " of " +
           std::to_string(evaluation.frames) +
           " frames could not be evaluated\n";
  return out;
}

std::string SegmentationEvalCsv(const SegmentationEvaluation& evaluation) {
  std::string csv =
      "method,category,level,frames,segments,candidates,matched,precision,"
      "recall,f1,mean_iou,over_segmented,under_segmented,ms_per_frame\n";
  for (const SegmentationEvalRow& row : evaluation.rows) {
    const SegmentationCounts& c = row.counts;
    const double ms = c.frames ? c.time_ms / c.frames : 0.0;
    char line[128];
    std::snprintf(line, sizeof line,
                  ",%d,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%d,%d,%.2f\n", c.frames,
                  c.segments, c.candidates, c.matched, c.Precision(),
                  c.Recall(), c.F1(), c.MeanIou(), c.over_segmented,
                  c.under_segmented, ms);
    csv += evaluation.method + "," + row.category + "," + row.level + line;
  }
  return csv;
}

namespace {

std::string OthersText(const SegmentOutcome& o) {
  std::string others;
  for (int x : o.others)
    others += (others.empty() ? "" : " ") + std::to_string(x);
  return others;
}

}  // namespace

std::string SegmentationEvalScenesCsv(
    const SegmentationEvaluation& evaluation) {
  std::string csv =
      "method,frame,category,level,segment,status,best_iou,others\n";
  for (const SceneOutcomes& scene : evaluation.scenes) {
    for (const auto& [level, outcomes] :
         {std::pair<const char*, const std::vector<SegmentOutcome>*>{
              "object", &scene.objects},
          {"part", &scene.parts}}) {
      for (const SegmentOutcome& o : *outcomes) {
        char numbers[64];
        std::snprintf(numbers, sizeof numbers, ",%d,%s,%.4f,", o.segment,
                      SegmentStatusName(o.status), o.best_iou);
        csv += evaluation.method + "," + FrameStem(scene.frame) + "," +
               scene.category + "," + level + numbers + OthersText(o) + "\n";
      }
    }
  }
  return csv;
}

std::string SegmentationEvalJson(const SegmentationEvaluation& evaluation) {
  using Json = nlohmann::json;  // Sorted keys, as the files always had.
  Json rows = Json::array();
  for (const SegmentationEvalRow& row : evaluation.rows) {
    const SegmentationCounts& c = row.counts;
    rows.push_back({{"method", evaluation.method},
                    {"category", row.category},
                    {"level", row.level},
                    {"frames", c.frames},
                    {"segments", c.segments},
                    {"candidates", c.candidates},
                    {"matched", c.matched},
                    {"precision", c.Precision()},
                    {"recall", c.Recall()},
                    {"f1", c.F1()},
                    {"mean_iou", c.MeanIou()},
                    {"over_segmented", c.over_segmented},
                    {"under_segmented", c.under_segmented},
                    {"ms_per_frame", c.frames ? c.time_ms / c.frames : 0.0}});
  }
  Json scenes = Json::array();
  for (const SceneOutcomes& scene : evaluation.scenes) {
    Json levels;
    for (const auto& [level, outcomes] :
         {std::pair<const char*, const std::vector<SegmentOutcome>*>{
              "object", &scene.objects},
          {"part", &scene.parts}}) {
      Json list = Json::array();
      for (const SegmentOutcome& o : *outcomes)
        list.push_back({{"segment", o.segment},
                        {"status", SegmentStatusName(o.status)},
                        {"best_iou", o.best_iou},
                        {"others", o.others}});
      levels[level] = list;
    }
    scenes.push_back({{"frame", FrameStem(scene.frame)},
                      {"category", scene.category},
                      {"segments", levels}});
  }
  Json failures = Json::array();
  for (const FrameFailure& f : evaluation.failures)
    failures.push_back({{"input", f.input}, {"error", f.error}});
  const Json root = {{"dataset", evaluation.dataset},
                     {"method", evaluation.method},
                     {"rows", rows},
                     {"scenes", scenes},
                     {"failures", failures}};
  return root.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

void WriteSegmentationEvalOutputs(const std::string& out_dir,
                                  const SegmentationEvaluation& evaluation) {
  const std::string base = out_dir + "/segment_" + evaluation.method;
  WriteOutputFile(base + ".csv", SegmentationEvalCsv(evaluation));
  WriteOutputFile(base + "_scenes.csv", SegmentationEvalScenesCsv(evaluation));
  WriteOutputFile(base + ".json", SegmentationEvalJson(evaluation));
}

}  // namespace objrec
