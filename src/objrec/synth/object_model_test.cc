#include "objrec/synth/object_model.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <set>

#include "objrec/core/error.h"

namespace objrec {
namespace {

int CornerCount(const cv::Mat& texture) {
  cv::Mat gray;
  cv::cvtColor(texture, gray, cv::COLOR_BGR2GRAY);
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(gray, corners, 1000, 0.05, 5);
  return static_cast<int>(corners.size());
}

TEST(ObjectModelTest, DistanceToSurfaceOfBox) {
  const ObjectModel box = MakeBox("b", Eigen::Vector3d(0.2, 0.1, 0.05));
  EXPECT_NEAR(DistanceToSurface(box, {0.1, 0.0, 0.02}), 0.0, 1e-12);
  EXPECT_NEAR(DistanceToSurface(box, {0.0, 0.0, 0.05}), 0.0, 1e-12);
  EXPECT_NEAR(DistanceToSurface(box, {0.0, 0.0, 0.02}), 0.02, 1e-12);
  EXPECT_NEAR(DistanceToSurface(box, {0.15, 0.0, 0.02}), 0.05, 1e-12);
  // Beyond a corner: Euclidean distance to it.
  EXPECT_NEAR(DistanceToSurface(box, {0.13, 0.09, 0.05}), 0.05, 1e-12);
}

TEST(ObjectModelTest, DistanceToSurfaceOfCylinderAndSphere) {
  const ObjectModel cylinder = MakeCylinder("c", 0.08, 0.12);
  EXPECT_NEAR(DistanceToSurface(cylinder, {0.04, 0.0, 0.06}), 0.0, 1e-12);
  EXPECT_NEAR(DistanceToSurface(cylinder, {0.0, 0.0, 0.06}), 0.04, 1e-12);
  EXPECT_NEAR(DistanceToSurface(cylinder, {0.0, 0.0, 0.15}), 0.03, 1e-12);
  EXPECT_NEAR(DistanceToSurface(cylinder, {0.0, 0.07, 0.06}), 0.03, 1e-12);
  const ObjectModel sphere = MakeSphere("s", 0.1);
  EXPECT_NEAR(DistanceToSurface(sphere, {0.0, 0.0, 0.0}), 0.0, 1e-12);
  EXPECT_NEAR(DistanceToSurface(sphere, {0.0, 0.0, 0.05}), 0.05, 1e-12);
  EXPECT_NEAR(DistanceToSurface(sphere, {0.0, 0.08, 0.05}), 0.03, 1e-12);
}

TEST(ObjectModelTest, IntersectRayHitsEachPrimitiveFromOutside) {
  const Eigen::Vector3d down(0, 0, -2);  // Not unit length on purpose.
  const ObjectModel box = MakeBox("b", Eigen::Vector3d(0.2, 0.1, 0.05));
  auto hit = IntersectRay(box, {0.01, 0.02, 1.0}, down);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 0.475, 1e-12);
  EXPECT_NEAR(hit->normal.z(), 1.0, 1e-12);

  auto side = IntersectRay(box, {1.0, 0.0, 0.02}, {-1, 0, 0});
  ASSERT_TRUE(side);
  EXPECT_NEAR(side->t, 0.9, 1e-12);
  EXPECT_NEAR(side->normal.x(), 1.0, 1e-12);
  // Face +x maps into the atlas cell (0, 0).
  EXPECT_LE(side->uv.x(), 1.0 / 3.0);
  EXPECT_LE(side->uv.y(), 0.5);

  const ObjectModel cylinder = MakeCylinder("c", 0.08, 0.12);
  auto top = IntersectRay(cylinder, {0.0, 0.0, 1.0}, down);
  ASSERT_TRUE(top);
  EXPECT_NEAR(top->t, (1.0 - 0.12) / 2.0, 1e-12);
  auto flank = IntersectRay(cylinder, {0.0, -1.0, 0.06}, {0, 1, 0});
  ASSERT_TRUE(flank);
  EXPECT_NEAR(flank->t, 0.96, 1e-12);
  EXPECT_NEAR(flank->normal.y(), -1.0, 1e-12);
  EXPECT_FALSE(IntersectRay(cylinder, {0.0, -1.0, 0.13}, {0, 1, 0}));

