#include "objrec/recognizers/sift_match.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core/persistence.hpp>
#include <sstream>

#include "objrec/core/error.h"
#include "objrec/io/image_io.h"
#include "objrec/recognizers/recognizer_test_util.h"
#include "objrec/recognizers/registry.h"
#include "objrec/segmentation/segmenter.h"
#include "objrec/synth/object_model.h"
#include "objrec/synth/render.h"
#include "objrec/synth/scene.h"

namespace objrec {
namespace {

const std::string kData = OBJREC_SHARED_DATA_DIR;

View ViewOf(const Candidate& c, const std::string& label,
            const std::string& source) {
  View v;
  v.candidate = c;
  v.label = label;
  v.source = source;
  return v;
}

Candidate WholeImage(const std::string& path) {
  CropOptions options;
  options.whole_image = true;
  return ReadCrop(path, options);
}

Eigen::Vector2d Apply(const Eigen::Matrix3d& H, double x, double y) {
  const Eigen::Vector3d p = H * Eigen::Vector3d(x, y, 1.0);
  return p.head<2>() / p.z();
}

// The largest error, pixels, of `estimated` against `truth` at the corners
// of a width x height image.
double CornerError(const Eigen::Matrix3d& estimated,
                   const Eigen::Matrix3d& truth, int width, int height) {
  double worst = 0;
  for (const auto& [x, y] : {std::pair<double, double>{0, 0},
                             {width - 1.0, 0},
                             {width - 1.0, height - 1.0},
                             {0, height - 1.0}})
    worst =
        std::max(worst, (Apply(estimated, x, y) - Apply(truth, x, y)).norm());
  return worst;
}

const ObjectPose* PoseOf(const Scores& scores, ObjectId id) {
  for (const ObjectPose& p : scores.poses)
    if (p.object == id) return &p;
  return nullptr;
}

TEST(SiftMatchTest, GraffitiHomographiesMatchTheGroundTruth) {
  const std::string dir = kData + "/feature_matching/graf";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << dir << " is absent";
  const std::string box = kData + "/feature_matching/box/box.png";
  SiftMatchRecognizer recognizer;
  recognizer.Train({ViewOf(WholeImage(dir + "/img1.png"), "graf", "img1.png"),
                    ViewOf(WholeImage(box), "box", "box.png")});
  const ObjectId graf = recognizer.Labels().Id("graf");
  for (const char* n : {"2", "3"}) {
    const Candidate query = WholeImage(dir + "/img" + n + ".png");
    const Scores scores = recognizer.Score(query);
    ASSERT_TRUE(scores.AnyValid());
    ASSERT_EQ(scores.Ranking()[0], graf) << "img" << n;
    const ObjectPose* pose = PoseOf(scores, graf);
    ASSERT_NE(pose, nullptr);
    ASSERT_TRUE(pose->image_from_model.has_value());
    EXPECT_FALSE(pose->camera_from_object.has_value());
    EXPECT_EQ(pose->inliers, scores.values[graf]);

    // The files lack the "<?xml ...?>" line OpenCV's parser wants first.
    std::ifstream file(dir + "/H1to" + n + "p.xml");
    std::stringstream text;
    text << "<?xml version=\"1.0\"?>\n" << file.rdbuf();
    cv::FileStorage fs(text.str(),
                       cv::FileStorage::READ | cv::FileStorage::MEMORY);
    ASSERT_TRUE(fs.isOpened());
    cv::Mat truth_cv = fs.getFirstTopLevelNode().mat();
    ASSERT_EQ(truth_cv.size(), cv::Size(3, 3));
    Eigen::Matrix3d truth;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) truth(r, c) = truth_cv.at<double>(r, c);
    const double error = CornerError(*pose->image_from_model, truth, 800, 640);
    std::printf(
        "graf img1 -> img%s: %d inliers (box: %g), corner error %.2f px\n", n,
        pose->inliers, scores.values[recognizer.Labels().Id("box")], error);
    EXPECT_LT(error, 5.0) << "img" << n;
  }
}

TEST(SiftMatchTest, FindsTheBoxInTheClutteredScene) {
  const std::string dir = kData + "/feature_matching";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << dir << " is absent";
  SiftMatchRecognizer recognizer;
  const Candidate model = WholeImage(dir + "/box/box.png");
  recognizer.Train({ViewOf(model, "box", "box.png")});
  const Scores scores =
      recognizer.Score(WholeImage(dir + "/box/box_in_scene.png"));
  ASSERT_TRUE(scores.AnyValid());
  const ObjectPose* pose = PoseOf(scores, 0);
  ASSERT_NE(pose, nullptr);
  EXPECT_GE(pose->inliers, 20);
  ASSERT_TRUE(pose->image_from_model.has_value());
  // Where box.png's corners lie in box_in_scene.png, read off the image: the
  // box lies tilted left of the centre. Its top-left corner is visible, the
  // bottom-right one meets the rice box's edge; the top-right one is hidden
  // under the rice box and the bottom-left one under the white bag, at the
  // extensions of the visible edges.
  const std::vector<Eigen::Vector2d> model_corners = {
      {0, 0},
      {model.crop.cols - 1.0, 0},
      {model.crop.cols - 1.0, model.crop.rows - 1.0},
      {0, model.crop.rows - 1.0}};
  const std::vector<Eigen::Vector2d> scene_corners = {
      {119, 161}, {285, 176}, {267, 298}, {90, 272}};
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d p = Apply(*pose->image_from_model,
                                    model_corners[i].x(), model_corners[i].y());
    std::printf("box corner %d -> (%.1f, %.1f)\n", i, p.x(), p.y());
    EXPECT_LT((p - scene_corners[i]).norm(), 10.0) << "corner " << i;
  }
  const Scores unrelated = recognizer.Score(WholeImage(dir + "/graf/img1.png"));
  std::printf("box in scene: %g inliers; in graf img1: %g\n", scores.values[0],
              unrelated.values[0]);
  EXPECT_LE(unrelated.values[0], scores.values[0] / 4);
}

