#include "objrec/fusion/ml_models.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/ml.hpp>
#include <random>

#include "objrec/core/error.h"

namespace objrec {
namespace {

// n rows of `dimension` values in [-1, 1], positive inside a ball of
// radius 0.8 around the origin of the first two values; the others are
// noise, so that the tree splits on several variables.
void Ball(int n, int dimension, uint64_t seed, cv::Mat& rows, cv::Mat& labels) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  rows.create(n, dimension, CV_32F);
  labels.create(n, 1, CV_32F);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < dimension; ++j) rows.at<float>(i, j) = u(rng);
    const float x = rows.at<float>(i, 0), y = rows.at<float>(i, 1);
    labels.at<float>(i) = x * x + y * y < 0.64f ? 1.0f : 0.0f;
  }
}

std::vector<uint8_t> Saved(const RegressionTree& tree) {
  BlobWriter writer("test", 1);
  tree.Save(writer);
  return writer.Finish();
}

std::vector<uint8_t> Saved(const Perceptron& perceptron) {
  BlobWriter writer("test", 1);
  perceptron.Save(writer);
  return writer.Finish();
}

RegressionTree LoadTree(const std::vector<uint8_t>& blob, int dimension) {
  BlobReader reader(blob, "test", 1);
  RegressionTree tree = RegressionTree::Load(reader, dimension);
  reader.Finish();
  return tree;
}

Perceptron LoadPerceptron(const std::vector<uint8_t>& blob, int dimension) {
  BlobReader reader(blob, "test", 1);
  Perceptron perceptron = Perceptron::Load(reader, dimension);
  reader.Finish();
  return perceptron;
}

TEST(RegressionTreeTest, AnswersExactlyLikeOpenCv) {
  for (const int depth : {2, 5, 16}) {
    cv::Mat rows, labels, test_rows, test_labels;
    Ball(500, 4, depth, rows, labels);
    Ball(1000, 4, 100 + depth, test_rows, test_labels);
    auto model = cv::ml::DTrees::create();
    model->setMaxDepth(depth);
    model->setMinSampleCount(3);
    model->setCVFolds(0);
    model->setUseSurrogates(false);
    model->setMaxCategories(2);
    model->train(cv::ml::TrainData::create(rows, cv::ml::ROW_SAMPLE, labels));
    const RegressionTree tree = RegressionTree::FromOpenCv(*model);
    ASSERT_EQ(tree.dimension, 4);
    if (depth > 2) {
      EXPECT_GT(tree.nodes.size(), 7u);
    }
    const RegressionTree loaded = LoadTree(Saved(tree), 4);
    cv::Mat out;
    model->predict(test_rows, out);
    for (int i = 0; i < test_rows.rows; ++i) {
      const float* row = test_rows.ptr<float>(i);
      ASSERT_EQ(static_cast<float>(tree.Predict(row)), out.at<float>(i))
          << "depth " << depth << ", row " << i;
      ASSERT_EQ(loaded.Predict(row), tree.Predict(row));
    }
  }
}

// A root split on variable 0 at 0.5 with two leaves.
RegressionTree Stump() {
  RegressionTree tree;
  tree.dimension = 2;
  tree.nodes.resize(3);
  tree.nodes[0].variable = 0;
  tree.nodes[0].threshold = 0.5f;
  tree.nodes[0].left = 1;
  tree.nodes[0].right = 2;
  tree.nodes[1].value = 0.25;
  tree.nodes[2].value = 0.75;
  return tree;
}

TEST(RegressionTreeTest, HandMadeTreeAnswersAndHostileTreesAreRefused) {
  const RegressionTree stump = LoadTree(Saved(Stump()), 2);
  const float low[] = {0.5f, 9}, high[] = {0.6f, -9};
  const float nan[] = {std::nanf(""), 0};
  EXPECT_EQ(stump.Predict(low), 0.25);
  EXPECT_EQ(stump.Predict(high), 0.75);
  EXPECT_EQ(stump.Predict(nan), 0.75);  // NaN is not <= 0.5: right.

  std::vector<RegressionTree> hostile(11, Stump());
  hostile[0].nodes[0].left = 0;                   // a loop onto itself
  hostile[1].nodes[0].right = 3;                  // out of range
  hostile[2].nodes[0].left = 2;                   // reached twice
  hostile[3].nodes[0].variable = 2;               // no such variable
  hostile[4].nodes[0].threshold = std::nanf("");  // no threshold
  hostile[5].nodes[1].value = INFINITY;           // not finite
  hostile[6].nodes[1].variable = -2;              // neither leaf nor split
  hostile[7].nodes[2].left = 1;                   // a leaf with a child
  hostile[8].nodes.push_back({});                 // a node nothing reaches
  hostile[9].dimension = 3;                       // another dimension
  hostile[10].nodes.clear();                      // no node
  for (size_t i = 0; i < hostile.size(); ++i)
    EXPECT_THROW(LoadTree(Saved(hostile[i]), 2), Error) << "tree " << i;
  // A child before its parent (a loop through two nodes).
  RegressionTree back = Stump();
  back.nodes[2].variable = 1;
  back.nodes[2].left = 1;
  back.nodes[2].right = 0;
  EXPECT_THROW(LoadTree(Saved(back), 2), Error);
  // A declared node count beyond the bytes.
  std::vector<uint8_t> blob = Saved(Stump());
  BlobWriter huge("test", 1);
  huge.Write<int32_t>(2);
  huge.Write<uint64_t>(uint64_t{1} << 19);
  EXPECT_THROW(LoadTree(huge.Finish(), 2), Error);
  // Every cut of the blob is refused.
  for (size_t size = 0; size < blob.size(); ++size) {
    std::vector<uint8_t> cut(blob.begin(), blob.begin() + size);
    EXPECT_THROW(LoadTree(cut, 2), Error) << size;
  }
}

