#include "objrec/pipeline/recognition.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>

#include "objrec/core/error.h"
#include "objrec/io/frame_io.h"
#include "objrec/segmentation/segmenter.h"
#include "objrec/synth/object_model.h"
#include "objrec/synth/render.h"
#include "objrec/synth/scene.h"

namespace objrec {
namespace {

namespace fs = std::filesystem;

std::string FreshDir(const std::string& name) {
  const std::string dir =
      std::string(OBJREC_TEST_TMP_DIR) + "/recognition_" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Two colours times two shapes: colour alone and shape alone each confuse
// two objects.
std::vector<ObjectModel> Catalog() {
  const cv::Vec3b red(40, 40, 200), blue(190, 90, 30);
  return {MakeBox("red_box", Eigen::Vector3d(0.12, 0.09, 0.10), red),
          MakeCylinder("red_can", 0.07, 0.15, red),
          MakeBox("blue_box", Eigen::Vector3d(0.12, 0.09, 0.10), blue),
          MakeCylinder("blue_can", 0.07, 0.15, blue)};
}

// The object alone on the table from the pose of `seed`, segmented: a view
// with depth and points.
View SegmentedView(const std::vector<ObjectModel>& catalog, int model,
                   uint64_t seed) {
  const RenderedScene scene = RenderTrainingView(catalog, model, seed);
  std::vector<Candidate> candidates =
      Segmenter(SegmentationOptions()).Segment(scene.frame).candidates;
  EXPECT_FALSE(candidates.empty()) << catalog[model].label << " " << seed;
  View view;
  if (candidates.empty()) return view;
  view.candidate = std::move(candidates[0]);
  view.label = catalog[model].label;
  view.source = "seed " + std::to_string(seed);
  return view;
}

RecognitionTrainingOptions FastOptions() {
  RecognitionTrainingOptions options;
  options.recognizers = {"hs_histogram", "silhouette", "shape"};
  return options;
}

class RecognitionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    catalog_ = new std::vector<ObjectModel>(Catalog());
    train_ = new std::vector<View>();
    test_ = new std::vector<View>();
    for (int k = 0; k < 4; ++k) {
      for (uint64_t s = 1; s <= 4; ++s)
        train_->push_back(SegmentedView(*catalog_, k, 100 * k + s));
      for (uint64_t s = 11; s <= 13; ++s)
        test_->push_back(SegmentedView(*catalog_, k, 100 * k + s));
    }
  }
  static void TearDownTestSuite() {
    delete catalog_;
    delete train_;
    delete test_;
  }
  static std::vector<Candidate> TestCandidates() {
    std::vector<Candidate> candidates;
    for (const View& v : *test_) candidates.push_back(v.candidate);
    return candidates;
  }

