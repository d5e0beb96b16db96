#include "objrec/segmentation/segmenter.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "objrec/core/error.h"
#include "objrec/segmentation/segmentation_internal.h"
#include "objrec/synth/object_model.h"
#include "objrec/synth/render.h"
#include "objrec/synth/scene.h"

namespace objrec {
namespace {

std::vector<ObjectModel> ThreeObjects() {
  return {
      MakeBox("box", Eigen::Vector3d(0.12, 0.08, 0.14), cv::Vec3b(40, 40, 200)),
      MakeCylinder("can", 0.08, 0.15, cv::Vec3b(200, 60, 40)),
      MakeSphere("ball", 0.11, cv::Vec3b(60, 200, 60))};
}

double Iou(const cv::Mat& a, const cv::Mat& b) {
  const int inter = cv::countNonZero(a & b);
  const int uni = cv::countNonZero(a | b);
  return uni ? double(inter) / uni : 0.0;
}

// Full-image mask of a candidate.
cv::Mat FullMask(const Candidate& c, const cv::Size& size) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
  c.mask.copyTo(mask(c.bbox));
  return mask;
}

// Mean of the points of object i in a noise-free render, in the colour
// camera frame.
Eigen::Vector3d TrueCentroid(const RenderedScene& clean, int i) {
  const cv::Mat points = clean.frame.DepthPoints();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (int v = 0; v < points.rows; ++v)
    for (int u = 0; u < points.cols; ++u) {
      const cv::Vec3f p = points.at<cv::Vec3f>(v, u);
      if (clean.frame.labels.at<int>(v, u) != kLabelFirstObject + i ||
          !std::isfinite(p[2]))
        continue;
      sum += clean.frame.color_from_depth * Eigen::Vector3d(p[0], p[1], p[2]);
      ++n;
    }
  return sum / n;
}

struct Match {
  const Candidate* candidate = nullptr;
  double iou = 0.0;
};

// The candidate with the best colour-mask IoU for each ground-truth object.
// With `valid_depth_only` (registered frames), only pixels with a depth
// measurement count, as in the mOSD evaluation: the sensor drops depth on
// faces seen at grazing angles, and no depth-based segmenter can know those
// pixels.
std::vector<Match> MatchObjects(const SegmentationResult& result,
                                const RenderedScene& scene,
                                bool valid_depth_only = false) {
  std::vector<Match> matches(scene.objects.size());
  cv::Mat valid(scene.color_labels.size(), CV_8UC1, cv::Scalar(255));
  if (valid_depth_only) valid = scene.frame.DepthMetres() > 0.f;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const cv::Mat truth =
        LabelMask(scene.color_labels, scene.objects[i].label_value) & valid;
    for (const Candidate& c : result.candidates) {
      const double iou = Iou(FullMask(c, truth.size()) & valid, truth);
      if (iou > matches[i].iou) matches[i] = {&c, iou};
    }
  }
  return matches;
}

class SeparatedObjectsTest
    : public ::testing::TestWithParam<SegmentationMethod> {};

