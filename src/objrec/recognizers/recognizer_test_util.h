#pragma once

// Checks shared by the recognizer tests (not installed).

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "objrec/core/error.h"
#include "objrec/core/thread_pool.h"
#include "objrec/recognizers/recognizer.h"

namespace objrec {
namespace test {

// A training view of `candidate` showing `label`, its source "<label>.png".
inline View MakeView(const Candidate& candidate, const std::string& label) {
  View v;
  v.candidate = candidate;
  v.label = label;
  v.source = label + ".png";
  return v;
}

// The scores of `candidates`, in order, from this thread.
inline std::vector<Scores> ScoreAll(const Recognizer& recognizer,
                                    const std::vector<Candidate>& candidates) {
  std::vector<Scores> scores;
  for (const Candidate& c : candidates) scores.push_back(recognizer.Score(c));
  return scores;
}

// The scores of `candidates` from two threads scoring at the same time, one
// front to back, the other back to front.
inline std::array<std::vector<Scores>, 2> ScoreFromTwoThreads(
    const Recognizer& recognizer, const std::vector<Candidate>& candidates) {
  std::array<std::vector<Scores>, 2> scores;
  scores[0].resize(candidates.size());
  scores[1].resize(candidates.size());
  std::thread forward([&] {
    for (size_t i = 0; i < candidates.size(); ++i)
      scores[0][i] = recognizer.Score(candidates[i]);
  });
  std::thread backward([&] {
    for (size_t i = candidates.size(); i-- > 0;)
      scores[1][i] = recognizer.Score(candidates[i]);
  });
  forward.join();
  backward.join();
  return scores;
}

// Expects the same values and validity.
inline void ExpectSameScores(const std::vector<Scores>& a,
                             const std::vector<Scores>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].values, b[i].values) << "candidate " << i;
    EXPECT_EQ(a[i].valid, b[i].valid) << "candidate " << i;
  }
}

// Expects that two threads scoring `candidates` at once get exactly the
// scores of one thread.
inline void ExpectThreadSafeScores(const Recognizer& recognizer,
                                   const std::vector<Candidate>& candidates) {
  const std::vector<Scores> serial = ScoreAll(recognizer, candidates);
  for (const std::vector<Scores>& parallel :
       ScoreFromTwoThreads(recognizer, candidates))
    ExpectSameScores(parallel, serial);
}

// Saves `trained`, loads the blob into `fresh` and expects the same labels,
// a byte-identical Save() and identical scores of `candidates`; then expects
// Load() of the blob cut in half to throw objrec::Error. Returns the blob.
inline std::vector<uint8_t> ExpectSaveLoadRoundTrip(
    const Recognizer& trained, Recognizer& fresh,
    const std::vector<Candidate>& candidates) {
  const std::vector<uint8_t> blob = trained.Save();
  fresh.Load(blob);
  EXPECT_EQ(fresh.Labels(), trained.Labels());
  EXPECT_EQ(fresh.Save(), blob);
  ExpectSameScores(ScoreAll(fresh, candidates), ScoreAll(trained, candidates));
  std::vector<uint8_t> truncated(blob.begin(), blob.begin() + blob.size() / 2);
  EXPECT_THROW(fresh.Load(truncated), Error);
  return blob;
}

// The id painted into pixel (0, 0) of a test view's crop (PaintViewId).
inline int PaintedViewId(const Candidate& c) {
  const cv::Vec3b p = c.crop.at<cv::Vec3b>(0, 0);
  return p[0] + 256 * p[1] + 65536 * p[2];
}
inline void PaintViewId(Candidate& c, int id) {
  c.crop.at<cv::Vec3b>(0, 0) =
      cv::Vec3b(id % 256, (id / 256) % 256, (id / 65536) % 256);
}

// A recognizer that remembers which views (by PaintedViewId) it was trained
// on and counts, in `*violations`, every Score() of a view it was trained
// on: stacking must never do that. Scores object j with the number of its
// training views that share the candidate's crop colour at (1, 1), so the
// true object tends to win.
class SpyRecognizer : public Recognizer {
 public:
  explicit SpyRecognizer(std::atomic<int>* violations)
      : violations_(violations) {}
  std::string Name() const override { return "spy"; }
  RecognizerInputs Inputs() const override { return {}; }
  std::unique_ptr<Recognizer> NewUntrained() const override {
    return std::make_unique<SpyRecognizer>(violations_);
  }
  const LabelSet& Labels() const override { return labels_; }
  Scores Score(const Candidate& c) const override {
    if (trained_ids_.count(PaintedViewId(c))) ++*violations_;
    Scores s = Scores::Make(labels_.size(), Polarity::kSimilarity);
    const cv::Vec3b colour = c.crop.at<cv::Vec3b>(1, 1);
    for (const auto& [object, view_colour] : colours_)
      if (view_colour == colour) s.values[object] += 1;
    return s;
  }
  std::vector<uint8_t> Save() const override {
    std::vector<uint8_t> bytes;
    for (int id : trained_ids_) bytes.push_back(static_cast<uint8_t>(id));
    return bytes;
  }
  void Load(const std::vector<uint8_t>&) override {}
  const std::set<int>& trained_ids() const { return trained_ids_; }

