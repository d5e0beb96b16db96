#include "objrec/fusion/classifier.h"

#include <svm.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <memory>
#include <mutex>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <random>

#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/fusion/ml_models.h"
#include "objrec/recognizers/registry.h"

namespace objrec {
namespace {

void Silent(const char*) {}

void CheckRows(const std::vector<std::vector<float>>& rows,
               const std::vector<int>& labels) {
  if (rows.empty()) throw Error("classifier: no training samples");
  if (rows.size() != labels.size())
    throw Error("classifier: one label per sample needed");
  for (const auto& row : rows)
    if (row.size() != rows[0].size() || row.empty())
      throw Error("classifier: samples of different lengths");
  for (int y : labels)
    if (y != 0 && y != 1) throw Error("classifier: labels must be 0 or 1");
}

// The fraction of positives when only one label occurs, else -1.
double ConstantAnswer(const std::vector<int>& labels) {
  const bool any_positive =
      std::find(labels.begin(), labels.end(), 1) != labels.end();
  const bool any_negative =
      std::find(labels.begin(), labels.end(), 0) != labels.end();
  if (any_positive && any_negative) return -1.0;
  return any_positive ? 1.0 : 0.0;
}

// ------------------------------------------------------------------ SVM

struct SvmModelDeleter {
  void operator()(svm_model* model) const {
    svm_free_and_destroy_model(&model);
  }
};
using SvmModelPtr = std::unique_ptr<svm_model, SvmModelDeleter>;

// P(positive | decision value f) = 1 / (1 + exp(a f + b)).
struct Sigmoid {
  double a = 0, b = 0;
};

// Platt's sigmoid fitted to held-out decision values (positive = label 1)
// by the Newton method with backtracking of Lin, Lin and Weng ("A note on
// Platt's probabilistic outputs for support vector machines", 2007): the
// targets are regularised to (N+ + 1) / (N+ + 2) and 1 / (N- + 2).
Sigmoid FitSigmoid(const std::vector<double>& decision,
                   const std::vector<int>& labels) {
  const int n = static_cast<int>(decision.size());
  double positives = 0, negatives = 0;
  for (int y : labels) (y == 1 ? positives : negatives) += 1;
  const double high = (positives + 1) / (positives + 2);
  const double low = 1 / (negatives + 2);
  std::vector<double> target(n);
  for (int i = 0; i < n; ++i) target[i] = labels[i] == 1 ? high : low;
  // The negative log-likelihood, computed without overflow.
  auto objective = [&](double a, double b) {
    double value = 0;
    for (int i = 0; i < n; ++i) {
      const double z = decision[i] * a + b;
      value += z >= 0 ? target[i] * z + std::log1p(std::exp(-z))
                      : (target[i] - 1) * z + std::log1p(std::exp(z));
    }
    return value;
  };
  Sigmoid s{0.0, std::log((negatives + 1) / (positives + 1))};
  double value = objective(s.a, s.b);
  constexpr int kMaxIterations = 100;
  constexpr double kMinStep = 1e-10, kRidge = 1e-12, kTolerance = 1e-5;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    double h11 = kRidge, h22 = kRidge, h21 = 0, g1 = 0, g2 = 0;
    for (int i = 0; i < n; ++i) {
      const double z = decision[i] * s.a + s.b;
      // p = 1 / (1 + exp(z)), q = 1 - p.
      const double p =
          z >= 0 ? std::exp(-z) / (1 + std::exp(-z)) : 1 / (1 + std::exp(z));
      const double q = 1 - p;
      const double w = p * q;
      h11 += decision[i] * decision[i] * w;
      h22 += w;
      h21 += decision[i] * w;
      g1 += decision[i] * (target[i] - p);
      g2 += target[i] - p;
    }
    if (std::abs(g1) < kTolerance && std::abs(g2) < kTolerance) break;
    const double det = h11 * h22 - h21 * h21;
    const double da = -(h22 * g1 - h21 * g2) / det;
    const double db = -(-h21 * g1 + h11 * g2) / det;
    const double slope = g1 * da + g2 * db;
    double step = 1;
    while (step >= kMinStep) {
      const double a = s.a + step * da, b = s.b + step * db;
      const double candidate = objective(a, b);
      if (candidate < value + 1e-4 * step * slope) {
        s = {a, b};
        value = candidate;
        break;
      }
      step /= 2;
    }
    if (step < kMinStep) break;  // No descent along the Newton direction.
  }
  return s;
}

// An RBF C-SVM trained by libsvm on `x` (rows ending in index -1) with
// labels 0 / 1 in `y`, without probability estimates.
SvmModelPtr TrainSvm(std::vector<svm_node*>& x, std::vector<double>& y,
                     const ClassifierOptions& options) {
  svm_problem problem{};
  problem.l = static_cast<int>(x.size());
  problem.y = y.data();
  problem.x = x.data();
  int weight_label[] = {1};
  double weight[] = {options.svm_positive_weight};
  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = RBF;
  param.gamma = options.svm_gamma;
  param.C = options.svm_cost;
  param.eps = 1e-3;
  param.cache_size = 100;
  param.shrinking = 1;
  param.probability = 0;
  param.nr_weight = 1;
  param.weight_label = weight_label;
  param.weight = weight;
  if (const char* error = svm_check_parameter(&problem, &param))
    throw Error(std::string("libsvm: ") + error);
  // libsvm's printer is process-wide: silenced once, before any training.
  static std::once_flag silenced;
  std::call_once(silenced, [] { svm_set_print_string_function(&Silent); });
  return SvmModelPtr(svm_train(&problem, &param));
}

// The decision value of `row` under a two-class `model`, positive for
// label 1.
double DecisionOfPositive(const svm_model& model, const svm_node* row) {
  double value = 0;
  svm_predict_values(&model, row, &value);
  return model.label[0] == 1 ? value : -value;
}

class SvmClassifier : public BinaryClassifier {
 public:
  explicit SvmClassifier(const ClassifierOptions& options)
      : options_(options) {}