TEST_P(SeparatedObjectsTest, FindsThreeObjectsWithTightMasksAndCentroids) {
  const auto catalog = ThreeObjects();
  SceneOptions scene_options;
  // The paper's 4 cm clustering merges anything closer.
  scene_options.min_gap_m = 0.08;
  scene_options.max_camera_distance_m = 0.9;
  for (uint64_t seed : {1, 2, 3}) {
    const SceneSpec spec = RandomScene(catalog, 3, seed, scene_options);
    const RenderedScene scene = Render(spec, catalog);
    SegmentationOptions options;
    options.method = GetParam();
    const SegmentationResult result = Segmenter(options).Segment(scene.frame);
    ASSERT_TRUE(result.plane.has_value());
    ASSERT_EQ(result.candidates.size(), 3u) << "seed " << seed;
    RenderOptions exact;
    exact.depth_noise = false;
    const RenderedScene clean = Render(spec, catalog, exact);
    const auto matches = MatchObjects(result, scene, /*valid_depth_only=*/true);
    for (size_t i = 0; i < matches.size(); ++i) {
      ASSERT_NE(matches[i].candidate, nullptr);
      EXPECT_GE(matches[i].iou, 0.9)
          << "seed " << seed << " object " << i << " ("
          << scene.objects[i].label << ", " << scene.objects[i].visible_pixels
          << " visible px, candidate " << matches[i].candidate->MaskArea()
          << " px)";
      const Eigen::Vector3d truth = TrueCentroid(clean, static_cast<int>(i));
      EXPECT_LT((*matches[i].candidate->centroid - truth).norm(), 0.01)
          << "seed " << seed << " object " << i;
      ASSERT_TRUE(matches[i].candidate->centroid_world.has_value());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllMethods, SeparatedObjectsTest,
                         ::testing::Values(SegmentationMethod::kPaper,
                                           SegmentationMethod::kOrganized,
                                           SegmentationMethod::kSplit,
                                           SegmentationMethod::kObjects),
                         [](const auto& info) {
                           return SegmentationMethodName(info.param);
                         });

TEST(SegmenterTest, PlaneAndExtentOfAKnownBox) {
  const std::vector<ObjectModel> catalog = {MakeBox(
      "box", Eigen::Vector3d(0.20, 0.10, 0.12), cv::Vec3b(50, 90, 200))};
  SceneOptions scene_options;
  scene_options.random_yaw = false;
  const SceneSpec spec = RandomScene(catalog, 1, 4, scene_options);
  RenderOptions exact;
  exact.depth_noise = false;
  const RenderedScene scene = Render(spec, catalog, exact);
  const SegmentationResult result = Segmenter().Segment(scene.frame);
  ASSERT_EQ(result.candidates.size(), 1u);
  // The plane z = 0 of the world, seen from the colour camera.
  const Eigen::Isometry3d camera_from_world =
      scene.frame.world_from_camera->inverse();
  const Eigen::Vector3d normal =
      camera_from_world.rotation() * Eigen::Vector3d::UnitZ();
  const double d = -normal.dot(camera_from_world.translation());
  EXPECT_NEAR(std::abs(result.plane->head<3>().dot(normal)), 1.0, 1e-4);
  EXPECT_NEAR(std::abs((*result.plane)[3]), std::abs(d), 2e-3);
  // Footprint and height of the visible box; the bottom 5 mm are cut off
  // with the plane's inlier band.
  const Eigen::Vector3d extent = *result.candidates[0].extent;
  EXPECT_NEAR(extent[0], 0.20, 0.01);
  EXPECT_NEAR(extent[1], 0.10, 0.01);
  EXPECT_NEAR(extent[2], 0.12, 0.01);
}

TEST(SegmenterTest, SecondColourCameraGivesDenseMasks) {
  const auto catalog = ThreeObjects();
  for (bool occlusion : {false, true}) {
    SceneOptions scene_options;
    scene_options.separate_color_camera = true;
    scene_options.color_scale = 2.0;
    scene_options.occlusion = occlusion;
    scene_options.min_gap_m = 0.05;
    const SceneSpec spec = RandomScene(catalog, 3, 11, scene_options);
    const RenderedScene scene = Render(spec, catalog);
    ASSERT_FALSE(scene.frame.IsRegistered());
    ASSERT_EQ(scene.frame.color.cols, 1280);
    for (SegmentationMethod method :
         {SegmentationMethod::kPaper, SegmentationMethod::kOrganized,
          SegmentationMethod::kSplit, SegmentationMethod::kObjects}) {
      if (occlusion && method == SegmentationMethod::kPaper)
        continue;  // 4 cm merges them.
      SegmentationOptions options;
      options.method = method;
      const SegmentationResult result = Segmenter(options).Segment(scene.frame);
      ASSERT_EQ(result.candidates.size(), 3u)
          << SegmentationMethodName(method) << " occlusion " << occlusion;
      const auto matches = MatchObjects(result, scene);
      for (size_t i = 0; i < matches.size(); ++i) {
        EXPECT_GE(matches[i].iou, 0.85)
            << SegmentationMethodName(method) << " occlusion " << occlusion
            << " object " << i;
      }
      EXPECT_EQ(result.candidates[0].crop.cols,
                result.candidates[0].bbox.width);
      EXPECT_EQ(result.candidates[0].crop_depth.size(),
                result.candidates[0].mask.size());
    }
  }
}

SceneSpec TouchingBoxes(const std::vector<ObjectModel>& catalog) {
  SceneSpec spec;
  spec.depth_camera = KinectDepthCamera();
  // From the front right, so that the tall box's side shows above the low
  // box: the two meet in a concave crease.
  spec.world_from_depth_camera = LookAt({0.35, -0.7, 0.6}, {0.0, 0.0, 0.05});
  // Side by side along x, touching (the left box is 12 cm wide); the low
  // box stands 2 cm further back, as boxes put down by hand do.
  PlacedObject left, right;
  left.model = 0;
  left.world_from_object.translation() = Eigen::Vector3d(-0.06, 0, 0);
  right.model = 1;
  right.world_from_object.translation() = Eigen::Vector3d(0.05, 0.02, 0);
  spec.objects = {left, right};
  spec.Check(static_cast<int>(catalog.size()));
  return spec;
}

TEST(SegmenterTest, SplitMethodSeparatesTouchingBoxes) {
  const std::vector<ObjectModel> catalog = {
      MakeBox("tall", Eigen::Vector3d(0.12, 0.10, 0.16),
              cv::Vec3b(60, 60, 180)),
      MakeBox("low", Eigen::Vector3d(0.10, 0.10, 0.08),
              cv::Vec3b(180, 60, 60))};
  const RenderedScene scene = Render(TouchingBoxes(catalog), catalog);
  SegmentationOptions options;
  options.method = SegmentationMethod::kOrganized;
  EXPECT_EQ(Segmenter(options).Segment(scene.frame).candidates.size(), 1u)
      << "touching boxes should be one cluster for the plain methods";
  options.method = SegmentationMethod::kSplit;
  const SegmentationResult split = Segmenter(options).Segment(scene.frame);
  ASSERT_EQ(split.candidates.size(), 2u);
  for (const Match& m : MatchObjects(split, scene)) EXPECT_GE(m.iou, 0.8);
}

TEST(SegmenterTest, EmptyTableGivesNoCandidates) {
  const auto catalog = ThreeObjects();
  SceneSpec spec = RandomScene(catalog, 1, 5);
  spec.objects.clear();
  const RenderedScene scene = Render(spec, catalog);
  for (SegmentationMethod method :
       {SegmentationMethod::kPaper, SegmentationMethod::kOrganized,
        SegmentationMethod::kSplit, SegmentationMethod::kObjects}) {
    SegmentationOptions options;
    options.method = method;
    const SegmentationResult result = Segmenter(options).Segment(scene.frame);
    EXPECT_TRUE(result.plane.has_value());
    EXPECT_TRUE(result.candidates.empty()) << SegmentationMethodName(method);
    EXPECT_EQ(cv::countNonZero(result.labels), 0);
  }
}

TEST(SegmenterTest, WithoutASupportPlaneTheClustersAreStillReported) {
  const auto catalog = ThreeObjects();
  SceneOptions scene_options;
  scene_options.min_gap_m = 0.08;
  RenderedScene scene =
      Render(RandomScene(catalog, 3, 9, scene_options), catalog);
  // Remove the table: only the objects remain, floating in the void.
  scene.frame.depth.setTo(0, scene.frame.labels < kLabelFirstObject);
  const SegmentationResult result = Segmenter().Segment(scene.frame);
  EXPECT_FALSE(result.plane.has_value());
  EXPECT_EQ(result.candidates.size(), 3u);
  for (const Match& m : MatchObjects(result, scene, /*valid_depth_only=*/true))
    EXPECT_GE(m.iou, 0.8);
}

TEST(SegmenterTest, FrameWithoutValidDepthIsAnError) {
  const auto catalog = ThreeObjects();
  RenderedScene scene = Render(RandomScene(catalog, 2, 6), catalog);
  scene.frame.source = "nan_frame";
  scene.frame.depth =
      cv::Mat(scene.frame.depth.size(), CV_32FC1,
              cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  scene.frame.depth_scale_m = 1.0;
  try {
    Segmenter().Segment(scene.frame);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nan_frame"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no valid depth"), std::string::npos);
  }
  scene.frame.depth = cv::Mat();
  EXPECT_THROW(Segmenter().Segment(scene.frame), Error);
}

TEST(SegmenterTest, LabelsMatchCandidates) {
  const auto catalog = ThreeObjects();
  const RenderedScene scene = Render(RandomScene(catalog, 3, 8), catalog);
  const SegmentationResult result = Segmenter().Segment(scene.frame);
  ASSERT_FALSE(result.candidates.empty());
  for (const Candidate& c : result.candidates) {
    const cv::Mat labelled = result.labels == c.id + 1;
    EXPECT_EQ(cv::countNonZero(labelled), static_cast<int>(c.points.size()));
    // Registered frame: the mask is the labelled pixels plus pixels without
    // depth that the mask encloses.
    cv::Mat mask = cv::Mat::zeros(labelled.size(), CV_8UC1);
    c.mask.copyTo(mask(c.bbox));
    EXPECT_EQ(cv::countNonZero(labelled & ~mask), 0);
    const cv::Mat added = mask & ~labelled;
    const cv::Mat depth = scene.frame.DepthMetres();
    EXPECT_EQ(cv::countNonZero(added & (depth > 0.f)), 0);
    EXPECT_LT(cv::countNonZero(added), c.MaskArea() / 10);
  }
  // Largest first.
  for (size_t i = 1; i < result.candidates.size(); ++i)
    EXPECT_GE(result.candidates[i - 1].points.size(),
              result.candidates[i].points.size());
}

TEST(SegmenterTest, OptionsAreChecked) {
  SegmentationOptions options;
  options.voxel_size_m = 0;
  EXPECT_THROW(Segmenter{options}, Error);
  EXPECT_THROW(ParseSegmentationMethod("magic"), Error);
  EXPECT_EQ(ParseSegmentationMethod("paper"), SegmentationMethod::kPaper);
  EXPECT_EQ(ParseSegmentationMethod("objects"), SegmentationMethod::kObjects);
  for (double bad : {std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity(), -0.1, 1.5}) {
    SegmentationOptions o;
    o.objects_color_similarity = bad;
    EXPECT_THROW(Segmenter{o}, Error) << bad;
    o = {};
    o.objects_max_gap_m = bad * 10;
    EXPECT_THROW(Segmenter{o}, Error) << bad;
    o = {};
    o.objects_flush_min_share = bad;
    EXPECT_THROW(Segmenter{o}, Error) << bad;
    o = {};
    o.objects_rim_residual = bad;
    EXPECT_THROW(Segmenter{o}, Error) << bad;
  }
  for (double bad : {0.0, 0.6}) {
    SegmentationOptions o;
    o.objects_flush_min_share = bad;
    EXPECT_THROW(Segmenter{o}, Error) << bad;
  }
  SegmentationOptions o;
  o.objects_rim_residual = 0;  // Off is allowed.
  EXPECT_NO_THROW(Segmenter{o});
  o.max_depth_m = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Segmenter{o}, Error);
  o = {};
  o.min_piece_area_m2 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(Segmenter{o}, Error);
}

