#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "objrec/core/camera.h"
#include "objrec/core/candidate.h"
#include "objrec/core/recognition_result.h"

namespace objrec {

// A copy of `color` (CV_8UC3) with every candidate's mask tinted in its own
// colour, its bounding box drawn and its id (or `captions[i]` when given)
// written above the box.
cv::Mat DrawCandidates(const cv::Mat& color,
                       const std::vector<Candidate>& candidates,
                       const std::vector<std::string>& captions = {});

// A copy of `color` (CV_8UC3) showing recognition results: each
// candidate's mask outline in its own colour (the object keeps its own
// colours), a thin box, and "id name 0.93" (or "id unknown 0.01", in grey)
// in white on a filled dark background above the box, kept inside the
// image and moved down until it overlaps no other label.
cv::Mat DrawRecognition(const cv::Mat& color,
                        const std::vector<CandidateResult>& results);

// `image` (CV_8UC3, seen by `camera`) with the support polygon (3-D
// corners in the camera's frame, as SegmentationResult::support_polygon)
// drawn as a thin dashed white outline; edges behind the camera are left
// out. An empty polygon gives `image` unchanged.
cv::Mat DrawSupportPolygon(cv::Mat image, const Camera& camera,
                           const std::vector<Eigen::Vector3d>& polygon);

// A distinct, stable colour (BGR) for index i.
cv::Scalar IndexColor(int i);

}  // namespace objrec
