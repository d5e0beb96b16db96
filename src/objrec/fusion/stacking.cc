#include "objrec/fusion/stacking.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>

#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/random.h"

namespace objrec {
namespace {

constexpr uint64_t kFoldOrderSeed = 0xf07d;
constexpr uint64_t kAugmentSeed = 0xa06e;
constexpr uint64_t kUnknownSeed = 0x0b0e;

}  // namespace

void StackingOptions::Check() const {
  augment.Check();
  RequireInRange("stacking: folds", folds, 1, 20);
  RequireInRange("stacking: augmentations", augmentations, 0, 64);
  RequireInRange("stacking: single-view augmentations",
                 single_view_augmentations, 1, 64);
  RequireInRange("stacking: unknown_objects", unknown_objects, 0.0, 0.5);
  if (turned_views.size() > 4)
    throw Error("stacking: at most 4 turned-view factors");
  for (double factor : turned_views)
    RequireInRange("stacking: a turned-view factor", factor, 0.2, 0.99);
}

void CheckStackingFitsFusion(const StackingOptions& stacking,
                             const FusionOptions& fusion) {
  if (stacking.unknown_objects > 0 && !fusion.Shared())
    throw Error(fusion.Name() +
                " cannot learn from objects held out as unknowns (they have "
                "no positive samples): only a fusion shared by all objects "
                "(object features) can");
}

StackingSet MakeStackingSet(const std::vector<View>& train,
                            const StackingOptions& options, uint64_t seed,
                            ThreadPool* pool) {
  options.Check();
  if (train.empty()) throw Error("stacking: no training views");
  std::map<std::string, std::vector<int>> by_object;
  for (int i = 0; i < static_cast<int>(train.size()); ++i)
    by_object[train[i].label].push_back(i);
  size_t most = 0;
  for (const auto& [label, views] : by_object)
    most = std::max(most, views.size());
  const int folds =
      std::max(1, std::min(options.folds, static_cast<int>(most)));

  StackingSet set;
  set.views = train;
  set.plan.num_folds = folds;
  set.plan.fold.assign(train.size(), -1);
  set.plan.train.assign(train.size(), true);
  for (int i = 0; i < static_cast<int>(train.size()); ++i)
    set.source.push_back(i);
  int next_single_fold = 0;
  // (source view, fold of its copies, number of copies)
  std::vector<std::tuple<int, int, int>> copies;
  // The objects held out as unknowns: all their views in one fold, so that
  // the fold's model never sees them; at least 2 objects stay known.
  const int num_objects = static_cast<int>(by_object.size());
  const int num_unknown = std::min(
      std::max(0, num_objects - 2),
      static_cast<int>(std::lround(options.unknown_objects * num_objects)));
  if (options.unknown_objects > 0 && num_unknown == 0)
    OBJREC_LOG_WARN(
        "stacking: unknown objects {} of {} objects holds none out (rounded, "
        "and at least 2 stay known): no unknown samples",
        options.unknown_objects, num_objects);
  std::vector<int> unknown_fold(num_objects, -1);
  {
    std::vector<int> order(num_objects);
    std::iota(order.begin(), order.end(), 0);
    std::mt19937_64 rng(MixSeed(seed, kUnknownSeed));
    std::shuffle(order.begin(), order.end(), rng);
    for (int k = 0; k < num_unknown; ++k) unknown_fold[order[k]] = k % folds;
  }
  int object_index = 0;
  for (const auto& [label, views] : by_object) {
    if (unknown_fold[object_index] >= 0) {
      const int fold = unknown_fold[object_index++];
      for (int view : views) {
        set.plan.fold[view] = fold;
        copies.emplace_back(view, fold,
                            views.size() == 1
                                ? options.single_view_augmentations
                                : options.augmentations);
      }
      continue;
    }
    if (views.size() == 1) {
      copies.emplace_back(views[0], next_single_fold++ % folds,
                          options.single_view_augmentations);
      ++object_index;
      continue;
    }
    std::vector<int> order = views;
    std::mt19937_64 rng(MixSeed(seed, kFoldOrderSeed, object_index++));
    std::shuffle(order.begin(), order.end(), rng);
    for (size_t k = 0; k < order.size(); ++k) {
      set.plan.fold[order[k]] = static_cast<int>(k % folds);
      copies.emplace_back(order[k], set.plan.fold[order[k]],
                          options.augmentations);
    }
  }
  std::sort(copies.begin(), copies.end());
  std::vector<std::pair<int, int>> jobs;  // (copy's source, fold)
  for (const auto& [source, fold, count] : copies)
    for (int c = 0; c < count; ++c) jobs.emplace_back(source, fold);
  const size_t first = set.views.size();
  set.views.resize(first + jobs.size());
  const TrainingContext context{pool, seed};
  context.ParallelFor(static_cast<int>(jobs.size()), [&](int j) {
    const auto [source, fold] = jobs[j];
    View& copy = set.views[first + j];
    copy = train[source];
    copy.candidate = AugmentCandidate(train[source].candidate, options.augment,
                                      MixSeed(seed, kAugmentSeed, j));
    copy.view_name = train[source].view_name + "~" + std::to_string(j);
  });
  for (const auto& [source, fold] : jobs) {
    set.plan.fold.push_back(fold);
    set.plan.train.push_back(false);
    set.source.push_back(source);
  }
  // A turned view goes to its view's fold. A single view, which every fold
  // model learns, has its turned views in the fold that scores its copies,
  // so that this fold model has learned the view but not its turned views.
  std::vector<int> turned_fold(set.plan.fold.begin(),
                               set.plan.fold.begin() + train.size());
  for (const auto& [source, fold, count] : copies)
    if (turned_fold[source] < 0) turned_fold[source] = fold;
  std::vector<View> turned = TurnedViews(train, options.turned_views);
  for (size_t t = 0; t < turned.size(); ++t) {
    const size_t i = t % train.size();
    set.views.push_back(std::move(turned[t]));
    set.plan.fold.push_back(turned_fold[i]);
    set.plan.train.push_back(true);
    set.source.push_back(static_cast<int>(i));
  }
  set.sample.assign(set.views.size(), true);
  for (size_t v = set.views.size() - turned.size(); v < set.views.size(); ++v)
    set.sample[v] = options.turned_view_samples;
  // A fold that scores nothing (fewer scored views than folds) is merged
  // away by renumbering the folds that do score.
  std::vector<int> used(folds, 0);
  for (int f : set.plan.fold)
    if (f >= 0) used[f] = 1;
  std::vector<int> renumber(folds, -1);
  int kept = 0;
  for (int f = 0; f < folds; ++f)
    if (used[f]) renumber[f] = kept++;
  for (int& f : set.plan.fold)
    if (f >= 0) f = renumber[f];
  set.plan.num_folds = std::max(1, kept);
  return set;
}

std::vector<View> TurnedViews(const std::vector<View>& views,
                              const std::vector<double>& factors) {
  std::vector<View> out;
  out.reserve(views.size() * factors.size());
  for (size_t k = 0; k < factors.size(); ++k)
    for (const View& view : views) {
      View turned = view;
      turned.candidate = SquashCandidate(view.candidate, factors[k]);
      turned.view_name = view.view_name + "~turned" + std::to_string(k);
      out.push_back(std::move(turned));
    }
  return out;
}

bool CanLearnFrom(const Recognizer& recognizer, const View& view) {
  const RecognizerInputs inputs = recognizer.Inputs();
  const Candidate& c = view.candidate;
  if (inputs.color && (c.crop.empty() || c.MaskArea() == 0)) return false;
  if (inputs.depth && !c.HasDepth()) return false;
  if (inputs.points && !c.HasPoints()) return false;
  return true;
}

FusionSamples TrainOutOfFold(const std::vector<Recognizer*>& recognizers,
                             const std::vector<std::string>& names,
                             const StackingSet& set,
                             const TrainingContext& context) {
  if (recognizers.empty()) throw Error("stacking: no recognizers");
  if (names.size() != recognizers.size())
    throw Error("stacking: one name per recognizer needed");
  set.plan.Check(set.views.size());
  if (!set.sample.empty() && set.sample.size() != set.views.size())
    throw Error("stacking: one sample flag per view needed");
  FusionSamples samples;
  samples.recognizers = names;
  std::vector<std::string> labels;
  for (size_t i = 0; i < set.views.size(); ++i)
    if (set.plan.train[i]) labels.push_back(set.views[i].label);
  samples.labels = LabelSet(labels);
  std::vector<int> scored;
  for (int i = 0; i < static_cast<int>(set.views.size()); ++i)
    if (set.plan.fold[i] >= 0 && (set.sample.empty() || set.sample[i]))
      scored.push_back(i);
  samples.scores.assign(scored.size(), std::vector<Scores>(recognizers.size()));
  for (int i : scored)
    samples.truth.push_back(samples.labels.Id(set.views[i].label));
  // A sample leaks when the fold model that scores it learned its source
  // view: the copies and turned views of an object's single view.
  if (set.source.size() == set.views.size()) {
    for (int i : scored) {
      const int source = set.source[i];
      samples.leaked.push_back(set.plan.train[source] &&
                               set.plan.fold[source] != set.plan.fold[i]);
    }
  }

  for (size_t r = 0; r < recognizers.size(); ++r) {
    Recognizer& recognizer = *recognizers[r];
    // Views it cannot learn from are scored only (and it answers
    // CannotScore for them when it needs what they lack).
    FoldPlan plan = set.plan;
    bool any = false;
    for (size_t i = 0; i < set.views.size(); ++i) {
      plan.train[i] = plan.train[i] && CanLearnFrom(recognizer, set.views[i]);
      any = any || plan.train[i];
    }
    if (!any) {
      for (size_t s = 0; s < scored.size(); ++s)
        samples.scores[s][r] =
            Scores::CannotScore(samples.labels.size(), Polarity::kSimilarity);
      continue;
    }
    const std::vector<Scores> out =
        recognizer.TrainOutOfFold(set.views, plan, context);
    for (size_t s = 0; s < scored.size(); ++s)
      samples.scores[s][r] =
          MapScores(out[scored[s]], recognizer.Labels(), samples.labels);
  }
  return samples;
}

}  // namespace objrec