// A synthetic scene of one catalog object at `world_from_object`, seen by a
// registered Kinect-like camera from `eye`.
RenderedScene RenderObject(const std::vector<ObjectModel>& catalog, int model,
                           const Eigen::Isometry3d& world_from_object,
                           const Eigen::Vector3d& eye, uint64_t noise_seed) {
  SceneSpec spec;
  spec.objects = {{model, world_from_object}};
  spec.depth_camera = KinectDepthCamera();
  spec.world_from_depth_camera = LookAt(eye, Eigen::Vector3d(0, 0, 0.05));
  spec.noise_seed = noise_seed;
  return Render(spec, catalog);
}

Candidate LargestCandidate(const RenderedScene& scene) {
  const SegmentationResult result = Segmenter().Segment(scene.frame);
  OBJREC_CHECK(!result.candidates.empty(),
               "no candidate in the rendered scene");
  return result.candidates[0];
}

std::vector<ObjectModel> TexturedCatalog() {
  ObjectModel box = MakeBox("label_box", Eigen::Vector3d(0.16, 0.11, 0.13));
  box.texture =
      MakeTexture(TextureStyle::kPrintedLabel, cv::Vec3b(60, 120, 200), 7);
  box.texture_style = TextureStyle::kPrintedLabel;
  ObjectModel can = MakeCylinder("label_can", 0.08, 0.14);
  can.texture =
      MakeTexture(TextureStyle::kPrintedLabel, cv::Vec3b(200, 90, 40), 8);
  can.texture_style = TextureStyle::kPrintedLabel;
  ObjectModel plain = MakeBox("plain_box", Eigen::Vector3d(0.14, 0.10, 0.12),
                              cv::Vec3b(90, 160, 90));
  return {box, can, plain};
}

