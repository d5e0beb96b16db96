#include "objrec/io/annotate.h"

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

}  // namespace objrec