  void Train(const std::vector<std::vector<float>>& rows,
             const std::vector<int>& labels,
             const TrainingContext& context) override {
    CheckRows(rows, labels);
    support_.clear();
    coef_.clear();
    constant_ = ConstantAnswer(labels);
    dimension_ = static_cast<int>(rows[0].size());
    if (constant_ >= 0) return;
    const int n = static_cast<int>(rows.size());
    // libsvm's sparse rows; zeros are left out (the RBF kernel is the same).
    std::vector<std::vector<svm_node>> nodes(n);
    std::vector<svm_node*> x(n);
    std::vector<double> y(n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < dimension_; ++j)
        if (rows[i][j] != 0.0f) nodes[i].push_back({j + 1, rows[i][j]});
      nodes[i].push_back({-1, 0.0});
      x[i] = nodes[i].data();
      y[i] = labels[i];
    }

    // Platt's probabilities as libsvm's `probability` option makes them
    // (a sigmoid fitted to held-out decision values of a cross-validation),
    // but with svm_platt_folds folds drawn from `context.seed` instead of
    // libsvm's 5 drawn with std::rand: no process-wide lock, so SVMs train
    // in parallel. Job k < folds trains without fold k and scores it; the
    // last job is the final model.
    const int folds = options_.svm_platt_folds;
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::mt19937_64 rng(context.seed);
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<double> held_out(n, 0.0);
    std::vector<SvmModelPtr> models(folds + 1);
    context.ParallelFor(folds + 1, [&](int k) {
      std::vector<svm_node*> fold_x;
      std::vector<double> fold_y;
      if (k == folds) {
        models[k] = TrainSvm(x, y, options_);
        return;
      }
      const int begin = k * n / folds, end = (k + 1) * n / folds;
      int positives = 0;
      for (int r = 0; r < n; ++r) {
        if (r >= begin && r < end) continue;
        fold_x.push_back(x[order[r]]);
        fold_y.push_back(y[order[r]]);
        positives += labels[order[r]];
      }
      const int negatives = static_cast<int>(fold_y.size()) - positives;
      if (positives == 0 || negatives == 0) {
        // One label only (or none): its side, as libsvm does.
        const double side = positives ? 1.0 : negatives ? -1.0 : 0.0;
        for (int r = begin; r < end; ++r) held_out[order[r]] = side;
        return;
      }
      const SvmModelPtr model = TrainSvm(fold_x, fold_y, options_);
      for (int r = begin; r < end; ++r)
        held_out[order[r]] = DecisionOfPositive(*model, x[order[r]]);
    });
    const Sigmoid sigmoid = FitSigmoid(held_out, labels);

