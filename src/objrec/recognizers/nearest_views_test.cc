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

double Gap(double x, double y) { return std::abs(x - y); }
double Mean(double x, double y) { return (x + y) / 2; }

TEST(NearestViewsTest, BlendsEachDescriptorWithItsNearestOfTheSameObject) {
  NearestViews<double> memory;
  memory.Learn(Labelled({"a", "a", "a", "b"}), {{0.0}, {1.0}, {10.0}, {100.0}},
               true);
  const ObjectId a = memory.labels().Id("a"), b = memory.labels().Id("b");
  const auto near = [](double q) {
    return [q](double d) { return std::abs(d - q); };
  };
  // No blends before Blend().
  EXPECT_DOUBLE_EQ(memory.Nearest(near(5.5)).values[a], 4.5);
  // One neighbour: 0 and 1 pick each other, 10 picks 1 (9 < 10).
  memory.Blend(1, Gap, Mean);
  EXPECT_EQ(memory.blends(a), (std::vector<double>{0.5, 5.5}));
  EXPECT_TRUE(memory.blends(b).empty());  // A single view has none.
  EXPECT_DOUBLE_EQ(memory.Nearest(near(5.5)).values[a], 0.0);
  EXPECT_DOUBLE_EQ(memory.Nearest(near(5.5)).values[b], 94.5);
  // The blends are made once per change: Blend() again keeps them, even with
  // another count, until the object's descriptors change.
  memory.Blend(2, Gap, Mean);
  EXPECT_EQ(memory.blends(a).size(), 2u);
  memory.Learn(Labelled({"a"}), {{4.0}}, false);
  memory.Blend(2, Gap, Mean);
  // Nearest two of 0: 1, 4; of 1: 0, 4; of 10: 4, 1; of 4: 1, 0. The pairs
  // in order of their descriptors (0 1 10 4): 0-1, 0-4, 1-10, 1-4, 10-4.
  EXPECT_EQ(memory.blends(a), (std::vector<double>{0.5, 2.0, 5.5, 2.5, 7.0}));
  memory.Learn(Labelled({"a", "a"}), {{0.0}, {2.0}}, true);
  memory.Blend(0, Gap, Mean);
  EXPECT_TRUE(memory.blends(0).empty());
  EXPECT_THROW(memory.Blend(-1, Gap, Mean), Error);
  // A NaN descriptor (a corrupt loaded model) is everyone's farthest.
  memory.Learn(Labelled({"a", "a", "a"}), {{std::nan("")}, {1.0}, {2.0}}, true);
  memory.Blend(1, Gap, Mean);
  ASSERT_EQ(memory.blends(0).size(), 2u);
  EXPECT_TRUE(std::isnan(memory.blends(0)[0]));  // NaN with its first other.
  EXPECT_EQ(memory.blends(0)[1], 1.5);
}

TEST(NearestViewsTest, LearningMoreBlendsAsOneLearningAndOnlyTheNewObjects) {
  const std::vector<View> first = Labelled({"b", "b", "m", "m"});
  const std::vector<std::vector<double>> first_d = {{1}, {3}, {20}, {26}};
  const std::vector<View> more = Labelled({"a", "a", "m"});
  const std::vector<std::vector<double>> more_d = {{50}, {54}, {21}};
  int mixed = 0;
  const auto counted = [&](double x, double y) {
    ++mixed;
    return Mean(x, y);
  };
  NearestViews<double> step;
  step.Learn(first, first_d, true);
  step.Blend(1, Gap, counted);
  ASSERT_EQ(mixed, 2);  // One pair each for b and m.
  mixed = 0;
  step.Learn(more, more_d, false);
  step.Blend(1, Gap, counted);
  EXPECT_EQ(mixed, 3);  // a's pair and m's two; b is left as it was.

  std::vector<View> all = first;
  all.insert(all.end(), more.begin(), more.end());
  std::vector<std::vector<double>> all_d = first_d;
  all_d.insert(all_d.end(), more_d.begin(), more_d.end());
  NearestViews<double> once;
  once.Learn(all, all_d, true);
  once.Blend(1, Gap, Mean);
  ASSERT_EQ(once.labels().labels(), step.labels().labels());
  for (ObjectId id = 0; id < once.labels().size(); ++id)
    EXPECT_EQ(once.blends(id), step.blends(id)) << once.labels().Label(id);
  EXPECT_EQ(once.blends(once.labels().Id("m")),
            (std::vector<double>{20.5, 23.5}));
}

}  // namespace
}  // namespace objrec
