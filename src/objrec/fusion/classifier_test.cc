#include "objrec/fusion/classifier.h"

#include <gtest/gtest.h>
#include <svm.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>

#include "objrec/core/error.h"

namespace objrec {
namespace {

// Points in [-1, 1]^2, positive inside the circle of radius 0.6: not
// linearly separable.
void Disc(int n, uint64_t seed, std::vector<std::vector<float>>& rows,
          std::vector<int>& labels) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  rows.clear();
  labels.clear();
  for (int i = 0; i < n; ++i) {
    const float x = u(rng), y = u(rng);
    rows.push_back({x, y});
    labels.push_back(x * x + y * y < 0.36f ? 1 : 0);
  }
}

class ClassifierTest : public ::testing::TestWithParam<ClassifierType> {};

TEST_P(ClassifierTest, LearnsANonLinearBoundaryWithProbabilities) {
  ClassifierOptions options;
  options.type = GetParam();
  options.svm_gamma = 2.0;
  std::vector<std::vector<float>> rows, test_rows;
  std::vector<int> labels, test_labels;
  Disc(400, 1, rows, labels);
  Disc(200, 2, test_rows, test_labels);
  auto classifier = MakeClassifier(options);
  classifier->Train(rows, labels, TrainingContext(nullptr, 7));
  EXPECT_EQ(classifier->Dimension(), 2);
  int correct = 0;
  for (size_t i = 0; i < test_rows.size(); ++i) {
    const double p = classifier->Probability(test_rows[i]);
    ASSERT_GE(p, 0.0);
    ASSERT_LE(p, 1.0);
    correct += (p >= 0.5) == (test_labels[i] == 1);
  }
  std::printf("%s: %d / 200 test points right\n",
              ClassifierTypeName(GetParam()).c_str(), correct);
  EXPECT_GE(correct, 180);
  // The centre is positive, a corner negative.
  EXPECT_GT(classifier->Probability({0, 0}), 0.7);
  EXPECT_LT(classifier->Probability({0.95f, 0.95f}), 0.3);

  // Save/Load: the same probabilities; a truncated blob is refused.
  BlobWriter writer("test", 1);
  classifier->Save(writer);
  const std::vector<uint8_t> blob = writer.Finish();
  auto loaded = MakeClassifier(options);
  BlobReader reader(blob, "test", 1);
  loaded->Load(reader);
  for (const auto& row : test_rows)
    EXPECT_EQ(loaded->Probability(row), classifier->Probability(row));
  std::vector<uint8_t> cut(blob.begin(), blob.begin() + blob.size() / 2);
  auto broken = MakeClassifier(options);
  EXPECT_THROW(
      {
        BlobReader r(cut, "test", 1);
        broken->Load(r);
      },
      Error);

  // The same seed gives the same model, also with two threads (the SVM
  // trains its Platt folds on the pool).
  ThreadPool pool(2);
  auto again = MakeClassifier(options);
  again->Train(rows, labels, TrainingContext(&pool, 7));
  for (const auto& row : test_rows)
    EXPECT_EQ(again->Probability(row), classifier->Probability(row));
}

// The SVM fits Platt's sigmoid itself (seeded folds, no std::rand): its
// probabilities match those of libsvm's own `probability` option, which
// differs only in how it draws the 5 folds, on classes that overlap (ours
// with as many folds).
TEST(ClassifierTest, SvmProbabilitiesMatchLibsvmsOwnPlattScaling) {
  // One feature; P(positive | x) = x for x uniform in [0, 1].
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<std::vector<float>> rows;
  std::vector<int> labels;
  for (int i = 0; i < 600; ++i) {
    const float x = u(rng);
    rows.push_back({x});
    labels.push_back(u(rng) < x ? 1 : 0);
  }
  ClassifierOptions options;
  options.svm_platt_folds = 5;
  auto ours = MakeClassifier(options);
  ours->Train(rows, labels, TrainingContext(nullptr, 3));

  std::vector<svm_node> nodes;
  for (const auto& row : rows) {
    nodes.push_back({1, row[0]});
    nodes.push_back({-1, 0.0});
  }
  std::vector<svm_node*> x;
  std::vector<double> y;
  for (size_t i = 0; i < rows.size(); ++i) {
    x.push_back(&nodes[2 * i]);
    y.push_back(labels[i]);
  }
  svm_problem problem{static_cast<int>(rows.size()), y.data(), x.data()};
  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = RBF;
  param.gamma = options.svm_gamma;
  param.C = options.svm_cost;
  param.eps = 1e-3;
  param.cache_size = 100;
  param.shrinking = 1;
  param.probability = 1;
  std::srand(3);  // libsvm draws its folds from std::rand.
  svm_model* reference = svm_train(&problem, &param);
  double worst = 0;
  for (int k = 0; k <= 10; ++k) {
    const float v = 0.1f * k;
    svm_node row[] = {{1, v}, {-1, 0.0}};
    double p[2];
    svm_predict_probability(reference, row, p);
    const double expected = reference->label[0] == 1 ? p[0] : p[1];
    worst = std::max(worst, std::abs(ours->Probability({v}) - expected));
  }
  svm_free_and_destroy_model(&reference);
  std::printf("largest difference to libsvm's probabilities: %.4f\n", worst);
  EXPECT_LT(worst, 0.02);
  // And they rise with x, as the truth does.
  EXPECT_LT(ours->Probability({0.2f}), ours->Probability({0.5f}));
  EXPECT_LT(ours->Probability({0.5f}), ours->Probability({0.9f}));
}

// The Platt folds shape only the sigmoid, not the SVM: any number of them
// orders the rows alike, and the probabilities themselves differ.
TEST(ClassifierTest, PlattFoldsChangeOnlyTheSigmoid) {
  std::vector<std::vector<float>> rows, test_rows;
  std::vector<int> labels, test_labels;
  Disc(300, 5, rows, labels);
  Disc(100, 6, test_rows, test_labels);
  std::vector<std::vector<double>> probabilities;
  for (const int folds : {2, 3, 5}) {
    ClassifierOptions options;
    options.svm_platt_folds = folds;
    auto classifier = MakeClassifier(options);
    classifier->Train(rows, labels, TrainingContext(nullptr, 8));
    std::vector<double> p;
    for (const auto& row : test_rows) p.push_back(classifier->Probability(row));
    probabilities.push_back(p);
  }
  for (size_t f = 1; f < probabilities.size(); ++f) {
    EXPECT_NE(probabilities[f], probabilities[0]);
    for (size_t i = 0; i < test_rows.size(); ++i)
      for (size_t j = 0; j < test_rows.size(); ++j)
        if (probabilities[0][i] < probabilities[0][j]) {
          ASSERT_LE(probabilities[f][i], probabilities[f][j])
              << "rows " << i << ", " << j << ", fold set " << f;
        }
  }
}

TEST_P(ClassifierTest, OneLabelOnlyGivesAConstant) {
  ClassifierOptions options;
  options.type = GetParam();
  auto classifier = MakeClassifier(options);
  classifier->Train({{1, 2}, {3, 4}}, {0, 0}, TrainingContext(nullptr, 1));
  EXPECT_EQ(classifier->Probability({1, 2}), 0.0);
  classifier->Train({{1, 2}, {3, 4}}, {1, 1}, TrainingContext(nullptr, 1));
  EXPECT_EQ(classifier->Probability({5, 5}), 1.0);
  EXPECT_THROW(classifier->Train({}, {}, TrainingContext(nullptr, 1)), Error);
  EXPECT_THROW(
      classifier->Train({{1, 2}, {3}}, {0, 1}, TrainingContext(nullptr, 1)),
      Error);
  EXPECT_THROW(classifier->Train({{1, 2}}, {2}, TrainingContext(nullptr, 1)),
               Error);
}

INSTANTIATE_TEST_SUITE_P(AllTypes, ClassifierTest,
                         ::testing::Values(ClassifierType::kSvm,
                                           ClassifierType::kTree,
                                           ClassifierType::kMlp),
                         [](const auto& info) {
                           return ClassifierTypeName(info.param);
                         });

// Every single-byte change of a stored tree or MLP classifier either loads
// a model that still answers probabilities, or is refused with an
// objrec::Error that leaves the classifier as it was. (OpenCV's own YAML
// readers, which objrec used before, crashed, hung or aborted on such
// inputs; fuzz_load_fusion found four.)
TEST(ClassifierTest, CorruptTreeAndMlpBlobsAreRefusedOrHarmless) {
  std::vector<std::vector<float>> rows;
  std::vector<int> labels;
  Disc(200, 3, rows, labels);
  for (const ClassifierType type :
       {ClassifierType::kTree, ClassifierType::kMlp}) {
    ClassifierOptions options;
    options.type = type;
    options.mlp_hidden = 4;
    auto classifier = MakeClassifier(options);
    classifier->Train(rows, labels, TrainingContext(nullptr, 5));
    BlobWriter writer("test", 1);
    classifier->Save(writer);
    const std::vector<uint8_t> blob = writer.Finish();
    auto loaded = MakeClassifier(options);
    loaded->Train(rows, labels, TrainingContext(nullptr, 6));
    const double before = loaded->Probability({0.1f, 0.2f});
    int refused = 0, accepted = 0;
    for (size_t at = 0; at < blob.size(); ++at) {
      for (const uint8_t change : {0x01, 0x80, 0xff}) {
        std::vector<uint8_t> bad = blob;
        bad[at] ^= change;
        auto target = MakeClassifier(options);
        target->Train(rows, labels, TrainingContext(nullptr, 6));
        try {
          BlobReader reader(bad, "test", 1);
          target->Load(reader);
          reader.Finish();
          ++accepted;
        } catch (const Error&) {
          ++refused;
          ASSERT_EQ(target->Probability({0.1f, 0.2f}), before);
          continue;
        }
        for (const auto& row :
             {std::vector<float>{0, 0}, std::vector<float>{0.9f, -0.9f}}) {
          const double p = target->Probability(row);
          ASSERT_TRUE(p >= 0 && p <= 1) << "byte " << at << ": " << p;
        }
      }
    }
    std::printf("%s: %zu bytes, %d changes refused, %d harmless\n",
                ClassifierTypeName(type).c_str(), blob.size(), refused,
                accepted);
    EXPECT_GT(refused, 0);
  }
}

TEST(ClassifierOptionsTest, RangesAreChecked) {
  ClassifierOptions options;
  EXPECT_NO_THROW(options.Check());
  options.svm_gamma = std::nan("");
  EXPECT_THROW(options.Check(), Error);
  options = ClassifierOptions();
  options.svm_cost = INFINITY;
  EXPECT_THROW(options.Check(), Error);
  options = ClassifierOptions();
  options.tree_min_samples = 0;
  EXPECT_THROW(options.Check(), Error);
  options = ClassifierOptions();
  options.mlp_hidden = 100000;
  EXPECT_THROW(options.Check(), Error);
  for (const int folds : {1, 11}) {
    options = ClassifierOptions();
    options.svm_platt_folds = folds;
    EXPECT_THROW(options.Check(), Error) << folds;
  }
  EXPECT_EQ(ParseClassifierType("tree"), ClassifierType::kTree);
  EXPECT_THROW(ParseClassifierType("forest"), Error);
  EXPECT_EQ(ClassifierOptions().ToString(),
            "svm:gamma=1,cost=0.1,positive_weight=1,platt_folds=3");
}

TEST(ClassifierOptionsTest, SpecsAreParsedAndPrintedBack) {
  const ClassifierOptions defaults;
  const ClassifierOptions svm = ParseClassifierOptions("svm:cost=0.25,gamma=3");
  EXPECT_EQ(svm.type, ClassifierType::kSvm);
  EXPECT_EQ(svm.svm_gamma, 3.0);
  EXPECT_EQ(svm.svm_cost, 0.25);
  EXPECT_EQ(svm.svm_positive_weight, defaults.svm_positive_weight);
  EXPECT_EQ(svm.Spec(), "svm:gamma=3,cost=0.25");
  EXPECT_EQ(ParseClassifierOptions("svm").Spec(), "svm");
  EXPECT_EQ(defaults.Spec(), "svm");
  const ClassifierOptions five = ParseClassifierOptions("svm:platt_folds=5");
  EXPECT_EQ(five.svm_platt_folds, 5);
  EXPECT_EQ(five.Spec(), "svm:platt_folds=5");

  const ClassifierOptions tree = ParseClassifierOptions("tree:max_depth=8");
  EXPECT_EQ(tree.type, ClassifierType::kTree);
  EXPECT_EQ(tree.tree_max_depth, 8);
  EXPECT_EQ(tree.tree_min_samples, defaults.tree_min_samples);
  EXPECT_EQ(tree.Spec(), "tree:max_depth=8");
  const ClassifierOptions mlp =
      ParseClassifierOptions("mlp:iterations=100,hidden=40");
  EXPECT_EQ(mlp.mlp_hidden, 40);
  EXPECT_EQ(mlp.mlp_iterations, 100);
  EXPECT_EQ(mlp.Spec(), "mlp:hidden=40,iterations=100");

  // Spec() reads back exactly, also for values without a short decimal.
  ClassifierOptions third;
  third.svm_cost = 1.0 / 3.0;
  third.svm_gamma = 0.1;
  const ClassifierOptions back = ParseClassifierOptions(third.Spec());
  EXPECT_EQ(back.svm_cost, third.svm_cost);
  EXPECT_EQ(back.svm_gamma, third.svm_gamma);
  EXPECT_EQ(back.Spec(), third.Spec());
  EXPECT_EQ(ParseClassifierOptions(third.ToString()).ToString(),
            third.ToString());
  EXPECT_EQ(tree.ToString(), "tree:min_samples=5,max_depth=8");

  for (const char* bad :
       {"forest", "svm:max_depth=3", "svm:cost=-1", "svm:cost=abc", "svm:cost",
        "svm:cost=1,cost=2", "tree:max_depth=0", ":cost=1", "mlp:hidden=1e9",
        "svm:platt_folds=1", "svm:platt_folds=2.5", "tree:platt_folds=3"})
    EXPECT_THROW(ParseClassifierOptions(bad), Error) << bad;
}

TEST(ClassifierOptionsTest, CommaListsAreJoinedBackIntoSpecs) {
  EXPECT_EQ(JoinClassifierSpecs({"svm", "tree", "mlp"}),
            (std::vector<std::string>{"svm", "tree", "mlp"}));
  EXPECT_EQ(JoinClassifierSpecs({"svm:gamma=2", "cost=3", "tree",
                                 "mlp:hidden=4", "iterations=5"}),
            (std::vector<std::string>{"svm:gamma=2,cost=3", "tree",
                                      "mlp:hidden=4,iterations=5"}));
  EXPECT_THROW(JoinClassifierSpecs({"cost=3", "svm"}), Error);
  EXPECT_TRUE(JoinClassifierSpecs({}).empty());
}

}  // namespace
}  // namespace objrec