TEST(SegmenterTest, OptionRangesBoundTheWork) {
  // Each out of range value is refused with the option's name.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Bad {
    double SegmentationOptions::*field;
    double value;
    const char* name;
  };
  using O = SegmentationOptions;
  const std::vector<Bad> bad = {
      {&O::voxel_size_m, 1e-30, "voxel_size_m"},
      {&O::voxel_size_m, 1e-4, "voxel_size_m"},
      {&O::hull_margin_m, -0.01, "hull_margin_m"},
      {&O::hull_margin_m, 1e6, "hull_margin_m"},
      {&O::max_depth_m, 1e9, "max_depth_m"},
      {&O::normal_radius_m, 5, "normal_radius_m"},
      {&O::support_join_gap_m, -1, "support_join_gap_m"},
      {&O::support_min_inside_share, 1.5, "support_min_inside_share"},
      {&O::support_max_gap_m, 1e3, "support_max_gap_m"},
      {&O::support_floating_rim_m, nan, "support_floating_rim_m"},
      {&O::occlusion_tolerance_m, nan, "occlusion_tolerance_m"},
      {&O::min_height_slope_per_m, nan, "min_height_slope_per_m"},
      {&O::neighbor_distance_slope_per_m, inf, "neighbor_distance_slope_per_m"},
      {&O::plane_min_inlier_ratio, 1.1, "plane_min_inlier_ratio"},
      {&O::objects_color_cut_delta, 201, "objects_color_cut_delta"},
      {&O::objects_footprint_overlap, -0.1, "objects_footprint_overlap"},
      {&O::objects_attachment_ratio, 1.5, "objects_attachment_ratio"},
      {&O::objects_stack_tolerance_m, 0.3, "objects_stack_tolerance_m"},
      {&O::objects_height_tolerance_m, -0.01, "objects_height_tolerance_m"},
      {&O::objects_min_gap_cover, 2, "objects_min_gap_cover"},
  };
  for (const Bad& b : bad) {
    SegmentationOptions o;
    o.*b.field = b.value;
    try {
      Segmenter{o};
      ADD_FAILURE() << b.name << " = " << b.value << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(b.name), std::string::npos)
          << e.what();
    }
  }
  SegmentationOptions o;
  o.plane_subsample_step = 1000;
  EXPECT_THROW(Segmenter{o}, Error);
  o = {};
  o.voxel_size_m = 0.003;  // The smallest PCL can index over the workspace.
  EXPECT_NO_THROW(Segmenter{o});
}

