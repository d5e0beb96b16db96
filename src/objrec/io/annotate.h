#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "objrec/core/candidate.h"

namespace objrec {

// A copy of `color` (CV_8UC3) with every candidate's mask tinted in its own
// colour, its bounding box drawn and its id (or `captions[i]` when given)
// written above the box.
cv::Mat DrawCandidates(const cv::Mat& color,
                       const std::vector<Candidate>& candidates,
                       const std::vector<std::string>& captions = {});

// A distinct, stable colour (BGR) for index i.
cv::Scalar IndexColor(int i);

}  // namespace objrec
