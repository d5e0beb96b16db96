#include "objrec/features/bag_of_words.h"

#include <gtest/gtest.h>

#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>

#include "objrec/core/error.h"
#include "objrec/features/dense_keypoints.h"
#include "objrec/features/image_rotation.h"
#include "objrec/features/local_descriptors.h"

namespace objrec {
namespace {

TEST(BagOfWordsTest, HistogramAndIntersection) {
  const std::vector<float> h = WordHistogram({0, 2, 2, 3}, 4);
  EXPECT_EQ(h, (std::vector<float>{0.25f, 0.0f, 0.5f, 0.25f}));
  EXPECT_EQ(WordHistogram({}, 3), (std::vector<float>{0, 0, 0}));
  EXPECT_DOUBLE_EQ(HistogramIntersection(h, h), 1.0);
  EXPECT_DOUBLE_EQ(HistogramIntersection(h, {1, 0, 0, 0}), 0.25);
  EXPECT_DOUBLE_EQ(HistogramIntersection(h, {0, 1, 0, 0}), 0.0);
}

TEST(BagOfWordsTest, NearestWordsAreSortedAndAgreeWithAssign) {
  const cv::Mat centers = (cv::Mat_<float>(4, 1) << 0, 10, 3, 7);
  const Vocabulary vocabulary(centers);
  const cv::Mat points = (cv::Mat_<float>(3, 1) << 1, 6, 11);
  cv::Mat words, distances;
  vocabulary.Nearest(points, 3, words, distances);
  ASSERT_EQ(words.rows, 3);
  ASSERT_EQ(words.cols, 3);
  // 1 -> 0 (1), 3 (4), 7 (36); 6 -> 7 (1), 3 (9), 10 (16);
  // 11 -> 10 (1), 7 (16), 3 (64).
  const int expected_words[3][3] = {{0, 2, 3}, {3, 2, 1}, {1, 3, 2}};
  const float expected_distances[3][3] = {{1, 4, 36}, {1, 9, 16}, {1, 16, 64}};
  const std::vector<int> assigned = vocabulary.Assign(points);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(words.at<int>(i, 0), assigned[i]);
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(words.at<int>(i, j), expected_words[i][j]) << i << "," << j;
      EXPECT_FLOAT_EQ(distances.at<float>(i, j), expected_distances[i][j]);
    }
  }
  // k is capped at the vocabulary size.
  vocabulary.Nearest(points, 10, words, distances);
  EXPECT_EQ(words.cols, 4);
  EXPECT_THROW(vocabulary.Nearest(cv::Mat(2, 3, CV_32FC1), 1, words, distances),
               Error);
}

// A descriptor with no finite distance to any centre gets word -1, which
// callers skip (bow's Histogram); a finite one still gets its word.
TEST(BagOfWordsTest, NonFiniteDistancesGiveNoWord) {
  const cv::Mat centers = (cv::Mat_<float>(2, 1) << 0, 1);
  const Vocabulary vocabulary(centers);
  const cv::Mat points =
      (cv::Mat_<float>(3, 1) << std::numeric_limits<float>::quiet_NaN(), 1e30f,
       0.9f);
  EXPECT_EQ(vocabulary.Assign(points), (std::vector<int>{-1, -1, 1}));
  cv::Mat words, distances;
  vocabulary.Nearest(points, 2, words, distances);
  EXPECT_EQ(words.at<int>(0, 0), -1);
  EXPECT_EQ(words.at<int>(1, 1), -1);
  EXPECT_EQ(words.at<int>(2, 0), 1);
  EXPECT_EQ(words.at<int>(2, 1), 0);
}

TEST(BagOfWordsTest, KMeansFindsClustersDeterministically) {
  // Three tight clusters in 2-D; words must split them exactly.
  cv::Mat points(300, 2, CV_32FC1);
  cv::RNG rng(1);
  const float centres[3][2] = {{0, 0}, {10, 0}, {0, 10}};
  for (int i = 0; i < 300; ++i)
    for (int d = 0; d < 2; ++d)
      points.at<float>(i, d) =
          centres[i % 3][d] + static_cast<float>(rng.gaussian(0.3));
  VocabularyOptions options;
  options.num_words = 3;
  const Vocabulary a = Vocabulary::Train(points, options);
  const Vocabulary b = Vocabulary::Train(points, options);
  EXPECT_EQ(cv::norm(a.centers(), b.centers(), cv::NORM_INF), 0.0);
  const std::vector<int> words = a.Assign(points);
  for (int i = 3; i < 300; ++i) EXPECT_EQ(words[i], words[i % 3]);
  EXPECT_NE(words[0], words[1]);
  EXPECT_NE(words[1], words[2]);
  EXPECT_NE(words[0], words[2]);
  // More words than descriptors: one word per descriptor.
  options.num_words = 500;
  EXPECT_EQ(Vocabulary::Train(points.rowRange(0, 10), options).size(), 10);
  EXPECT_THROW(Vocabulary::Train(cv::Mat(0, 2, CV_32FC1), options), Error);
}