// A room around the table (walls, a wall touching the table's far edge,
// floor, the table's body, furniture with boxes on it): no candidate may
// lie on the background. Every candidate's depth pixels are mostly pixels
// of the objects on the table.
TEST(SegmenterTest, RoomScenesGiveNoBackgroundCandidate) {
  const auto catalog = ThreeObjects();
  int candidates = 0, objects = 0;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    const RenderedScene scene = Render(RoomScene(catalog, 3, seed), catalog);
    const SegmentationResult result = Segmenter().Segment(scene.frame);
    ASSERT_TRUE(result.plane.has_value()) << "seed " << seed;
    EXPECT_GE(result.support_polygon.size(), 3u) << "seed " << seed;
    for (size_t i = 0; i < result.candidates.size(); ++i) {
      const cv::Mat mask = result.labels == static_cast<int>(i + 1);
      const int all = cv::countNonZero(mask);
      const int on_objects = cv::countNonZero(mask & (scene.frame.labels >= 2));
      EXPECT_GE(on_objects, 0.5 * all)
          << "seed " << seed << ": candidate " << i << " at "
          << result.candidates[i].bbox << " is background";
    }
    candidates += static_cast<int>(result.candidates.size());
    for (int label = 2; label < 2 + 3; ++label)
      objects += cv::countNonZero(scene.frame.labels == label) > 150;
  }
  // And the objects are still found (a few are hidden behind others).
  EXPECT_GE(candidates, 0.9 * objects);
}