 protected:
  void DoTrain(const std::vector<View>& views,
               const TrainingContext&) override {
    std::vector<std::string> names;
    for (const View& v : views) names.push_back(v.label);
    labels_ = LabelSet(names);
    trained_ids_.clear();
    colours_.clear();
    for (const View& v : views) {
      trained_ids_.insert(PaintedViewId(v.candidate));
      colours_.emplace_back(labels_.Id(v.label),
                            v.candidate.crop.at<cv::Vec3b>(1, 1));
    }
  }

 private:
  std::atomic<int>* violations_;
  LabelSet labels_;
  std::set<int> trained_ids_;
  std::vector<std::pair<ObjectId, cv::Vec3b>> colours_;
};

// Expects that training on `first` and then Add()ing `second` gives exactly
// the model (Save() bytes) and scores of Train() on first + second, for a
// recognizer whose Add() is documented as exact.
inline void ExpectExactAdd(const Recognizer& prototype,
                           const std::vector<View>& first,
                           const std::vector<View>& second,
                           const std::vector<Candidate>& candidates) {
  std::vector<View> all = first;
  all.insert(all.end(), second.begin(), second.end());
  std::unique_ptr<Recognizer> whole = prototype.NewUntrained();
  whole->Train(all);
  std::unique_ptr<Recognizer> grown = prototype.NewUntrained();
  EXPECT_FALSE(grown->Add(second)) << "Add() on an untrained recognizer";
  grown->Train(first);
  EXPECT_TRUE(grown->Add(second));
  EXPECT_EQ(grown->Labels(), whole->Labels());
  EXPECT_EQ(grown->Save(), whole->Save());
  ExpectSameScores(ScoreAll(*grown, candidates), ScoreAll(*whole, candidates));
}

// A fold plan over `views`: view i in fold i % num_folds, all training
// views.
inline FoldPlan RoundRobinPlan(size_t num_views, int num_folds) {
  FoldPlan plan;
  plan.num_folds = num_folds;
  for (size_t i = 0; i < num_views; ++i) {
    plan.fold.push_back(static_cast<int>(i % num_folds));
    plan.train.push_back(true);
  }
  return plan;
}

// Expects the TrainOutOfFold() contract of `recognizer` on `views`: one
// score per view in the final model's object order; the final model equals
// a fresh Train() on the training views with the same context (Save()
// bytes); each view's scores equal those of a fresh recognizer trained on
// the training views of the other folds with the fold's derived seed.
inline void ExpectOutOfFoldContract(Recognizer& recognizer,
                                    const std::vector<View>& views,
                                    const FoldPlan& plan,
                                    const TrainingContext& context) {
  const std::vector<Scores> scores =
      recognizer.TrainOutOfFold(views, plan, context);
  ASSERT_EQ(scores.size(), views.size());
  std::vector<View> train;
  for (size_t i = 0; i < views.size(); ++i)
    if (plan.train[i]) train.push_back(views[i]);
  std::unique_ptr<Recognizer> final_model = recognizer.NewUntrained();
  final_model->Train(train, context);
  EXPECT_EQ(recognizer.Save(), final_model->Save());
  for (int f = 0; f < plan.num_folds; ++f) {
    std::vector<View> fold_train;
    for (size_t i = 0; i < views.size(); ++i)
      if (plan.train[i] && plan.fold[i] != f) fold_train.push_back(views[i]);
    std::unique_ptr<Recognizer> fold_model = recognizer.NewUntrained();
    fold_model->Train(fold_train, context.Derive(kFoldSeed, f));
    for (size_t i = 0; i < views.size(); ++i) {
      if (plan.fold[i] != f) continue;
      const Scores expected =
          MapScores(fold_model->Score(views[i].candidate), fold_model->Labels(),
                    recognizer.Labels());
      EXPECT_EQ(scores[i].values, expected.values) << "view " << i;
      EXPECT_EQ(scores[i].valid, expected.valid) << "view " << i;
    }
  }
  for (size_t i = 0; i < views.size(); ++i) {
    if (plan.fold[i] < 0) {
      EXPECT_FALSE(scores[i].AnyValid());
    }
  }
}

// For a recognizer whose Add() is exact: ExpectExactAdd() with views[0,
// split) first and the rest added, scored on the views' own candidates,
// then ExpectOutOfFoldContract() on all views in 2 round-robin folds, on a
// pool of 2 threads with seed 3.
inline void ExpectExactAddAndOutOfFoldContract(const Recognizer& prototype,
                                               const std::vector<View>& views,
                                               size_t split) {
  const std::vector<View> first(views.begin(), views.begin() + split);
  const std::vector<View> second(views.begin() + split, views.end());
  std::vector<Candidate> candidates;
  for (const View& v : views) candidates.push_back(v.candidate);
  ExpectExactAdd(prototype, first, second, candidates);
  std::unique_ptr<Recognizer> recognizer = prototype.NewUntrained();
  ThreadPool pool(2);
  ExpectOutOfFoldContract(*recognizer, views, RoundRobinPlan(views.size(), 2),
                          {&pool, 3});
}

}  // namespace test
}  // namespace objrec