  static std::vector<ObjectModel>* catalog_;
  static std::vector<View>* train_;
  static std::vector<View>* test_;
};

std::vector<ObjectModel>* RecognitionTest::catalog_ = nullptr;
std::vector<View>* RecognitionTest::train_ = nullptr;
std::vector<View>* RecognitionTest::test_ = nullptr;

TEST_F(RecognitionTest, WithoutNamedRecognizersGreyViewsAlsoGetGreyNbnn) {
  ThreadPool pool(2);
  // New pixels: the copies share their crops' with the fixture's views.
  const auto grey_copy = [](const cv::Mat& crop) {
    cv::Mat g, out;
    cv::cvtColor(crop, g, cv::COLOR_BGR2GRAY);
    cv::cvtColor(g, out, cv::COLOR_GRAY2BGR);
    return out;
  };
  std::vector<View> grey = *train_;
  for (View& view : grey) view.candidate.crop = grey_copy(view.candidate.crop);
  const RecognitionTrainingOptions defaults;
  ASSERT_TRUE(defaults.recognizers.empty());
  EXPECT_EQ(DefaultRecognizerSpecsFor(*train_), DefaultRecognizerSpecs());
  // The synthetic views have depth and points: every recognizer learns.
  const RecognitionModel model = RecognitionModel::Train(
      grey, defaults, DefaultRecognizerRegistry(), {&pool, 1});
  EXPECT_EQ(model.specs(), GreyRecognizerSpecs());
  // Red and blue are about the same grey here, but boxes and cans differ:
  // the grey model tells the shapes of new grey views apart.
  std::vector<Candidate> candidates = TestCandidates();
  for (Candidate& c : candidates) c.crop = grey_copy(c.crop);
  const std::vector<CandidateResult> results =
      Recognition(model, {}).RecognizeCandidates(candidates, &pool);
  ASSERT_EQ(results.size(), test_->size());
  int right_shape = 0;
  for (size_t i = 0; i < results.size(); ++i) {
    EXPECT_EQ(results[i].recognizers.size(), GreyRecognizerSpecs().size());
    const std::string& truth = (*test_)[i].label;
    const std::string named = results[i].label.value_or("");
    right_shape += named.size() > 4 && named.substr(named.size() - 4) ==
                                           truth.substr(truth.size() - 4);
  }
  EXPECT_GE(right_shape, 11) << right_shape << " of " << results.size();
}

TEST_F(RecognitionTest, NamesNewViewsOfEveryObject) {
  ThreadPool pool(2);
  const RecognitionModel model = RecognitionModel::Train(
      *train_, FastOptions(), DefaultRecognizerRegistry(), {&pool, 1});
  EXPECT_EQ(model.specs(), FastOptions().recognizers);
  EXPECT_EQ(model.labels().size(), 4u);
  const Recognition recognition(model, {});
  const std::vector<CandidateResult> results =
      recognition.RecognizeCandidates(TestCandidates(), &pool);
  ASSERT_EQ(results.size(), test_->size());
  int right = 0;
  for (size_t i = 0; i < results.size(); ++i) {
    const CandidateResult& r = results[i];
    right += r.label == (*test_)[i].label;
    ASSERT_EQ(r.recognizers.size(), 3u);
    EXPECT_EQ(r.recognizers[2].recognizer, "shape");
    EXPECT_EQ(r.recognizers[2].status, "ok");
    ASSERT_TRUE(r.centroid_m.has_value());
    EXPECT_GT(r.centroid_m->z(), 0.2);
    ASSERT_FALSE(r.ranking.empty());
    EXPECT_LE(r.ranking.size(), 4u);
    for (size_t k = 1; k < r.ranking.size(); ++k)
      EXPECT_GE(r.ranking[k - 1].confidence, r.ranking[k].confidence);
  }
  // 12 new views of objects that only colour and shape together tell apart.
  EXPECT_GE(right, 11) << right << " of " << results.size();
}

TEST_F(RecognitionTest, StoredModelsAnswerExactlyLikeFreshOnes) {
  ThreadPool pool(2);
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  const RecognitionModel fresh =
      RecognitionModel::Train(*train_, FastOptions(), registry, {&pool, 3});
  const auto parts = fresh.Save();
  EXPECT_EQ(parts.size(), 4u);
  EXPECT_TRUE(parts.count("fusion"));
  EXPECT_TRUE(parts.count("recognizer:shape"));
  const RecognitionModel stored = RecognitionModel::Load(parts, registry);
  EXPECT_EQ(stored.Save(), parts);
  const auto a = Recognition(fresh, {}).RecognizeCandidates(TestCandidates());
  const auto b = Recognition(stored, {}).RecognizeCandidates(TestCandidates());
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].label, b[i].label);
    EXPECT_EQ(a[i].confidence, b[i].confidence);
    ASSERT_EQ(a[i].ranking.size(), b[i].ranking.size());
    for (size_t k = 0; k < a[i].ranking.size(); ++k)
      EXPECT_EQ(a[i].ranking[k].confidence, b[i].ranking[k].confidence);
  }
}

TEST_F(RecognitionTest, TheSameSeedGivesTheSameModelWithAnyThreads) {
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  ThreadPool one(1), two(2);
  const auto serial =
      RecognitionModel::Train(*train_, FastOptions(), registry, {nullptr, 9});
  const auto parallel =
      RecognitionModel::Train(*train_, FastOptions(), registry, {&two, 9});
  const auto single =
      RecognitionModel::Train(*train_, FastOptions(), registry, {&one, 9});
  EXPECT_EQ(serial.Save(), parallel.Save());
  EXPECT_EQ(serial.Save(), single.Save());
}

// A gallery holds its objects in the order they were taught; eval reads them
// sorted by name. The model must not depend on that order (it did: the
// COIL-100 gallery and eval fusion disagreed by 2 of 1970 views).
TEST_F(RecognitionTest, TheOrderOfTheObjectsDoesNotChangeTheModel) {
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  std::vector<View> reversed;
  for (int k = 3; k >= 0; --k)
    for (const View& v : *train_)
      if (v.label == (*catalog_)[k].label) reversed.push_back(v);
  ASSERT_EQ(reversed.size(), train_->size());
  ASSERT_NE(reversed.front().label, train_->front().label);
  const auto in_order =
      RecognitionModel::Train(*train_, FastOptions(), registry, {nullptr, 4});
  const auto backwards =
      RecognitionModel::Train(reversed, FastOptions(), registry, {nullptr, 4});
  EXPECT_EQ(in_order.Save(), backwards.Save());
}

