#include "objrec/fusion/ml_models.h"

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include "objrec/core/error.h"

namespace objrec {
namespace {

// OpenCV's DTrees marks a missing value with FLT_MAX and stops at the node
// that would split on it.
constexpr float kMissing = std::numeric_limits<float>::max();

constexpr int kMaxLayers = 16;
constexpr int kMaxNeurons = 100000;

bool AllFinite(const std::vector<double>& values) {
  for (const double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace

// ------------------------------------------------------- RegressionTree

double RegressionTree::Predict(const float* row) const {
  int i = 0;
  for (;;) {
    const Node& node = nodes[i];
    if (node.variable < 0) break;
    const float value = row[node.variable];
    if (value == kMissing) break;
    i = value <= node.threshold ? node.left : node.right;
  }
  return nodes[i].value;
}

void RegressionTree::Save(BlobWriter& w) const {
  w.Write<int32_t>(dimension);
  w.Write<uint64_t>(nodes.size());
  for (const Node& node : nodes) {
    w.Write(node.value);
    w.Write(node.variable);
    w.Write(node.threshold);
    w.Write(node.left);
    w.Write(node.right);
  }
}

RegressionTree RegressionTree::Load(BlobReader& r, int dimension,
                                    int max_nodes) {
  const auto bad = [](const char* why) {
    throw Error(std::string("fusion model: corrupt tree classifier (") + why +
                ")");
  };
  RegressionTree tree;
  tree.dimension = r.Read<int32_t>();
  if (tree.dimension != dimension) bad("dimension");
  const uint64_t count = r.Read<uint64_t>();
  if (count < 1 || count > static_cast<uint64_t>(max_nodes)) bad("node count");
  // Each node takes 28 bytes; Read() refuses a blob that is too short, so
  // the allocation below is bounded by max_nodes.
  tree.nodes.resize(count);
  std::vector<uint8_t> reached(count, 0);
  reached[0] = 1;
  const int n = static_cast<int>(count);
  for (int i = 0; i < n; ++i) {
    Node& node = tree.nodes[i];
    node.value = r.Read<double>();
    node.variable = r.Read<int32_t>();
    node.threshold = r.Read<float>();
    node.left = r.Read<int32_t>();
    node.right = r.Read<int32_t>();
    if (!std::isfinite(node.value)) bad("node value");
    if (!reached[i]) bad("a node no split leads to");
    if (node.variable < 0) {
      if (node.variable != -1 || node.left != -1 || node.right != -1)
        bad("leaf");
      continue;
    }
    if (node.variable >= dimension) bad("split variable");
    if (std::isnan(node.threshold)) bad("split threshold");
    // Children after their parent: Predict() always moves forward.
    for (const int32_t child : {node.left, node.right}) {
      if (child <= i || child >= n) bad("child index");
      if (reached[child]) bad("a node two splits lead to");
      reached[child] = 1;
    }
  }
  return tree;
}

RegressionTree RegressionTree::FromOpenCv(const cv::ml::DTrees& model) {
  const std::vector<int>& roots = model.getRoots();
  const std::vector<cv::ml::DTrees::Node>& nodes = model.getNodes();
  const std::vector<cv::ml::DTrees::Split>& splits = model.getSplits();
  if (roots.size() != 1) throw Error("tree classifier: not one tree");
  // Subsets exist only for splits on categorical variables.
  if (!model.getSubsets().empty())
    throw Error("tree classifier: a categorical split");
  RegressionTree tree;
  tree.dimension = model.getVarCount();
  // Pre-order: a node, its left subtree, its right subtree. Each entry is
  // an OpenCV node and the index of the (parent, side) slot to fill in.
  struct Pending {
    int source;
    int parent;
    bool left;
  };
  std::vector<Pending> stack = {{roots[0], -1, false}};
  while (!stack.empty()) {
    const Pending p = stack.back();
    stack.pop_back();
    if (p.source < 0 || p.source >= static_cast<int>(nodes.size()))
      throw Error("tree classifier: node index out of range");
    const cv::ml::DTrees::Node& source = nodes[p.source];
    const int index = static_cast<int>(tree.nodes.size());
    if (p.parent >= 0)
      (p.left ? tree.nodes[p.parent].left : tree.nodes[p.parent].right) = index;
    Node node;
    node.value = source.value;
    if (source.split >= 0) {
      const cv::ml::DTrees::Split& split = splits.at(source.split);
      node.variable = split.varIdx;
      node.threshold = split.c;
    }
    tree.nodes.push_back(node);
    if (source.split >= 0) {
      const bool inversed = splits[source.split].inversed;
      // "value <= c" goes to OpenCV's left child, or its right one when the
      // split is inversed.
      const int go_left = inversed ? source.right : source.left;
      const int go_right = inversed ? source.left : source.right;
      stack.push_back({go_right, index, false});
      stack.push_back({go_left, index, true});
    }
  }
  return tree;
}

// ------------------------------------------------------------ Perceptron

double Perceptron::Predict(const float* row) const {
  std::vector<double> in(layer_sizes[0]), out;
  for (int j = 0; j < layer_sizes[0]; ++j)
    in[j] = row[j] * input_scale[2 * j] + input_scale[2 * j + 1];
  for (size_t l = 0; l + 1 < layer_sizes.size(); ++l) {
    const int rows = layer_sizes[l], cols = layer_sizes[l + 1];
    const double* w = weights[l].data();
    const double* bias = w + static_cast<size_t>(rows) * cols;
    out.assign(cols, 0.0);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j) out[j] += in[i] * w[i * cols + j];
    for (int j = 0; j < cols; ++j) {
      // OpenCV's form of beta tanh(alpha x / 2).
      const double e = std::exp(-alpha * (out[j] + bias[j]));
      out[j] = std::isinf(e) ? -beta : beta * (1.0 - e) / (1.0 + e);
    }
    in.swap(out);
  }
  return in[0] * output_scale[0] + output_scale[1];
}

void Perceptron::Save(BlobWriter& w) const {
  w.WriteVector(layer_sizes);
  w.WriteVector(input_scale);
  for (const auto& layer : weights) w.WriteVector(layer);
  w.WriteVector(output_scale);
  w.Write(alpha);
  w.Write(beta);
}

Perceptron Perceptron::Load(BlobReader& r, int dimension) {
  const auto bad = [](const char* why) {
    throw Error(std::string("fusion model: corrupt perceptron classifier (") +
                why + ")");
  };
  Perceptron p;
  p.layer_sizes = r.ReadVector<int32_t>();
  if (p.layer_sizes.size() < 2 || p.layer_sizes.size() > kMaxLayers)
    bad("layer count");
  for (const int32_t size : p.layer_sizes)
    if (size < 1 || size > kMaxNeurons) bad("layer size");
  if (p.layer_sizes.front() != dimension || p.layer_sizes.back() != 1)
    bad("inputs or outputs");
  p.input_scale = r.ReadVector<double>();
  if (p.input_scale.size() != 2 * static_cast<size_t>(dimension) ||
      !AllFinite(p.input_scale))
    bad("input scale");
  for (size_t l = 0; l + 1 < p.layer_sizes.size(); ++l) {
    p.weights.push_back(r.ReadVector<double>());
    const size_t expected = (static_cast<size_t>(p.layer_sizes[l]) + 1) *
                            static_cast<size_t>(p.layer_sizes[l + 1]);
    if (p.weights.back().size() != expected || !AllFinite(p.weights.back()))
      bad("weights");
  }
  p.output_scale = r.ReadVector<double>();
  if (p.output_scale.size() != 2 || !AllFinite(p.output_scale))
    bad("output scale");
  p.alpha = r.Read<double>();
  p.beta = r.Read<double>();
  if (!std::isfinite(p.alpha) || !std::isfinite(p.beta) || p.alpha == 0)
    bad("activation");
  return p;
}

Perceptron Perceptron::FromOpenCv(const cv::ml::ANN_MLP& mlp, double alpha,
                                  double beta) {
  Perceptron p;
  // OpenCV replaces a parameter below FLT_EPSILON by its default.
  p.alpha = std::fabs(alpha) < FLT_EPSILON ? 2.0 / 3.0 : alpha;
  p.beta = std::fabs(beta) < FLT_EPSILON ? 1.7159 : beta;
  const cv::Mat sizes = mlp.getLayerSizes();
  for (int i = 0; i < static_cast<int>(sizes.total()); ++i)
    p.layer_sizes.push_back(sizes.at<int>(i));
  const int layers = static_cast<int>(p.layer_sizes.size());
  if (layers < 2) throw Error("perceptron classifier: not trained");
  const auto values = [](const cv::Mat& m) {
    cv::Mat d;
    m.convertTo(d, CV_64F);
    d = d.reshape(1, 1);
    return std::vector<double>(d.begin<double>(), d.end<double>());
  };
  // OpenCV keeps the input scale, the layers' weights, then the scale that
  // maps the last layer to outputs (what predict() applies) and its inverse
  // (to map training targets), in that order; the test compares with
  // predict().
  p.input_scale = values(mlp.getWeights(0));
  for (int l = 1; l < layers; ++l)
    p.weights.push_back(values(mlp.getWeights(l)));
  p.output_scale = values(mlp.getWeights(layers));
  return p;
}

}  // namespace objrec
