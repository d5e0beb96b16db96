#include "objrec/fusion/classifier.h"

#include <gtest/gtest.h>

#include <cmath>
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
  classifier->Train(rows, labels, 7);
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

  // The same seed gives the same model.
  auto again = MakeClassifier(options);
  again->Train(rows, labels, 7);
  for (const auto& row : test_rows)
    EXPECT_EQ(again->Probability(row), classifier->Probability(row));
}

TEST_P(ClassifierTest, OneLabelOnlyGivesAConstant) {
  ClassifierOptions options;
  options.type = GetParam();
  auto classifier = MakeClassifier(options);
  classifier->Train({{1, 2}, {3, 4}}, {0, 0}, 1);
  EXPECT_EQ(classifier->Probability({1, 2}), 0.0);
  classifier->Train({{1, 2}, {3, 4}}, {1, 1}, 1);
  EXPECT_EQ(classifier->Probability({5, 5}), 1.0);
  EXPECT_THROW(classifier->Train({}, {}, 1), Error);
  EXPECT_THROW(classifier->Train({{1, 2}, {3}}, {0, 1}, 1), Error);
  EXPECT_THROW(classifier->Train({{1, 2}}, {2}, 1), Error);
}

INSTANTIATE_TEST_SUITE_P(AllTypes, ClassifierTest,
                         ::testing::Values(ClassifierType::kSvm,
                                           ClassifierType::kTree,
                                           ClassifierType::kMlp),
                         [](const auto& info) {
                           return ClassifierTypeName(info.param);
                         });

// The model text of an OpenCV classifier's blob (constant, dimension,
// text), and a blob with another text.
std::string ModelText(const BinaryClassifier& classifier) {
  BlobWriter writer("test", 1);
  classifier.Save(writer);
  const std::vector<uint8_t> blob = writer.Finish();
  BlobReader reader(blob, "test", 1);
  reader.Read<double>();
  reader.Read<int32_t>();
  return reader.ReadString();
}

std::vector<uint8_t> BlobWithText(int dimension, const std::string& text) {
  BlobWriter writer("test", 1);
  writer.Write<double>(-1.0);
  writer.Write<int32_t>(dimension);
  writer.WriteString(text);
  return writer.Finish();
}

// Replaces the first `from` in `text` (which must hold it) by `to`.
std::string Replaced(std::string text, const std::string& from,
                     const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// OpenCV's readers trust their input (a categorical variable without its
// categories crashed DTrees; fuzz_load_fusion found it): hostile model texts
// are refused before OpenCV reads them, and the model stays unchanged.
TEST(ClassifierTest, HostileOpenCvModelTextsAreRefused) {
  std::vector<std::vector<float>> rows;
  std::vector<int> labels;
  Disc(200, 3, rows, labels);
  for (const ClassifierType type :
       {ClassifierType::kTree, ClassifierType::kMlp}) {
    ClassifierOptions options;
    options.type = type;
    auto classifier = MakeClassifier(options);
    classifier->Train(rows, labels, 5);
    const std::string text = ModelText(*classifier);
    std::vector<std::string> hostile;
    if (type == ClassifierType::kTree) {
      hostile = {Replaced(text, "var_type: [ 0", "var_type: [ 1"),
                 Replaced(text, "var:0", "var:2"),
                 Replaced(text, "var:0", "var:-1"),
                 Replaced(text, "var_count: 2", "var_count: 3"),
                 Replaced(text, "splits:", "splitz:"),
                 Replaced(text, "var_type: [ 0,", "var_type: [ 0,#"),
                 Replaced(text, "format: 3", "format: 2"),
                 Replaced(text, "{ var:0,", "{ : 54,")};
    } else {
      hostile = {Replaced(text, "layer_sizes: [ 2,", "layer_sizes: [ 3,"),
                 Replaced(text, "weights:", "weightz:")};
    }
    // Cut in the middle: nodes or weights missing.
    hostile.push_back(text.substr(0, text.size() / 2));
    // Bytes OpenCV never writes (a NUL made its parser loop for minutes).
    hostile.push_back(Replaced(text, "model:", std::string("model:\0\x94", 8)));
    hostile.push_back("model: 1\n" + text);
    for (const std::string& bad : hostile) {
      const std::vector<uint8_t> blob = BlobWithText(2, bad);
      auto loaded = MakeClassifier(options);
      loaded->Train(rows, labels, 5);
      const double before = loaded->Probability({0, 0});
      EXPECT_THROW(
          {
            BlobReader reader(blob, "test", 1);
            loaded->Load(reader);
          },
          Error)
          << ClassifierTypeName(type) << ":\n"
          << bad;
      EXPECT_EQ(loaded->Probability({0, 0}), before);
    }
    // The real text still loads.
    auto loaded = MakeClassifier(options);
    const std::vector<uint8_t> blob = BlobWithText(2, text);
    BlobReader reader(blob, "test", 1);
    loaded->Load(reader);
    EXPECT_EQ(loaded->Probability({0.1f, 0.2f}),
              classifier->Probability({0.1f, 0.2f}));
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
  EXPECT_EQ(ParseClassifierType("tree"), ClassifierType::kTree);
  EXPECT_THROW(ParseClassifierType("forest"), Error);
  EXPECT_EQ(ClassifierOptions().ToString(),
            "svm:gamma=1,cost=1,positive_weight=1");
}

}  // namespace
}  // namespace objrec