// A textured object of irregular outline on black: the crop and its mask.
Candidate TexturedObject(int seed) {
  cv::RNG rng(seed);
  Candidate c;
  c.crop = cv::Mat(160, 160, CV_8UC3, cv::Scalar::all(0));
  c.mask = cv::Mat(160, 160, CV_8UC1, cv::Scalar(0));
  std::vector<cv::Point> outline;
  for (int k = 0; k < 9; ++k) {
    const double a = 2 * CV_PI * k / 9, r = rng.uniform(40.0, 70.0);
    outline.emplace_back(80 + r * std::cos(a), 80 + r * std::sin(a));
  }
  cv::fillPoly(c.mask, std::vector<std::vector<cv::Point>>{outline},
               cv::Scalar(255));
  cv::Mat texture(160, 160, CV_8UC3,
                  cv::Scalar(rng.uniform(60, 200), rng.uniform(60, 200),
                             rng.uniform(60, 200)));
  for (int i = 0; i < 50; ++i) {
    const cv::Scalar colour(rng.uniform(0, 256), rng.uniform(0, 256),
                            rng.uniform(0, 256));
    const cv::Point p(rng.uniform(0, 160), rng.uniform(0, 160));
    if (i % 2)
      cv::circle(texture, p, rng.uniform(3, 14), colour, cv::FILLED,
                 cv::LINE_AA);
    else
      cv::line(texture, p, {rng.uniform(0, 160), rng.uniform(0, 160)}, colour,
               rng.uniform(2, 5), cv::LINE_AA);
  }
  texture.copyTo(c.crop, c.mask);
  c.bbox = cv::Rect(0, 0, 160, 160);
  return c;
}

cv::Mat GrayDescriptors(const Candidate& c, KeypointOrientation orientation) {
  std::vector<cv::KeyPoint> kps = DenseGridKeypoints(c.mask, {});
  cv::Mat gray;
  cv::cvtColor(c.crop, gray, cv::COLOR_BGR2GRAY);
  OrientKeypoints(orientation, gray, ComputeMaskGeometry(c.mask), kps);
  return ComputeDescriptors(c.crop, kps, DescriptorType::kGray);
}

// Paper B's claim: Radial (and Local) signatures are invariant to in-plane
// rotation, Fixed ones are not. Histogram intersection of the word
// histogram of a rotated object with the upright one (1 = identical).
// The measured values (seed 11, 100 words) are about 0.79 / 0.80 (Radial,
// 37 / 123 degrees), 0.80 / 0.76 (Local) and 0.60 / 0.52 (Fixed): the
// bounds below leave a margin of ~0.05 and require Fixed to stay at least
// 0.15 below both rotation-invariant schemes.
TEST(BagOfWordsTest, RadialAndLocalHistogramsSurviveRotationFixedDoesNot) {
  const Candidate object = TexturedObject(11);
  std::map<std::pair<KeypointOrientation, int>, double> similarity;
  for (auto orientation :
       {KeypointOrientation::kRadial, KeypointOrientation::kLocal,
        KeypointOrientation::kFixed}) {
    // A vocabulary of 100 words from this object and four others.
    cv::Mat all = GrayDescriptors(object, orientation);
    for (int s = 20; s < 24; ++s)
      all.push_back(GrayDescriptors(TexturedObject(s), orientation));
    VocabularyOptions options;
    options.num_words = 100;
    const Vocabulary vocabulary = Vocabulary::Train(all, options);
    const std::vector<float> upright = WordHistogram(
        vocabulary.Assign(GrayDescriptors(object, orientation)), 100);
    for (int angle : {37, 123}) {
      const std::vector<float> turned =
          WordHistogram(vocabulary.Assign(GrayDescriptors(
                            RotateCandidate(object, angle), orientation)),
                        100);
      similarity[{orientation, angle}] = HistogramIntersection(upright, turned);
      std::printf("%s %d deg: intersection %.3f\n",
                  KeypointOrientationName(orientation).c_str(), angle,
                  similarity[{orientation, angle}]);
    }
  }
  for (int angle : {37, 123}) {
    const double radial = similarity[{KeypointOrientation::kRadial, angle}];
    const double local = similarity[{KeypointOrientation::kLocal, angle}];
    const double fixed = similarity[{KeypointOrientation::kFixed, angle}];
    EXPECT_GT(radial, 0.72) << angle;
    EXPECT_GT(local, 0.70) << angle;
    EXPECT_LT(fixed, 0.65) << angle;
    EXPECT_LT(fixed, radial - 0.15) << angle;
    EXPECT_LT(fixed, local - 0.15) << angle;
  }
}

TEST(BagOfWordsTest, VocabularyOptionsAreChecked) {
  VocabularyOptions options;
  options.num_words = 50;
  options.max_descriptors = 1;  // Fewer descriptors than words.
  EXPECT_THROW(options.Check(), Error);
  options.max_descriptors = 50;
  EXPECT_NO_THROW(options.Check());
  options.max_descriptors = 0;  // All.
  EXPECT_NO_THROW(options.Check());
}

}  // namespace
}  // namespace objrec