// The object-level cases of issue 11: each scene must give exactly the
// ground-truth objects, each covered with IoU >= 0.9 over the pixels with
// depth.
void ExpectObjects(const RenderedScene& scene, const std::string& what) {
  SegmentationOptions options;
  options.method = SegmentationMethod::kObjects;
  const SegmentationResult result = Segmenter(options).Segment(scene.frame);
  SegmentationOptions split;
  split.method = SegmentationMethod::kSplit;
  EXPECT_EQ(result.candidates.size(), scene.objects.size())
      << what
      << " (split: " << Segmenter(split).Segment(scene.frame).candidates.size()
      << ")";
  const auto matches = MatchObjects(result, scene, /*valid_depth_only=*/true);
  for (size_t i = 0; i < matches.size(); ++i)
    EXPECT_GE(matches[i].iou, 0.9)
        << what << " object " << i << " (" << scene.objects[i].label << ")";
}

// Each model of `catalog` alone (TrainingViewScene), seeds 1 to
// `num_seeds`: ExpectObjects.
void ExpectEachModelWhole(const std::vector<ObjectModel>& catalog,
                          uint64_t num_seeds, const SceneOptions& options) {
  for (int model = 0; model < static_cast<int>(catalog.size()); ++model)
    for (uint64_t seed = 1; seed <= num_seeds; ++seed)
      ExpectObjects(
          Render(TrainingViewScene(catalog, model, seed, options), catalog),
          catalog[model].label + " seed " + std::to_string(seed));
}