  const ObjectModel sphere = MakeSphere("s", 0.1);
  auto ball = IntersectRay(sphere, {0.0, 0.0, 1.0}, down);
  ASSERT_TRUE(ball);
  EXPECT_NEAR(ball->t, 0.45, 1e-12);
  EXPECT_FALSE(IntersectRay(sphere, {0.2, 0.0, 1.0}, down));
  // From inside: no hit.
  EXPECT_FALSE(IntersectRay(sphere, {0.0, 0.0, 0.05}, down));
  EXPECT_FALSE(IntersectRay(box, {0.0, 0.0, 0.02}, down));
  // Pointing away: no hit.
  EXPECT_FALSE(IntersectRay(box, {0.0, 0.0, 1.0}, -down));
}

TEST(ObjectModelTest, IntersectionPointsLieOnTheSurface) {
  const std::vector<ObjectModel> catalog = MakeCatalog(9, 3);
  for (const ObjectModel& model : catalog) {
    int hits = 0;
    for (int k = 0; k < 200; ++k) {
      const double a = 0.0314 * k;
      const Eigen::Vector3d origin(0.5 * std::cos(a), 0.5 * std::sin(a),
                                   0.3 + 0.1 * std::sin(3 * a));
      // A target inside the primitive, near its axis.
      const Eigen::Vector3d target(
          0.2 * model.size_m.x() * std::sin(5 * a), 0.1 * model.size_m.y(),
          model.size_m.z() * (0.5 + 0.25 * std::cos(7 * a)));
      const auto hit = IntersectRay(model, origin, target - origin);
      if (!hit) continue;
      ++hits;
      const Eigen::Vector3d p = origin + hit->t * (target - origin);
      EXPECT_LT(DistanceToSurface(model, p), 1e-9) << model.label;
      EXPECT_LE(p.norm(), model.BoundingRadius() + 1e-12);
      EXPECT_LE(p.head<2>().norm(), model.FootprintRadius() + 1e-12);
      EXPECT_NEAR(hit->normal.norm(), 1.0, 1e-9);
      EXPECT_LT(hit->normal.dot(target - origin), 0) << model.label;
    }
    EXPECT_GT(hits, 100) << model.label;
  }
}

TEST(ObjectModelTest, CatalogIsDistinctAndDeterministic) {
  CatalogOptions options;
  const std::vector<ObjectModel> a = MakeCatalog(10, 42, options);
  const std::vector<ObjectModel> b = MakeCatalog(10, 42, options);
  const std::vector<ObjectModel> c = MakeCatalog(10, 43, options);
  ASSERT_EQ(a.size(), 10u);
  std::set<std::string> labels;
  std::set<ObjectModel::Shape> shapes;
  int plain = 0, printed = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    labels.insert(a[i].label);
    shapes.insert(a[i].shape);
    EXPECT_NO_THROW(a[i].Check());
    EXPECT_GE(a[i].size_m.minCoeff(), options.min_size_m);
    EXPECT_LE(a[i].size_m.maxCoeff(), options.max_size_m);
    EXPECT_EQ(a[i].label, b[i].label);
    EXPECT_EQ(cv::norm(a[i].texture, b[i].texture, cv::NORM_INF), 0);
    EXPECT_EQ(a[i].label.substr(0, ShapeName(a[i].shape).size()),
              ShapeName(a[i].shape));
    plain += a[i].texture_style == TextureStyle::kPlain;
    printed += a[i].texture_style == TextureStyle::kPrintedLabel;
  }
  EXPECT_EQ(labels.size(), 10u);
  EXPECT_EQ(shapes.size(), 3u);
  EXPECT_EQ(plain, 2);  // 25 % of 10, rounded.
  EXPECT_GE(printed, 3);
  bool differs = false;
  for (size_t i = 0; i < a.size(); ++i) {
    differs |= a[i].size_m != c[i].size_m || a[i].label != c[i].label;
  }
  EXPECT_TRUE(differs);
  EXPECT_EQ(a[0].label.substr(a[0].label.size() - 3), "_00");
}

