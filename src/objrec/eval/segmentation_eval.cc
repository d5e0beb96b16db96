#include "objrec/eval/segmentation_eval.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>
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