TEST(PerceptronTest, AnswersLikeOpenCv) {
  cv::Mat rows, labels, test_rows, test_labels;
  Ball(300, 3, 1, rows, labels);
  Ball(500, 3, 2, test_rows, test_labels);
  // With and without OpenCV's own input scaling; default and own
  // activation parameters.
  for (const bool scale_inputs : {false, true}) {
    const double alpha = scale_inputs ? 1.0 : 0.0;
    const double beta = scale_inputs ? 1.5 : 0.0;
    auto model = cv::ml::ANN_MLP::create();
    const cv::Mat layers = (cv::Mat_<int>(1, 4) << 3, 8, 6, 1);
    model->setLayerSizes(layers);
    model->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, alpha, beta);
    model->setTrainMethod(cv::ml::ANN_MLP::RPROP, 0.1, FLT_EPSILON);
    model->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, 50, 0));
    cv::theRNG().state = 3;
    model->train(cv::ml::TrainData::create(rows, cv::ml::ROW_SAMPLE, labels),
                 scale_inputs ? 0 : cv::ml::ANN_MLP::NO_INPUT_SCALE);
    const Perceptron perceptron = Perceptron::FromOpenCv(*model, alpha, beta);
    const Perceptron loaded = LoadPerceptron(Saved(perceptron), 3);
    cv::Mat out;
    model->predict(test_rows, out);
    double spread = 0;
    for (int i = 0; i < test_rows.rows; ++i) {
      const float* row = test_rows.ptr<float>(i);
      ASSERT_NEAR(perceptron.Predict(row), out.at<float>(i), 1e-5)
          << "row " << i << (scale_inputs ? ", scaled inputs" : "");
      ASSERT_EQ(loaded.Predict(row), perceptron.Predict(row));
      spread = std::max(spread, std::fabs(out.at<float>(i) - 0.5));
    }
    // Not a constant network.
    EXPECT_GT(spread, 0.2);
  }
}

Perceptron Tiny() {
  Perceptron p;
  p.layer_sizes = {2, 1};
  p.input_scale = {1, 0, 1, 0};
  p.weights = {{1, -1, 0.5}};
  p.output_scale = {1, 0};
  return p;
}

TEST(PerceptronTest, HandMadeNetworkAnswersAndHostileOnesAreRefused) {
  const Perceptron tiny = LoadPerceptron(Saved(Tiny()), 2);
  const float row[] = {1, 0.5f};
  // beta tanh(alpha (1 - 0.5 + 0.5) / 2).
  EXPECT_NEAR(tiny.Predict(row), 1.7159 * std::tanh(1.0 / 3.0), 1e-12);

  std::vector<Perceptron> hostile(9, Tiny());
  hostile[0].layer_sizes = {3, 1};     // another dimension
  hostile[1].layer_sizes = {2, 2};     // two outputs
  hostile[2].layer_sizes = {2};        // one layer
  hostile[3].weights[0].push_back(1);  // one weight too many
  hostile[4].weights[0][1] = NAN;      // not finite
  hostile[5].input_scale.pop_back();   // a short scale
  hostile[6].output_scale[0] = INFINITY;
  hostile[7].alpha = 0;
  hostile[8].layer_sizes = std::vector<int32_t>(17, 2);
  hostile[8].layer_sizes.back() = 1;
  for (size_t i = 0; i < hostile.size(); ++i)
    EXPECT_THROW(LoadPerceptron(Saved(hostile[i]), 2), Error) << "net " << i;
  // Layer sizes that would need terabytes of weights are refused before
  // anything of that size is allocated.
  Perceptron huge = Tiny();
  huge.layer_sizes = {2, 100000, 100000, 100000, 1};
  huge.weights.clear();
  EXPECT_THROW(LoadPerceptron(Saved(huge), 2), Error);
  const std::vector<uint8_t> blob = Saved(Tiny());
  for (size_t size = 0; size < blob.size(); ++size) {
    std::vector<uint8_t> cut(blob.begin(), blob.begin() + size);
    EXPECT_THROW(LoadPerceptron(cut, 2), Error) << size;
  }
}

}  // namespace
}  // namespace objrec
