#include "objrec/recognizers/nearest_views.h"

#include <gtest/gtest.h>

#include <cmath>

namespace objrec {
namespace {

std::vector<View> Labelled(const std::vector<std::string>& labels) {
  std::vector<View> views(labels.size());
  for (size_t i = 0; i < labels.size(); ++i) views[i].label = labels[i];
  return views;
}

TEST(NearestViewsTest, ScoresEachObjectByItsNearestDescriptor) {
  NearestViews<double> memory;
  EXPECT_TRUE(memory.empty());
  // "b" has two views, the second with two descriptors.
  memory.Learn(Labelled({"b", "a", "b"}), {{10.0}, {1.0}, {4.0, 7.0}},
               /*from_scratch=*/true);
  ASSERT_EQ(memory.labels().size(), 2);
  const ObjectId a = memory.labels().Id("a"), b = memory.labels().Id("b");
  const Scores scores =
      memory.Nearest([](double d) { return std::abs(d - 6.0); });
  EXPECT_EQ(scores.polarity, Polarity::kDistance);
  EXPECT_DOUBLE_EQ(scores.values[a], 5.0);
  EXPECT_DOUBLE_EQ(scores.values[b], 1.0);
  EXPECT_TRUE(scores.valid[a] && scores.valid[b]);
  EXPECT_EQ(scores.Named(), b);
}

TEST(NearestViewsTest, LearningMoreKeepsTheOldObjectsOfTheOldDescriptors) {
  NearestViews<double> memory;
  memory.Learn(Labelled({"m", "k"}), {{1.0}, {2.0}}, true);
  // A label that sorts first renumbers the ids; the old descriptors follow.
  memory.Learn(Labelled({"a", "k"}), {{3.0}, {4.0}}, false);
  ASSERT_EQ(memory.labels().size(), 3);
  ASSERT_EQ(memory.descriptors(), (std::vector<double>{1.0, 2.0, 3.0, 4.0}));
  const std::vector<std::string> expected = {"m", "k", "a", "k"};
  for (size_t i = 0; i < expected.size(); ++i)
    EXPECT_EQ(memory.labels().Label(memory.objects()[i]), expected[i]) << i;
  memory.Learn(Labelled({"z"}), {{5.0}}, true);
  EXPECT_EQ(memory.labels().size(), 1);
  EXPECT_EQ(memory.descriptors().size(), 1u);
}

TEST(NearestViewsTest, SetRefusesAMemoryThatDoesNotAddUp) {
  NearestViews<double> memory;
  memory.Learn(Labelled({"a"}), {{1.0}}, true);
  const std::vector<std::string> two = {"a", "b"};
  EXPECT_THROW(memory.Set({}, {}, {}, "test"), Error);
  // Unsorted or repeated names would give the ids to other objects.
  EXPECT_THROW(memory.Set({"b", "a"}, {1.0, 2.0}, {0, 1}, "test"), Error);
  EXPECT_THROW(memory.Set({"a", "a"}, {1.0, 2.0}, {0, 1}, "test"), Error);
  EXPECT_THROW(memory.Set(two, {1.0}, {0, 1}, "test"), Error);       // counts
  EXPECT_THROW(memory.Set(two, {1.0, 2.0}, {0, 2}, "test"), Error);  // range
  EXPECT_THROW(memory.Set(two, {1.0, 2.0}, {0, 0}, "test"), Error);  // "b"
  try {
    memory.Set(two, {1.0, 2.0}, {0, -1}, "shape model");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "shape model: object id -1 out of range");
  }
  // A refused memory leaves the old one.
  EXPECT_EQ(memory.labels().size(), 1);
  memory.Set(two, {1.0, 2.0}, {1, 0}, "test");
  EXPECT_EQ(memory.labels().size(), 2);
  EXPECT_EQ(memory.objects(), (std::vector<ObjectId>{1, 0}));
}

}  // namespace
}  // namespace objrec
