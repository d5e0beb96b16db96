#pragma once

#include <cstdint>
#include <vector>

#include "objrec/core/blob.h"
#include "objrec/core/scores.h"

namespace objrec {

// A recognizer's scores of one candidate turned "higher is better": the
// values of similarity scores as they are, distances negated. Objects the
// recognizer could not score are NaN.
std::vector<double> OrientedScores(const Scores& scores);

// Options of the score features (paper A §IV-C).
struct ScoreFeatureOptions {
  // The top k scores of each recognizer feed the gap and DCT features
  // (default 10, paper A's best). In [2, 50].
  int top_k = 10;
  // Appends, per recognizer, 1 when it abstained for the candidate (no
  // valid score at all) and 0 otherwise (default true; our addition, see
  // RankFeatures). Off gives exactly paper A's (m + 2k - 1) n features.
  bool missing_indicators = true;

  // Throws objrec::Error when a value is out of range.
  void Check() const;
};

// The gap and DCT features of one recognizer's oriented scores (paper A
// eq. (1)): with s_1 >= ... >= s_k the top k valid scores, the k - 1 gaps
// s_1 - s_i (i = 2..k) followed by the k coefficients of the orthonormal
// DCT-II of (s_1, ..., s_k): X_u = c_u sum_i s_i cos(pi (i + 1/2) u / k),
// c_0 = sqrt(1/k), c_u = sqrt(2/k) (OpenCV's cv::dct). Scores are divided
// by `scale` first (1 = raw, as in paper A). When fewer than k objects are
// valid, the gaps of the missing places are NaN (missing values) and the
// DCT takes them as the lowest valid score; all 2k - 1 are NaN when none is
// valid.
std::vector<double> GapAndDctFeatures(const std::vector<double>& oriented,
                                      int top_k, double scale = 1.0);

// Paper A's rank features of one candidate (eq. (1)): for each of the n
// recognizers in order, the m oriented raw scores, then its gap and DCT
// features; (m + 2k - 1) n values, followed by n missing-value indicators
// when options.missing_indicators. Missing values (objects a recognizer
// could not score, places below its number of valid objects) are NaN: the
// FeatureScaler replaces them by the training mean of the feature, and the
// indicator tells the classifier that the recognizer abstained. Every entry
// of `per_recognizer` must hold the same m objects.
std::vector<float> RankFeatures(const std::vector<Scores>& per_recognizer,
                                const ScoreFeatureOptions& options);
// (m + 2k - 1) n, plus n with missing indicators.
int RankFeatureLength(int num_objects, int num_recognizers,
                      const ScoreFeatureOptions& options);

// The object-centric features of the pair (candidate, object j), our answer
// to paper A's open problem of features that grow with the gallery: a fixed
// number per recognizer, whatever the number of objects m, so that a model
// trained on one gallery applies to another. Per recognizer, with s its
// oriented valid scores of the candidate, mu and sigma their mean and
// standard deviation (sigma = 0 counts as 1):
//   s_j (raw), (s_j - mu) / sigma, 1 / (1 + rank of j), (s_j - max_{i != j}
//   s_i) / sigma, (s_1 - mu) / sigma, the k - 1 gaps and k DCT
//   coefficients of the top k divided by sigma, and 1 when j has no valid
//   score (then the j-specific values are NaN; all are NaN when the
//   recognizer abstained).
// 2k + 5 values per recognizer, then three of paper B's average of all
// recognizers (AverageOfStandardizedScores) as one more: the object's
// average, 1 / (1 + its rank) and its gap to the best other object (NaN
// when no recognizer scored it), so that a classifier can at least
// reproduce the unlearned average.
// (2k + 5) n + 3 values in all.
std::vector<float> ObjectFeatures(const std::vector<Scores>& per_recognizer,
                                  ObjectId object,
                                  const ScoreFeatureOptions& options);
int ObjectFeatureLength(int num_recognizers,
                        const ScoreFeatureOptions& options);

// The objects worth a classifier's look for one candidate, in increasing
// id order: the top `average_depth` valid objects of paper B's average
// (AverageOfStandardizedScores), and every object among the top
// `each_depth` valid objects of any one recognizer. Either depth may be 0.
std::vector<ObjectId> Shortlist(const std::vector<Scores>& per_recognizer,
                                int average_depth, int each_depth);

// The unlearned baseline of paper B's Fused, for any number of
// recognizers: the mean over the recognizers of each one's oriented scores
// standardised over the candidate's valid objects, z = (s - mu) / sigma
// (sigma 0 gives z = 0). A recognizer counts only for the objects it
// scored; an object no recognizer scored is not valid, and when none
// scored anything the answer is Scores::NoEvidence. Similarity polarity.
Scores AverageOfStandardizedScores(const std::vector<Scores>& per_recognizer);

// Standardises features: (x - mean) / std per feature, with mean and std
// fitted on training rows (NaN ignored), then scaled by 1 / sqrt(number of
// features) so that the squared distance of two rows is about 2 whatever
// their length (an RBF kernel's gamma then means the same for every feature
// set). NaN (a missing value) becomes 0, the training mean; features with
// std 0 become 0; values are clipped to +-10 standard deviations.
class FeatureScaler {
 public:
  // Fits on the rows of `rows` (CV_32FC1-like: each of the same length).
  void Fit(const std::vector<std::vector<float>>& rows);
  // Scales one row in place. Its length must equal the fitted one.
  void Apply(std::vector<float>& row) const;
  int size() const { return static_cast<int>(mean_.size()); }

  void Save(BlobWriter& writer) const;
  // Throws objrec::Error for a corrupt scaler.
  void Load(BlobReader& reader);

 private:
  std::vector<float> mean_, inverse_std_;
  float row_scale_ = 1.0f;
};

}  // namespace objrec
