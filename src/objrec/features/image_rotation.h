#pragma once

#include <opencv2/core.hpp>

#include "objrec/core/candidate.h"

namespace objrec {

// An in-plane rotated copy of an image-only candidate: crop and mask turned
// by `angle_deg` (counter-clockwise on screen, as cv::getRotationMatrix2D)
// about the crop's centre, on a canvas just large enough to hold the whole
// rotated crop. The crop is interpolated bilinearly with black (0) outside;
// the mask with nearest neighbour (still 0/255). bbox keeps its top-left
// corner and takes the new size; depth and points are dropped.
Candidate RotateCandidate(const Candidate& candidate, double angle_deg);

// Where `point` of the original crop lands in RotateCandidate's crop.
cv::Point2d RotatedPoint(const cv::Size& crop_size, double angle_deg,
                         const cv::Point2d& point);

}  // namespace objrec