Eigen::Isometry3d Yawed(double yaw_deg, double x, double y) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() =
      Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ())
          .matrix();
  pose.translation() = Eigen::Vector3d(x, y, 0);
  return pose;
}

TEST(SiftMatchTest, RecoversTheSixDofPoseOfARenderedBox) {
  const auto catalog = TexturedCatalog();
  const Eigen::Vector3d eye(0.4, -0.32, 0.45);
  const RenderedScene train = RenderObject(catalog, 0, Yawed(0, 0, 0), eye, 1);
  const RenderedScene query =
      RenderObject(catalog, 0, Yawed(20, 0.04, -0.03), eye, 2);
  const Candidate view = LargestCandidate(train);
  ASSERT_TRUE(view.HasDepth());
  SiftMatchRecognizer recognizer;
  recognizer.Train({ViewOf(view, "label_box", "train"),
                    ViewOf(LargestCandidate(RenderObject(
                               catalog, 1, Yawed(0, 0, 0), eye, 3)),
                           "label_can", "can")});
  const ObjectId box = recognizer.Labels().Id("label_box");
  const Scores scores = recognizer.Score(LargestCandidate(query));
  ASSERT_TRUE(scores.AnyValid());
  EXPECT_EQ(scores.Ranking()[0], box);
  const ObjectPose* pose = PoseOf(scores, box);
  ASSERT_NE(pose, nullptr);
  ASSERT_TRUE(pose->camera_from_object.has_value());
  EXPECT_FALSE(pose->image_from_model.has_value());
  // The object frame is the training view's camera frame.
  const Eigen::Isometry3d truth = query.objects[0].camera_from_object *
                                  train.objects[0].camera_from_object.inverse();
  const Eigen::Isometry3d error = truth.inverse() * *pose->camera_from_object;
  const double angle_deg =
      Eigen::AngleAxisd(error.rotation()).angle() * 180 / M_PI;
  // Position error: the largest displacement of the box's 8 corners (the
  // model frame's origin is the training camera, ~0.7 m from the box, where
  // the rotation error alone would move points by millimetres).
  const Eigen::Vector3d size = catalog[0].size_m;
  double offset_m = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d in_object((corner & 1 ? 0.5 : -0.5) * size.x(),
                                    (corner & 2 ? 0.5 : -0.5) * size.y(),
                                    corner & 4 ? size.z() : 0.0);
    const Eigen::Vector3d in_model =
        train.objects[0].camera_from_object * in_object;
    offset_m = std::max(
        offset_m,
        (*pose->camera_from_object * in_model - truth * in_model).norm());
  }
  std::printf(
      "pose: %d inliers, rotation error %.3f deg, corner error %.4f m\n",
      pose->inliers, angle_deg, offset_m);
  EXPECT_GE(pose->inliers, 20);
  EXPECT_LT(angle_deg, 3.0);
  EXPECT_LT(offset_m, 0.01);
}

TEST(SiftMatchTest, TexturelessObjectCannotBeScored) {
  const auto catalog = TexturedCatalog();
  const Eigen::Vector3d eye(0.4, -0.32, 0.45);
  SiftMatchRecognizer recognizer;
  recognizer.Train({ViewOf(
      LargestCandidate(RenderObject(catalog, 0, Yawed(0, 0, 0), eye, 1)),
      "label_box", "box")});
  const Scores scores = recognizer.Score(
      LargestCandidate(RenderObject(catalog, 2, Yawed(10, 0, 0), eye, 4)));
  EXPECT_FALSE(scores.AnyValid());
  EXPECT_EQ(scores.size(), 1);
  EXPECT_TRUE(scores.poses.empty());
  // An empty crop is no crash either.
  EXPECT_FALSE(recognizer.Score(Candidate()).AnyValid());
}

