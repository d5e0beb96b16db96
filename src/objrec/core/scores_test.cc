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
  EXPECT_EQ(scores.Named(), -1);
  EXPECT_EQ(scores.StatusName(), "cannot_score");
  const Scores none = Scores::NoEvidence(3, Polarity::kSimilarity);
  EXPECT_FALSE(none.AnyValid());
  EXPECT_EQ(none.Named(), -1);
  EXPECT_EQ(none.StatusName(), "no_evidence");
  EXPECT_EQ(Scores::Make(3, Polarity::kDistance).abstention, Abstention::kNone);
}

TEST(ScoresTest, NamedIsTheUniqueBestValidObject) {
  Scores distance = Scores::Make(4, Polarity::kDistance);
  distance.values = {0.5, 0.1, 0.9, 0.05};
  distance.valid[3] = false;  // Best value, but not valid.
  EXPECT_EQ(distance.Named(), 1);
  EXPECT_EQ(distance.StatusName(), "ok");
  Scores similarity = distance;
  similarity.polarity = Polarity::kSimilarity;
  EXPECT_EQ(similarity.Named(), 2);
  // A tie at the top names nothing; a tie below it does not matter.
  similarity.values = {3, 7, 7, 9};
  EXPECT_EQ(similarity.Named(), -1);
  similarity.values = {7, 7, 9, 0};
  EXPECT_EQ(similarity.Named(), 2);
  // One valid object is named.
  Scores one = Scores::CannotScore(3, Polarity::kSimilarity);
  one.valid[1] = true;
  EXPECT_EQ(one.Named(), 1);
}

}  // namespace
}  // namespace objrec
