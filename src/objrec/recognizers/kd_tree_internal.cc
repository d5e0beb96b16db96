#include "objrec/recognizers/kd_tree_internal.h"

#include <opencv2/core.hpp>

#include "objrec/core/random.h"

namespace objrec {
namespace internal {

std::unique_ptr<cv::flann::Index> BuildKdTrees(const cv::Mat& data, int trees,
                                               uint64_t seed) {
  // FLANN picks split dimensions with std::rand (hold its lock) and
  // shuffles the points with this thread's cv::RNG, whose state is put back
  // afterwards: an index built lazily while scoring leaves no trace.
  const SeededGlobalRand rand(seed);
  const uint64_t saved = cv::theRNG().state;
  cv::theRNG().state = seed ? seed : 0x9e3779b97f4a7c15ULL;
  auto index = std::make_unique<cv::flann::Index>(
      data, cv::flann::KDTreeIndexParams(trees), cvflann::FLANN_DIST_L2);
  cv::theRNG().state = saved;
  return index;
}

cv::flann::Index* LazyKdTrees::Get(const cv::Mat& data, int trees,
                                   uint64_t seed) const {
  std::call_once(built_, [&] {
    if (data.rows >= 2) index_ = BuildKdTrees(data, trees, seed);
  });
  return index_.get();
}

void KnnSearch(cv::flann::Index* index, const cv::Mat& data,
               const cv::Mat& queries, int k, int checks, cv::Mat& indices,
               cv::Mat& distances) {
  const auto exact = [&] {
    cv::batchDistance(queries, data, distances, CV_32F, indices, cv::NORM_L2SQR,
                      k);
  };
  if (index == nullptr || data.rows <= checks) return exact();
  try {
    index->knnSearch(queries, indices, distances, k,
                     cv::flann::SearchParams(checks));
  } catch (const cv::Exception&) {
    exact();
  }
}

}  // namespace internal
}  // namespace objrec
