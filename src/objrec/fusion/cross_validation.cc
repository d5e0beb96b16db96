#include "objrec/fusion/cross_validation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "objrec/core/error.h"
#include "objrec/core/progress.h"
#include "objrec/core/random.h"

namespace objrec {
namespace {

constexpr uint64_t kFoldSeed = 0xcf01;

}  // namespace

CrossValidationResult CrossValidate(const FusionSamples& samples,
                                    const FusionOptions& options, int folds,
                                    const TrainingContext& context) {
  samples.Check();
  const int n = static_cast<int>(samples.scores.size());
  RequireInRange("cross-validation: folds", folds, 2, n);
  const int m = samples.labels.size();
  std::vector<int> fold_of(n);
  std::vector<std::vector<int>> by_object(m);
  for (int i = 0; i < n; ++i) by_object[samples.truth[i]].push_back(i);
  int offset = 0;
  for (int j = 0; j < m; ++j) {
    std::mt19937_64 rng(MixSeed(context.seed, kFoldSeed, j));
    std::shuffle(by_object[j].begin(), by_object[j].end(), rng);
    // Continue where the previous object stopped, so folds stay balanced.
    for (int i : by_object[j]) fold_of[i] = offset++ % folds;
  }
  std::vector<std::vector<double>> confidences(n);
  ProgressCounter progress(
      context.progress, "cross-validation " + options.classifier.Spec(), folds);
  context.ParallelFor(folds, [&](int f) {
    std::vector<int> train, test;
    for (int i = 0; i < n; ++i) (fold_of[i] == f ? test : train).push_back(i);
    FusionOptions fold_options = options;
    fold_options.target_false_accept = 0;
    FusionModel model(fold_options);
    model.Train(samples.Subset(train), context.Derive(kFoldSeed, f));
    for (int i : test) confidences[i] = model.Confidences(samples.scores[i]);
    progress.Step();
  });
  CrossValidationResult result;
  std::vector<int> tp(m, 0), fp(m, 0), fn(m, 0), present(m, 0);
  int correct = 0;
  for (int i = 0; i < n; ++i) {
    const std::vector<double>& c = confidences[i];
    ++present[samples.truth[i]];
    for (int j = 0; j < m; ++j) {
      const bool positive = c[j] >= 0.5, truth = samples.truth[i] == j;
      tp[j] += positive && truth;
      fp[j] += positive && !truth;
      fn[j] += !positive && truth;
    }
    correct +=
        std::max_element(c.begin(), c.end()) - c.begin() == samples.truth[i];
  }
  result.per_object_f1.assign(m, std::numeric_limits<double>::quiet_NaN());
  int counted = 0;
  for (int j = 0; j < m; ++j) {
    if (present[j] == 0) continue;
    const int denominator = 2 * tp[j] + fp[j] + fn[j];
    result.per_object_f1[j] = denominator ? 2.0 * tp[j] / denominator : 0.0;
    result.mean_f1 += result.per_object_f1[j];
    ++counted;
  }
  if (counted) result.mean_f1 /= counted;
  result.top1 = static_cast<double>(correct) / n;
  return result;
}

std::vector<ClassifierOptions> PaperAGrid(ClassifierType type) {
  std::vector<ClassifierOptions> grid;
  ClassifierOptions base;
  base.type = type;
  switch (type) {
    case ClassifierType::kSvm:
      for (double gamma : {5.0, 10.0})
        for (double cost : {10.0, 25.0}) {
          ClassifierOptions o = base;
          o.svm_gamma = gamma;
          o.svm_cost = cost;
          o.svm_platt_folds = kLibsvmPlattFolds;
          grid.push_back(o);
        }
      break;
    case ClassifierType::kTree:
      for (int min_samples : {5, 20}) {
        ClassifierOptions o = base;
        o.tree_min_samples = min_samples;
        grid.push_back(o);
      }
      break;
    case ClassifierType::kMlp:
      for (int hidden : {40, 60})
        for (int iterations : {100, 200}) {
          ClassifierOptions o = base;
          o.mlp_hidden = hidden;
          o.mlp_iterations = iterations;
          grid.push_back(o);
        }
      break;
  }
  return grid;
}

std::vector<ClassifierOptions> PaperAGrid(
    const std::vector<ClassifierType>& types) {
  std::vector<ClassifierOptions> grid;
  for (ClassifierType type : types)
    for (const ClassifierOptions& c : PaperAGrid(type)) grid.push_back(c);
  return grid;
}

std::vector<ClassifierOptions> CrossValidationGrid(
    const std::vector<std::string>& specs) {
  if (specs.empty())
    throw Error("cross-validation: no classifier to cross-validate");
  std::vector<ClassifierOptions> grid;
  for (const std::string& spec : specs) {
    if (spec.find(':') == std::string::npos) {
      for (const ClassifierOptions& c : PaperAGrid(ParseClassifierType(spec)))
        grid.push_back(c);
    } else {
      grid.push_back(ParseClassifierOptions(spec));
    }
  }
  return grid;
}

}  // namespace objrec
