#include "objrec/synth/render.h"

#include <gtest/gtest.h>

#include <array>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "objrec/core/error.h"

namespace objrec {
namespace {

RenderOptions Exact() {
  RenderOptions options;
  options.depth_noise = false;
  options.color_noise_sigma = 0;
  options.depth_format = DepthFormat::kMetres32F;
  return options;
}

Camera HighResCamera() { return KinectDepthCamera().Scaled(2.0); }

// A spec with the given objects and camera, no random parts.
SceneSpec FixedSpec(const std::vector<PlacedObject>& objects,
                    const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                    const Camera& camera) {
  SceneSpec spec;
  spec.objects = objects;
  spec.depth_camera = camera;
  spec.world_from_depth_camera = LookAt(eye, target);
  return spec;
}

PlacedObject Place(int model, double x, double y, double yaw) {
  PlacedObject placed;
  placed.model = model;
  placed.world_from_object.linear() =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  placed.world_from_object.translation() = Eigen::Vector3d(x, y, 0);
  return placed;
}

// For every pixel with a depth and an object label: the worst ratio of its
// distance to the object's surface over `tolerance(z, ray length)`.
template <typename Tolerance>
double WorstSurfaceRatio(const RenderedScene& scene,
                         const std::vector<ObjectModel>& catalog,
                         Tolerance tolerance, int* checked) {
  const Frame& frame = scene.frame;
  double worst = 0;
  *checked = 0;
  for (int v = 0; v < frame.depth.rows; ++v) {
    for (int u = 0; u < frame.depth.cols; ++u) {
      const int label = frame.labels.at<int>(v, u);
      const double z = frame.DepthAt(u, v);
      if (label < kLabelFirstObject || z <= 0) continue;
      const ObjectGroundTruth& truth = scene.objects[label - kLabelFirstObject];
      const Eigen::Vector3d p_depth = frame.depth_camera.Unproject(u, v, z);
      const Eigen::Vector3d p_object =
          truth.depth_camera_from_object.inverse() * p_depth;
      const double distance = DistanceToSurface(catalog[truth.model], p_object);
      worst = std::max(worst, distance / tolerance(z, p_depth.norm() / z));
      ++*checked;
    }
  }
  return worst;
}

// FNV-1a over the bytes of the images of a rendered scene.
uint64_t ImageHash(const RenderedScene& scene) {
  uint64_t hash = 1469598103934665603ull;
  for (const cv::Mat* image :
       {&scene.frame.color, &scene.frame.depth, &scene.frame.labels,
        &scene.color_labels, &scene.part_labels}) {
    const cv::Mat m = image->isContinuous() ? *image : image->clone();
    const uchar* bytes = m.ptr<uchar>();
    for (size_t i = 0; i < m.total() * m.elemSize(); ++i) {
      hash = (hash ^ bytes[i]) * 1099511628211ull;
    }
  }
  return hash;
}

TEST(RenderTest, DepthNoiseSigmaFollowsTheKinectModel) {
  EXPECT_DOUBLE_EQ(DepthNoiseSigma(0.4), 0.0012);
  EXPECT_NEAR(DepthNoiseSigma(1.4), 0.0012 + 0.0019, 1e-15);
  EXPECT_GT(DepthNoiseSigma(3.0), DepthNoiseSigma(2.0));
}

TEST(RenderTest, ExactDepthLiesOnTheObjectSurfaces) {
  const std::vector<ObjectModel> catalog = MakeCatalog(6, 21);
  const SceneSpec spec = RandomScene(catalog, 6, 3);
  const RenderedScene scene = Render(spec, catalog, Exact());
  ASSERT_EQ(scene.frame.depth.type(), CV_32FC1);
  int checked = 0;
  const double worst = WorstSurfaceRatio(
      scene, catalog, [](double, double) { return 1e-4; }, &checked);
  EXPECT_GT(checked, 3000);
  EXPECT_LT(worst, 1.0);
}

TEST(RenderTest, NoisyDepthStaysWithinThreeSigmaOfTheSurfaces) {
  const std::vector<ObjectModel> catalog = MakeCatalog(6, 21);
  const SceneSpec spec = RandomScene(catalog, 6, 3);
  const RenderedScene scene = Render(spec, catalog);
  ASSERT_EQ(scene.frame.depth.type(), CV_16UC1);
  EXPECT_DOUBLE_EQ(scene.frame.depth_scale_m, 0.001);
  int checked = 0;
  // Axial noise moves the point along its ray by up to (3 sigma + half a
  // millimetre of rounding) times the ray's length per unit depth.
  const double worst = WorstSurfaceRatio(
      scene, catalog,
      [](double z, double ray_length) {
        return (3 * DepthNoiseSigma(z) + 0.001) * ray_length + 1e-5;
      },
      &checked);
  EXPECT_GT(checked, 3000);
  EXPECT_LT(worst, 1.0);

  // The noise is really there, with about the model's spread: compare with
  // the exact depth over the table.
  const RenderedScene exact = Render(spec, catalog, Exact());
  double sum_sq = 0, sigma_sq = 0;
  int n = 0, object_pixels = 0, object_valid = 0;
  for (int v = 0; v < scene.frame.depth.rows; ++v) {
    for (int u = 0; u < scene.frame.depth.cols; ++u) {
      const int label = scene.frame.labels.at<int>(v, u);
      const double z = scene.frame.DepthAt(u, v);
      const double truth = exact.frame.DepthAt(u, v);
      if (label >= kLabelFirstObject) {
        ++object_pixels;
        object_valid += z > 0;
      }
      if (label != kLabelTable || z <= 0) continue;
      sum_sq += (z - truth) * (z - truth);
      sigma_sq += DepthNoiseSigma(truth) * DepthNoiseSigma(truth);
      ++n;
    }
  }
  ASSERT_GT(n, 10000);
  const double ratio = std::sqrt(sum_sq / sigma_sq);
  // Rounding to millimetres adds about 0.29 mm of spread.
  EXPECT_GT(ratio, 0.9);
  EXPECT_LT(ratio, 1.2);
  // Dropout removes some object pixels (edges, grazing angles), not most.
  EXPECT_LT(object_valid, object_pixels);
  EXPECT_GT(object_valid, 0.8 * object_pixels);
}

TEST(RenderTest, KnownBoxGivesItsSize) {
  std::vector<ObjectModel> catalog = {MakeBox(
      "box", Eigen::Vector3d(0.20, 0.10, 0.05), cv::Vec3b(30, 60, 200))};
  const PlacedObject placed = Place(0, 0.05, -0.03, 0.4);
  // Elevated oblique view: the top and two side faces are visible.
  const SceneSpec spec =
      FixedSpec({placed}, Eigen::Vector3d(0.55, -0.45, 0.6),
                Eigen::Vector3d(0.05, -0.03, 0.02), HighResCamera());
  const RenderedScene scene = Render(spec, catalog, Exact());
  const Frame& frame = scene.frame;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9);
  Eigen::Vector3d hi = -lo;
  int n = 0;
  const Eigen::Isometry3d object_from_depth =
      scene.objects[0].depth_camera_from_object.inverse();
  for (int v = 0; v < frame.depth.rows; ++v) {
    for (int u = 0; u < frame.depth.cols; ++u) {
      if (frame.labels.at<int>(v, u) != kLabelFirstObject) continue;
      const Eigen::Vector3d p =
          object_from_depth *
          frame.depth_camera.Unproject(u, v, frame.DepthAt(u, v));
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      ++n;
    }
  }
  ASSERT_GT(n, 10000);
  const Eigen::Vector3d extent = hi - lo;
  EXPECT_NEAR(extent.x(), 0.20, 0.002);
  EXPECT_NEAR(extent.y(), 0.10, 0.002);
  EXPECT_NEAR(extent.z(), 0.05, 0.002);
  EXPECT_EQ(scene.objects[0].visible_pixels, n);
  EXPECT_EQ(scene.objects[0].label, "box");
  EXPECT_TRUE(
      scene.objects[0].world_from_object.isApprox(placed.world_from_object));
}

TEST(RenderTest, TablePixelsFitThePlaneAtTheCameraHeight) {
  std::vector<ObjectModel> catalog = {MakeSphere("ball", 0.08)};
  const Eigen::Vector3d eye(0.1, -0.6, 0.75);
  const SceneSpec spec = FixedSpec(
      {Place(0, 0, 0, 0)}, eye, Eigen::Vector3d::Zero(), KinectDepthCamera());
  const RenderedScene scene = Render(spec, catalog, Exact());
  const Frame& frame = scene.frame;
  const Eigen::Isometry3d world_from_depth = scene.world_from_depth_camera;
  // The world's normal (0, 0, 1) seen in the camera frame, and the camera's
  // height above the plane.
  const Eigen::Vector3d normal = world_from_depth.linear().transpose().col(2);
  int n = 0;
  double worst = 0, worst_height = 0;
  for (int v = 0; v < frame.depth.rows; ++v) {
    for (int u = 0; u < frame.depth.cols; ++u) {
      if (frame.labels.at<int>(v, u) != kLabelTable) continue;
      const Eigen::Vector3d p =
          frame.depth_camera.Unproject(u, v, frame.DepthAt(u, v));
      worst = std::max(worst, std::abs((world_from_depth * p).z()));
      // Height of the camera over the plane through p.
      worst_height = std::max(worst_height, std::abs(-normal.dot(p) - eye.z()));
      ++n;
    }
  }
  EXPECT_GT(n, 100000);
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT(worst_height, 1e-4);
  // Outside the table there is nothing: label 0 and no depth.
  int background = 0;
  for (int v = 0; v < frame.depth.rows; ++v) {
    for (int u = 0; u < frame.depth.cols; ++u) {
      if (frame.labels.at<int>(v, u) != kLabelBackground) continue;
      ++background;
      EXPECT_EQ(frame.DepthAt(u, v), 0.f);
    }
  }
  EXPECT_GT(background, 0);
}

TEST(RenderTest, SameSeedIsBitIdenticalOtherSeedDiffers) {
  const std::vector<ObjectModel> catalog = MakeCatalog(5, 8);
  const RenderedScene a = Render(RandomScene(catalog, 4, 12), catalog);
  const RenderedScene b = Render(RandomScene(catalog, 4, 12), catalog);
  const RenderedScene c = Render(RandomScene(catalog, 4, 13), catalog);
  EXPECT_EQ(cv::norm(a.frame.color, b.frame.color, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.frame.depth, b.frame.depth, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.frame.labels, b.frame.labels, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a.frame.color, c.frame.color, cv::NORM_L1), 0);
  EXPECT_GT(cv::norm(a.frame.depth, c.frame.depth, cv::NORM_L1), 0);
  EXPECT_NO_THROW(a.frame.Check());
  EXPECT_TRUE(a.frame.IsRegistered());
  EXPECT_EQ(cv::norm(a.frame.labels, a.color_labels, cv::NORM_INF), 0);
}

TEST(RenderTest, ColourCameraLabelsAgreeWithProjectedDepthPoints) {
  const std::vector<ObjectModel> catalog = MakeCatalog(6, 5);
  SceneOptions options;
  options.separate_color_camera = true;
  const SceneSpec spec = RandomScene(catalog, 5, 4, options);
  const RenderedScene scene = Render(spec, catalog);
  const Frame& frame = scene.frame;
  ASSERT_NO_THROW(frame.Check());
  EXPECT_FALSE(frame.IsRegistered());
  EXPECT_EQ(frame.color.cols, 1280);
  EXPECT_EQ(frame.color.rows, 960);
  EXPECT_EQ(scene.color_labels.size(), frame.color.size());
  EXPECT_EQ(frame.labels.size(), frame.depth.size());
  ASSERT_TRUE(frame.world_from_camera.has_value());
  EXPECT_TRUE(frame.world_from_camera->isApprox(
      scene.world_from_depth_camera * frame.color_from_depth.inverse()));
  int projected = 0, agree = 0;
  for (int v = 0; v < frame.depth.rows; ++v) {
    for (int u = 0; u < frame.depth.cols; ++u) {
      const int label = frame.labels.at<int>(v, u);
      const float z = frame.DepthAt(u, v);
      if (label < kLabelFirstObject || z <= 0) continue;
      const Eigen::Vector3d p =
          frame.color_from_depth * frame.depth_camera.Unproject(u, v, z);
      const Eigen::Vector2d pixel = frame.color_camera.Project(p);
      if (!frame.color_camera.Contains(pixel)) continue;
      ++projected;
      agree += scene.color_labels.at<int>(
                   static_cast<int>(std::lround(pixel.y())),
                   static_cast<int>(std::lround(pixel.x()))) == label;
    }
  }
  ASSERT_GT(projected, 3000);
  EXPECT_GT(agree, 0.95 * projected);
  // Ground truth counts match the label images; the colour grid has about
  // four times as many pixels per object.
  for (const ObjectGroundTruth& truth : scene.objects) {
    EXPECT_EQ(truth.visible_pixels,
              cv::countNonZero(LabelMask(frame.labels, truth.label_value)));
    EXPECT_EQ(
        truth.visible_color_pixels,
        cv::countNonZero(LabelMask(scene.color_labels, truth.label_value)));
    EXPECT_GT(truth.visible_color_pixels, 3 * truth.visible_pixels);
    EXPECT_LT(truth.visible_color_pixels, 5 * truth.visible_pixels);
    EXPECT_TRUE(truth.camera_from_object.isApprox(
        frame.world_from_camera->inverse() * truth.world_from_object));
  }
}

TEST(RenderTest, LightingChangesColourOnly) {
  const std::vector<ObjectModel> catalog = MakeCatalog(5, 8);
  SceneSpec spec = RandomScene(catalog, 4, 30);
  const RenderedScene a = Render(spec, catalog);
  spec.lighting.ambient *= 0.6;
  spec.lighting.direction = Eigen::Vector3d(-0.5, 0.4, 0.77).normalized();
  const RenderedScene b = Render(spec, catalog);
  EXPECT_EQ(cv::norm(a.frame.depth, b.frame.depth, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.frame.labels, b.frame.labels, cv::NORM_INF), 0);
  cv::Mat difference;
  cv::absdiff(a.frame.color, b.frame.color, difference);
  EXPECT_GT(cv::mean(difference)[0], 5.0);
}

TEST(RenderTest, PartialOcclusionHidesPartOfTheBackObject) {
  const std::vector<ObjectModel> catalog = MakeCatalog(6, 9);
  SceneOptions options;
  options.occlusion = true;
  int occluded = 0;
  for (uint64_t seed = 0; seed < 4; ++seed) {
    SceneSpec spec = RandomScene(catalog, 2, seed, options);
    const RenderedScene both = Render(spec, catalog, Exact());
    spec.objects.erase(spec.objects.begin());
    const RenderedScene alone = Render(spec, catalog, Exact());
    const int with_occluder = both.objects[1].visible_pixels;
    const int without = alone.objects[0].visible_pixels;
    EXPECT_LE(with_occluder, without);
    occluded += with_occluder < 0.95 * without && with_occluder > 0;
  }
  EXPECT_GE(occluded, 2);
}

TEST(RenderTest, TrainingViewShowsTheObjectAlone) {
  const std::vector<ObjectModel> catalog = MakeCatalog(4, 6);
  const RenderedScene view = RenderTrainingView(catalog, 1, 3);
  ASSERT_EQ(view.objects.size(), 1u);
  EXPECT_EQ(view.objects[0].label, catalog[1].label);
  EXPECT_GT(view.objects[0].visible_pixels, 500);
  const cv::Rect box = view.objects[0].color_bbox;
  const cv::Point centre = (box.tl() + box.br()) / 2;
  EXPECT_NEAR(centre.x, 320, 80);
  EXPECT_NEAR(centre.y, 240, 80);
  double max_label = 0;
  cv::minMaxLoc(view.frame.labels, nullptr, &max_label);
  EXPECT_EQ(max_label, kLabelFirstObject);
}

TEST(RenderTest, PrintedLabelObjectShowsManyCornersPlainFew) {
  std::vector<ObjectModel> catalog = {
      MakeBox("printed", Eigen::Vector3d(0.16, 0.12, 0.10),
              cv::Vec3b(40, 160, 220)),
      MakeBox("plain", Eigen::Vector3d(0.16, 0.12, 0.10),
              cv::Vec3b(40, 160, 220))};
  catalog[0].texture =
      MakeTexture(TextureStyle::kPrintedLabel, catalog[0].color, 4);
  auto corners_inside = [&](int model) {
    const SceneSpec spec =
        FixedSpec({Place(model, 0, 0, 0.3)}, Eigen::Vector3d(0.45, -0.35, 0.55),
                  Eigen::Vector3d(0, 0, 0.05), HighResCamera());
    const RenderedScene scene = Render(spec, catalog);
    cv::Mat mask = LabelMask(scene.color_labels, kLabelFirstObject);
    // Stay away from the silhouette.
    cv::erode(mask, mask, cv::Mat(), cv::Point(-1, -1), 6);
    std::vector<cv::KeyPoint> keypoints;
    cv::SIFT::create()->detect(scene.frame.color, keypoints, mask);
    return static_cast<int>(keypoints.size());
  };
  const int printed = corners_inside(0);
  const int plain = corners_inside(1);
  // The plain box keeps a few keypoints where its shaded faces meet.
  EXPECT_GT(printed, 50) << "plain: " << plain;
  EXPECT_LT(plain, 30) << "printed: " << printed;
  EXPECT_GT(printed, 10 * plain);
}

TEST(RenderTest, FloorAndOptionErrors) {
  std::vector<ObjectModel> catalog = {MakeSphere("ball", 0.08)};
  SceneSpec spec = FixedSpec({Place(0, 0, 0, 0)}, Eigen::Vector3d(0, -1.2, 0.7),
                             Eigen::Vector3d::Zero(), KinectDepthCamera());
  spec.table.floor = true;
  const RenderedScene scene = Render(spec, catalog, Exact());
  // Beyond the table the floor has depth but label 0.
  int floor_pixels = 0;
  for (int v = 0; v < scene.frame.depth.rows; ++v) {
    for (int u = 0; u < scene.frame.depth.cols; ++u) {
      floor_pixels += scene.frame.labels.at<int>(v, u) == kLabelBackground &&
                      scene.frame.DepthAt(u, v) > 0;
    }
  }
  EXPECT_GT(floor_pixels, 1000);
  RenderOptions bad;
  bad.discontinuity_dropout = 2;
  EXPECT_THROW(Render(spec, catalog, bad), Error);
  spec.objects[0].model = 1;
  EXPECT_THROW(Render(spec, catalog), Error);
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

// Containers: seen from above, the inside is visible (depth beyond the rim)
// and every hit lies on the model's surface; the mug's handle shows beside
// the body.
TEST(RenderTest, ContainersShowTheirInsideAndHandle) {
  const std::vector<ObjectModel> catalog = {
      MakeBowl("bowl", 0.16, 0.07, cv::Vec3b(40, 160, 200)),
      MakePot("pot", 0.14, 0.12, cv::Vec3b(90, 90, 90)),
      MakeMug("mug", 0.08, 0.10, cv::Vec3b(200, 80, 40))};
  for (int model = 0; model < 3; ++model) {
    const ObjectModel& m = catalog[model];
    const Eigen::Vector3d eye(0.0, -0.45, 0.55);
    const SceneSpec spec =
        FixedSpec({Place(model, 0, 0, 0)}, eye, {0, 0, 0.5 * m.size_m.z()},
                  KinectDepthCamera());
    const RenderedScene scene = Render(spec, catalog, Exact());
    const Eigen::Isometry3d depth_from_object =
        scene.objects[0].depth_camera_from_object;
    const Eigen::Isometry3d object_from_depth = depth_from_object.inverse();
    const cv::Mat points = scene.frame.DepthPoints();
    int object_pixels = 0, inside = 0, handle = 0;
    double worst = 0;
    for (int v = 0; v < points.rows; ++v)
      for (int u = 0; u < points.cols; ++u) {
        if (scene.frame.labels.at<int>(v, u) != kLabelFirstObject) continue;
        const cv::Vec3f q = points.at<cv::Vec3f>(v, u);
        const Eigen::Vector3d p =
            object_from_depth * Eigen::Vector3d(q[0], q[1], q[2]);
        ++object_pixels;
        worst = std::max(worst, DistanceToSurface(m, p));
        const double rho = std::hypot(p.x(), p.y());
        // Inside: on or within the inner wall, below the rim (a bowl's
        // inside also lies within the rim radius minus half the wall).
        const double r = 0.5 * m.size_m.x(), h = m.size_m.z();
        const double sphere = (r * r + h * h) / (2 * h);
        const bool within = m.shape == ObjectModel::Shape::kBowl
                                ? (p - Eigen::Vector3d(0, 0, sphere)).norm() <
                                      sphere - 0.5 * m.wall_m
                                : rho < r - 0.5 * m.wall_m;
        if (within && p.z() < h - 1e-3) ++inside;
        if (rho > 0.5 * m.size_m.x() + 0.003) ++handle;
      }
    EXPECT_GT(object_pixels, 2000) << m.label;
    EXPECT_LT(worst, 1e-4) << m.label;
    EXPECT_GT(inside, object_pixels / 10) << m.label;
    if (m.shape == ObjectModel::Shape::kMug) {
      EXPECT_GT(handle, 50) << m.label;
    } else {
      EXPECT_EQ(handle, 0) << m.label;
    }
  }
  EXPECT_THROW(MakeBowl("flat", 0.10, 0.08), Error);
  EXPECT_THROW(MakePot("thick", 0.02, 0.1, cv::Vec3b(), 0.02), Error);
}

// The arranged scenes: touching objects are one connected region, stacked
// ones stand on each other, and the occluded object shows two pieces.
TEST(RenderTest, ArrangedScenesHaveTheirPartGroundTruth) {
  const std::vector<ObjectModel> catalog = {
      MakeBox("a", Eigen::Vector3d(0.12, 0.10, 0.16), cv::Vec3b(60, 60, 180)),
      MakeBox("b", Eigen::Vector3d(0.10, 0.10, 0.08), cv::Vec3b(180, 60, 60)),
      MakeCylinder("can", 0.06, 0.26, cv::Vec3b(60, 180, 60)),
      MakeBox("long", Eigen::Vector3d(0.32, 0.08, 0.10),
              cv::Vec3b(30, 120, 220))};
  for (uint64_t seed : {1, 2}) {
    const RenderedScene side =
        Render(ArrangedScene(catalog, Arrangement::kSideBySide, 0, 1, seed),
               catalog, Exact());
    const RenderedScene stacked =
        Render(ArrangedScene(catalog, Arrangement::kStacked, 0, 1, seed),
               catalog, Exact());
    const RenderedScene occluded = Render(
        ArrangedScene(catalog, Arrangement::kOccluded, 2, 3, seed, LowView()),
        catalog, Exact());
    for (const RenderedScene* scene : {&side, &stacked, &occluded}) {
      ASSERT_EQ(scene->objects.size(), 2u);
      EXPECT_GT(scene->objects[0].visible_pixels, 1000);
      EXPECT_GT(scene->objects[1].visible_pixels, 1000);
    }
    // Object and part labels agree.
    for (int v = 0; v < occluded.part_labels.rows; ++v)
      for (int u = 0; u < occluded.part_labels.cols; ++u) {
        const int part = occluded.part_labels.at<int>(v, u);
        if (part)
          ASSERT_EQ(part / kPartsPerObject,
                    occluded.frame.labels.at<int>(v, u));
      }
    EXPECT_GT(cv::countNonZero(occluded.part_labels ==
                               kPartsPerObject * (kLabelFirstObject + 1) + 1),
              300)
        << "seed " << seed << ": the back object shows two pieces";
    // The stacked box's bottom rests on the lower box's top.
    EXPECT_NEAR(stacked.objects[1].world_from_object.translation().z(), 0.16,
                1e-12);
    EXPECT_EQ(cv::countNonZero(side.part_labels ==
                               kPartsPerObject * kLabelFirstObject + 1),
              0);
  }
}

// Pins the output of the default renderer (x86-64, no FMA contraction):
// new scene features must leave default scenes bit-identical.
TEST(RenderTest, DefaultScenesRenderAsBefore) {
  const std::vector<ObjectModel> catalog = MakeCatalog(6, 7);
  SceneOptions separate;
  separate.separate_color_camera = true;
  separate.occlusion = true;
  const RenderedScene registered = Render(RandomScene(catalog, 6, 11), catalog);
  const RenderedScene with_color_camera =
      Render(RandomScene(catalog, 4, 12, separate), catalog);
  EXPECT_EQ(ImageHash(registered), 404364792086623960u);
  EXPECT_EQ(ImageHash(with_color_camera), 6632408712040543593u);
}

bool IsRoomSurface(int surface) {
  return surface >= static_cast<int>(Surface::kTableBody);
}

// The room is drawn, and all of it is background: walls, floor, the table's
// body and the furniture have label 0 and lie outside the table top, the
// walls beyond its far edge or beside it.
TEST(RenderTest, RoomIsRenderedAsBackground) {
  const std::vector<ObjectModel> catalog = MakeCatalog(5, 7);
  const SceneOptions options;
  const double hx = 0.5 * options.table.size_m.x();
  const double hy = 0.5 * options.table.size_m.y();
  std::array<int, 8> seeds_with{};  // Seeds showing each Surface.
  const int num_seeds = 10;
  for (int seed = 0; seed < num_seeds; ++seed) {
    const RenderedScene scene =
        Render(RoomScene(catalog, 5, seed), catalog, Exact());
    const Frame& frame = scene.frame;
    ASSERT_EQ(scene.surfaces.type(), CV_8UC1);
    std::array<int, 8> count{};
    int wall_depth_pixels = 0;
    for (int v = 0; v < frame.labels.rows; ++v) {
      for (int u = 0; u < frame.labels.cols; ++u) {
        const int surface = scene.surfaces.at<uint8_t>(v, u);
        const int label = frame.labels.at<int>(v, u);
        ASSERT_LT(surface, 8);
        ++count[surface];
        if (surface == static_cast<int>(Surface::kTableTop)) {
          ASSERT_EQ(label, kLabelTable);
        } else if (surface == static_cast<int>(Surface::kObject)) {
          ASSERT_GE(label, kLabelFirstObject);
        } else {
          ASSERT_EQ(label, kLabelBackground)
              << "seed " << seed << " pixel " << u << "," << v;
        }
        const double z = frame.DepthAt(u, v);
        if (!IsRoomSurface(surface) || z <= 0) continue;
        const Eigen::Vector3d p = scene.world_from_depth_camera *
                                  frame.depth_camera.Unproject(u, v, z);
        if (surface == static_cast<int>(Surface::kWall)) {
          ++wall_depth_pixels;
          ASSERT_TRUE(p.y() >= hy - 1e-4 || std::abs(p.x()) >= hx)
              << "seed " << seed << ": a wall point on the table";
        } else {
          // Nothing of the room rises above the table top within its
          // rectangle.
          ASSERT_FALSE(std::abs(p.x()) < hx - 1e-4 &&
                       std::abs(p.y()) < hy - 1e-4 && p.z() > -1e-4)
              << "seed " << seed;
        }
      }
    }
    EXPECT_GT(wall_depth_pixels, 2000) << "seed " << seed;
    for (int k = 0; k < 8; ++k) seeds_with[k] += count[k] > 100;
  }
  EXPECT_EQ(seeds_with[static_cast<int>(Surface::kNone)], 0)
      << "the room leaves no hole";
  EXPECT_EQ(seeds_with[static_cast<int>(Surface::kWall)], num_seeds);
  EXPECT_GE(seeds_with[static_cast<int>(Surface::kFloor)], 3);
  EXPECT_GE(seeds_with[static_cast<int>(Surface::kTableBody)], 3);
  EXPECT_GE(seeds_with[static_cast<int>(Surface::kFurniture)], 6);
  EXPECT_GE(seeds_with[static_cast<int>(Surface::kFurnitureObject)], 1);
}

// The room is behind and below what stands on the table: removing it
// changes no label, no part and no colour of the table and the objects.
TEST(RenderTest, RoomLeavesTableAndObjectsUnchanged) {
  const std::vector<ObjectModel> catalog = MakeCatalog(6, 21);
  SceneOptions separate;
  separate.separate_color_camera = true;
  for (int seed = 0; seed < 4; ++seed) {
    const SceneSpec spec =
        RoomScene(catalog, 6, seed, seed % 2 ? separate : SceneOptions{});
    SceneSpec bare = spec;
    bare.room = Room{};
    bare.table.floor = false;
    const RenderedScene room = Render(spec, catalog);
    const RenderedScene without = Render(bare, catalog);
    EXPECT_EQ(cv::countNonZero(room.frame.labels != without.frame.labels), 0)
        << "seed " << seed;
    EXPECT_EQ(cv::countNonZero(room.color_labels != without.color_labels), 0);
    EXPECT_EQ(cv::countNonZero(room.part_labels != without.part_labels), 0);
    for (size_t i = 0; i < spec.objects.size(); ++i) {
      EXPECT_EQ(room.objects[i].visible_pixels,
                without.objects[i].visible_pixels);
      EXPECT_EQ(room.objects[i].bbox, without.objects[i].bbox);
    }
    cv::Mat differs;
    cv::compare(room.frame.color.reshape(1), without.frame.color.reshape(1),
                differs, cv::CMP_NE);
    differs = differs.reshape(3);
    const cv::Mat foreground = room.color_labels != kLabelBackground;
    int changed = 0;
    for (int v = 0; v < differs.rows; ++v)
      for (int u = 0; u < differs.cols; ++u)
        changed += foreground.at<uint8_t>(v, u) &&
                   differs.at<cv::Vec3b>(v, u) != cv::Vec3b(0, 0, 0);
    EXPECT_EQ(changed, 0) << "seed " << seed;
    // And the room is really there.
    EXPECT_GT(cv::countNonZero(room.frame.depth != without.frame.depth), 20000);
  }
}

TEST(RenderTest, RoomScenesAreDeterministicPerSeed) {
  const std::vector<ObjectModel> catalog = MakeCatalog(4, 3);
  const uint64_t a = ImageHash(Render(RoomScene(catalog, 4, 5), catalog));
  EXPECT_EQ(ImageHash(Render(RoomScene(catalog, 4, 5), catalog)), a);
  EXPECT_NE(ImageHash(Render(RoomScene(catalog, 4, 6), catalog)), a);
}

// A room that is turned off explicitly gives the default scene.
TEST(RenderTest, RoomOffIsTheDefaultScene) {
  const std::vector<ObjectModel> catalog = MakeCatalog(4, 3);
  SceneOptions off;
  off.room.enabled = false;
  const SceneSpec spec = RandomScene(catalog, 4, 9, off);
  EXPECT_TRUE(spec.room.empty());
  EXPECT_FALSE(spec.table.floor);
  EXPECT_EQ(ImageHash(Render(spec, catalog)),
            ImageHash(Render(RandomScene(catalog, 4, 9), catalog)));
}

}  // namespace
}  // namespace objrec
