#include "objrec/core/scores.h"

#include <gtest/gtest.h>

#include "objrec/core/error.h"

namespace objrec {
namespace {

TEST(LabelSetTest, SortedDenseIds) {
  const LabelSet labels({"mug", "box", "can", "box"});
  ASSERT_EQ(labels.size(), 3);
  EXPECT_EQ(labels.Id("box"), 0);
  EXPECT_EQ(labels.Id("can"), 1);
  EXPECT_EQ(labels.Id("mug"), 2);
  EXPECT_EQ(labels.Label(2), "mug");
  EXPECT_EQ(labels.Find("cup"), -1);
}

TEST(LabelSetTest, UnknownLabelNamesIt) {
  const LabelSet labels({"mug", "box"});
  try {
    labels.Id("cup");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'cup'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("box, mug"), std::string::npos);
  }
  EXPECT_THROW(labels.Label(5), Error);
}

TEST(ScoresTest, RankingFollowsPolarityAndSkipsInvalid) {
  Scores distance = Scores::Make(4, Polarity::kDistance);
  distance.values = {0.5, 0.1, 0.9, 0.05};
  distance.valid[3] = false;
  EXPECT_EQ(distance.Ranking(), (std::vector<ObjectId>{1, 0, 2}));
  Scores similarity = distance;
  similarity.polarity = Polarity::kSimilarity;
  EXPECT_EQ(similarity.Ranking(), (std::vector<ObjectId>{2, 0, 1}));
}

TEST(ScoresTest, CannotScoreHasNoValidObject) {
  const Scores scores = Scores::CannotScore(3, Polarity::kSimilarity);
  EXPECT_FALSE(scores.AnyValid());
  EXPECT_TRUE(scores.Ranking().empty());
}

}  // namespace
}  // namespace objrec