    const svm_model& model = *models[folds];
    first_is_positive_ = model.label[0] == 1;
    rho_ = model.rho[0];
    // Probability() applies the sigmoid to the decision value of label[0].
    prob_a_ = sigmoid.a;
    prob_b_ = first_is_positive_ ? sigmoid.b : -sigmoid.b;
    for (int s = 0; s < model.l; ++s) {
      std::vector<float> dense(dimension_, 0.0f);
      for (const svm_node* node = model.SV[s]; node->index != -1; ++node)
        dense[node->index - 1] = static_cast<float>(node->value);
      support_.push_back(std::move(dense));
      coef_.push_back(model.sv_coef[0][s]);
    }
    OBJREC_LOG_DEBUG("fusion svm: {} rows ({} positive), {} support vectors", n,
                     std::count(labels.begin(), labels.end(), 1),
                     support_.size());
  }

  double Probability(const std::vector<float>& row) const override {
    if (constant_ >= 0) return constant_;
    OBJREC_CHECK(static_cast<int>(row.size()) == dimension_,
                 "feature length " << row.size() << " != " << dimension_);
    double decision = -rho_;
    for (size_t s = 0; s < support_.size(); ++s) {
      double d2 = 0;
      const float* sv = support_[s].data();
      for (int j = 0; j < dimension_; ++j) {
        const double diff = static_cast<double>(row[j]) - sv[j];
        d2 += diff * diff;
      }
      decision += coef_[s] * std::exp(-options_.svm_gamma * d2);
    }
    // libsvm's sigmoid_predict: P(label[0]) = 1 / (1 + exp(A f + B)).
    const double f = decision * prob_a_ + prob_b_;
    const double p_first = f >= 0 ? std::exp(-f) / (1.0 + std::exp(-f))
                                  : 1.0 / (1.0 + std::exp(f));
    return first_is_positive_ ? p_first : 1.0 - p_first;
  }

  int Dimension() const override { return dimension_; }

  void Save(BlobWriter& w) const override {
    w.Write(options_.svm_gamma);
    w.Write(constant_);
    w.Write<int32_t>(dimension_);
    w.Write<uint8_t>(first_is_positive_ ? 1 : 0);
    w.Write(rho_);
    w.Write(prob_a_);
    w.Write(prob_b_);
    w.WriteVector(coef_);
    for (const auto& sv : support_) w.WriteVector(sv);
  }

