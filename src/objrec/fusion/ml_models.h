#pragma once

#include <cstdint>
#include <vector>

#include "objrec/core/blob.h"

namespace cv {
namespace ml {
class DTrees;
class ANN_MLP;
}  // namespace ml
}  // namespace cv

namespace objrec {

// objrec's own forms of the two classifiers that OpenCV ml trains for the
// fusion (classifier.h): OpenCV trains them, these keep, store and evaluate
// them. OpenCV's own readers of its model texts trust their input (a hostile
// text crashed, hung or aborted them; bench/results.md, issue 12), so a
// model file never reaches OpenCV: Load() reads objrec's binary form and
// checks every index, size and number before it is used.

// A regression tree over rows of `dimension` ordered variables.
struct RegressionTree {
  struct Node {
    // Leaf value (and, for a split, OpenCV's value of the node).
    double value = 0;
    // The split's variable, or -1 for a leaf.
    int32_t variable = -1;
    // A row goes left when row[variable] <= threshold (NaN goes right).
    float threshold = 0;
    // Indices into nodes, each after this node's own index.
    int32_t left = -1, right = -1;
  };
  int dimension = 0;
  // nodes[0] is the root.
  std::vector<Node> nodes;

  // The leaf value of `row` (dimension values), exactly as OpenCV's
  // DTrees::predict of the tree it came from gives it.
  double Predict(const float* row) const;

  void Save(BlobWriter& writer) const;
  // Throws objrec::Error unless the tree is a tree over `dimension`
  // variables: children in range and after their parent, every node reached
  // once, variables in range, numbers finite, at most `max_nodes` nodes.
  static RegressionTree Load(BlobReader& reader, int dimension,
                             int max_nodes = 1 << 20);
  // The single tree of a trained OpenCV regression tree over ordered
  // variables (no surrogate splits). Throws objrec::Error for other trees.
  static RegressionTree FromOpenCv(const cv::ml::DTrees& tree);
};

// A feed-forward perceptron with OpenCV's symmetric sigmoid
// f(x) = beta (1 - exp(-alpha x)) / (1 + exp(-alpha x)) on every layer
// after the input, and linear scaling of the inputs and outputs.
struct Perceptron {
  // Neurons per layer, inputs first.
  std::vector<int32_t> layer_sizes;
  // Per input: scale, shift (x' = x scale + shift).
  std::vector<double> input_scale;
  // weights[l] maps layer l to layer l + 1: (layer_sizes[l] + 1) rows of
  // layer_sizes[l + 1] values, row-major, the last row the bias.
  std::vector<std::vector<double>> weights;
  // Per output: scale, shift.
  std::vector<double> output_scale;
  double alpha = 2.0 / 3.0, beta = 1.7159;

  // The first output for `row` (layer_sizes[0] values), as OpenCV's
  // ANN_MLP::predict gives it (up to rounding).
  double Predict(const float* row) const;

  void Save(BlobWriter& writer) const;
  // Throws objrec::Error unless the layers run from `dimension` inputs to
  // one output through at most 16 layers of at most 100000 neurons, with
  // scales and weights of the sizes the layers give, all finite.
  static Perceptron Load(BlobReader& reader, int dimension);
  // A trained OpenCV perceptron with the symmetric sigmoid (alpha, beta as
  // it was created with; OpenCV's defaults for 0). Throws objrec::Error for
  // another activation.
  static Perceptron FromOpenCv(const cv::ml::ANN_MLP& mlp, double alpha,
                               double beta);
};

}  // namespace objrec
