#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <opencv2/flann.hpp>

namespace objrec {
namespace internal {

// A FLANN index of `trees` randomised k-d trees (L2) over the rows of `data`
// (CV_32FC1), built reproducibly: FLANN shuffles the points with the calling
// thread's cv::RNG and picks split dimensions with std::rand, so both are
// seeded from `seed` first (std::rand under SeededGlobalRand's lock, so that
// indices built by several threads at once are still reproducible; the
// thread's cv::RNG is restored afterwards). The index
// refers to `data`, which must outlive it. Searching the index from several
// threads at once is safe.
std::unique_ptr<cv::flann::Index> BuildKdTrees(const cv::Mat& data, int trees,
                                               uint64_t seed);

// BuildKdTrees' trees, built on the first Get() from whichever thread asks
// first; threads that ask at the same time wait for the one build. A model
// that is loaded only to be added to or saved (RecognitionModel::Add loads
// every recognizer's saved bytes first) never pays the build, about 0.6 s
// for sift_match's 67 000 features of COIL-100. Seeded, so the trees do not
// depend on when or where they are built. Neither copyable nor movable.
class LazyKdTrees {
 public:
  // The trees over `data` (which must outlive them; every call passes the
  // same data, trees and seed), or null when `data` has fewer than 2 rows.
  cv::flann::Index* Get(const cv::Mat& data, int trees, uint64_t seed) const;

 private:
  mutable std::once_flag built_;
  mutable std::unique_ptr<cv::flann::Index> index_;
};

// The k nearest rows of `data` (squared L2) for each row of `queries`:
// indices CV_32SC1 and distances CV_32FC1, nearest first, k <= data.rows.
// `index` (built over `data` by BuildKdTrees, may be null) answers with
// `checks` leaves. FLANN keeps pending branches in a heap as large as the
// database and drops what does not fit, so with few rows and many trees it
// can come back short of k and fail an assertion: a database of at most
// `checks` rows (or without index) is searched exactly, at the same cost,
// and so is any search FLANN refuses.
void KnnSearch(cv::flann::Index* index, const cv::Mat& data,
               const cv::Mat& queries, int k, int checks, cv::Mat& indices,
               cv::Mat& distances);

}  // namespace internal
}  // namespace objrec