TEST(SiftMatchTest, RegistryOptionsAndErrors) {
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  auto recognizer = registry.Create("sift_match:ratio=0.7,min_inliers=9");
  const auto& options =
      dynamic_cast<SiftMatchRecognizer&>(*recognizer).options();
  EXPECT_EQ(options.ratio, 0.7);
  EXPECT_EQ(options.min_inliers, 9);
  // The seed comes from the training context, not from the spec.
  EXPECT_THROW(registry.Create("sift_match:seed=5"), Error);
  try {
    registry.Create("sift_match:ratoi=0.7");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("unknown option 'ratoi'"), std::string::npos)
        << message;
    EXPECT_NE(message.find("ratio, flann_trees"), std::string::npos) << message;
  }
  EXPECT_THROW(registry.Create("sift_match:ratio=1.5"), Error);
  EXPECT_THROW(registry.Create("sift_match:min_inliers=3"), Error);
  // Bounds that keep the work finite.
  try {
    registry.Create("sift_match:mask_erosion_px=1000000000");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "sift_match: mask_erosion_px must be in [0, 255], got "
                 "1000000000");
  }
  EXPECT_NO_THROW(registry.Create("sift_match:mask_erosion_px=255"));
  EXPECT_THROW(registry.Create("sift_match:ransac_iterations=100001"), Error);
  EXPECT_NO_THROW(registry.Create("sift_match:ransac_iterations=100000"));
  EXPECT_THROW(SiftMatchRecognizer().Score(Candidate()), Error);
}

// The front views (yaw 0, seed 1) of the two textured objects of `catalog`,
// seen from kEye.
const Eigen::Vector3d kEye(0.4, -0.32, 0.45);
std::vector<View> FrontViewsOfTheTexturedObjects(
    const std::vector<ObjectModel>& catalog) {
  std::vector<View> views;
  for (int model : {0, 1})
    views.push_back(ViewOf(
        LargestCandidate(RenderObject(catalog, model, Yawed(0, 0, 0), kEye, 1)),
        catalog[model].label, catalog[model].label));
  return views;
}

TEST(SiftMatchTest, SaveLoadAndThreadsGiveIdenticalScores) {
  const auto catalog = TexturedCatalog();
  const Eigen::Vector3d& eye = kEye;
  const std::vector<View> views = FrontViewsOfTheTexturedObjects(catalog);
  SiftMatchRecognizer recognizer;
  recognizer.Train(views);
  std::vector<Candidate> queries;
  for (int i = 0; i < 4; ++i) {
    Candidate c = LargestCandidate(
        RenderObject(catalog, i % 2, Yawed(15.0 * i, 0, 0), eye, 10 + i));
    queries.push_back(c);
    c.camera = Camera();  // Without a camera: homographies.
    queries.push_back(c);
  }
  std::vector<Scores> serial;
  for (const Candidate& q : queries) serial.push_back(recognizer.Score(q));
  EXPECT_GT(serial[0].values[0], 0);
  ASSERT_FALSE(serial[0].poses.empty());
  EXPECT_TRUE(serial[0].poses[0].camera_from_object.has_value());
  ASSERT_FALSE(serial[1].poses.empty());
  EXPECT_TRUE(serial[1].poses[0].image_from_model.has_value());

  auto same = [](const Scores& a, const Scores& b) {
    EXPECT_EQ(a.values, b.values);
    EXPECT_EQ(a.valid, b.valid);
    ASSERT_EQ(a.poses.size(), b.poses.size());
    for (size_t i = 0; i < a.poses.size(); ++i) {
      EXPECT_EQ(a.poses[i].object, b.poses[i].object);
      EXPECT_EQ(a.poses[i].inliers, b.poses[i].inliers);
      if (a.poses[i].camera_from_object) {
        EXPECT_EQ(a.poses[i].camera_from_object->matrix(),
                  b.poses[i].camera_from_object->matrix());
      }
      if (a.poses[i].image_from_model) {
        EXPECT_EQ(*a.poses[i].image_from_model, *b.poses[i].image_from_model);
      }
    }
  };
  SiftMatchRecognizer loaded;
  test::ExpectSaveLoadRoundTrip(recognizer, loaded, queries);
  loaded.Load(recognizer.Save());
  EXPECT_EQ(loaded.NumModelFeatures(0), recognizer.NumModelFeatures(0));
  for (size_t i = 0; i < queries.size(); ++i)
    same(loaded.Score(queries[i]), serial[i]);
  // Poses too, from two threads at once.
  for (const std::vector<Scores>& parallel :
       test::ScoreFromTwoThreads(recognizer, queries))
    for (size_t i = 0; i < queries.size(); ++i) same(parallel[i], serial[i]);
  // A loaded model builds its k-d trees on its first search, here asked for
  // by two threads at once: one build, the same trees.
  SiftMatchRecognizer fresh;
  fresh.Load(recognizer.Save());
  for (const std::vector<Scores>& parallel :
       test::ScoreFromTwoThreads(fresh, queries))
    for (size_t i = 0; i < queries.size(); ++i) same(parallel[i], serial[i]);
  // Training on two threads gives the same model as on one.
  ThreadPool pool(2);
  SiftMatchRecognizer threaded;
  threaded.Train(views, {&pool, 1});
  EXPECT_EQ(threaded.Save(), recognizer.Save());
}

