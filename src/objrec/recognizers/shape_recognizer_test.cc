#include "objrec/recognizers/shape_recognizer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <map>

#include "objrec/core/blob.h"
#include "objrec/core/error.h"
#include "objrec/io/frame_io.h"
#include "objrec/recognizers/recognizer_test_util.h"
#include "objrec/recognizers/registry.h"
#include "objrec/segmentation/segmenter.h"
#include "objrec/synth/object_model.h"
#include "objrec/synth/render.h"
#include "objrec/synth/scene.h"

namespace objrec {
namespace {

// Three objects of one colour and similar size: only their shape differs.
std::vector<ObjectModel> ThreeShapes() {
  const cv::Vec3b color(60, 120, 200);
  return {MakeBox("box", Eigen::Vector3d(0.10, 0.08, 0.12), color),
          MakeCylinder("cylinder", 0.09, 0.12, color),
          MakeSphere("sphere", 0.11, color)};
}

// The segmented candidates of a rendered scene that cover one object each
// (at least 80 % of a candidate's depth pixels show that object), with that
// object's model label.
std::vector<View> LabelledCandidates(const RenderedScene& scene,
                                     const std::vector<ObjectModel>& catalog,
                                     const std::string& source) {
  const SegmentationResult result = Segmenter().Segment(scene.frame);
  std::vector<View> views;
  for (const Candidate& candidate : result.candidates) {
    std::map<int, int> votes;
    int total = 0;
    for (int v = 0; v < result.labels.rows; ++v)
      for (int u = 0; u < result.labels.cols; ++u) {
        if (result.labels.at<int>(v, u) != candidate.id + 1) continue;
        ++votes[scene.frame.labels.at<int>(v, u)];
        ++total;
      }
    for (const auto& [label_value, count] : votes) {
      if (label_value < kLabelFirstObject || count < 0.8 * total) continue;
      const int object = label_value - kLabelFirstObject;
      View view;
      view.candidate = candidate;
      view.label = catalog[scene.objects[object].model].label;
      view.source = source;
      view.view_name = std::to_string(candidate.id);
      views.push_back(std::move(view));
    }
  }
  return views;
}

struct SyntheticData {
  std::vector<View> train;
  std::vector<View> test;
  int test_scene_objects = 0;  // Objects placed in the test scenes.
};

// Training: 4 views of each object alone (seeds 1-4). Test: 10 other views
// of each object alone (seeds 101-110) and 10 random scenes with all three
// objects (seeds 1-10): 60 objects in all.
const SyntheticData& Synthetic() {
  static const SyntheticData data = [] {
    const auto catalog = ThreeShapes();
    SyntheticData out;
    for (int model = 0; model < 3; ++model) {
      for (uint64_t seed = 1; seed <= 4; ++seed) {
        auto views =
            LabelledCandidates(RenderTrainingView(catalog, model, seed),
                               catalog, "train" + std::to_string(seed));
        EXPECT_EQ(views.size(), 1u) << "model " << model << " seed " << seed;
        for (auto& v : views) out.train.push_back(std::move(v));
      }
      for (uint64_t seed = 101; seed <= 110; ++seed) {
        for (auto& v :
             LabelledCandidates(RenderTrainingView(catalog, model, seed),
                                catalog, "view" + std::to_string(seed)))
          out.test.push_back(std::move(v));
        ++out.test_scene_objects;
      }
    }
    SceneOptions scene_options;
    scene_options.min_gap_m = 0.06;
    for (uint64_t seed = 1; seed <= 10; ++seed) {
      const SceneSpec spec = RandomScene(catalog, 3, seed, scene_options);
      for (auto& v : LabelledCandidates(Render(spec, catalog), catalog,
                                        "scene" + std::to_string(seed)))
        out.test.push_back(std::move(v));
      out.test_scene_objects += 3;
    }
    return out;
  }();
  return data;
}

class ShapeSeparationTest
    : public ::testing::TestWithParam<GlobalDescriptorType> {};

TEST_P(ShapeSeparationTest, BestObjectIsTheTrueShape) {
  const SyntheticData& data = Synthetic();
  ASSERT_EQ(data.train.size(), 12u);
  // Every placed object must come out of the segmenter as one candidate.
  ASSERT_EQ(data.test_scene_objects, 60);
  ASSERT_EQ(data.test.size(), 60u);

  ShapeRecognizerOptions options;
  options.descriptor.type = GetParam();
  ShapeRecognizer recognizer(options);
  recognizer.Train(data.train);
  ASSERT_EQ(recognizer.Labels().size(), 3);
  int correct = 0;
  for (const View& view : data.test) {
    const Scores scores = recognizer.Score(view.candidate);
    ASSERT_EQ(scores.size(), 3);
    ASSERT_EQ(scores.polarity, Polarity::kDistance);
    ASSERT_TRUE(scores.AnyValid());
    const std::string best = recognizer.Labels().Label(scores.Ranking()[0]);
    if (best == view.label) {
      ++correct;
    } else {
      std::cout << view.source << " candidate " << view.view_name << " ("
                << view.label << ") scored best as " << best << "\n";
    }
  }
  std::cout << GlobalDescriptorTypeName(GetParam()) << ": " << correct << " of "
            << data.test.size() << " correct\n";
  // Measured with PCL 1.13: VFH 59 of 60 (one box in a cluttered scene
  // taken for the cylinder), CVFH and OUR-CVFH 60 of 60.
  EXPECT_GE(correct, 57) << "fewer than 95 % correct";
}

INSTANTIATE_TEST_SUITE_P(AllDescriptors, ShapeSeparationTest,
                         ::testing::Values(GlobalDescriptorType::kVfh,
                                           GlobalDescriptorType::kCvfh,
                                           GlobalDescriptorType::kOurCvfh),
                         [](const auto& info) {
                           return GlobalDescriptorTypeName(info.param);
                         });

// A recognizer trained on the synthetic training views.
const ShapeRecognizer& Trained() {
  static const ShapeRecognizer recognizer = [] {
    ShapeRecognizer r;
    r.Train(Synthetic().train);
    return r;
  }();
  return recognizer;
}

TEST(ShapeRecognizerTest, NeedsPointsOnly) {
  const RecognizerInputs inputs = ShapeRecognizer().Inputs();
  EXPECT_TRUE(inputs.points);
  EXPECT_FALSE(inputs.color);
  EXPECT_FALSE(inputs.depth);
  EXPECT_EQ(ShapeRecognizer().Name(), "shape");
}

TEST(ShapeRecognizerTest, ImageOnlyOrTooFewPointsCannotScore) {
  const ShapeRecognizer& recognizer = Trained();
  Candidate image_only;
  image_only.bbox = cv::Rect(0, 0, 40, 30);
  image_only.crop = cv::Mat(30, 40, CV_8UC3, cv::Scalar(60, 120, 200));
  image_only.mask = cv::Mat(30, 40, CV_8UC1, cv::Scalar(255));
  const Scores none = recognizer.Score(image_only);
  EXPECT_EQ(none.size(), 3);
  EXPECT_EQ(none.polarity, Polarity::kDistance);
  EXPECT_FALSE(none.AnyValid());

  // 20 points: below min_points (30) whatever the voxels.
  Candidate sparse;
  for (int i = 0; i < 20; ++i)
    sparse.points.emplace_back(0.01f * (i % 5), 0.01f * (i / 5), 0.8f);
  EXPECT_FALSE(recognizer.Score(sparse).AnyValid());

  // A real candidate cut down to its first 25 points cannot be scored
  // either, while the whole one can.
  Candidate cut = Synthetic().test[0].candidate;
  EXPECT_TRUE(recognizer.Score(cut).AnyValid());
  cut.points.resize(25);
  EXPECT_FALSE(recognizer.Score(cut).AnyValid());
}

TEST(ShapeRecognizerTest, UntrainedScoreAndBadTrainingViewsThrow) {
  ShapeRecognizer recognizer;
  EXPECT_THROW(recognizer.Score(Synthetic().test[0].candidate), Error);
  EXPECT_THROW(recognizer.Train({}), Error);

  std::vector<View> views = {Synthetic().train[0], Synthetic().train[5]};
  views[1].candidate.points.clear();
  views[1].label = "mug";
  views[1].source = "kitchen.pcd";
  views[1].view_name = "3";
  try {
    recognizer.Train(views);
    FAIL() << "a view without points must be rejected";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("'mug' (kitchen.pcd, view 3)"), std::string::npos)
        << message;
    EXPECT_NE(message.find("no 3-D points"), std::string::npos) << message;
  }
  views[1].candidate.points.assign(10, Eigen::Vector3f(0, 0, 1));
  try {
    recognizer.Train(views);
    FAIL() << "a view with too few points must be rejected";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'mug'"), std::string::npos)
        << e.what();
  }
  // A failed Train() leaves the recognizer untrained.
  EXPECT_TRUE(recognizer.Labels().empty());
}

TEST(ShapeRecognizerTest, SaveLoadGivesIdenticalScores) {
  for (GlobalDescriptorType type :
       {GlobalDescriptorType::kVfh, GlobalDescriptorType::kOurCvfh}) {
    ShapeRecognizerOptions options;
    options.descriptor.type = type;
    options.descriptor.voxel_size_m = 0.006;
    options.metric = DescriptorMetric::kChiSquared;
    ShapeRecognizer trained(options);
    trained.Train(Synthetic().train);

    // Loading restores the model and the options it was trained with.
    std::vector<Candidate> candidates;
    for (const View& view : Synthetic().test)
      candidates.push_back(view.candidate);
    ShapeRecognizer loaded;
    SCOPED_TRACE(GlobalDescriptorTypeName(type));
    test::ExpectSaveLoadRoundTrip(trained, loaded, candidates);
    loaded.Load(trained.Save());
    EXPECT_EQ(loaded.NumDescriptors(), trained.NumDescriptors());
    EXPECT_EQ(loaded.options().descriptor.type, type);
    EXPECT_EQ(loaded.options().descriptor.voxel_size_m, 0.006);
    EXPECT_EQ(loaded.options().metric, DescriptorMetric::kChiSquared);
  }
}

TEST(ShapeRecognizerTest, LoadRejectsForeignTruncatedAndCorruptBlobs) {
  const std::vector<uint8_t> blob = Trained().Save();
  ShapeRecognizer recognizer;
  std::vector<uint8_t> truncated(blob.begin(), blob.end() - 7);
  EXPECT_THROW(recognizer.Load(truncated), Error);
  std::vector<uint8_t> longer = blob;
  longer.push_back(0);
  EXPECT_THROW(recognizer.Load(longer), Error);
  BlobWriter other("hs_histogram", ShapeRecognizer::kFormatVersion);
  EXPECT_THROW(recognizer.Load(other.Finish()), Error);
  BlobWriter newer("shape", ShapeRecognizer::kFormatVersion + 1);
  EXPECT_THROW(recognizer.Load(newer.Finish()), Error);
  EXPECT_TRUE(recognizer.Labels().empty());

  // A good blob loaded over a failed one works.
  recognizer.Load(blob);
  EXPECT_EQ(recognizer.Labels(), Trained().Labels());
}

TEST(ShapeRecognizerTest, ConcurrentScoresEqualSerialOnes) {
  std::vector<Candidate> candidates;
  for (const View& view : Synthetic().test)
    candidates.push_back(view.candidate);
  test::ExpectThreadSafeScores(Trained(), candidates);
}

TEST(ShapeRecognizerTest, AddIsExactAndOutOfFoldFollowsTheContract) {
  const std::vector<View>& train = Synthetic().train;
  const std::vector<View> first(train.begin(), train.begin() + 5);
  const std::vector<View> second(train.begin() + 5, train.end());
  std::vector<Candidate> candidates;
  for (size_t i = 0; i < 6; ++i)
    candidates.push_back(Synthetic().test[i * 10].candidate);
  test::ExpectExactAdd(ShapeRecognizer(), first, second, candidates);
  ShapeRecognizer recognizer;
  ThreadPool pool(2);
  test::ExpectOutOfFoldContract(
      recognizer, train, test::RoundRobinPlan(train.size(), 4), {&pool, 1});
}

TEST(ShapeRecognizerTest, RegistryCreatesWithOptions) {
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  auto recognizer = registry.Create(
      "shape:descriptor=cvfh,metric=chi2,voxel_size_m=0.004,normal_k=12");
  ASSERT_NE(recognizer, nullptr);
  EXPECT_EQ(recognizer->Name(), "shape");
  const auto& shape = dynamic_cast<const ShapeRecognizer&>(*recognizer);
  EXPECT_EQ(shape.options().descriptor.type, GlobalDescriptorType::kCvfh);
  EXPECT_EQ(shape.options().metric, DescriptorMetric::kChiSquared);
  EXPECT_EQ(shape.options().descriptor.voxel_size_m, 0.004);
  EXPECT_EQ(shape.options().descriptor.normal_k, 12);
  EXPECT_EQ(dynamic_cast<const ShapeRecognizer&>(*registry.Create("shape"))
                .options()
                .metric,
            DescriptorMetric::kL1);
  for (const char* bad :
       {"shape:descriptor=esf", "shape:metric=l2", "shape:voxel_size_m=-1",
        "shape:normal_radius=0.01", "shape:min_points=x"}) {
    try {
      registry.Create(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("shape"), std::string::npos)
          << e.what();
    }
  }
}

TEST(ShapeRecognizerTest, RealSceneCandidatesScoreThemselvesBest) {
  const std::string path =
      std::string(OBJREC_SHARED_DATA_DIR) + "/mosd_test/test/test35.pcd";
  if (!std::filesystem::exists(path))
    GTEST_SKIP() << path << " is absent (../shared/data)";
  const Frame frame = ReadFrame(path);
  const SegmentationResult result = Segmenter().Segment(frame);
  ASSERT_GE(result.candidates.size(), 3u);
  std::vector<View> views;
  for (const Candidate& candidate : result.candidates) {
    View view;
    view.candidate = candidate;
    view.label = "object" + std::to_string(candidate.id);
    view.source = path;
    views.push_back(std::move(view));
  }
  for (GlobalDescriptorType type :
       {GlobalDescriptorType::kVfh, GlobalDescriptorType::kCvfh,
        GlobalDescriptorType::kOurCvfh}) {
    ShapeRecognizerOptions options;
    options.descriptor.type = type;
    ShapeRecognizer recognizer(options);
    recognizer.Train(views);
    for (const View& view : views) {
      const Scores scores = recognizer.Score(view.candidate);
      const ObjectId own = recognizer.Labels().Id(view.label);
      ASSERT_TRUE(scores.valid[own]);
      EXPECT_EQ(scores.values[own], 0.0)
          << GlobalDescriptorTypeName(type) << " " << view.label;
      for (ObjectId other = 0; other < scores.size(); ++other) {
        if (other != own) {
          EXPECT_GT(scores.values[other], 0.0);
        }
      }
      EXPECT_EQ(scores.Ranking()[0], own);
    }
  }
}

}  // namespace
}  // namespace objrec