TEST(ObjectModelTest, CatalogColoursHaveDistinctHues) {
  const std::vector<ObjectModel> catalog = MakeCatalog(6, 7);
  std::vector<double> hues;
  for (const ObjectModel& model : catalog) {
    cv::Mat pixel(1, 1, CV_8UC3,
                  cv::Scalar(model.color[0], model.color[1], model.color[2]));
    cv::Mat hsv;
    cv::cvtColor(pixel, hsv, cv::COLOR_BGR2HSV_FULL);
    hues.push_back(hsv.at<cv::Vec3b>(0, 0)[0] * 360.0 / 256.0);
  }
  for (size_t i = 0; i < hues.size(); ++i) {
    for (size_t j = i + 1; j < hues.size(); ++j) {
      double gap = std::abs(hues[i] - hues[j]);
      gap = std::min(gap, 360.0 - gap);
      EXPECT_GT(gap, 20.0) << catalog[i].label << " vs " << catalog[j].label;
    }
  }
}

TEST(ObjectModelTest, PrintedLabelHasManyCornersPlainHasNone) {
  const cv::Vec3b color(40, 120, 200);
  const cv::Mat printed = MakeTexture(TextureStyle::kPrintedLabel, color, 5);
  const cv::Mat plain = MakeTexture(TextureStyle::kPlain, color, 5);
  const cv::Mat checker = MakeTexture(TextureStyle::kCheckerboard, color, 5);
  const cv::Mat stripes = MakeTexture(TextureStyle::kStripes, color, 5);
  EXPECT_GT(CornerCount(printed), 150);
  EXPECT_EQ(CornerCount(plain), 0);
  EXPECT_GT(CornerCount(checker), 20);
  EXPECT_EQ(printed.type(), CV_8UC3);
  EXPECT_EQ(printed.cols, 768);
  EXPECT_EQ(printed.rows, 512);
  // Stripes have two colours only.
  cv::Mat gray;
  cv::cvtColor(stripes, gray, cv::COLOR_BGR2GRAY);
  double lo = 0, hi = 0;
  cv::minMaxLoc(gray, &lo, &hi);
  EXPECT_GT(hi - lo, 60);
  // Same seed, same texture; another seed, another one.
  EXPECT_EQ(
      cv::norm(printed, MakeTexture(TextureStyle::kPrintedLabel, color, 5),
               cv::NORM_INF),
      0);
  EXPECT_GT(
      cv::norm(printed, MakeTexture(TextureStyle::kPrintedLabel, color, 6),
               cv::NORM_L1),
      0);
}

TEST(ObjectModelTest, CheckRejectsBadModels) {
  EXPECT_THROW(MakeBox("b", Eigen::Vector3d(0.1, 0.0, 0.1)), Error);
  ObjectModel cylinder = MakeCylinder("c", 0.1, 0.1);
  cylinder.size_m.y() = 0.2;
  EXPECT_THROW(cylinder.Check(), Error);
  ObjectModel sphere = MakeSphere("s", 0.1);
  sphere.texture = cv::Mat(4, 4, CV_8UC1);
  EXPECT_THROW(sphere.Check(), Error);
  EXPECT_THROW(MakeCatalog(-1, 0), Error);
  CatalogOptions bad;
  bad.min_size_m = 0.3;
  EXPECT_THROW(MakeCatalog(3, 0, bad), Error);
}

TEST(ObjectModelTest, BoundsContainThePrimitive) {
  for (const ObjectModel& model : MakeCatalog(6, 11)) {
    const double r = model.FootprintRadius();
    // A point just outside the footprint circle at mid height is outside.
    const Eigen::Vector3d outside(r + 1e-6, 0, 0.5 * model.size_m.z());
    EXPECT_FALSE(IntersectRay(model, outside + Eigen::Vector3d(0, 0, 1),
                              Eigen::Vector3d(0, 0, -1)))
        << model.label;
    // The top of the primitive is inside the bounding sphere.
    EXPECT_LE(model.size_m.z(), model.BoundingRadius() + 1e-12);
  }
}

}  // namespace
}  // namespace objrec