// FLANN's k-d tree search drops pending branches when its heap (as large as
// the database) fills, so many trees over few features failed its
// "result.full()" assertion when scoring (fuzz_load_sift_match). Every
// neighbour of a small database is asked for here with 64 trees and one
// check: the answer must be that of the exact search.
TEST(SiftMatchTest, FewFeaturesAndManyTreesStillMatch) {
  const auto catalog = TexturedCatalog();
  const std::vector<View> views = FrontViewsOfTheTexturedObjects(catalog);
  const Candidate query =
      LargestCandidate(RenderObject(catalog, 0, Yawed(10, 0, 0), kEye, 5));
  SiftMatchOptions hostile;
  hostile.max_features = 40;
  hostile.flann_trees = 64;
  hostile.flann_checks = 1;
  hostile.match_neighbors = 1000;
  SiftMatchOptions exact = hostile;
  exact.flann_checks = 1000000;  // Never fewer features than checks.
  SiftMatchRecognizer a(hostile), b(exact);
  a.Train(views);
  b.Train(views);
  ASSERT_LT(a.NumModelFeatures(0) + a.NumModelFeatures(1), 1000);
  const Scores sa = a.Score(query), sb = b.Score(query);
  EXPECT_EQ(sa.values, sb.values);
  EXPECT_EQ(sa.valid, sb.valid);
  for (const char* spec :
       {"sift_match:flann_trees=65", "sift_match:flann_checks=1000001",
        "sift_match:match_neighbors=1001"})
    EXPECT_THROW(DefaultRecognizerRegistry().Create(spec), Error) << spec;
}

// A blob whose mask erosion asked for a structuring element of 16 GB
// (fuzz_load_sift_match with OBJREC_FUZZ_SCORE=1 ran out of memory scoring
// it): Load() refuses it.
TEST(SiftMatchTest, LoadRefusesAnAbsurdMaskErosion) {
  SiftMatchOptions options;
  options.mask_erosion_px = 97;
  SiftMatchRecognizer recognizer(options);
  recognizer.Train({FrontViewsOfTheTexturedObjects(TexturedCatalog())[0]});
  const std::vector<uint8_t> blob = recognizer.Save();
  // mask_erosion_px, then min_keypoints (10).
  const int32_t fields[2] = {97, 10};
  const auto* f = reinterpret_cast<const uint8_t*>(fields);
  const auto at = std::search(blob.begin(), blob.end(), f, f + sizeof fields);
  ASSERT_NE(at, blob.end());
  std::vector<uint8_t> hostile = blob;
  const int32_t huge = 1 << 30;
  std::memcpy(hostile.data() + (at - blob.begin()), &huge, sizeof huge);
  SiftMatchRecognizer loaded;
  EXPECT_THROW(loaded.Load(hostile), Error);
  EXPECT_NO_THROW(loaded.Load(blob));
  EXPECT_EQ(loaded.options().mask_erosion_px, 97);
}

