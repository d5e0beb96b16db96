#include "objrec/eval/segmentation_eval.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <tuple>

#include "objrec/core/error.h"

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

SegmentationCounts CompareSegmentation(const cv::Mat& predicted,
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
  SegmentationCounts counts;
  counts.frames = 1;
  counts.segments = static_cast<int>(seg_size.size());
  counts.candidates = static_cast<int>(cand_size.size());
  std::map<int, int> pieces;  // segment -> candidates mostly inside it
  std::map<int, std::vector<int>>
      holds;  // candidate -> segments it holds >= 50% of
  std::vector<std::tuple<double, int, int>> pairs;  // (IoU, segment, candidate)
  for (const auto& [key, n] : overlap) {
    const auto [s, c] = key;
    const double iou = double(n) / (seg_size[s] + cand_size[c] - n);
    if (iou >= iou_threshold) pairs.emplace_back(iou, s, c);
    if (2 * n >= cand_size[c]) pieces[s]++;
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
  for (const auto& [s, n] : pieces) counts.over_segmented += n >= 2;
  std::set<int> merged;
  for (const auto& [c, segments] : holds)
    if (segments.size() >= 2) merged.insert(segments.begin(), segments.end());
  counts.under_segmented = static_cast<int>(merged.size());
  return counts;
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
  truth.parts = cv::Mat::zeros(frame.labels.size(), CV_32SC1);
  for (int v = 0; v < frame.labels.rows; ++v)
    for (int u = 0; u < frame.labels.cols; ++u) {
      const int label = frame.labels.at<int>(v, u);
      if (truth.valid.at<uint8_t>(v, u) && label >= 2)
        truth.parts.at<int>(v, u) = label;
    }
  truth.objects = truth.parts.clone();
  return truth;
}

std::string MosdCategory(const std::string& path) {
  static const std::regex kName(R"(test(\d+)\.pcd)");
  std::smatch match;
  const std::string name = std::filesystem::path(path).filename().string();
  if (!std::regex_match(name, match, kName)) return "all";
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

}  // namespace objrec
