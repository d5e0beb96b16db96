#include "objrec/features/image_rotation.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace objrec {
namespace {

// The affine map of RotateCandidate and the size of its canvas.
cv::Mat RotationMap(const cv::Size& size, double angle_deg, cv::Size& canvas) {
  const cv::Point2f centre((size.width - 1) / 2.0f, (size.height - 1) / 2.0f);
  cv::Mat map = cv::getRotationMatrix2D(centre, angle_deg, 1.0);
  const double c = std::abs(map.at<double>(0, 0)),
               s = std::abs(map.at<double>(0, 1));
  canvas =
      cv::Size(static_cast<int>(std::ceil(size.width * c + size.height * s)),
               static_cast<int>(std::ceil(size.width * s + size.height * c)));
  map.at<double>(0, 2) += (canvas.width - 1) / 2.0 - centre.x;
  map.at<double>(1, 2) += (canvas.height - 1) / 2.0 - centre.y;
  return map;
}

}  // namespace

Candidate RotateCandidate(const Candidate& candidate, double angle_deg) {
  cv::Size canvas;
  const cv::Mat map = RotationMap(candidate.crop.size(), angle_deg, canvas);
  Candidate out;
  out.id = candidate.id;
  cv::warpAffine(candidate.crop, out.crop, map, canvas, cv::INTER_LINEAR,
                 cv::BORDER_CONSTANT, cv::Scalar::all(0));
  cv::warpAffine(candidate.mask, out.mask, map, canvas, cv::INTER_NEAREST,
                 cv::BORDER_CONSTANT, cv::Scalar::all(0));
  out.bbox = cv::Rect(candidate.bbox.tl(), canvas);
  return out;
}

cv::Point2d RotatedPoint(const cv::Size& crop_size, double angle_deg,
                         const cv::Point2d& point) {
  cv::Size canvas;
  const cv::Mat m = RotationMap(crop_size, angle_deg, canvas);
  return {m.at<double>(0, 0) * point.x + m.at<double>(0, 1) * point.y +
              m.at<double>(0, 2),
          m.at<double>(1, 0) * point.x + m.at<double>(1, 1) * point.y +
              m.at<double>(1, 2)};
}

}  // namespace objrec
