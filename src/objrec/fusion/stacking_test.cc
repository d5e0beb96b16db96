#include "objrec/fusion/stacking.h"

#include <gtest/gtest.h>

#include <set>

#include "objrec/core/error.h"
#include "objrec/recognizers/recognizer_test_util.h"

namespace objrec {
namespace {

// `objects` objects with `views` views each; object k's crops have colour
// k at (1, 1) and every view its own id at (0, 0).
std::vector<View> PaintedViews(int objects, int views, int first_id = 0) {
  std::vector<View> out;
  for (int k = 0; k < objects; ++k)
    for (int v = 0; v < views; ++v) {
      View view;
      view.label = "obj" + std::to_string(first_id + k);
      view.view_name = std::to_string(v);
      view.candidate.crop =
          cv::Mat(6, 6, CV_8UC3, cv::Scalar(first_id + k, 3, 3));
      view.candidate.mask = cv::Mat(6, 6, CV_8UC1, cv::Scalar(255));
      test::PaintViewId(view.candidate,
                        1000 * (first_id + k) + static_cast<int>(v));
      out.push_back(view);
    }
  return out;
}

// Copies identical to their source, so the spy recognizes them as it.
StackingOptions IdentityCopies() {
  StackingOptions options;
  options.folds = 3;
  options.augmentations = 2;
  options.single_view_augmentations = 5;
  options.augment.max_rotation_deg = 0;
  options.augment.max_scale = 1;
  options.augment.max_brightness = 0;
  options.augment.max_squash = 0;
  options.augment.occlusion_probability = 0;
  options.turned_views = {};
  return options;
}

TEST(StackingTest, NoSampleIsScoredByAModelThatLearnedItOrItsSource) {
  for (const int threads : {1, 2}) {
    ThreadPool pool(threads);
    std::atomic<int> violations{0};
    test::SpyRecognizer a(&violations), b(&violations);
    const std::vector<View> train = PaintedViews(4, 3);
    const StackingSet set = MakeStackingSet(train, IdentityCopies(), 9, &pool);
    ASSERT_EQ(set.views.size(), 12u + 24u);
    EXPECT_EQ(set.plan.num_folds, 3);
    // Each object's three views are in three different folds.
    for (int k = 0; k < 4; ++k) {
      std::set<int> folds;
      for (int v = 0; v < 3; ++v) folds.insert(set.plan.fold[3 * k + v]);
      EXPECT_EQ(folds.size(), 3u);
    }
    const FusionSamples samples =
        TrainOutOfFold({&a, &b}, {"a", "b"}, set, {&pool, 3});
    EXPECT_EQ(violations.load(), 0);
    ASSERT_EQ(samples.scores.size(), 36u);
    EXPECT_EQ(samples.recognizers, (std::vector<std::string>{"a", "b"}));
    EXPECT_EQ(samples.labels.size(), 4);
    for (size_t s = 0; s < samples.scores.size(); ++s) {
      ASSERT_EQ(samples.scores[s].size(), 2u);
      // Every fold model knows all objects: the true one wins.
      EXPECT_EQ(samples.scores[s][0].Named(), samples.truth[s]) << s;
    }
    // The final models learned exactly the 12 training views.
    EXPECT_EQ(a.trained_ids().size(), 12u);
    // No sample leaked.
    EXPECT_EQ(samples.leaked, std::vector<bool>(36, false));
    samples.Check();
  }
}

TEST(StackingTest, ASingleViewObjectIsOnlySampledThroughItsCopies) {
  std::atomic<int> violations{0};
  test::SpyRecognizer spy(&violations);
  std::vector<View> train = PaintedViews(3, 3);
  const std::vector<View> single = PaintedViews(1, 1, 7);
  train.push_back(single[0]);
  const StackingSet set = MakeStackingSet(train, IdentityCopies(), 1);
  // The single view is learned by every fold model and never scored.
  EXPECT_EQ(set.plan.fold[9], -1);
  const FusionSamples samples = TrainOutOfFold({&spy}, {"spy"}, set, {});
  // Its 5 copies are scored by models that learned their source: the one
  // leak of the stacking, documented in stacking.h.
  EXPECT_EQ(violations.load(), 5);
  EXPECT_EQ(samples.scores.size(), 9u + 18u + 5u);
  // Exactly those five are flagged as leaked.
  ASSERT_EQ(samples.leaked.size(), samples.scores.size());
  const ObjectId obj7 = samples.labels.Id("obj7");
  for (size_t s = 0; s < samples.scores.size(); ++s)
    EXPECT_EQ(samples.leaked[s], samples.truth[s] == obj7) << s;
}

TEST(StackingTest, OnlySingleViewsGiveOneFoldOfCopies) {
  StackingOptions options;
  options.turned_views = {};
  const StackingSet set = MakeStackingSet(PaintedViews(3, 1), options, 1);
  EXPECT_EQ(set.plan.num_folds, 1);
  EXPECT_EQ(set.views.size(), 3u + 3u * 8u);
  for (size_t i = 3; i < set.views.size(); ++i) {
    EXPECT_EQ(set.plan.fold[i], 0);
    EXPECT_FALSE(set.plan.train[i]);
    EXPECT_EQ(set.views[i].label, set.views[set.source[i]].label);
  }
  // Deterministic given the seed.
  const StackingSet again = MakeStackingSet(PaintedViews(3, 1), options, 1);
  for (size_t i = 0; i < set.views.size(); ++i)
    EXPECT_EQ(cv::norm(set.views[i].candidate.crop,
                       again.views[i].candidate.crop, cv::NORM_INF),
              0);
  EXPECT_THROW(MakeStackingSet({}, {}, 1), Error);
}

// PaintedViews whose id is painted twice, at (0, 0) and (0, 1), so that a
// view squashed to half its width keeps it (and its colour at (1, 1)).
std::vector<View> TwiceIdentifiedViews(int objects, int views,
                                       int first_id = 0) {
  std::vector<View> out = PaintedViews(objects, views, first_id);
  for (View& v : out)
    v.candidate.crop.at<cv::Vec3b>(0, 1) = v.candidate.crop.at<cv::Vec3b>(0, 0);
  return out;
}

TEST(StackingTest, TurnedViewsAreLearnedInTheirViewsFoldOnly) {
  StackingOptions options = IdentityCopies();
  options.turned_views = {0.5};
  std::vector<View> train = TwiceIdentifiedViews(4, 3);
  const std::vector<View> single = TwiceIdentifiedViews(1, 1, 7);
  train.push_back(single[0]);
  ThreadPool pool(2);
  const StackingSet set = MakeStackingSet(train, options, 9, &pool);
  // 13 training views, 4 x 3 x 2 + 5 copies, 13 turned views.
  ASSERT_EQ(set.views.size(), 13u + 29u + 13u);
  int single_copies_fold = -1;
  for (size_t i = 13; i < 13 + 29; ++i)
    if (set.source[i] == 12) single_copies_fold = set.plan.fold[i];
  ASSERT_GE(single_copies_fold, 0);
  for (size_t i = 42; i < set.views.size(); ++i) {
    const int source = set.source[i];
    ASSERT_EQ(source, static_cast<int>(i - 42));
    EXPECT_TRUE(set.plan.train[i]);
    EXPECT_EQ(set.views[i].label, train[source].label);
    // Squashed to half the width, nothing else.
    EXPECT_EQ(set.views[i].candidate.crop.cols, 3);
    EXPECT_EQ(set.views[i].candidate.crop.rows, 6);
    EXPECT_EQ(test::PaintedViewId(set.views[i].candidate),
              test::PaintedViewId(train[source].candidate));
    // In its view's fold; a single view's in the fold of its copies.
    EXPECT_EQ(set.plan.fold[i],
              source == 12 ? single_copies_fold : set.plan.fold[source]);
  }
  // The spy takes a turned view for its source (same id): no model that
  // scores a view learned its turned view. The only violations are the
  // documented leak of the single view: its 5 copies and its turned view
  // are scored by models that learned it.
  // Turned views are no samples unless asked for.
  for (const bool turned_samples : {false, true}) {
    options.turned_view_samples = turned_samples;
    const StackingSet with = MakeStackingSet(train, options, 9, &pool);
    std::atomic<int> violations{0};
    test::SpyRecognizer spy(&violations);
    const FusionSamples samples =
        TrainOutOfFold({&spy}, {"spy"}, with, {&pool, 3});
    EXPECT_EQ(violations.load(), 5 + 1);
    EXPECT_EQ(samples.scores.size(),
              12u + 24u + 5u + (turned_samples ? 13u : 0u));
    // The samples of the single view, its copies and (as a sample) its
    // turned view, are the leaked ones.
    const ObjectId obj7 = samples.labels.Id("obj7");
    int leaked = 0;
    for (size_t s = 0; s < samples.scores.size(); ++s) {
      EXPECT_EQ(samples.leaked.at(s), samples.truth[s] == obj7) << s;
      leaked += samples.leaked[s];
    }
    EXPECT_EQ(leaked, turned_samples ? 6 : 5);
  }

  options.turned_views = {1.2};
  EXPECT_THROW(options.Check(), Error);
  options.turned_views = {0.7, 0.7, 0.7, 0.7, 0.7};
  EXPECT_THROW(options.Check(), Error);
}

TEST(StackingTest, HeldOutObjectsAreScoredOnlyByAModelThatNeverSawThem) {
  for (const int views : {3, 1}) {
    std::atomic<int> violations{0};
    test::SpyRecognizer spy(&violations);
    StackingOptions options = IdentityCopies();
    options.unknown_objects = 0.25;  // 2 of the 8 objects.
    const std::vector<View> train = PaintedViews(8, views);
    const StackingSet set = MakeStackingSet(train, options, 4);
    const FusionSamples samples = TrainOutOfFold({&spy}, {"spy"}, set, {});
    std::set<ObjectId> unknown, known;
    for (size_t s = 0; s < samples.scores.size(); ++s) {
      const ObjectId truth = samples.truth[s];
      if (samples.scores[s][0].valid[truth]) {
        known.insert(truth);
        // A known object's sample names it (the spy knows its views).
        EXPECT_EQ(samples.scores[s][0].Named(), truth) << s;
      } else {
        unknown.insert(truth);
      }
    }
    EXPECT_EQ(unknown.size(), 2u) << views << " views";
    EXPECT_EQ(known.size(), 6u);
    // No object is both: every sample of a held-out object comes from the
    // fold model that did not learn it.
    for (ObjectId o : unknown) EXPECT_FALSE(known.count(o));
    // The final model still learns every view.
    EXPECT_EQ(spy.trained_ids().size(), train.size());
  }
  StackingOptions bad;
  bad.unknown_objects = 0.6;
  EXPECT_THROW(MakeStackingSet(PaintedViews(4, 2), bad, 1), Error);
  // At least two objects stay known.
  bad.unknown_objects = 0.5;
  const StackingSet two = MakeStackingSet(PaintedViews(3, 2), bad, 1);
  std::atomic<int> violations{0};
  test::SpyRecognizer spy(&violations);
  const FusionSamples samples = TrainOutOfFold({&spy}, {"spy"}, two, {});
  std::set<ObjectId> known;
  for (size_t s = 0; s < samples.scores.size(); ++s)
    if (samples.scores[s][0].valid[samples.truth[s]])
      known.insert(samples.truth[s]);
  EXPECT_EQ(known.size(), 2u);
}

// A recognizer that needs 3-D points.
class PointsOnly : public test::SpyRecognizer {
 public:
  using SpyRecognizer::SpyRecognizer;
  RecognizerInputs Inputs() const override { return {false, false, true}; }
};

TEST(StackingTest, ARecognizerWithNothingToLearnFromScoresNothing) {
  std::atomic<int> violations{0};
  PointsOnly shape(&violations);
  test::SpyRecognizer colour(&violations);
  const StackingSet set = MakeStackingSet(PaintedViews(2, 2), {}, 1);
  EXPECT_FALSE(CanLearnFrom(shape, set.views[0]));
  EXPECT_TRUE(CanLearnFrom(colour, set.views[0]));
  const FusionSamples samples =
      TrainOutOfFold({&colour, &shape}, {"colour", "shape"}, set, {});
  for (const auto& scores : samples.scores) {
    EXPECT_TRUE(scores[0].AnyValid());
    EXPECT_FALSE(scores[1].AnyValid());
  }
  EXPECT_TRUE(shape.Labels().empty());
}

TEST(AugmentTest, CopiesChangeButKeepTheObject) {
  Candidate c;
  c.crop = cv::Mat(40, 30, CV_8UC3, cv::Scalar(20, 100, 200));
  c.mask = cv::Mat(40, 30, CV_8UC1, cv::Scalar(255));
  c.points = {Eigen::Vector3f(0, 0, 1)};
  c.camera.width = 100;
  c.camera.height = 100;
  c.camera.fx = c.camera.fy = 50;
  AugmentOptions options;
  options.occlusion_probability = 1.0;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const Candidate a = AugmentCandidate(c, options, seed);
    EXPECT_GT(a.MaskArea(), 0);
    EXPECT_EQ(a.crop.size(), a.mask.size());
    EXPECT_EQ(a.points.size(), 1u);
    EXPECT_FALSE(a.camera.IsValid());
    const Candidate b = AugmentCandidate(c, options, seed);
    EXPECT_EQ(cv::norm(a.crop, b.crop, cv::NORM_INF), 0);
  }
  // The original is not touched.
  EXPECT_EQ(cv::countNonZero(c.mask), 40 * 30);
  options.max_rotation_deg = 200;
  EXPECT_THROW(options.Check(), Error);
}

TEST(AugmentTest, SquashNarrowsTheUprightCropAndLeavesTheOtherChanges) {
  Candidate c;
  c.crop = cv::Mat(40, 30, CV_8UC3, cv::Scalar(20, 100, 200));
  c.mask = cv::Mat(40, 30, CV_8UC1, cv::Scalar(255));
  AugmentOptions plain;
  plain.max_rotation_deg = 0;
  plain.max_scale = 1;
  plain.occlusion_probability = 0;
  plain.max_squash = 0;
  AugmentOptions squash = plain;
  squash.max_squash = 0.5;
  int narrower = 0;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    const Candidate a = AugmentCandidate(c, plain, seed);
    const Candidate b = AugmentCandidate(c, squash, seed);
    EXPECT_EQ(a.crop.size(), c.crop.size());
    // Only the width changes, by a factor in [0.5, 1].
    EXPECT_EQ(b.crop.rows, 40);
    EXPECT_GE(b.crop.cols, 15);
    EXPECT_LE(b.crop.cols, 30);
    EXPECT_EQ(b.mask.size(), b.crop.size());
    EXPECT_EQ(b.bbox.size(), b.crop.size());
    EXPECT_EQ(b.MaskArea(), b.crop.rows * b.crop.cols);
    if (b.crop.cols < 27) ++narrower;
    // The brightness drawn from the seed is the same with and without it.
    EXPECT_NEAR(cv::mean(a.crop)[2], cv::mean(b.crop)[2], 1.0);
  }
  EXPECT_GE(narrower, 5);
  // A one-pixel-wide view keeps a pixel.
  c.crop = cv::Mat(10, 1, CV_8UC3, cv::Scalar(20, 100, 200));
  c.mask = cv::Mat(10, 1, CV_8UC1, cv::Scalar(255));
  for (uint64_t seed = 0; seed < 5; ++seed)
    EXPECT_GT(AugmentCandidate(c, squash, seed).MaskArea(), 0);
  squash.max_squash = 0.95;
  EXPECT_THROW(squash.Check(), Error);
  squash.max_squash = -0.1;
  EXPECT_THROW(squash.Check(), Error);
}

