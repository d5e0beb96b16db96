#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "objrec/core/blob.h"
#include "objrec/core/training_context.h"

namespace objrec {

// The binary classifiers of paper A §IV-F, selectable by name.
enum class ClassifierType {
  kSvm,   // "svm": RBF SVM with probability output (libsvm), paper A's choice.
  kTree,  // "tree": CART decision tree (OpenCV ml), paper A's C4.5.
  kMlp,   // "mlp": multi-layer perceptron trained with Rprop (OpenCV ml).
};

// "svm", "tree", "mlp".
std::string ClassifierTypeName(ClassifierType type);
// Throws objrec::Error listing the valid names.
ClassifierType ParseClassifierType(const std::string& name);

struct ClassifierOptions;
// A classifier spec TYPE[:key=value,...] (docs/fusion.md): "svm",
// "svm:cost=0.3", "tree:min_samples=20,max_depth=8", "mlp:hidden=40". Keys
// are the type's own parameters (svm: gamma, cost, positive_weight,
// platt_folds; tree: min_samples, max_depth; mlp: hidden, iterations); the
// others keep their defaults. Throws objrec::Error for an unknown type or
// key, a malformed spec and values out of range (ClassifierOptions::Check()).
ClassifierOptions ParseClassifierOptions(const std::string& spec);
// Puts back together the specs of a comma list that was split at every
// comma ("svm:gamma=2,cost=3,tree" arrives as "svm:gamma=2", "cost=3",
// "tree"): an item with '=' and no ':' continues the spec before it.
// Throws objrec::Error when the first item is such a continuation.
std::vector<std::string> JoinClassifierSpecs(
    const std::vector<std::string>& items);

// The Platt folds of libsvm's own `probability` option (`-b 1`): what
// paper A's probabilities and fusion models before blob version 6 were
// fitted with.
constexpr int kLibsvmPlattFolds = 5;

// Options of one binary classifier. Defaults are paper A's chosen settings
// (Table I), except where our measurements (bench/results.md) say otherwise.
struct ClassifierOptions {
  ClassifierType type = ClassifierType::kSvm;
  // SVM: RBF kernel exp(-gamma |x - y|^2) on FeatureScaler's rows (squared
  // distances of about 2), cost C, Platt probabilities from a
  // cross-validation as libsvm's own (svm_platt_folds folds, seeded, run in
  // parallel).
  // Paper A chose gamma 5, C 10 on its own feature scaling; on ours, 5-fold
  // cross-validation of the out-of-fold training samples of COIL-100 (4 views
  // per object, not the test views) puts gamma 5, C 10 lowest (top-1 0.965) and
  // gamma <= 1 with C in [0.1, 10] on a plateau (0.970 - 0.972): gamma 1.
  // That cross-validation cannot see that a test view is nearer a training
  // view than a held-out training view is to the rest; on the tuning objects
  // 2 - 31 the smoother C 0.1 put the fusion above C 1 in grey (fixed views
  // and random draws) and level in colour, and on all of COIL-100 above it in
  // all six fixed-view conditions (bench/results.md, sixteenth session).
  double svm_gamma = 1.0;
  double svm_cost = 0.1;
  // Positive samples weigh this much more than negatives in the SVM's cost
  // (1 = paper A; an object has few positives against many negatives).
  double svm_positive_weight = 1.0;
  // Folds of the cross-validation whose held-out decision values Platt's
  // sigmoid is fitted to (in [2, 10]). libsvm's `probability` option uses
  // 5; Platt (1999) used 3, our default. The folds change only the sigmoid,
  // not the final SVM, so a shared fusion names the same objects and ranks
  // its hypotheses alike whatever their number; 3 trains the 4-view COIL-100
  // fusion's SVM in 9.8 s instead of 16.6 s with 5 (bench/results.md,
  // "Fewer Platt folds").
  int svm_platt_folds = 3;
  // Tree: CART regression tree on the 0/1 label (variance reduction, which
  // for two classes is the Gini index; OpenCV has no gain ratio), at least
  // tree_min_samples samples per node (paper A: 5 or 20) and at most
  // tree_max_depth levels. The leaf's fraction of positives is the
  // confidence.
  int tree_min_samples = 5;
  int tree_max_depth = 16;
  // MLP: two hidden layers of mlp_hidden neurons each (paper A: 40 or 60),
  // symmetric sigmoids, Rprop for mlp_iterations epochs (paper A: 100 or
  // 200); the output, trained on 0/1, clipped to [0, 1] is the confidence.
  int mlp_hidden = 60;
  int mlp_iterations = 200;

  // Throws objrec::Error when a value is out of range or not finite.
  void Check() const;
  // The spec with all of the type's own parameters,
  // "svm:gamma=1,cost=0.1,positive_weight=1,platt_folds=3"
  // (ParseClassifierOptions() reads it back).
  std::string ToString() const;
  // The shortest spec that ParseClassifierOptions() reads back to these
  // options: the type, then only those of its own parameters that differ
  // from the defaults ("svm", "svm:cost=0.3"). Parameters of the other
  // types are not part of it.
  std::string Spec() const;
};

// A two-class classifier that gives the probability of the positive class.
// Thread safety: Train() and Load() must not run concurrently with anything
// else; Probability() is const and thread-safe.
class BinaryClassifier {
 public:
  virtual ~BinaryClassifier() = default;

  // Learns from `rows` (one feature vector each, all of one length) and
  // their labels (1 = positive, 0 = negative). With only one label among
  // the rows the classifier always answers that label's probability (0 or
  // 1). Deterministic given context.seed, whatever the number of threads
  // (the SVM trains its Platt folds on context.pool). Throws objrec::Error
  // for empty or inconsistent input.
  virtual void Train(const std::vector<std::vector<float>>& rows,
                     const std::vector<int>& labels,
                     const TrainingContext& context) = 0;
  // P(positive | row), in [0, 1]. The row must have Dimension() values.
  virtual double Probability(const std::vector<float>& row) const = 0;
  // The feature length it was trained on (0 before).
  virtual int Dimension() const = 0;

  virtual void Save(BlobWriter& writer) const = 0;
  // Throws objrec::Error for a corrupt model.
  virtual void Load(BlobReader& reader) = 0;
};

// An untrained classifier of options.type (options checked).
std::unique_ptr<BinaryClassifier> MakeClassifier(
    const ClassifierOptions& options);

}  // namespace objrec
