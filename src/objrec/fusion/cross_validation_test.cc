#include "objrec/fusion/cross_validation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <mutex>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "objrec/core/error.h"
#include "objrec/core/thread_pool.h"

namespace objrec {
namespace {

// `m` objects (obj100, ...), `per_object` samples each, scored by two
// recognizers of Gaussian noise. With `signal` > 0 the first recognizer
// adds it to the true object's score, so a fusion can learn to name it;
// with 0 nothing tells the objects apart. `extra_labels` more objects are
// in the label set without any sample.
FusionSamples MakeSamples(int m, int per_object, double signal, uint64_t seed,
                          int extra_labels = 0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  FusionSamples samples;
  std::vector<std::string> labels;
  for (int j = 0; j < m + extra_labels; ++j)
    labels.push_back("obj" + std::to_string(100 + j));
  samples.labels = LabelSet(labels);
  samples.recognizers = {"signal", "noise"};
  const int all = m + extra_labels;
  for (int t = 0; t < m; ++t) {
    for (int k = 0; k < per_object; ++k) {
      std::vector<Scores> scores;
      for (int r = 0; r < 2; ++r) {
        Scores s = Scores::Make(all, Polarity::kSimilarity);
        for (int j = 0; j < all; ++j) s.values[j] = noise(rng);
        if (r == 0) s.values[t] += signal;
        scores.push_back(s);
      }
      samples.scores.push_back(scores);
      samples.truth.push_back(t);
    }
  }
  return samples;
}

FusionOptions TreeFusion() {
  FusionOptions options;
  options.classifier.type = ClassifierType::kTree;
  return options;
}

TEST(CrossValidationTest, FoldsMustBeAtLeastTwoAndAtMostTheSamples) {
  const FusionSamples samples = MakeSamples(3, 2, 5.0, 1);
  EXPECT_THROW(CrossValidate(samples, TreeFusion(), 1, {}), Error);
  EXPECT_THROW(CrossValidate(samples, TreeFusion(), 7, {}), Error);
  EXPECT_NO_THROW(CrossValidate(samples, TreeFusion(), 6, {}));
}

TEST(CrossValidationTest, ClearSamplesScoreHighAndNoiseLow) {
  const CrossValidationResult clear =
      CrossValidate(MakeSamples(6, 10, 6.0, 1), TreeFusion(), 5, {});
  ASSERT_EQ(clear.per_object_f1.size(), 6u);
  EXPECT_GE(clear.top1, 0.95);
  EXPECT_GE(clear.mean_f1, 0.9);
  double sum = 0;
  for (double f : clear.per_object_f1) {
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
    sum += f;
  }
  EXPECT_NEAR(clear.mean_f1, sum / 6, 1e-12);

  // Without a signal the held-out folds cannot be named: about 1 in 6.
  const CrossValidationResult noise =
      CrossValidate(MakeSamples(6, 10, 0.0, 1), TreeFusion(), 5, {});
  EXPECT_LT(noise.top1, 0.45);
  EXPECT_LT(noise.mean_f1, 0.5);
}

TEST(CrossValidationTest, ObjectsWithoutSamplesAreLeftOutOfTheMean) {
  const CrossValidationResult r =
      CrossValidate(MakeSamples(4, 10, 6.0, 2, 2), TreeFusion(), 5, {});
  ASSERT_EQ(r.per_object_f1.size(), 6u);
  double sum = 0;
  for (int j = 0; j < 4; ++j) {
    EXPECT_FALSE(std::isnan(r.per_object_f1[j]));
    sum += r.per_object_f1[j];
  }
  EXPECT_TRUE(std::isnan(r.per_object_f1[4]));
  EXPECT_TRUE(std::isnan(r.per_object_f1[5]));
  EXPECT_NEAR(r.mean_f1, sum / 4, 1e-12);
}

TEST(CrossValidationTest, SameSeedSameResultOnOneAndTwoThreads) {
  const FusionSamples samples = MakeSamples(5, 8, 3.0, 3);
  FusionOptions svm;
  svm.classifier.type = ClassifierType::kSvm;
  ThreadPool pool(2);
  const CrossValidationResult two = CrossValidate(samples, svm, 4, {&pool, 7});
  const CrossValidationResult one =
      CrossValidate(samples, svm, 4, {nullptr, 7});
  EXPECT_EQ(two.per_object_f1, one.per_object_f1);
  EXPECT_EQ(two.top1, one.top1);
  // Another seed deals other folds.
  const CrossValidationResult other =
      CrossValidate(samples, svm, 4, {&pool, 8});
  EXPECT_NE(other.per_object_f1, two.per_object_f1);
}

TEST(CrossValidationTest, TellsProgressAsFoldsFinish) {
  std::mutex mutex;
  std::vector<std::pair<std::string, std::pair<int, int>>> calls;
  ThreadPool pool(2);
  const TrainingContext context(
      &pool, 1, [&](const std::string& stage, int done, int total) {
        std::lock_guard<std::mutex> lock(mutex);
        calls.push_back({stage, {done, total}});
      });
  CrossValidate(MakeSamples(4, 6, 4.0, 4), TreeFusion(), 3, context);
  ASSERT_EQ(calls.size(), 4u);  // The start and each of the 3 folds.
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(calls[i].first, "cross-validation tree");
    EXPECT_EQ(calls[i].second, std::make_pair(i, 3));
  }
}

TEST(CrossValidationTest, PaperAGridIsTableI) {
  const std::vector<ClassifierOptions> svm = PaperAGrid(ClassifierType::kSvm);
  ASSERT_EQ(svm.size(), 4u);
  std::vector<std::pair<double, double>> points;
  for (const ClassifierOptions& c : svm) {
    EXPECT_EQ(c.type, ClassifierType::kSvm);
    EXPECT_EQ(c.svm_platt_folds, 5);  // libsvm's, as paper A used it.
    points.emplace_back(c.svm_gamma, c.svm_cost);
  }
  const std::vector<std::pair<double, double>> expected = {
      {5, 10}, {5, 25}, {10, 10}, {10, 25}};
  EXPECT_EQ(points, expected);
  const std::vector<ClassifierOptions> tree = PaperAGrid(ClassifierType::kTree);
  ASSERT_EQ(tree.size(), 2u);
  EXPECT_EQ(tree[0].tree_min_samples, 5);
  EXPECT_EQ(tree[1].tree_min_samples, 20);
  const std::vector<ClassifierOptions> mlp = PaperAGrid(ClassifierType::kMlp);
  std::vector<std::pair<int, int>> layers;
  for (const ClassifierOptions& c : mlp)
    layers.emplace_back(c.mlp_hidden, c.mlp_iterations);
  const std::vector<std::pair<int, int>> expected_layers = {
      {40, 100}, {40, 200}, {60, 100}, {60, 200}};
  EXPECT_EQ(layers, expected_layers);
  EXPECT_EQ(PaperAGrid().size(), 10u);
}

TEST(CrossValidationTest, GridOfTypesAndSpecs) {
  // A bare type is paper A's grid, a spec with parameters that point.
  const std::vector<ClassifierOptions> grid = CrossValidationGrid(
      JoinClassifierSpecs({"tree", "svm:gamma=10", "cost=10", "mlp:hidden=7"}));
  ASSERT_EQ(grid.size(), 4u);
  EXPECT_EQ(grid[0].type, ClassifierType::kTree);
  EXPECT_EQ(grid[0].tree_min_samples, 5);
  EXPECT_EQ(grid[1].type, ClassifierType::kTree);
  EXPECT_EQ(grid[1].tree_min_samples, 20);
  EXPECT_EQ(grid[2].type, ClassifierType::kSvm);
  EXPECT_EQ(grid[2].svm_gamma, 10);
  EXPECT_EQ(grid[2].svm_cost, 10);
  EXPECT_EQ(grid[3].type, ClassifierType::kMlp);
  EXPECT_EQ(grid[3].mlp_hidden, 7);
  EXPECT_EQ(CrossValidationGrid({"svm", "tree", "mlp"}).size(), 10u);
  EXPECT_THROW(CrossValidationGrid({}), Error);
  EXPECT_THROW(CrossValidationGrid({"forest"}), Error);
  EXPECT_THROW(CrossValidationGrid({"svm:gamma=-1"}), Error);
  EXPECT_THROW(CrossValidationGrid({"svm:depth=3"}), Error);
}

}  // namespace
}  // namespace objrec
