#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/flann.hpp>

namespace objrec {
namespace internal {

// A FLANN index of `trees` randomised k-d trees (L2) over the rows of `data`
// (CV_32FC1), built reproducibly: FLANN shuffles the points with the calling
// thread's cv::RNG and picks split dimensions with std::rand, so both are
// seeded from `seed` first (std::rand under SeededGlobalRand's lock, so that
// indices built by several threads at once are still reproducible). The index
// refers to `data`, which must outlive it. Searching the index from several
// threads at once is safe.
std::unique_ptr<cv::flann::Index> BuildKdTrees(const cv::Mat& data, int trees,
                                               uint64_t seed);

}  // namespace internal
}  // namespace objrec