TEST(ObjectsMethodTest, BowlMugAndPotStayWhole) {
  const std::vector<ObjectModel> catalog = {
      MakeBowl("bowl", 0.18, 0.08, cv::Vec3b(40, 160, 200)),
      MakeMug("mug", 0.085, 0.10, cv::Vec3b(200, 80, 40)),
      MakePot("pot", 0.16, 0.12, cv::Vec3b(90, 90, 110))};
  SceneOptions scene_options;
  scene_options.max_camera_distance_m = 0.9;
  ExpectEachModelWhole(catalog, 3, scene_options);
}

// Seen from 1.6 to 1.9 m, a container's thin rim gets no depth where its
// inside and outside meet: the two surfaces touch in the image only, and
// their rims, one circle together, join them.
SceneOptions FarLowView() {
  SceneOptions options;
  options.min_camera_distance_m = 1.6;
  options.max_camera_distance_m = 1.9;
  options.min_elevation_deg = 25;
  options.max_elevation_deg = 40;
  return options;
}

TEST(ObjectsMethodTest, FarContainersStayWhole) {
  const std::vector<ObjectModel> catalog = {
      MakeBowl("bowl", 0.18, 0.08, cv::Vec3b(40, 160, 200)),
      MakeBowl("wide bowl", 0.22, 0.09, cv::Vec3b(200, 200, 200)),
      MakePot("pot", 0.16, 0.12, cv::Vec3b(90, 90, 110))};
  ExpectEachModelWhole(catalog, 8, FarLowView());
}

// Two open rims side by side, 2 cm apart, fit no one circle: objects of
// one colour and height whose pieces meet in the image are never joined
// (no candidate holds a third of each). Whether each stays whole is the
// test above; here a far bowl whose inside shows no rim of its own may stay
// in two pieces (docs/segmentation.md, "where it fails").
TEST(ObjectsMethodTest, FarContainersSideBySideAreNotJoined) {
  const std::vector<ObjectModel> catalog = {
      MakeBowl("bowl", 0.18, 0.08, cv::Vec3b(200, 200, 200)),
      MakeBowl("bowl 2", 0.18, 0.08, cv::Vec3b(190, 200, 210)),
      MakeCylinder("can", 0.09, 0.08, cv::Vec3b(200, 200, 200))};
  SegmentationOptions options;
  options.method = SegmentationMethod::kObjects;
  const Segmenter segmenter(options);
  for (const auto& [first, second] : {std::pair{0, 1}, std::pair{0, 2}})
    for (uint64_t seed = 1; seed <= 8; ++seed) {
      SceneSpec spec = ArrangedScene(catalog, Arrangement::kSideBySide, first,
                                     second, seed, FarLowView());
      spec.objects[1].world_from_object.translation().x() += 0.02;
      const RenderedScene scene = Render(spec, catalog);
      const SegmentationResult result = segmenter.Segment(scene.frame);
      const std::string what = catalog[first].label + " and " +
                               catalog[second].label + " seed " +
                               std::to_string(seed);
      EXPECT_GE(result.candidates.size(), 2u) << what;
      const cv::Mat valid = scene.frame.DepthMetres() > 0.f;
      for (const Candidate& c : result.candidates) {
        const cv::Mat mask = FullMask(c, valid.size()) & valid;
        int holds = 0;
        for (const auto& object : scene.objects) {
          const cv::Mat truth =
              LabelMask(scene.color_labels, object.label_value) & valid;
          holds += cv::countNonZero(mask & truth) > cv::countNonZero(truth) / 3;
        }
        EXPECT_LE(holds, 1) << what;
      }
    }
}