  void Load(BlobReader& r) override {
    const double gamma = r.Read<double>();
    const double constant = r.Read<double>();
    const int dimension = r.Read<int32_t>();
    const bool first_is_positive = r.Read<uint8_t>() != 0;
    const double rho = r.Read<double>(), a = r.Read<double>(),
                 b = r.Read<double>();
    std::vector<double> coef = r.ReadVector<double>();
    std::vector<std::vector<float>> support;
    for (size_t s = 0; s < coef.size(); ++s) {
      support.push_back(r.ReadVector<float>());
      if (static_cast<int>(support.back().size()) != dimension)
        throw Error("fusion model: corrupt support vector");
    }
    if (!(gamma > 0) || !std::isfinite(gamma) || dimension < 1 ||
        !std::isfinite(rho) || !std::isfinite(a) || !std::isfinite(b) ||
        constant > 1)
      throw Error("fusion model: corrupt SVM");
    options_.svm_gamma = gamma;
    constant_ = constant;
    dimension_ = dimension;
    first_is_positive_ = first_is_positive;
    rho_ = rho;
    prob_a_ = a;
    prob_b_ = b;
    coef_ = std::move(coef);
    support_ = std::move(support);
  }

 private:
  ClassifierOptions options_;
  double constant_ = -1;  // >= 0: always this probability.
  int dimension_ = 0;
  bool first_is_positive_ = true;
  double rho_ = 0, prob_a_ = 0, prob_b_ = 0;
  std::vector<double> coef_;
  std::vector<std::vector<float>> support_;
};

// ------------------------------------------------------- OpenCV ml models

cv::Mat RowsToMat(const std::vector<std::vector<float>>& rows) {
  cv::Mat m(static_cast<int>(rows.size()), static_cast<int>(rows[0].size()),
            CV_32F);
  for (size_t i = 0; i < rows.size(); ++i)
    std::copy(rows[i].begin(), rows[i].end(),
              m.ptr<float>(static_cast<int>(i)));
  return m;
}

// A tree or an MLP: OpenCV ml trains it, objrec's own form (ml_models.h)
// keeps, stores and evaluates it, so that no model file reaches OpenCV's
// readers.
template <typename Model>
class OpenCvTrainedClassifier : public BinaryClassifier {
 public:
  double Probability(const std::vector<float>& row) const override {
    if (constant_ >= 0) return constant_;
    OBJREC_CHECK(static_cast<int>(row.size()) == dimension_,
                 "feature length " << row.size() << " != " << dimension_);
    const double p = model_.Predict(row.data());
    // NaN only from a model whose sums overflow (a corrupt one).
    return std::isnan(p) ? 0.0 : std::clamp(p, 0.0, 1.0);
  }

  int Dimension() const override { return dimension_; }

  void Save(BlobWriter& w) const override {
    w.Write(constant_);
    w.Write<int32_t>(dimension_);
    if (constant_ < 0) model_.Save(w);
  }

  void Load(BlobReader& r) override {
    const double constant = r.Read<double>();
    const int dimension = r.Read<int32_t>();
    if (dimension < 1 || dimension > 1000000 || !(constant <= 1))
      throw Error("fusion model: corrupt classifier");
    Model model;
    if (constant < 0) model = Model::Load(r, dimension);
    constant_ = constant;
    dimension_ = dimension;
    model_ = std::move(model);
  }

 protected:
  // Starts a Train(): checks the samples, sets the dimension and the
  // constant answer. False when the labels leave nothing to train.
  bool BeginTraining(const std::vector<std::vector<float>>& rows,
                     const std::vector<int>& labels) {
    CheckRows(rows, labels);
    dimension_ = static_cast<int>(rows[0].size());
    constant_ = ConstantAnswer(labels);
    model_ = Model();
    return constant_ < 0;
  }

  double constant_ = -1;
  int dimension_ = 0;
  Model model_;
};

cv::Mat LabelsToMat(const std::vector<int>& labels) {
  cv::Mat responses(static_cast<int>(labels.size()), 1, CV_32F);
  for (size_t i = 0; i < labels.size(); ++i)
    responses.at<float>(static_cast<int>(i)) = static_cast<float>(labels[i]);
  return responses;
}

class TreeClassifier : public OpenCvTrainedClassifier<RegressionTree> {
 public:
  explicit TreeClassifier(const ClassifierOptions& options)
      : options_(options) {}