TEST_F(RecognitionTest, ProgressIsReportedPerStage) {
  std::vector<std::string> stages;
  std::mutex mutex;
  TrainingContext context(nullptr, 1,
                          [&](const std::string& stage, int done, int total) {
                            std::lock_guard<std::mutex> lock(mutex);
                            EXPECT_LE(done, total);
                            stages.push_back(stage);
                          });
  RecognitionModel::Train(*train_, FastOptions(), DefaultRecognizerRegistry(),
                          context);
  ASSERT_FALSE(stages.empty());
  EXPECT_EQ(stages.front(), "training hs_histogram");
  EXPECT_EQ(stages.back(), "training the fusion");
}

TEST_F(RecognitionTest, AddLearnsANewObjectWithoutRetrainingTheFusion) {
  ThreadPool pool(2);
  std::vector<View> first, added;
  for (const View& v : *train_)
    (v.label == "blue_can" ? added : first).push_back(v);
  RecognitionModel model = RecognitionModel::Train(
      first, FastOptions(), DefaultRecognizerRegistry(), {&pool, 1});
  EXPECT_EQ(model.labels().size(), 3u);
  ASSERT_TRUE(model.fusion().GalleryIndependent());
  const std::vector<uint8_t> fusion_before = model.Save().at("fusion");
  // The other objects' answers before the new one is learned.
  std::vector<std::optional<std::string>> before;
  {
    const Recognition recognition(model, {});
    for (const View& v : *test_)
      if (v.label != "blue_can")
        before.push_back(
            recognition.RecognizeCandidates({v.candidate})[0].label);
  }
  ASSERT_TRUE(model.Add(added, *train_, FastOptions().stacking.turned_views,
                        {&pool, 1}));
  EXPECT_EQ(model.labels().size(), 4u);
  EXPECT_EQ(model.Save().at("fusion"), fusion_before);
  const Recognition recognition(model, {});
  int right = 0, total = 0, unchanged = 0;
  size_t other = 0;
  for (const View& v : *test_) {
    const std::optional<std::string> answer =
        recognition.RecognizeCandidates({v.candidate})[0].label;
    if (v.label != "blue_can") {
      unchanged += answer == before[other++];
      continue;
    }
    ++total;
    right += answer == v.label;
  }
  EXPECT_GE(right, total - 1);
  // Learning one object leaves the others' answers as they were (their
  // recognizers' models only gain the new object's entries).
  EXPECT_GE(unchanged, static_cast<int>(before.size()) - 1);

  // A fusion with per-object rank features is tied to its objects.
  RecognitionTrainingOptions rank = FastOptions();
  rank.fusion.features = FusionFeatures::kRank;
  RecognitionModel tied = RecognitionModel::Train(
      first, rank, DefaultRecognizerRegistry(), {&pool, 1});
  const auto parts = tied.Save();
  EXPECT_FALSE(tied.Add(added, *train_, FastOptions().stacking.turned_views,
                        {&pool, 1}));
  EXPECT_EQ(tied.Save(), parts);  // Unchanged.
}

// A fusion learned elsewhere (RecognitionTrainingOptions::fusion_model):
// the recognizers are trained without out-of-fold scoring, yet equal the
// final models of a normal training with the same seed, and the fusion is
// the given one, byte for byte.
TEST_F(RecognitionTest, AGivenFusionIsUsedAsItIs) {
  ThreadPool pool(2);
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  const RecognitionModel own =
      RecognitionModel::Train(*train_, FastOptions(), registry, {&pool, 6});
  RecognitionTrainingOptions options = FastOptions();
  options.fusion_model = own.fusion().Save();
  const RecognitionModel given =
      RecognitionModel::Train(*train_, options, registry, {&pool, 6});
  EXPECT_EQ(given.Save(), own.Save());
  EXPECT_EQ(given.specs(), own.specs());
  EXPECT_EQ(given.labels(), own.labels());

  // A fusion of other objects: only the recognizers learn this gallery.
  std::vector<View> others;
  for (const View& v : *train_)
    if (v.label != "red_box") others.push_back(v);
  const RecognitionModel lent =
      RecognitionModel::Train(others, options, registry, {&pool, 6});
  EXPECT_EQ(lent.labels().size(), 3u);
  EXPECT_EQ(lent.Save().at("fusion"), own.Save().at("fusion"));

  // Refused: a fusion tied to its objects, one of other recognizers, and a
  // corrupt blob.
  RecognitionTrainingOptions rank = FastOptions();
  rank.fusion.features = FusionFeatures::kRank;
  options.fusion_model =
      RecognitionModel::Train(*train_, rank, registry, {&pool, 6})
          .fusion()
          .Save();
  EXPECT_THROW(RecognitionModel::Train(*train_, options, registry, {&pool, 6}),
               Error);
  RecognitionTrainingOptions two = FastOptions();
  two.recognizers = {"hs_histogram", "silhouette"};
  options.fusion_model =
      RecognitionModel::Train(*train_, two, registry, {&pool, 6})
          .fusion()
          .Save();
  try {
    RecognitionModel::Train(*train_, options, registry, {&pool, 6});
    ADD_FAILURE() << "a fusion of other recognizers was taken";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "fuses hs_histogram, silhouette; these views train "
                  "hs_histogram, silhouette, shape"),
              std::string::npos)
        << e.what();
  }
  options.fusion_model = own.fusion().Save();
  options.fusion_model->resize(options.fusion_model->size() / 2);
  EXPECT_THROW(RecognitionModel::Train(*train_, options, registry, {&pool, 6}),
               Error);
}