TEST(ObjectsMethodTest, TouchingAndStackedBoxesStayTwo) {
  const std::vector<ObjectModel> catalog = {
      MakeBox("tall", Eigen::Vector3d(0.12, 0.10, 0.16),
              cv::Vec3b(60, 60, 180)),
      MakeBox("low", Eigen::Vector3d(0.10, 0.12, 0.08), cv::Vec3b(180, 60, 60)),
      MakeBox("top", Eigen::Vector3d(0.08, 0.07, 0.06),
              cv::Vec3b(60, 170, 60))};
  // Some seeds put the two boxes' fronts flush (side by side 2, 6, 11;
  // stacked 3, 5, 10, 12): no crease between them, and the flush split
  // separates them by colour.
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    ExpectObjects(
        Render(ArrangedScene(catalog, Arrangement::kSideBySide, 0, 1, seed),
               catalog),
        "side by side seed " + std::to_string(seed));
  }
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    ExpectObjects(
        Render(ArrangedScene(catalog, Arrangement::kStacked, 1, 2, seed),
               catalog),
        "stacked seed " + std::to_string(seed));
  }
}

// A camera low enough that a tall front object hides the middle of a low
// one behind it.
SceneOptions LowView() {
  SceneOptions options;
  options.min_elevation_deg = 30;
  options.max_elevation_deg = 40;
  options.max_camera_distance_m = 0.9;
  return options;
}

// The flush split must not cut one box or can in two at its print.
TEST(ObjectsMethodTest, PrintedObjectsStayWhole) {
  for (const TextureStyle style :
       {TextureStyle::kStripes, TextureStyle::kCheckerboard,
        TextureStyle::kPrintedLabel}) {
    for (uint64_t seed : {1, 2, 3}) {
      ObjectModel box = MakeBox("box", Eigen::Vector3d(0.14, 0.10, 0.16));
      box.texture = MakeTexture(style, cv::Vec3b(40, 60, 200), seed);
      ObjectModel can = MakeCylinder("can", 0.08, 0.15);
      can.texture = MakeTexture(style, cv::Vec3b(200, 120, 40), seed + 10);
      const std::vector<ObjectModel> catalog = {box, can};
      for (int model : {0, 1}) {
        const RenderedScene scene =
            Render(TrainingViewScene(catalog, model, seed), catalog);
        ExpectObjects(scene, TextureStyleName(style) + " " +
                                 catalog[model].label + " seed " +
                                 std::to_string(seed));
      }
    }
  }
  // A box printed in two colours, one above the other, looks like a box
  // standing flush on another, but its lower colour shows no top.
  ObjectModel two_tone = MakeBox("two_tone", Eigen::Vector3d(0.12, 0.10, 0.18));
  two_tone.texture = cv::Mat(512, 768, CV_8UC3, cv::Scalar(40, 60, 200));
  for (int face = 0; face < 4; ++face) {
    const cv::Rect cell((face % 3) * 256, (face / 3) * 256, 256, 256);
    two_tone.texture(cv::Rect(cell.x, cell.y + 128, 256, 128))
        .setTo(cv::Scalar(200, 160, 40));
  }
  const std::vector<ObjectModel> catalog = {two_tone};
  for (uint64_t seed : {1, 2, 3, 4}) {
    ExpectObjects(Render(TrainingViewScene(catalog, 0, seed), catalog),
                  "two-tone box seed " + std::to_string(seed));
  }
}

// The occluded arrangement is what it claims: the back object (scene object
// 1) shows a second visible piece of more than `min_pixels`.
bool BackObjectShowsTwoPieces(const RenderedScene& scene, int min_pixels) {
  const int back = scene.objects[1].label_value;
  return cv::countNonZero(scene.part_labels == kPartsPerObject * back + 1) >
         min_pixels;
}

