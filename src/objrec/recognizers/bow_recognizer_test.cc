#include "objrec/recognizers/bow_recognizer.h"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "objrec/core/error.h"
#include "objrec/features/image_rotation.h"
#include "objrec/recognizers/recognizer_test_util.h"
#include "objrec/synth/object_model.h"
#include "objrec/synth/render.h"

namespace objrec {
namespace {

// An image-only candidate of the object alone on the table, rendered from a
// random camera pose drawn from `seed`.
Candidate RenderedCandidate(const std::vector<ObjectModel>& catalog, int model,
                            uint64_t seed) {
  RenderOptions render;
  render.depth_noise = false;
  const RenderedScene scene =
      RenderTrainingView(catalog, model, seed, {}, render);
  const cv::Mat mask = LabelMask(scene.color_labels, kLabelFirstObject);
  Candidate c;
  c.bbox = cv::boundingRect(mask);
  c.crop = scene.frame.color(c.bbox).clone();
  c.mask = mask(c.bbox).clone();
  return c;
}

struct SyntheticSet {
  std::vector<View> train;
  std::vector<std::pair<Candidate, std::string>> test;
};

// 10 textured objects: one training view each, two new poses each to test.
const SyntheticSet& Synthetic() {
  static const SyntheticSet set = [] {
    CatalogOptions options;
    options.textured_fraction = 1.0;
    const std::vector<ObjectModel> catalog = MakeCatalog(10, 5, options);
    SyntheticSet s;
    for (int m = 0; m < 10; ++m) {
      View view;
      view.candidate = RenderedCandidate(catalog, m, 100 + m);
      view.label = catalog[m].label;
      view.source = "synthetic";
      s.train.push_back(view);
      for (uint64_t k : {1, 2})
        s.test.emplace_back(RenderedCandidate(catalog, m, 1000 * k + m),
                            catalog[m].label);
    }
    return s;
  }();
  return set;
}

int CountCorrect(const Recognizer& recognizer) {
  int correct = 0;
  for (const auto& [candidate, label] : Synthetic().test) {
    const Scores scores = recognizer.Score(candidate);
    correct += recognizer.Labels().Label(scores.Ranking().front()) == label;
  }
  return correct;
}

BowOptions SmallOptions() { return BowOptions(); }

// Training runs on two threads.
TrainingContext TwoThreads() {
  static ThreadPool pool(2);
  return {&pool, 1};
}

TEST(BowRecognizerTest, FusedNamesNewPosesFromOneViewEach) {
  FusedRecognizer fused(SmallOptions());
  fused.Train(Synthetic().train, TwoThreads());
  ASSERT_EQ(fused.Labels().size(), 10);
  const int correct = CountCorrect(fused);
  std::printf("fused radial: %d / 20 correct\n", correct);
  // 10 objects, 2 new poses each: at least 9 of 10 per pose on average.
  EXPECT_GE(correct, 18);
}

TEST(BowRecognizerTest, NbnnAndSoftAssignmentNameNewPoses) {
  BowOptions nbnn = SmallOptions();
  nbnn.classifier = BowClassifier::kNbnn;
  BowRecognizer a(nbnn);
  a.Train(Synthetic().train, TwoThreads());
  const int nbnn_correct = CountCorrect(a);
  BowOptions soft = SmallOptions();
  soft.soft_words = 4;
  soft.root_sift = true;
  BowRecognizer b(soft);
  b.Train(Synthetic().train, TwoThreads());
  const int soft_correct = CountCorrect(b);
  std::printf("gray radial nbnn: %d / 20, soft + RootSIFT: %d / 20\n",
              nbnn_correct, soft_correct);
  // Grey gradients only, on colour-textured objects (chance: 2 of 20).
  EXPECT_GE(nbnn_correct, 15);
  EXPECT_GE(soft_correct, 15);
  // Soft assignment spreads the votes: the model differs from hard
  // assignment, and NBNN scores are <= 0 only for never-seen objects.
  BowOptions hard = soft;
  hard.soft_words = 1;
  BowRecognizer c(hard);
  c.Train(Synthetic().train, TwoThreads());
  EXPECT_NE(c.Score(Synthetic().test[0].first).values,
            b.Score(Synthetic().test[0].first).values);
  for (double v : a.Score(Synthetic().test[0].first).values) EXPECT_GE(v, 0);
}

std::vector<Candidate> TestCandidates(size_t n) {
  std::vector<Candidate> candidates;
  for (size_t i = 0; i < n && i < Synthetic().test.size(); ++i)
    candidates.push_back(Synthetic().test[i].first);
  return candidates;
}

TEST(BowRecognizerTest, SaveLoadRoundTripsExactly) {
  for (const std::string kind : {"bow", "bow_fused"}) {
    BowOptions options = SmallOptions();
    options.descriptor = DescriptorType::kOpponent;
    options.rings = 2;
    options.grid.size_reference = SizeReference::kMoments;
    options.mask_background = true;
    std::unique_ptr<Recognizer> a, b;
    if (kind == "bow") {
      a = std::make_unique<BowRecognizer>(options);
      b = std::make_unique<BowRecognizer>();
    } else {
      a = std::make_unique<FusedRecognizer>(options);
      b = std::make_unique<FusedRecognizer>();
    }
    a->Train(Synthetic().train);
    SCOPED_TRACE(kind);
    test::ExpectSaveLoadRoundTrip(*a, *b, TestCandidates(4));
  }
  // NBNN and soft-assignment models too; Load() restores their options.
  for (const bool use_nbnn : {true, false}) {
    BowOptions options = SmallOptions();
    if (use_nbnn) {
      options.classifier = BowClassifier::kNbnn;
    } else {
      options.soft_words = 3;
      options.soft_sigma = 0.5;
    }
    options.root_sift = true;
    BowRecognizer a(options), b;
    a.Train(Synthetic().train, TwoThreads());
    SCOPED_TRACE(use_nbnn ? "nbnn" : "soft");
    test::ExpectSaveLoadRoundTrip(a, b, TestCandidates(4));
    b.Load(a.Save());
    EXPECT_EQ(b.options().classifier, options.classifier);
    EXPECT_EQ(b.options().soft_words, options.soft_words);
    EXPECT_TRUE(b.options().root_sift);
  }
  BowRecognizer bow;
  FusedRecognizer fused;
  fused.Train(Synthetic().train, TwoThreads());
  EXPECT_THROW(bow.Load(fused.Save()), Error);
  EXPECT_THROW(bow.Score(Synthetic().test[0].first), Error);
}

// Offset of the header (rows, cols, type) of the first CV_32FC1 matrix with
// `cols` columns in a saved blob, or -1.
long FindMatHeader(const std::vector<uint8_t>& blob, int32_t cols) {
  for (size_t at = 0; at + 12 <= blob.size(); ++at) {
    int32_t header[3];
    std::memcpy(header, blob.data() + at, sizeof(header));
    if (header[0] > 0 && header[1] == cols && header[2] == CV_32FC1)
      return static_cast<long>(at);
  }
  return -1;
}

// A blob whose descriptor matrix (the SVM's vocabulary, the NBNN database)
// has the right bytes but another element type or width is rejected with
// objrec::Error, not a cv::Exception from FLANN (found by fuzz_load_bow),
// and the loaded model stays.
TEST(BowRecognizerTest, LoadRejectsDescriptorMatricesOfTheWrongShape) {
  for (const bool use_nbnn : {true, false}) {
    SCOPED_TRACE(use_nbnn ? "nbnn" : "svm");
    BowOptions options = SmallOptions();
    if (use_nbnn) options.classifier = BowClassifier::kNbnn;
    BowRecognizer bow(options);
    bow.Train(Synthetic().train, TwoThreads());
    const std::vector<uint8_t> blob = bow.Save();
    const long at = FindMatHeader(blob, 128);
    ASSERT_GE(at, 0);
    int32_t rows;
    std::memcpy(&rows, blob.data() + at, sizeof(rows));
    const Scores before = bow.Score(Synthetic().test[0].first);
    // Same bytes: rows x 64 doubles, rows x 512 bytes, 2 x rows x 64 floats.
    for (const std::array<int32_t, 3>& header :
         {std::array<int32_t, 3>{rows, 64, CV_64FC1},
          std::array<int32_t, 3>{rows, 512, CV_8UC1},
          std::array<int32_t, 3>{rows, 64, CV_32FC2},
          std::array<int32_t, 3>{2 * rows, 64, CV_32FC1}}) {
      std::vector<uint8_t> corrupt = blob;
      std::memcpy(corrupt.data() + at, header.data(), sizeof(int32_t) * 3);
      EXPECT_THROW(bow.Load(corrupt), Error) << header[1] << " " << header[2];
    }
    EXPECT_EQ(bow.Score(Synthetic().test[0].first).values, before.values);
  }
}

TEST(BowRecognizerTest, ScoreIsThreadSafeAndDeterministic) {
  for (const BowClassifier classifier :
       {BowClassifier::kSvm, BowClassifier::kNbnn}) {
    BowOptions options = SmallOptions();
    options.orientation = KeypointOrientation::kLocal;
    options.classifier = classifier;
    BowRecognizer bow(options);
    bow.Train(Synthetic().train, TwoThreads());
    test::ExpectThreadSafeScores(bow, TestCandidates(20));
    // Retraining with the same options and seed on one thread gives the
    // same model as on two; another seed another one.
    BowRecognizer again(options);
    again.Train(Synthetic().train);
    EXPECT_EQ(again.Save(), bow.Save());
    BowRecognizer reseeded(options);
    reseeded.Train(Synthetic().train, {nullptr, 2});
    EXPECT_NE(reseeded.Save(), bow.Save());
  }
}

// Two views of each of the 10 objects: the training view and a new pose.
std::vector<View> TwoViewsEach() {
  std::vector<View> views = Synthetic().train;
  for (size_t i = 0; i < Synthetic().test.size(); i += 2) {
    View view;
    view.candidate = Synthetic().test[i].first;
    view.label = Synthetic().test[i].second;
    view.source = "synthetic pose";
    views.push_back(view);
  }
  return views;
}

TEST(BowRecognizerTest, OutOfFoldEqualsTrainingEachFoldFromScratch) {
  // Features are extracted once for all folds; the models must be the ones
  // that training each fold on its own gives.
  for (const BowClassifier classifier :
       {BowClassifier::kSvm, BowClassifier::kNbnn}) {
    BowOptions options = SmallOptions();
    options.classifier = classifier;
    options.vocabulary.num_words = 60;
    BowRecognizer bow(options);
    std::vector<View> views = TwoViewsEach();
    FoldPlan plan = test::RoundRobinPlan(views.size(), 2);
    // Fold 0 holds each object's first view, fold 1 its second: every fold
    // model knows all 10 objects.
    for (size_t i = 0; i < views.size(); ++i) plan.fold[i] = i < 10 ? 0 : 1;
    // A rotated copy of view 0, scored only; an empty mask, scored only.
    View rotated = views[0];
    rotated.candidate = RotateCandidate(views[0].candidate, 90);
    views.push_back(rotated);
    View empty = views[1];
    // (A new Mat: assigning Mat::zeros() would write into the shared one.)
    empty.candidate.mask =
        cv::Mat(views[1].candidate.mask.size(), CV_8UC1, cv::Scalar(0));
    views.push_back(empty);
    plan.fold.insert(plan.fold.end(), {1, 1});
    plan.train.insert(plan.train.end(), {false, false});
    SCOPED_TRACE(classifier == BowClassifier::kSvm ? "svm" : "nbnn");
    test::ExpectOutOfFoldContract(bow, views, plan, TwoThreads());
  }
  FusedRecognizer fused(SmallOptions());
  test::ExpectOutOfFoldContract(fused, TwoViewsEach(),
                                test::RoundRobinPlan(20, 2), TwoThreads());
}

TEST(BowRecognizerTest, AddLearnsNewObjectsWithTheOldVocabulary) {
  for (const BowClassifier classifier :
       {BowClassifier::kSvm, BowClassifier::kNbnn}) {
    BowOptions options = SmallOptions();
    options.classifier = classifier;
    FusedRecognizer whole(options), grown(options);
    const std::vector<View>& train = Synthetic().train;
    whole.Train(train, TwoThreads());
    grown.Train({train.begin(), train.begin() + 7}, TwoThreads());
    ASSERT_EQ(grown.Labels().size(), 7);
    ASSERT_TRUE(grown.Add({train.begin() + 7, train.end()}, TwoThreads()));
    EXPECT_EQ(grown.Labels(), whole.Labels());
    // The grown model names new poses about as well as the whole one, and
    // survives Save/Load (with its training histograms) and another Add.
    const int correct = CountCorrect(grown);
    std::printf("%s: grown by Add %d / 20, trained at once %d / 20\n",
                classifier == BowClassifier::kSvm ? "svm" : "nbnn", correct,
                CountCorrect(whole));
    EXPECT_GE(correct, 17);
    FusedRecognizer loaded;
    loaded.Load(grown.Save());
    test::ExpectSameScores(test::ScoreAll(loaded, TestCandidates(6)),
                           test::ScoreAll(grown, TestCandidates(6)));
    View again = train[0];
    again.label = "zz_copy_of_" + train[0].label;
    ASSERT_TRUE(loaded.Add({again}));
    EXPECT_EQ(loaded.Labels().size(), 11);
  }
}

TEST(BowRecognizerTest, CannotScoreEmptyMask) {
  FusedRecognizer fused(SmallOptions());
  fused.Train(Synthetic().train, TwoThreads());
  Candidate empty;
  empty.crop = cv::Mat(20, 20, CV_8UC3, cv::Scalar::all(90));
  empty.mask = cv::Mat(20, 20, CV_8UC1, cv::Scalar(0));
  EXPECT_FALSE(fused.Score(empty).AnyValid());
}

TEST(BowRecognizerTest, RegistryParsesOptions) {
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  auto r = registry.Create("bow:descriptor=hsv,orientation=local,words=50");
  auto* bow = dynamic_cast<BowRecognizer*>(r.get());
  ASSERT_NE(bow, nullptr);
  EXPECT_EQ(bow->options().descriptor, DescriptorType::kHsv);
  EXPECT_EQ(bow->options().orientation, KeypointOrientation::kLocal);
  EXPECT_EQ(bow->options().vocabulary.num_words, 50);
  EXPECT_FALSE(bow->options().mask_background);
  auto masked =
      registry.Create("bow:mask_background=true,size_reference=moments");
  EXPECT_TRUE(
      dynamic_cast<BowRecognizer*>(masked.get())->options().mask_background);
  EXPECT_EQ(
      dynamic_cast<BowRecognizer*>(masked.get())->options().grid.size_reference,
      SizeReference::kMoments);
  EXPECT_EQ(registry.Create("bow_fused")->Name(), "bow_fused");
  EXPECT_THROW(registry.Create("fused"), Error);
  EXPECT_THROW(registry.Create("bow:descriptor=rgb"), Error);
  EXPECT_THROW(registry.Create("bow:orientation=up"), Error);
  EXPECT_THROW(registry.Create("bow_fused:descriptor=gray"), Error);
  EXPECT_THROW(registry.Create("bow:seed=3"), Error);  // The context seeds.
  EXPECT_THROW(registry.Create("bow:rings=0"), Error);
  auto nbnn = registry.Create(
      "bow:classifier=nbnn,nbnn_neighbors=5,soft_words=3,soft_sigma=2,"
      "root_sift=true");
  const BowOptions& o = dynamic_cast<BowRecognizer*>(nbnn.get())->options();
  EXPECT_EQ(o.classifier, BowClassifier::kNbnn);
  EXPECT_EQ(o.nbnn_neighbors, 5);
  EXPECT_EQ(o.soft_words, 3);
  EXPECT_EQ(o.soft_sigma, 2.0);
  EXPECT_TRUE(o.root_sift);
  EXPECT_THROW(registry.Create("bow:classifier=knn"), Error);
  EXPECT_THROW(registry.Create("bow:soft_words=0"), Error);
  EXPECT_THROW(registry.Create("bow:nbnn_neighbors=0"), Error);
}

TEST(BowRecognizerTest, RegistryParsesGridSizes) {
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  auto r = registry.Create("bow:num_sizes=2,size_divisor=32,size_factor=3");
  const BowOptions& o = dynamic_cast<BowRecognizer*>(r.get())->options();
  EXPECT_EQ(o.grid.num_sizes, 2);
  EXPECT_EQ(o.grid.size_divisor, 32.0);
  EXPECT_EQ(o.grid.size_factor, 3.0);
  EXPECT_THROW(registry.Create("bow:num_sizes=0"), Error);
  EXPECT_THROW(registry.Create("bow:num_sizes=17"), Error);
  EXPECT_THROW(registry.Create("bow_fused:size_divisor=0"), Error);
  EXPECT_THROW(registry.Create("bow:size_factor=0.5"), Error);

  // Fewer sizes: the same grid locations (location-major) with the largest
  // sizes left out.
  const Candidate& view = Synthetic().train[0].candidate;
  BowOptions four, two;
  two.grid.num_sizes = 2;
  const std::vector<cv::KeyPoint> all = BowKeypoints(view, four);
  const std::vector<cv::KeyPoint> fewer = BowKeypoints(view, two);
  ASSERT_FALSE(fewer.empty());
  ASSERT_EQ(all.size(), 2 * fewer.size());
  for (size_t i = 0; i < fewer.size(); ++i) {
    const cv::KeyPoint& same = all[(i / 2) * 4 + i % 2];
    EXPECT_EQ(fewer[i].pt, same.pt);
    EXPECT_FLOAT_EQ(fewer[i].size, same.size);
  }
}

TEST(BowRecognizerTest, StandardizeScores) {
  const std::vector<double> z = StandardizeScores({1, 2, 3});
  EXPECT_NEAR(z[0], -std::sqrt(1.5), 1e-12);
  EXPECT_NEAR(z[1], 0.0, 1e-12);
  EXPECT_NEAR(z[2], std::sqrt(1.5), 1e-12);
  EXPECT_EQ(StandardizeScores({4, 4}), (std::vector<double>{0, 0}));
}

}  // namespace
}  // namespace objrec