  void Train(const std::vector<std::vector<float>>& rows,
             const std::vector<int>& labels,
             const TrainingContext& context) override {
    if (!BeginTraining(rows, labels)) return;
    auto tree = cv::ml::DTrees::create();
    tree->setMaxDepth(options_.tree_max_depth);
    tree->setMinSampleCount(options_.tree_min_samples);
    tree->setCVFolds(0);  // No pruning by internal (random) folds.
    tree->setUseSurrogates(false);
    tree->setRegressionAccuracy(1e-6f);
    tree->setMaxCategories(2);
    cv::theRNG().state = context.seed ? context.seed : 1;
    tree->train(cv::ml::TrainData::create(RowsToMat(rows), cv::ml::ROW_SAMPLE,
                                          LabelsToMat(labels)));
    model_ = RegressionTree::FromOpenCv(*tree);
  }

 private:
  ClassifierOptions options_;
};

class MlpClassifier : public OpenCvTrainedClassifier<Perceptron> {
 public:
  explicit MlpClassifier(const ClassifierOptions& options)
      : options_(options) {}

  void Train(const std::vector<std::vector<float>>& rows,
             const std::vector<int>& labels,
             const TrainingContext& context) override {
    if (!BeginTraining(rows, labels)) return;
    auto mlp = cv::ml::ANN_MLP::create();
    const cv::Mat layers = (cv::Mat_<int>(1, 4) << dimension_,
                            options_.mlp_hidden, options_.mlp_hidden, 1);
    mlp->setLayerSizes(layers);
    // 0, 0: OpenCV's alpha 2/3 and beta 1.7159.
    mlp->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, 0, 0);
    mlp->setTrainMethod(cv::ml::ANN_MLP::RPROP, 0.1, FLT_EPSILON);
    mlp->setTermCriteria(
        cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS,
                         options_.mlp_iterations, 1e-6));
    // The initial weights come from this thread's cv::RNG.
    cv::theRNG().state = context.seed ? context.seed : 1;
    mlp->train(cv::ml::TrainData::create(RowsToMat(rows), cv::ml::ROW_SAMPLE,
                                         LabelsToMat(labels)),
               cv::ml::ANN_MLP::NO_INPUT_SCALE);
    model_ = Perceptron::FromOpenCv(*mlp, 0, 0);
  }

 private:
  ClassifierOptions options_;
};

}  // namespace

std::string ClassifierTypeName(ClassifierType type) {
  switch (type) {
    case ClassifierType::kSvm:
      return "svm";
    case ClassifierType::kTree:
      return "tree";
    case ClassifierType::kMlp:
      return "mlp";
  }
  return "svm";
}

ClassifierType ParseClassifierType(const std::string& name) {
  if (name == "svm") return ClassifierType::kSvm;
  if (name == "tree") return ClassifierType::kTree;
  if (name == "mlp") return ClassifierType::kMlp;
  throw Error("unknown classifier '" + name + "' (valid: svm, tree, mlp)");
}

namespace {

// The spec keys of each classifier type and the fields they set (a field
// is a double or an int): the one list ParseClassifierOptions() reads and
// Spec() writes.
struct SpecKey {
  ClassifierType type;
  const char* key;
  double ClassifierOptions::*real;
  int ClassifierOptions::*whole;
};
constexpr SpecKey kSpecKeys[] = {
    {ClassifierType::kSvm, "gamma", &ClassifierOptions::svm_gamma, nullptr},
    {ClassifierType::kSvm, "cost", &ClassifierOptions::svm_cost, nullptr},
    {ClassifierType::kSvm, "positive_weight",
     &ClassifierOptions::svm_positive_weight, nullptr},
    {ClassifierType::kSvm, "platt_folds", nullptr,
     &ClassifierOptions::svm_platt_folds},
    {ClassifierType::kTree, "min_samples", nullptr,
     &ClassifierOptions::tree_min_samples},
    {ClassifierType::kTree, "max_depth", nullptr,
     &ClassifierOptions::tree_max_depth},
    {ClassifierType::kMlp, "hidden", nullptr, &ClassifierOptions::mlp_hidden},
    {ClassifierType::kMlp, "iterations", nullptr,
     &ClassifierOptions::mlp_iterations},
};

// The shortest text that std::from_chars reads back to `value`.
std::string ShortestText(double value) {
  char text[64];
  const auto result = std::to_chars(text, text + sizeof text, value);
  return std::string(text, result.ptr);
}

}  // namespace

