#include "objrec/io/annotate.h"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace objrec {

cv::Scalar IndexColor(int i) {
  // Golden-angle hue steps keep neighbouring ids apart.
  const int hue = static_cast<int>(std::fmod(i * 137.508, 180.0));
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(hue, 220, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return {double(c[0]), double(c[1]), double(c[2])};
}

cv::Mat DrawCandidates(const cv::Mat& color,
                       const std::vector<Candidate>& candidates,
                       const std::vector<std::string>& captions) {
  cv::Mat out = color.clone();
  for (size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    if (c.bbox.area() == 0 || c.mask.empty()) continue;
    const cv::Scalar tint = IndexColor(c.id);
    cv::Mat roi = out(c.bbox);
    cv::Mat tinted(roi.size(), roi.type(), tint);
    cv::Mat blended;
    cv::addWeighted(roi, 0.5, tinted, 0.5, 0, blended);
    blended.copyTo(roi, c.mask);
    cv::rectangle(out, c.bbox, tint, 2);
    const std::string text =
        i < captions.size() ? captions[i] : std::to_string(c.id);
    const cv::Point origin(c.bbox.x, std::max(12, c.bbox.y - 4));
    cv::putText(out, text, origin, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 3);
    cv::putText(out, text, origin, cv::FONT_HERSHEY_SIMPLEX, 0.5, tint, 1);
  }
  return out;
}

cv::Mat DrawSupportPolygon(cv::Mat image, const Camera& camera,
                           const std::vector<Eigen::Vector3d>& polygon) {
  const size_t n = polygon.size();
  for (size_t i = 0; i < n && n >= 2; ++i) {
    const Eigen::Vector3d& a = polygon[i];
    const Eigen::Vector3d& b = polygon[(i + 1) % n];
    // Dashes: 40 steps along the 3-D edge, every other one drawn.
    constexpr int kSteps = 40;
    for (int s = 0; s < kSteps; s += 2) {
      const Eigen::Vector3d p = a + (b - a) * (double(s) / kSteps);
      const Eigen::Vector3d q = a + (b - a) * (double(s + 1) / kSteps);
      if (!(p.z() > 0.01 && q.z() > 0.01)) continue;
      const Eigen::Vector2d u = camera.Project(p), v = camera.Project(q);
      if (!u.allFinite() || !v.allFinite() || u.cwiseAbs().maxCoeff() > 1e5 ||
          v.cwiseAbs().maxCoeff() > 1e5)
        continue;
      cv::line(image, cv::Point(cvRound(u.x()), cvRound(u.y())),
               cv::Point(cvRound(v.x()), cvRound(v.y())),
               cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    }
  }
  return image;
}

cv::Mat DrawRecognition(const cv::Mat& color,
                        const std::vector<CandidateResult>& results) {
  cv::Mat out = color.clone();
  const cv::Rect image(0, 0, out.cols, out.rows);
  auto tint_of = [](const CandidateResult& r) {
    return r.label ? IndexColor(r.id) : cv::Scalar(160, 160, 160);
  };
  // Masks and boxes first, so that no mask covers a label.
  for (const CandidateResult& r : results) {
    const cv::Rect box = r.bbox & image;
    if (box.area() == 0) continue;
    // The mask's outline, not a tint: the object keeps its own colours.
    if (!r.mask.empty() && r.mask.size() == r.bbox.size() && box == r.bbox) {
      std::vector<std::vector<cv::Point>> outline;
      cv::findContours(r.mask.clone(), outline, cv::RETR_EXTERNAL,
                       cv::CHAIN_APPROX_SIMPLE, box.tl());
      cv::drawContours(out, outline, -1, tint_of(r), 2, cv::LINE_AA);
    }
    cv::rectangle(out, box, tint_of(r), 1);
  }
  // Labels: above the box, else inside its top, else below it; moved down
  // until it overlaps no label drawn before.
  std::vector<cv::Rect> placed;
  const double scale = std::clamp(out.cols / 1000.0, 0.45, 1.2);
  for (const CandidateResult& r : results) {
    const cv::Rect box = r.bbox & image;
    if (box.area() == 0) continue;
    char confidence[16];
    std::snprintf(confidence, sizeof confidence, "%.2f", r.confidence);
    const std::string text = std::to_string(r.id) + " " +
                             (r.label ? *r.label : "unknown") + " " +
                             confidence;
    int baseline = 0;
    const cv::Size size =
        cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
    const int height = size.height + baseline + 5;
    cv::Rect label(std::clamp(box.x, 0, std::max(0, out.cols - size.width - 4)),
                   box.y - height - 2, size.width + 4, height);
    if (label.y < 0) label.y = box.y + 2;
    auto overlaps = [&](const cv::Rect& l) {
      return std::any_of(placed.begin(), placed.end(),
                         [&](const cv::Rect& p) { return (p & l).area() > 0; });
    };
    for (int step = 0; step < 40 && overlaps(label); ++step)
      label.y += height / 2 + 1;
    if (label.y + label.height > out.rows)
      label.y = std::max(0, out.rows - label.height);
    placed.push_back(label);
    cv::rectangle(out, label & image, cv::Scalar(30, 30, 30), cv::FILLED);
    cv::rectangle(out, label & image, tint_of(r), 1);
    cv::putText(out, text, {label.x + 2, label.y + size.height + 2},
                cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 1,
                cv::LINE_AA);
  }
  return out;
}

}  // namespace objrec