TEST_F(RecognitionTest, LoadRefusesPartsThatDoNotFit) {
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  RecognitionTrainingOptions rank = FastOptions();
  rank.fusion.features = FusionFeatures::kRank;
  const RecognitionModel model =
      RecognitionModel::Train(*train_, rank, registry, {nullptr, 1});
  auto no_fusion = model.Save();
  no_fusion.erase("fusion");
  EXPECT_THROW(RecognitionModel::Load(no_fusion, registry), Error);
  auto no_shape = model.Save();
  no_shape.erase("recognizer:shape");
  EXPECT_THROW(RecognitionModel::Load(no_shape, registry), Error);
  auto corrupt = model.Save();
  corrupt["fusion"].resize(corrupt["fusion"].size() / 2);
  EXPECT_THROW(RecognitionModel::Load(corrupt, registry), Error);
  // Recognizers of three objects under a fusion of four.
  std::vector<View> three;
  for (const View& v : *train_)
    if (v.label != "blue_can") three.push_back(v);
  auto mixed = model.Save();
  const auto other =
      RecognitionModel::Train(three, rank, registry, {nullptr, 1}).Save();
  mixed["recognizer:hs_histogram"] = other.at("recognizer:hs_histogram");
  mixed["recognizer:silhouette"] = other.at("recognizer:silhouette");
  mixed["recognizer:shape"] = other.at("recognizer:shape");
  try {
    RecognitionModel::Load(mixed, registry);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("other objects"), std::string::npos)
        << e.what();
  }
}

TEST_F(RecognitionTest, ScenesBadInputsAndEmptyTables) {
  const std::string dir = FreshDir("inputs");
  ThreadPool pool(2);
  const RecognitionModel model = RecognitionModel::Train(
      *train_, FastOptions(), DefaultRecognizerRegistry(), {&pool, 1});
  const Recognition recognition(model, {});

  SceneOptions scene_options;
  scene_options.min_gap_m = 0.08;
  const SceneSpec spec = RandomScene(*catalog_, 3, 21, scene_options);
  WriteFrameFolder(Render(spec, *catalog_).frame, dir + "/scene");
  SceneSpec empty = spec;
  empty.objects.clear();
  WriteFrameFolder(Render(empty, *catalog_).frame, dir + "/table");

  const std::vector<InputResult> results = recognition.RecognizeAll(
      {dir + "/scene", dir + "/missing", dir + "/table"}, &pool);
  ASSERT_EQ(results.size(), 3u);
  EXPECT_EQ(results[0].status, "ok");
  EXPECT_TRUE(results[0].is_scene);
  ASSERT_EQ(results[0].candidates.size(), 3u);
  std::set<std::string> truth, named;
  for (const PlacedObject& o : spec.objects)
    truth.insert((*catalog_)[o.model].label);
  for (const CandidateResult& c : results[0].candidates)
    if (c.label) named.insert(*c.label);
  EXPECT_EQ(named, truth);
  EXPECT_EQ(results[1].status, "error");
  EXPECT_NE(results[1].error.find("missing"), std::string::npos);
  EXPECT_TRUE(results[1].candidates.empty());
  // A table without objects is an answer, not an error.
  EXPECT_EQ(results[2].status, "ok");
  EXPECT_TRUE(results[2].candidates.empty());

  RecognitionOptions bad;
  bad.threshold = 1.5;
  EXPECT_THROW(Recognition(model, bad), Error);
  const RecognitionModel untrained;
  EXPECT_THROW(Recognition(untrained, {}), Error);
}

TEST_F(RecognitionTest, TheThresholdRejects) {
  const RecognitionModel model = RecognitionModel::Train(
      *train_, FastOptions(), DefaultRecognizerRegistry(), {nullptr, 1});
  RecognitionOptions strict;
  strict.threshold = 1.0;
  const auto results =
      Recognition(model, strict).RecognizeCandidates(TestCandidates());
  for (const CandidateResult& r : results) {
    EXPECT_FALSE(r.label.has_value());
    // The ranking stays, for the record.
    EXPECT_FALSE(r.ranking.empty());
  }
}

}  // namespace
}  // namespace objrec
