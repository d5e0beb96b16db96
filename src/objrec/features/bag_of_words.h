#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace objrec {

// Options of Vocabulary::Train (paper B, §3.2: k-means to 300 words).
struct VocabularyOptions {
  // Number of visual words (default 300, paper B). Fewer when there are
  // fewer descriptors than words.
  int num_words = 300;
  // At most this many descriptors, drawn at random, go into k-means
  // (default 20000; paper B clustered "about 4000 to 30000"). 0 = all;
  // otherwise at least num_words.
  int max_descriptors = 20000;
  // k-means iterations (default 20) and restarts (default 1; the best
  // compactness wins).
  int max_iterations = 20;
  int attempts = 1;
  // Seed of the descriptor sample and of k-means++ (default 1).
  uint64_t seed = 1;

  // Throws objrec::Error when a value is out of range.
  void Check() const;
};

// A visual vocabulary: cluster centres of local descriptors; words are
// assigned by nearest centre in L2.
class Vocabulary {
 public:
  Vocabulary() = default;
  // Takes `centers` (CV_32FC1, one word per row) as they are.
  explicit Vocabulary(cv::Mat centers);

  // Clusters the rows of `descriptors` (CV_32FC1) with OpenCV's k-means
  // (k-means++ seeding from `options.seed`). Deterministic. Throws
  // objrec::Error when there are no descriptors or the options are invalid.
  static Vocabulary Train(const cv::Mat& descriptors,
                          const VocabularyOptions& options);

  int size() const { return centers_.rows; }
  int dimension() const { return centers_.cols; }
  const cv::Mat& centers() const { return centers_; }

  // The nearest word (L2) of each row of `descriptors` (CV_32FC1 with
  // dimension() columns), or -1 where no centre is nearer than FLT_MAX in
  // squared distance (NaN, infinite or huge values, as in a corrupt model
  // file): callers skip those. Thread-safe.
  std::vector<int> Assign(const cv::Mat& descriptors) const;

  // The min(k, size()) nearest words of each row of `descriptors`, nearest
  // first: `words` (CV_32SC1) and their squared L2 distances `distances`
  // (CV_32FC1), one row per descriptor; -1 as in Assign() where fewer than
  // k centres are nearer than FLT_MAX. Thread-safe.
  void Nearest(const cv::Mat& descriptors, int k, cv::Mat& words,
               cv::Mat& distances) const;

 private:
  cv::Mat centers_;
};

// The word histogram of `words` over `num_words` words, normalised to sum
// 1 (all zeros when `words` is empty).
std::vector<float> WordHistogram(const std::vector<int>& words, int num_words);

// Histogram intersection sum_i min(a_i, b_i) (Barla et al. 2003): 1 for
// equal normalised histograms, 0 for disjoint ones. Sizes must match.
double HistogramIntersection(const std::vector<float>& a,
                             const std::vector<float>& b);

}  // namespace objrec
