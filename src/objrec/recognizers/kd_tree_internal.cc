#include "objrec/recognizers/kd_tree_internal.h"

#include <cstdlib>

namespace objrec {
namespace internal {

std::unique_ptr<cv::flann::Index> BuildKdTrees(const cv::Mat& data, int trees,
                                               uint64_t seed) {
  std::srand(static_cast<unsigned>(seed));
  cv::theRNG().state = seed ? seed : 0x9e3779b97f4a7c15ULL;
  return std::make_unique<cv::flann::Index>(
      data, cv::flann::KDTreeIndexParams(trees), cvflann::FLANN_DIST_L2);
}

}  // namespace internal
}  // namespace objrec
