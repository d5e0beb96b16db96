#include "objrec/recognizers/recognizer.h"

#include <string>

#include "objrec/core/error.h"

namespace objrec {

void FoldPlan::Check(size_t num_views) const {
  if (fold.size() != num_views || train.size() != num_views)
    throw Error("fold plan: " + std::to_string(fold.size()) + " folds and " +
                std::to_string(train.size()) + " training flags for " +
                std::to_string(num_views) + " views");
  if (num_folds < 1) throw Error("fold plan: needs at least one fold");
  std::vector<int> scored(num_folds, 0);
  for (int f : fold) {
    if (f < -1 || f >= num_folds)
      throw Error("fold plan: fold " + std::to_string(f) + " out of range");
    if (f >= 0) ++scored[f];
  }
  for (int f = 0; f < num_folds; ++f)
    if (scored[f] == 0)
      throw Error("fold plan: fold " + std::to_string(f) + " scores no view");
}

void Recognizer::Train(const std::vector<View>& views,
                       const TrainingContext& context) {
  if (views.empty()) throw Error(Name() + ": no training views");
  DoTrain(views, context);
}

bool Recognizer::Add(const std::vector<View>& views,
                     const TrainingContext& context) {
  if (views.empty()) throw Error(Name() + ": no views to add");
  if (Labels().empty()) return false;
  return DoAdd(views, context);
}

std::vector<Scores> Recognizer::TrainOutOfFold(const std::vector<View>& views,
                                               const FoldPlan& plan,
                                               const TrainingContext& context) {
  plan.Check(views.size());
  return DoTrainOutOfFold(views, plan, context);
}

bool Recognizer::DoAdd(const std::vector<View>&, const TrainingContext&) {
  return false;
}

std::vector<Scores> Recognizer::DoTrainOutOfFold(
    const std::vector<View>& views, const FoldPlan& plan,
    const TrainingContext& context) {
  const int n = static_cast<int>(views.size());
  std::vector<View> final_views;
  for (int i = 0; i < n; ++i)
    if (plan.train[i]) final_views.push_back(views[i]);
  // Created before training starts: Train() below changes this object.
  std::vector<std::unique_ptr<Recognizer>> models(plan.num_folds);
  for (auto& model : models) model = NewUntrained();
  // Task f < num_folds trains fold f's model; the last one the final model.
  context.ParallelFor(plan.num_folds + 1, [&](int f) {
    if (f == plan.num_folds) {
      Train(final_views, context);
      return;
    }
    std::vector<View> fold_views;
    for (int i = 0; i < n; ++i)
      if (plan.train[i] && plan.fold[i] != f) fold_views.push_back(views[i]);
    models[f]->Train(fold_views, context.Derive(kFoldSeed, f));
  });
  std::vector<Scores> scores(n);
  context.ParallelFor(n, [&](int i) {
    const int f = plan.fold[i];
    if (f < 0) {
      scores[i] = Scores::CannotScore(Labels().size(), Polarity::kSimilarity);
      return;
    }
    scores[i] = MapScores(models[f]->Score(views[i].candidate),
                          models[f]->Labels(), Labels());
  });
  return scores;
}

Scores MapScores(const Scores& scores, const LabelSet& from,
                 const LabelSet& to) {
  if (from == to) return scores;
  Scores mapped = Scores::CannotScore(to.size(), scores.polarity);
  mapped.abstention = scores.abstention;
  std::vector<ObjectId> to_id(from.size());
  for (ObjectId i = 0; i < from.size(); ++i) {
    to_id[i] = to.Find(from.Label(i));
    if (to_id[i] < 0) continue;
    mapped.values[to_id[i]] = scores.values[i];
    mapped.valid[to_id[i]] = scores.valid[i];
  }
  for (ObjectPose pose : scores.poses) {
    if (pose.object < 0 || pose.object >= from.size() || to_id[pose.object] < 0)
      continue;
    pose.object = to_id[pose.object];
    mapped.poses.push_back(pose);
  }
  return mapped;
}

}  // namespace objrec
