#include "objrec/eval/paired_comparison.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "objrec/core/error.h"

namespace objrec {
namespace {

TEST(McNemarExactPTest, MatchesTheBinomialTailsComputedByHand) {
  EXPECT_DOUBLE_EQ(McNemarExactP(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(McNemarExactP(3, 3), 1.0);
  // One discordant view: either side is as likely.
  EXPECT_DOUBLE_EQ(McNemarExactP(1, 0), 1.0);
  // 2 * (1 / 32).
  EXPECT_NEAR(McNemarExactP(5, 0), 0.0625, 1e-12);
  EXPECT_NEAR(McNemarExactP(0, 5), 0.0625, 1e-12);
  // 2 * (1 + 6 + 15) / 64.
  EXPECT_NEAR(McNemarExactP(2, 4), 0.6875, 1e-12);
  EXPECT_NEAR(McNemarExactP(10, 0), 2.0 / 1024, 1e-12);
  // Exact sums of binomial coefficients (Python's math.comb).
  EXPECT_NEAR(McNemarExactP(23, 9), 0.0200616070069, 1e-9);
  EXPECT_NEAR(McNemarExactP(15, 5), 0.0413894653320, 1e-9);
  // Large counts neither overflow nor lose the tail.
  EXPECT_NEAR(McNemarExactP(1000, 900), 0.0231088451089, 1e-8);
  EXPECT_THROW(McNemarExactP(-1, 2), Error);
}

ViewAnswers Answer(int train_views, int run, const std::string& condition,
                   const std::string& truth,
                   const std::vector<std::string>& named, bool known = true) {
  ViewAnswers a;
  a.train_views = train_views;
  a.run = run;
  a.condition = condition;
  a.truth = truth;
  a.known = known;
  a.named = named;
  a.second.assign(named.size(), "");
  a.confidence.assign(named.size(), 0.0);
  a.second_confidence.assign(named.size(), 0.0);
  return a;
}

TEST(CompareFusionsPairedTest, CountsTheViewsOnlyOneAnswerNamedRight) {
  FusionEvalResults results;
  results.answer_names = {"r1", "r2", "average", "fusion:a", "fusion:b"};
  auto& a = results.answers;
  // One view, two runs: r2 is the best recognizer (3 right against 1).
  //                          r1     r2     average  fusion:a  fusion:b
  a.push_back(Answer(1, 0, "upright", "x", {"x", "x", "x", "x", "y"}));
  a.push_back(Answer(1, 0, "upright", "y", {"x", "y", "x", "y", "y"}));
  a.push_back(Answer(1, 1, "upright", "x", {"y", "x", "y", "x", "x"}));
  a.push_back(Answer(1, 1, "upright", "y", {"y", ""}));  // Malformed: skipped.
  // An unknown view: left out although every answer "missed" it.
  a.push_back(Answer(1, 1, "upright", "z", {"x", "x", "x", "x", "x"}, false));
  // Rotated copies are their own condition; r1 and r2 tie: r1 is taken.
  a.push_back(Answer(1, 0, "rotated", "x", {"x", "y", "y", "x", "y"}));
  a.push_back(Answer(1, 0, "rotated", "y", {"x", "y", "y", "x", "y"}));

  const std::vector<PairedComparison> c = CompareFusionsPaired(results);
  // Per fusion and group: the average and the best recognizer.
  ASSERT_EQ(c.size(), 8u);
  // Ordered by fusion, number of views, condition ("rotated" < "upright").
  EXPECT_EQ(c[0].first, "fusion:a");
  EXPECT_EQ(c[0].condition, "rotated");
  EXPECT_EQ(c[0].second, "average");
  EXPECT_EQ(c[0].views, 2);
  EXPECT_EQ(c[0].runs, 1);
  EXPECT_EQ(c[0].only_first, 1);   // The first rotated view.
  EXPECT_EQ(c[0].only_second, 1);  // The second.
  EXPECT_EQ(c[1].second, "r1");
  EXPECT_EQ(c[1].only_first, 0);
  EXPECT_EQ(c[1].only_second, 0);

  const PairedComparison& up = c[2];
  EXPECT_EQ(up.condition, "upright");
  EXPECT_EQ(up.second, "average");
  EXPECT_EQ(up.train_views, 1);
  EXPECT_EQ(up.runs, 2);
  EXPECT_EQ(up.views, 3);
  EXPECT_EQ(up.only_first, 2);
  EXPECT_EQ(up.only_second, 0);
  EXPECT_DOUBLE_EQ(up.p_value, McNemarExactP(2, 0));
  EXPECT_EQ(c[3].second, "r2");
  EXPECT_EQ(c[3].only_first, 0);
  EXPECT_EQ(c[3].only_second, 0);

  EXPECT_EQ(c[6].first, "fusion:b");
  EXPECT_EQ(c[6].second, "average");
  EXPECT_EQ(c[6].only_first, 2);  // The second and third views.
  EXPECT_EQ(c[6].only_second, 1);
  EXPECT_EQ(c[7].second, "r2");
  EXPECT_EQ(c[7].only_first, 0);
  EXPECT_EQ(c[7].only_second, 1);

  const std::string table = PairedComparisonsTable(c);
  EXPECT_NE(table.find("McNemar"), std::string::npos);
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 4 + 8);
  const std::string csv = PairedComparisonsCsv(c);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "fusion,against,train_views,condition,runs,views,only_fusion,"
            "only_other,p_value");
  EXPECT_NE(csv.find("\"fusion:a\",\"average\",1,upright,2,3,2,0,0.5\n"),
            std::string::npos)
      << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 8);
}

TEST(CompareFusionsPairedTest, NothingToCompareWithoutTheAverage) {
  FusionEvalResults results;
  results.answer_names = {"r1", "fusion:a"};
  results.answers.push_back(Answer(1, 0, "upright", "x", {"x", "y"}));
  EXPECT_TRUE(CompareFusionsPaired(results).empty());
  results.answer_names = {"r1", "average", "fusion:a"};
  results.answers.clear();
  EXPECT_TRUE(CompareFusionsPaired(results).empty());
}

}  // namespace
}  // namespace objrec