// A stored descriptor value outside OpenCV's SIFT range [0, 512] made the
// k-d tree search fail an OpenCV assertion when scoring (-2.7e36, found by
// fuzz_load_sift_match with OBJREC_FUZZ_SCORE=1): Load() refuses it.
TEST(SiftMatchTest, LoadRefusesDescriptorsOutOfRange) {
  SiftMatchRecognizer recognizer;
  recognizer.Train({FrontViewsOfTheTexturedObjects(TexturedCatalog())[0]});
  const std::vector<uint8_t> blob = recognizer.Save();
  ASSERT_GT(recognizer.NumModelFeatures(0), 0);
  // The descriptor matrix: rows, 128 columns, CV_32F, then its values.
  const int32_t header[2] = {128, CV_32F};
  const auto* h = reinterpret_cast<const uint8_t*>(header);
  const auto at = std::search(blob.begin(), blob.end(), h, h + sizeof header);
  ASSERT_NE(at, blob.end());
  const size_t first_value = (at - blob.begin()) + sizeof header;
  SiftMatchRecognizer loaded;
  for (const float bad : {-2.7e36f, -1.0f, 513.0f, std::nanf("")}) {
    std::vector<uint8_t> hostile = blob;
    std::memcpy(hostile.data() + first_value, &bad, sizeof bad);
    EXPECT_THROW(loaded.Load(hostile), Error) << bad;
  }
  // In range, it loads.
  std::vector<uint8_t> edge = blob;
  const float top = 512.0f;
  std::memcpy(edge.data() + first_value, &top, sizeof top);
  EXPECT_NO_THROW(loaded.Load(edge));
}

TEST(SiftMatchTest, AddIsExactAndOutOfFoldFollowsTheContract) {
  const auto catalog = TexturedCatalog();
  const Eigen::Vector3d eye(0.4, -0.32, 0.45);
  std::vector<View> views;
  std::vector<Candidate> queries;
  for (int model : {0, 1}) {
    for (int yaw : {0, 40}) {
      views.push_back(ViewOf(LargestCandidate(RenderObject(
                                 catalog, model, Yawed(yaw, 0, 0), eye, 1)),
                             catalog[model].label, catalog[model].label));
    }
    queries.push_back(LargestCandidate(
        RenderObject(catalog, model, Yawed(20, 0, 0), eye, 7)));
  }
  const SiftMatchRecognizer prototype;
  test::ExpectExactAdd(prototype, {views[0], views[2]}, {views[1], views[3]},
                       queries);
  SiftMatchRecognizer recognizer;
  ThreadPool pool(2);
  FoldPlan plan = test::RoundRobinPlan(views.size(), 2);
  test::ExpectOutOfFoldContract(recognizer, views, plan, {&pool, 4});
}

TEST(SiftMatchTest, NoVerifiedMatchIsNoEvidence) {
  const auto catalog = TexturedCatalog();
  const Eigen::Vector3d eye(0.4, -0.32, 0.45);
  SiftMatchRecognizer recognizer;
  recognizer.Train({ViewOf(
      LargestCandidate(RenderObject(catalog, 0, Yawed(0, 0, 0), eye, 1)),
      catalog[0].label, "front")});
  // Object 1 is textured (keypoints) but not object 0: nothing verifies.
  const Scores scores = recognizer.Score(
      LargestCandidate(RenderObject(catalog, 1, Yawed(0, 0, 0), eye, 2)));
  EXPECT_FALSE(scores.AnyValid());
  EXPECT_EQ(scores.abstention, Abstention::kNoEvidence);
  EXPECT_EQ(scores.Named(), -1);
}

}  // namespace
}  // namespace objrec