TEST(ObjectsMethodTest, OccludedObjectIsOneCandidate) {
  const std::vector<ObjectModel> catalog = {
      MakeCylinder("can", 0.07, 0.24, cv::Vec3b(60, 180, 60)),
      MakeBox("long", Eigen::Vector3d(0.34, 0.08, 0.10),
              cv::Vec3b(30, 120, 220))};
  for (uint64_t seed : {1, 2, 3}) {
    const RenderedScene scene = Render(
        ArrangedScene(catalog, Arrangement::kOccluded, 0, 1, seed, LowView()),
        catalog);
    ASSERT_TRUE(BackObjectShowsTwoPieces(scene, 500)) << "seed " << seed;
    ExpectObjects(scene, "occluded seed " + std::to_string(seed));
    // The split method leaves the two pieces apart.
    SegmentationOptions split;
    split.method = SegmentationMethod::kSplit;
    EXPECT_EQ(Segmenter(split).Segment(scene.frame).candidates.size(), 3u);
  }
}

// The fast hull and dilation stand in for OpenCV's own: they must agree with
// it exactly, not approximately.
TEST(SegmentationInternalTest, HullCandidatesKeepTheHull) {
  cv::RNG rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<cv::Point2f> points;
    const int n = 20 + trial * 97;
    // Discs, squares (many points on the hull's edges) and repeated points.
    for (int i = 0; i < n; ++i) {
      cv::Point2f p(rng.uniform(-0.4f, 0.6f), rng.uniform(-0.3f, 0.5f));
      if (trial % 3 == 0)
        p = cv::Point2f(cvRound(p.x * 50) / 50.f, cvRound(p.y * 50) / 50.f);
      if (trial % 3 == 1 && std::hypot(p.x - 0.1, p.y - 0.1) > 0.3) continue;
      points.push_back(p);
    }
    const std::vector<cv::Point2f> kept = internal::HullCandidates(points);
    EXPECT_LE(kept.size(), points.size());
    if (points.size() > 200) {
      EXPECT_LT(kept.size(), points.size() / 2);
    }
    std::vector<cv::Point2f> hull_all, hull_kept;
    cv::convexHull(points, hull_all);
    cv::convexHull(kept, hull_kept);
    EXPECT_EQ(hull_all, hull_kept) << "trial " << trial;
    const cv::RotatedRect a = cv::minAreaRect(points);
    const cv::RotatedRect b = cv::minAreaRect(kept);
    EXPECT_EQ(a.center, b.center) << "trial " << trial;
    EXPECT_EQ(a.size, b.size) << "trial " << trial;
    EXPECT_EQ(a.angle, b.angle) << "trial " << trial;
  }
}

TEST(SegmentationInternalTest, DilateDiscEqualsTheEllipseDilation) {
  cv::RNG rng(11);
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(7, 1), cv::Size(1, 9),
                              cv::Size(40, 30), cv::Size(123, 77)}) {
    for (int radius : {0, 1, 2, 4, 7, 15, 40}) {
      cv::Mat src(size, CV_8UC1);
      rng.fill(src, cv::RNG::UNIFORM, 0, 100);
      src = src > 97;  // Sparse 0 / 255.
      cv::Mat expected;
      cv::dilate(
          src, expected,
          cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                    cv::Size(2 * radius + 1, 2 * radius + 1)));
      const cv::Mat got = internal::DilateDisc(src, radius);
      EXPECT_EQ(cv::countNonZero(got != expected), 0)
          << size << " radius " << radius;
    }
  }
}

// A lying object so flat that its pieces show no height of their own (only
// their tops) is still joined behind the object that splits it: neither
// piece stands on the other.
TEST(ObjectsMethodTest, FlatOccludedObjectIsOneCandidate) {
  const std::vector<ObjectModel> catalog = {
      MakeCylinder("can", 0.07, 0.24, cv::Vec3b(60, 180, 60)),
      MakeBox("tray", Eigen::Vector3d(0.34, 0.10, 0.012),
              cv::Vec3b(30, 120, 220))};
  for (uint64_t seed : {1, 2, 3}) {
    const RenderedScene scene = Render(
        ArrangedScene(catalog, Arrangement::kOccluded, 0, 1, seed), catalog);
    ASSERT_TRUE(BackObjectShowsTwoPieces(scene, 300)) << "seed " << seed;
    ExpectObjects(scene, "flat occluded seed " + std::to_string(seed));
  }
}

}  // namespace
}  // namespace objrec
