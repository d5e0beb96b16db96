#include "objrec/recognizers/recognizer.h"

#include <gtest/gtest.h>

#include "objrec/core/error.h"
#include "objrec/recognizers/recognizer_test_util.h"

namespace objrec {
namespace {

// Object k's views have crop colour k at (1, 1); every view its own id.
std::vector<View> PaintedViews(int objects, int views_per_object) {
  std::vector<View> views;
  for (int k = 0; k < objects; ++k)
    for (int v = 0; v < views_per_object; ++v) {
      View view;
      view.label = "obj" + std::to_string(k);
      view.candidate.crop = cv::Mat(4, 4, CV_8UC3, cv::Scalar(k, k, k));
      view.candidate.mask = cv::Mat(4, 4, CV_8UC1, cv::Scalar(255));
      test::PaintViewId(view.candidate, static_cast<int>(views.size()));
      views.push_back(view);
    }
  return views;
}

TEST(RecognizerTest, TheSpyCatchesScoringATrainingView) {
  std::atomic<int> violations{0};
  test::SpyRecognizer spy(&violations);
  const std::vector<View> views = PaintedViews(2, 2);
  spy.Train(views);
  spy.Score(views[3].candidate);
  EXPECT_EQ(violations.load(), 1);
}

TEST(RecognizerTest, OutOfFoldNeverScoresAViewWithAModelThatLearnedIt) {
  for (const int threads : {1, 2}) {
    ThreadPool pool(threads);
    std::atomic<int> violations{0};
    test::SpyRecognizer spy(&violations);
    std::vector<View> views = PaintedViews(3, 4);
    FoldPlan plan = test::RoundRobinPlan(views.size(), 4);
    // Two augmented copies of view 0: scored only, never learned.
    for (int copy = 0; copy < 2; ++copy) {
      View extra = views[0];
      extra.candidate.crop = views[0].candidate.crop.clone();
      test::PaintViewId(extra.candidate, 100 + copy);
      views.push_back(extra);
      plan.fold.push_back(copy);
      plan.train.push_back(false);
    }
    // One view no fold scores (learned by every fold model).
    plan.fold[5] = -1;
    const std::vector<Scores> scores =
        spy.TrainOutOfFold(views, plan, {&pool, 7});
    EXPECT_EQ(violations.load(), 0);
    ASSERT_EQ(scores.size(), views.size());
    for (size_t i = 0; i < views.size(); ++i) {
      EXPECT_EQ(scores[i].AnyValid(), plan.fold[i] >= 0) << i;
      // Every fold model still knows every object: the true one wins.
      if (plan.fold[i] >= 0) {
        EXPECT_EQ(spy.Labels().Label(scores[i].Named()), views[i].label) << i;
      }
    }
    // The final model learned exactly the training views.
    EXPECT_EQ(spy.trained_ids(),
              (std::set<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}));
    // Scoring a learned view with the final model is what the spy catches.
    spy.Score(views[2].candidate);
    EXPECT_EQ(violations.load(), 1);
  }
}

TEST(RecognizerTest, FoldPlanIsChecked) {
  std::atomic<int> violations{0};
  test::SpyRecognizer spy(&violations);
  const std::vector<View> views = PaintedViews(2, 2);
  FoldPlan plan = test::RoundRobinPlan(views.size(), 2);
  plan.fold.pop_back();
  EXPECT_THROW(spy.TrainOutOfFold(views, plan), Error);
  plan = test::RoundRobinPlan(views.size(), 3);  // Fold 2 would score none.
  plan.num_folds = 5;
  EXPECT_THROW(spy.TrainOutOfFold(views, plan), Error);
  plan = test::RoundRobinPlan(views.size(), 2);
  plan.fold[0] = 2;
  EXPECT_THROW(spy.TrainOutOfFold(views, plan), Error);
  EXPECT_THROW(spy.Train({}), Error);
}

TEST(RecognizerTest, MapScoresFollowsLabels) {
  const LabelSet from({"b", "c"}), to({"a", "b", "c"});
  Scores s = Scores::Make(2, Polarity::kDistance);
  s.values = {0.2, 0.7};
  ObjectPose pose;
  pose.object = 1;
  pose.inliers = 9;
  s.poses.push_back(pose);
  const Scores mapped = MapScores(s, from, to);
  EXPECT_EQ(mapped.values, (std::vector<double>{0, 0.2, 0.7}));
  EXPECT_EQ(mapped.valid, (std::vector<bool>{false, true, true}));
  EXPECT_EQ(mapped.polarity, Polarity::kDistance);
  ASSERT_EQ(mapped.poses.size(), 1u);
  EXPECT_EQ(mapped.poses[0].object, 2);
  EXPECT_EQ(mapped.abstention, Abstention::kNone);
}

}  // namespace
}  // namespace objrec
