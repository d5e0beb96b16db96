#pragma once

#include <string>
#include <vector>

#include "objrec/core/training_context.h"
#include "objrec/fusion/fusion_model.h"

namespace objrec {

// What k-fold cross-validation of a fusion says (paper A, Table I).
struct CrossValidationResult {
  // Per object: the F-measure of its binary decision "confidence >= 0.5"
  // over the held-out samples of all folds (NaN for an object without
  // samples), and their mean over the objects that have samples.
  std::vector<double> per_object_f1;
  double mean_f1 = 0;
  // Fraction of held-out samples whose most confident object is the true
  // one (top-1, no rejection).
  double top1 = 0;
};

// Splits `samples` into `folds` folds (each object's samples dealt round
// robin in a seeded random order), trains a FusionModel with `options` on
// all but one fold and evaluates it on that one, for every fold; folds run
// in parallel on context.pool. Tells context.progress as folds finish
// (stage "cross-validation <classifier spec>"). Throws objrec::Error for
// fewer than 2 folds or more folds than samples.
CrossValidationResult CrossValidate(const FusionSamples& samples,
                                    const FusionOptions& options, int folds,
                                    const TrainingContext& context);

// The parameter sets of paper A's Table I for `type`: SVM gamma {5, 10} x
// cost {10, 25}, with libsvm's 5 Platt folds (its `-b 1`, which paper A's
// probabilities came from; the F-measure thresholds them at 0.5); tree
// minimum samples per node {5, 20}; MLP {40, 60} neurons x {100, 200}
// iterations.
std::vector<ClassifierOptions> PaperAGrid(ClassifierType type);
// The grids of several types, one after the other (default: all three).
std::vector<ClassifierOptions> PaperAGrid(
    const std::vector<ClassifierType>& types = {
        ClassifierType::kSvm, ClassifierType::kTree, ClassifierType::kMlp});
// The grid that `specs` asks for, in order: a bare type name ("svm") stands
// for paper A's grid of that type, a spec with parameters
// ("svm:gamma=10,cost=10", ParseClassifierOptions()) for that one point.
// The specs are whole (JoinClassifierSpecs() puts a split comma list back
// together). Throws objrec::Error for an empty list or a bad spec.
std::vector<ClassifierOptions> CrossValidationGrid(
    const std::vector<std::string>& specs);

}  // namespace objrec
