#include "objrec/features/bag_of_words.h"

#include <algorithm>
#include <numeric>
#include <random>

#include "objrec/core/error.h"

namespace objrec {

void VocabularyOptions::Check() const {
  if (num_words < 1) throw Error("vocabulary: num_words must be >= 1");
  if (max_descriptors < 0 ||
      (max_descriptors > 0 && max_descriptors < num_words))
    throw Error(
        "vocabulary: max_descriptors must be 0 (all) or at least num_words");
  if (max_iterations < 1)
    throw Error("vocabulary: max_iterations must be >= 1");
  if (attempts < 1) throw Error("vocabulary: attempts must be >= 1");
}

Vocabulary::Vocabulary(cv::Mat centers) : centers_(std::move(centers)) {
  OBJREC_CHECK(centers_.empty() || centers_.type() == CV_32FC1,
               "centres must be CV_32FC1");
}

Vocabulary Vocabulary::Train(const cv::Mat& descriptors,
                             const VocabularyOptions& options) {
  options.Check();
  if (descriptors.rows == 0)
    throw Error("vocabulary: no descriptors to cluster");
  OBJREC_CHECK(descriptors.type() == CV_32FC1, "descriptors must be CV_32FC1");
  cv::Mat sample = descriptors;
  if (options.max_descriptors > 0 &&
      descriptors.rows > options.max_descriptors) {
    std::vector<int> order(descriptors.rows);
    std::iota(order.begin(), order.end(), 0);
    std::mt19937_64 rng(options.seed);
    std::shuffle(order.begin(), order.end(), rng);
    order.resize(options.max_descriptors);
    std::sort(order.begin(), order.end());
    sample = cv::Mat(options.max_descriptors, descriptors.cols, CV_32FC1);
    for (int i = 0; i < options.max_descriptors; ++i)
      descriptors.row(order[i]).copyTo(sample.row(i));
  }
  const int k = std::min(options.num_words, sample.rows);
  cv::Mat labels, centers;
  // cv::kmeans draws its k-means++ seeds from the calling thread's cv::RNG.
  cv::theRNG().state = options.seed ? options.seed : 0x9e3779b97f4a7c15ULL;
  cv::kmeans(sample, k, labels,
             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                              options.max_iterations, 1e-4),
             options.attempts, cv::KMEANS_PP_CENTERS, centers);
  return Vocabulary(centers);
}

std::vector<int> Vocabulary::Assign(const cv::Mat& descriptors) const {
  OBJREC_CHECK(!centers_.empty(), "vocabulary is empty");
  std::vector<int> words(descriptors.rows);
  if (descriptors.rows == 0) return words;
  OBJREC_CHECK(
      descriptors.type() == CV_32FC1 && descriptors.cols == centers_.cols,
      "descriptors have " << descriptors.cols << " columns, vocabulary "
                          << centers_.cols);
  cv::Mat distances, nearest;
  cv::batchDistance(descriptors, centers_, distances, CV_32F, nearest,
                    cv::NORM_L2SQR, 1);
  for (int i = 0; i < descriptors.rows; ++i) words[i] = nearest.at<int>(i, 0);
  return words;
}

void Vocabulary::Nearest(const cv::Mat& descriptors, int k, cv::Mat& words,
                         cv::Mat& distances) const {
  OBJREC_CHECK(!centers_.empty(), "vocabulary is empty");
  OBJREC_CHECK(k >= 1, "k must be >= 1");
  k = std::min(k, centers_.rows);
  if (descriptors.rows == 0) {
    words = cv::Mat(0, k, CV_32SC1);
    distances = cv::Mat(0, k, CV_32FC1);
    return;
  }
  OBJREC_CHECK(
      descriptors.type() == CV_32FC1 && descriptors.cols == centers_.cols,
      "descriptors have " << descriptors.cols << " columns, vocabulary "
                          << centers_.cols);
  cv::batchDistance(descriptors, centers_, distances, CV_32F, words,
                    cv::NORM_L2SQR, k);
}

std::vector<float> WordHistogram(const std::vector<int>& words, int num_words) {
  std::vector<float> histogram(num_words, 0.0f);
  if (words.empty()) return histogram;
  for (int w : words) {
    OBJREC_CHECK(w >= 0 && w < num_words, "word " << w << " out of range");
    histogram[w] += 1.0f;
  }
  const float inv = 1.0f / static_cast<float>(words.size());
  for (float& h : histogram) h *= inv;
  return histogram;
}

double HistogramIntersection(const std::vector<float>& a,
                             const std::vector<float>& b) {
  OBJREC_CHECK(a.size() == b.size(), "histograms of different sizes");
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += std::min(a[i], b[i]);
  return sum;
}

}  // namespace objrec