TEST(AugmentTest, SquashCandidateNarrowsOnlyTheWidth) {
  Candidate c;
  c.crop = cv::Mat(40, 30, CV_8UC3, cv::Scalar(20, 100, 200));
  c.mask = cv::Mat(40, 30, CV_8UC1, cv::Scalar(255));
  c.crop_depth = cv::Mat(40, 30, CV_32F, cv::Scalar(1.0f));
  const Candidate s = SquashCandidate(c, 0.7);
  EXPECT_EQ(s.crop.size(), cv::Size(21, 40));
  EXPECT_EQ(s.mask.size(), s.crop.size());
  EXPECT_EQ(s.bbox.size(), s.crop.size());
  EXPECT_EQ(s.MaskArea(), 21 * 40);
  EXPECT_NEAR(cv::mean(s.crop)[2], 200, 0.5);
  // The registered depth no longer matches the crop.
  EXPECT_TRUE(s.crop_depth.empty());
  // The source is not touched.
  EXPECT_EQ(c.crop.cols, 30);
  EXPECT_EQ(SquashCandidate(c, 1.0).crop.size(), c.crop.size());
  EXPECT_THROW(SquashCandidate(c, 0.0), Error);
  EXPECT_THROW(SquashCandidate(c, 1.5), Error);
}

}  // namespace
}  // namespace objrec
