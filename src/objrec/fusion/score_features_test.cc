#include "objrec/fusion/score_features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

namespace objrec {
namespace {

Scores Similarity(const std::vector<double>& values) {
  Scores s =
      Scores::Make(static_cast<int>(values.size()), Polarity::kSimilarity);
  s.values = values;
  return s;
}

TEST(ScoreFeaturesTest, RankFeatureLengthIsPaperAsEquationOne) {
  ScoreFeatureOptions options;
  options.missing_indicators = false;
  // Paper A: m = 45, n = 3, k = 10 gives 192.
  EXPECT_EQ(RankFeatureLength(45, 3, options), 192);
  std::vector<Scores> scores;
  for (int r = 0; r < 3; ++r) {
    std::vector<double> values(45);
    for (int j = 0; j < 45; ++j) values[j] = std::sin(j + r);
    scores.push_back(Similarity(values));
  }
  EXPECT_EQ(RankFeatures(scores, options).size(), 192u);
  options.missing_indicators = true;
  EXPECT_EQ(RankFeatures(scores, options).size(), 195u);
  EXPECT_EQ(RankFeatureLength(45, 3, options), 195);
  options.top_k = 4;
  options.missing_indicators = false;
  EXPECT_EQ(RankFeatures(scores, options).size(), (45u + 7u) * 3u);
}

TEST(ScoreFeaturesTest, GapsAndDctOfAHandComputedRanking) {
  // Sorted: 9, 7, 4, 0. Gaps 2, 5, 9.
  const std::vector<double> f = GapAndDctFeatures({4, 9, 0, 7}, 4);
  ASSERT_EQ(f.size(), 7u);
  EXPECT_DOUBLE_EQ(f[0], 2);
  EXPECT_DOUBLE_EQ(f[1], 5);
  EXPECT_DOUBLE_EQ(f[2], 9);
  // DCT-II, orthonormal: X0 = (9 + 7 + 4 + 0) / 2 = 10;
  // X1 = sqrt(1/2) sum x_i cos(pi (i + 1/2) / 4).
  EXPECT_NEAR(f[3], 10.0, 1e-12);
  const double c1 = std::cos(M_PI / 8), c3 = std::cos(3 * M_PI / 8);
  EXPECT_NEAR(f[4], std::sqrt(0.5) * (9 * c1 + 7 * c3 - 4 * c3 - 0 * c1),
              1e-12);
  // The same as OpenCV's DCT.
  cv::Mat x = (cv::Mat_<double>(1, 4) << 9, 7, 4, 0), X;
  cv::dct(x, X);
  for (int u = 0; u < 4; ++u) EXPECT_NEAR(f[3 + u], X.at<double>(u), 1e-12);
  // Scaled: everything divides.
  const std::vector<double> half = GapAndDctFeatures({4, 9, 0, 7}, 4, 2.0);
  for (size_t i = 0; i < f.size(); ++i) EXPECT_NEAR(half[i], f[i] / 2, 1e-12);
}

TEST(ScoreFeaturesTest, DistancesAreNegatedAndMissingValuesAreNaN) {
  Scores distance = Scores::Make(3, Polarity::kDistance);
  distance.values = {0.2, 0.5, 0.1};
  distance.valid[1] = false;
  const std::vector<double> oriented = OrientedScores(distance);
  EXPECT_DOUBLE_EQ(oriented[0], -0.2);
  EXPECT_TRUE(std::isnan(oriented[1]));
  EXPECT_DOUBLE_EQ(oriented[2], -0.1);
  // Two valid objects, k = 3: one gap, the second missing; the DCT pads
  // with the lowest valid score.
  const std::vector<double> f = GapAndDctFeatures(oriented, 3);
  EXPECT_NEAR(f[0], 0.1, 1e-12);
  EXPECT_TRUE(std::isnan(f[1]));
  EXPECT_NEAR(f[2], (-0.1 - 0.2 - 0.2) / std::sqrt(3.0), 1e-12);
  // An abstaining recognizer: every feature missing, indicator 1.
  ScoreFeatureOptions options;
  options.top_k = 3;
  const std::vector<float> rank = RankFeatures(
      {Similarity({1, 2, 3}), Scores::NoEvidence(3, Polarity::kSimilarity)},
      options);
  ASSERT_EQ(rank.size(), static_cast<size_t>((3 + 5) * 2 + 2));
  for (int i = 8; i < 16; ++i) EXPECT_TRUE(std::isnan(rank[i])) << i;
  EXPECT_EQ(rank[16], 0.0f);
  EXPECT_EQ(rank[17], 1.0f);
}

TEST(ScoreFeaturesTest, ObjectFeaturesHaveAFixedLengthAndDescribeTheObject) {
  ScoreFeatureOptions options;
  options.top_k = 3;
  const std::vector<Scores> small = {Similarity({1, 5, 3})};
  const std::vector<Scores> large = {Similarity({1, 5, 3, 2, 0, 4})};
  EXPECT_EQ(ObjectFeatures(small, 1, options).size(),
            static_cast<size_t>(ObjectFeatureLength(1, options)));
  EXPECT_EQ(ObjectFeatures(large, 4, options).size(),
            ObjectFeatures(small, 1, options).size());
  // Object 1 is best: raw 5, z = (5 - 3) / sqrt(8/3), rank 0 -> 1, gap to
  // the best other (3) = 2 / sd, not missing.
  const std::vector<float> f = ObjectFeatures(small, 1, options);
  const double sd = std::sqrt(8.0 / 3.0);
  EXPECT_FLOAT_EQ(f[0], 5.0f);
  EXPECT_NEAR(f[1], 2 / sd, 1e-6);
  EXPECT_FLOAT_EQ(f[2], 1.0f);
  EXPECT_NEAR(f[3], 2 / sd, 1e-6);
  EXPECT_NEAR(f[4], 2 / sd, 1e-6);  // The best's z.
  EXPECT_NEAR(f[5], 2 / sd, 1e-6);  // First gap / sd.
  EXPECT_FLOAT_EQ(f[10], 0.0f);     // Not missing.
  // The average block (one recognizer: its z-score), rank 0, gap to 3.
  EXPECT_NEAR(f[11], 2 / sd, 1e-6);
  EXPECT_FLOAT_EQ(f[12], 1.0f);
  EXPECT_NEAR(f[13], 2 / sd, 1e-6);
  // Object 0 is last (rank 2) and 4 below the best.
  const std::vector<float> g = ObjectFeatures(small, 0, options);
  EXPECT_FLOAT_EQ(g[2], 1.0f / 3.0f);
  EXPECT_NEAR(g[3], -4 / sd, 1e-6);
  // Not valid for the object: its values missing, indicator 1.
  Scores partial = Similarity({1, 5, 3});
  partial.valid[0] = false;
  const std::vector<float> h = ObjectFeatures({partial}, 0, options);
  EXPECT_TRUE(std::isnan(h[0]));
  EXPECT_FLOAT_EQ(h[10], 1.0f);
  EXPECT_TRUE(std::isnan(h[11]));
}

TEST(ScoreFeaturesTest, ShortlistIsTheUnionOfTopRanks) {
  Scores a = Similarity({9, 1, 8, 0, 0});
  Scores b = Scores::Make(5, Polarity::kDistance);
  b.values = {5, 5, 5, 0.1, 5};
  // Every recognizer's top 2: a's 0 and 2, b's 3 and (of the tied rest)
  // the lowest id, 0.
  EXPECT_EQ(Shortlist({a, b}, 0, 2), (std::vector<ObjectId>{0, 2, 3}));
  // The average of the z-scores (a: 1.34, -0.64, 1.09, -0.89, -0.89;
  // b oriented: -0.5, -0.5, -0.5, 2, -0.5) ranks 3, 0, 2, 1, 4.
  EXPECT_EQ(Shortlist({a, b}, 1, 0), std::vector<ObjectId>{3});
  EXPECT_EQ(Shortlist({a, b}, 2, 0), (std::vector<ObjectId>{0, 3}));
  EXPECT_EQ(Shortlist({a, b}, 3, 0), (std::vector<ObjectId>{0, 2, 3}));
  // The union of both: the average's 3 and each recognizer's first.
  EXPECT_EQ(Shortlist({a, b}, 1, 1), (std::vector<ObjectId>{0, 3}));
  EXPECT_EQ(Shortlist({a, b}, 5, 0), (std::vector<ObjectId>{0, 1, 2, 3, 4}));
  for (const auto& [average, each] : {std::pair{2, 0}, {0, 2}, {2, 2}})
    EXPECT_EQ(Shortlist({Scores::CannotScore(5, Polarity::kSimilarity)},
                        average, each),
              std::vector<ObjectId>{});
}

TEST(ScoreFeaturesTest, AverageOfStandardizedScoresIsPaperBsFused) {
  Scores distance = Scores::Make(3, Polarity::kDistance);
  distance.values = {0.1, 0.5, 0.9};  // Oriented -0.1, -0.5, -0.9.
  const Scores similarity = Similarity({0, 6, 3});
  const Scores average = AverageOfStandardizedScores({distance, similarity});
  const double a = std::sqrt(1.5);  // z of (-0.1, -0.5, -0.9): +a, 0, -a.
  const double b = std::sqrt(1.5);  // z of (0, 6, 3): -b, +b, 0.
  EXPECT_NEAR(average.values[0], (a - b) / 2, 1e-12);
  EXPECT_NEAR(average.values[1], b / 2, 1e-12);
  EXPECT_NEAR(average.values[2], -a / 2, 1e-12);
  EXPECT_EQ(average.Named(), 1);
  // An abstaining recognizer does not count; nobody scoring is no evidence.
  const Scores alone = AverageOfStandardizedScores(
      {similarity, Scores::CannotScore(3, Polarity::kSimilarity)});
  EXPECT_EQ(alone.Named(), 1);
  EXPECT_EQ(AverageOfStandardizedScores(
                {Scores::CannotScore(3, Polarity::kSimilarity)})
                .abstention,
            Abstention::kNoEvidence);
}

TEST(FeatureScalerTest, StandardisesAndFillsMissingWithTheMean) {
  const float nan = std::nanf("");
  FeatureScaler scaler;
  scaler.Fit({{1, 10, 3}, {3, 10, nan}, {5, 10, 7}, {7, 10, nan}});
  std::vector<float> row = {4, 99, nan};
  scaler.Apply(row);
  // Mean 4, std sqrt(5); constant feature -> 0; NaN -> 0; / sqrt(3).
  EXPECT_NEAR(row[0], 0.0f, 1e-6);
  EXPECT_EQ(row[1], 0.0f);
  EXPECT_EQ(row[2], 0.0f);
  std::vector<float> high = {4 + std::sqrt(5.0f), 10, 9};
  scaler.Apply(high);
  EXPECT_NEAR(high[0], 1.0f / std::sqrt(3.0f), 1e-5);
  EXPECT_NEAR(high[2], 2.0f / std::sqrt(3.0f), 1e-5);  // (9 - 5) / 2.
  BlobWriter writer("scaler", 1);
  scaler.Save(writer);
  const std::vector<uint8_t> blob = writer.Finish();
  BlobReader reader(blob, "scaler", 1);
  FeatureScaler loaded;
  loaded.Load(reader);
  std::vector<float> again = {4 + std::sqrt(5.0f), 10, 9};
  loaded.Apply(again);
  EXPECT_EQ(again, high);
}

}  // namespace
}  // namespace objrec