ClassifierOptions ParseClassifierOptions(const std::string& spec) {
  const RecognizerSpec parsed = ParseRecognizerSpec(spec, "classifier");
  ClassifierOptions options;
  options.type = ParseClassifierType(parsed.name);
  OptionReader reader("classifier " + parsed.name, parsed.options);
  for (const SpecKey& key : kSpecKeys) {
    if (key.type != options.type) continue;
    if (key.real)
      reader.Read(key.key, options.*key.real);
    else
      reader.Read(key.key, options.*key.whole);
  }
  reader.Finish();
  options.Check();
  return options;
}

std::vector<std::string> JoinClassifierSpecs(
    const std::vector<std::string>& items) {
  std::vector<std::string> specs;
  for (const std::string& item : items) {
    const bool continues = item.find('=') != std::string::npos &&
                           item.find(':') == std::string::npos;
    if (!continues) {
      specs.push_back(item);
    } else if (specs.empty()) {
      throw Error("classifier spec '" + item +
                  "' has no type (write svm:" + item + ")");
    } else {
      specs.back() += "," + item;
    }
  }
  return specs;
}

void ClassifierOptions::Check() const {
  RequireInRange("fusion: svm gamma", svm_gamma, 0.0, 1e4, Ends::kOpenLow);
  RequireInRange("fusion: svm cost", svm_cost, 0.0, 1e6, Ends::kOpenLow);
  RequireInRange("fusion: svm positive weight", svm_positive_weight, 0.0, 1e4,
                 Ends::kOpenLow);
  RequireInRange("fusion: svm platt folds", svm_platt_folds, 2, 10);
  RequireInRange("fusion: tree min samples", tree_min_samples, 1, 100000);
  RequireInRange("fusion: tree max depth", tree_max_depth, 1, 64);
  RequireInRange("fusion: mlp hidden neurons", mlp_hidden, 1, 4096);
  RequireInRange("fusion: mlp iterations", mlp_iterations, 1, 100000);
}

namespace {

// The type, then its parameters in kSpecKeys' order: all of them, or only
// those that differ from the defaults.
std::string SpecText(const ClassifierOptions& options, bool all) {
  const ClassifierOptions defaults;
  std::string spec = ClassifierTypeName(options.type);
  char separator = ':';
  for (const SpecKey& key : kSpecKeys) {
    if (key.type != options.type) continue;
    std::string value;
    if (key.real && (all || options.*key.real != defaults.*key.real))
      value = ShortestText(options.*key.real);
    else if (key.whole && (all || options.*key.whole != defaults.*key.whole))
      value = std::to_string(options.*key.whole);
    if (value.empty()) continue;
    spec += separator + std::string(key.key) + "=" + value;
    separator = ',';
  }
  return spec;
}

}  // namespace

std::string ClassifierOptions::Spec() const { return SpecText(*this, false); }

std::string ClassifierOptions::ToString() const {
  return SpecText(*this, true);
}

std::unique_ptr<BinaryClassifier> MakeClassifier(
    const ClassifierOptions& options) {
  options.Check();
  switch (options.type) {
    case ClassifierType::kSvm:
      return std::make_unique<SvmClassifier>(options);
    case ClassifierType::kTree:
      return std::make_unique<TreeClassifier>(options);
    case ClassifierType::kMlp:
      return std::make_unique<MlpClassifier>(options);
  }
  throw Error("unknown classifier type");
}

}  // namespace objrec
