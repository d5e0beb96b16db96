#include "objrec/features/global_descriptor.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numeric>

#include "objrec/core/error.h"

namespace objrec {
namespace {

// The half of a sphere (centre 0.8 m in front of the camera) that faces the
// camera, sampled every `step_m` in x and y.
std::vector<Eigen::Vector3f> SphereCap(double radius_m, double step_m) {
  std::vector<Eigen::Vector3f> points;
  for (double x = -radius_m; x <= radius_m; x += step_m)
    for (double y = -radius_m; y <= radius_m; y += step_m) {
      const double r2 = radius_m * radius_m - x * x - y * y;
      if (r2 < 0) continue;
      points.emplace_back(x, y, 0.8 - std::sqrt(r2));
    }
  return points;
}

// A flat square tilted 30 degrees about the x axis, 0.8 m away.
std::vector<Eigen::Vector3f> TiltedSquare(double side_m, double step_m) {
  std::vector<Eigen::Vector3f> points;
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  for (double x = -side_m / 2; x <= side_m / 2; x += step_m)
    for (double t = -side_m / 2; t <= side_m / 2; t += step_m)
      points.emplace_back(x, t * c, 0.8 + t * s);
  return points;
}

// Two visible faces of an axis-aligned cube seen along its diagonal.
std::vector<Eigen::Vector3f> CubeCorner(double side_m, double step_m) {
  std::vector<Eigen::Vector3f> points;
  const Eigen::Matrix3f rotation =
      (Eigen::AngleAxisf(0.6f, Eigen::Vector3f::UnitX()) *
       Eigen::AngleAxisf(0.785f, Eigen::Vector3f::UnitY()))
          .toRotationMatrix();
  for (double a = 0; a <= side_m; a += step_m)
    for (double b = 0; b <= side_m; b += step_m) {
      for (const Eigen::Vector3f& p :
           {Eigen::Vector3f(a, b, 0), Eigen::Vector3f(0, a, b),
            Eigen::Vector3f(b, 0, a)}) {
        points.push_back(
            rotation * (p - Eigen::Vector3f::Constant(float(side_m / 2))) +
            Eigen::Vector3f(0, 0, 0.8f));
      }
    }
  return points;
}

double Sum(const GlobalDescriptor& d) {
  return std::accumulate(d.begin(), d.end(), 0.0);
}

TEST(GlobalDescriptorTest, NamesRoundTrip) {
  for (GlobalDescriptorType type :
       {GlobalDescriptorType::kVfh, GlobalDescriptorType::kCvfh,
        GlobalDescriptorType::kOurCvfh}) {
    EXPECT_EQ(ParseGlobalDescriptorType(GlobalDescriptorTypeName(type)), type);
  }
  EXPECT_THROW(ParseGlobalDescriptorType("esf"), Error);
  EXPECT_EQ(ParseDescriptorMetric("chi2"), DescriptorMetric::kChiSquared);
  EXPECT_EQ(ParseDescriptorMetric("l1"), DescriptorMetric::kL1);
  EXPECT_THROW(ParseDescriptorMetric("l2"), Error);
}

TEST(GlobalDescriptorTest, OptionsCheckRejectsBadValues) {
  EXPECT_NO_THROW(GlobalDescriptorOptions().Check());
  GlobalDescriptorOptions options;
  options.voxel_size_m = -0.001;
  EXPECT_THROW(options.Check(), Error);
  options = {};
  options.normal_radius_m = 0;
  EXPECT_THROW(options.Check(), Error);
  options.normal_k = 10;  // k neighbours instead of the radius: fine for VFH.
  EXPECT_NO_THROW(options.Check());
  options.type = GlobalDescriptorType::kCvfh;  // CVFH still needs the radius.
  EXPECT_THROW(options.Check(), Error);
  options = {};
  options.min_points = 2;
  EXPECT_THROW(options.Check(), Error);
  options = {};
  options.type = GlobalDescriptorType::kOurCvfh;
  options.eps_angle_deg = 0;
  EXPECT_THROW(options.Check(), Error);
  EXPECT_THROW(ComputeGlobalDescriptors(SphereCap(0.05, 0.003), options),
               Error);
}

TEST(GlobalDescriptorTest, VfhIsOneNormalisedDeterministicHistogram) {
  const auto sphere = SphereCap(0.05, 0.002);
  const auto first = ComputeGlobalDescriptors(sphere);
  ASSERT_EQ(first.size(), 1u);
  EXPECT_NEAR(Sum(first[0]), 1.0, 1e-5);
  for (float bin : first[0]) EXPECT_GE(bin, 0.f);
  const auto second = ComputeGlobalDescriptors(sphere);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(first[0], second[0]);
  EXPECT_EQ(
      DescriptorDistance(first[0], second[0], DescriptorMetric::kChiSquared),
      0.0);
}

TEST(GlobalDescriptorTest, EveryTypeSeparatesSphereCubeAndPlane) {
  // A second, denser sampling of each shape must stay nearer to its own
  // shape than to the others.
  const std::vector<std::vector<Eigen::Vector3f>> shapes = {
      SphereCap(0.05, 0.003), CubeCorner(0.08, 0.003),
      TiltedSquare(0.1, 0.003)};
  const std::vector<std::vector<Eigen::Vector3f>> resampled = {
      SphereCap(0.05, 0.0021), CubeCorner(0.08, 0.0021),
      TiltedSquare(0.1, 0.0021)};
  for (GlobalDescriptorType type :
       {GlobalDescriptorType::kVfh, GlobalDescriptorType::kCvfh,
        GlobalDescriptorType::kOurCvfh}) {
    GlobalDescriptorOptions options;
    options.type = type;
    for (DescriptorMetric metric :
         {DescriptorMetric::kChiSquared, DescriptorMetric::kL1}) {
      for (size_t q = 0; q < resampled.size(); ++q) {
        const auto query = ComputeGlobalDescriptors(resampled[q], options);
        ASSERT_FALSE(query.empty()) << GlobalDescriptorTypeName(type);
        std::vector<double> best(shapes.size(), 1e9);
        for (size_t m = 0; m < shapes.size(); ++m) {
          const auto model = ComputeGlobalDescriptors(shapes[m], options);
          ASSERT_FALSE(model.empty()) << GlobalDescriptorTypeName(type);
          for (const auto& a : query)
            for (const auto& b : model)
              best[m] = std::min(best[m], DescriptorDistance(a, b, metric));
        }
        for (size_t m = 0; m < shapes.size(); ++m) {
          if (m == q) continue;
          EXPECT_LT(best[q], best[m]) << GlobalDescriptorTypeName(type) << " "
                                      << DescriptorMetricName(metric)
                                      << " query " << q << " model " << m;
        }
      }
    }
  }
}

TEST(GlobalDescriptorTest, CvfhGivesOneDescriptorPerSmoothRegion) {
  // The three faces of the cube corner are three smooth regions.
  GlobalDescriptorOptions options;
  options.type = GlobalDescriptorType::kCvfh;
  const auto descriptors =
      ComputeGlobalDescriptors(CubeCorner(0.08, 0.003), options);
  EXPECT_EQ(descriptors.size(), 3u);
  for (const auto& d : descriptors) EXPECT_NEAR(Sum(d), 1.0, 1e-5);
}

TEST(GlobalDescriptorTest, TooFewPointsGiveNoDescriptor) {
  GlobalDescriptorOptions options;
  // 25 points 1 cm apart: below min_points = 30, with or without voxels.
  std::vector<Eigen::Vector3f> grid;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) grid.emplace_back(0.01f * i, 0.01f * j, 0.8f);
  EXPECT_TRUE(ComputeGlobalDescriptors(grid, options).empty());
  EXPECT_TRUE(ComputeGlobalDescriptors({}, options).empty());
  options.min_points = 25;
  EXPECT_EQ(ComputeGlobalDescriptors(grid, options).size(), 1u);
  // 900 points in a 1.5 cm square fall into at most 4 x 4 voxels of 5 mm.
  options = {};
  std::vector<Eigen::Vector3f> dense;
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j)
      dense.emplace_back(0.0005f * i, 0.0005f * j, 0.8f + 0.0002f * i);
  EXPECT_TRUE(ComputeGlobalDescriptors(dense, options).empty());
  options.voxel_size_m = 0;
  EXPECT_EQ(ComputeGlobalDescriptors(dense, options).size(), 1u);
}

TEST(GlobalDescriptorTest, IgnoresNonFinitePoints) {
  auto sphere = SphereCap(0.05, 0.003);
  const auto clean = ComputeGlobalDescriptors(sphere);
  sphere.push_back(Eigen::Vector3f::Constant(NAN));
  sphere.push_back(Eigen::Vector3f(INFINITY, 0, 1));
  const auto dirty = ComputeGlobalDescriptors(sphere);
  ASSERT_EQ(clean.size(), 1u);
  ASSERT_EQ(dirty.size(), 1u);
  EXPECT_EQ(clean[0], dirty[0]);
}

TEST(GlobalDescriptorTest, EveryTypeGivesTheSameDescriptorsEveryTime) {
  // The sphere is the case where PCL's OUR-CVFH would read uninitialised
  // memory (its smooth region narrows to one point); calls in between
  // change what that memory holds.
  const std::vector<std::vector<Eigen::Vector3f>> shapes = {
      SphereCap(0.05, 0.002), CubeCorner(0.08, 0.003),
      TiltedSquare(0.1, 0.003)};
  for (GlobalDescriptorType type :
       {GlobalDescriptorType::kVfh, GlobalDescriptorType::kCvfh,
        GlobalDescriptorType::kOurCvfh}) {
    GlobalDescriptorOptions options;
    options.type = type;
    std::vector<std::vector<GlobalDescriptor>> first;
    for (const auto& shape : shapes)
      first.push_back(ComputeGlobalDescriptors(shape, options));
    for (int round = 0; round < 3; ++round) {
      for (size_t i = shapes.size(); i-- > 0;) {
        EXPECT_EQ(ComputeGlobalDescriptors(shapes[i], options), first[i])
            << GlobalDescriptorTypeName(type) << " shape " << i;
      }
    }
  }
  // The cap is one smooth region: OUR-CVFH gives 1, 2 or 4 descriptors for
  // it, one per candidate reference frame.
  GlobalDescriptorOptions options;
  options.type = GlobalDescriptorType::kOurCvfh;
  const size_t n = ComputeGlobalDescriptors(shapes[0], options).size();
  EXPECT_TRUE(n == 1 || n == 2 || n == 4) << n;
}

TEST(GlobalDescriptorTest, DistancesOfDisjointHistogramsAreMaximal) {
  GlobalDescriptor a{}, b{};
  a[0] = 1.f;
  b[1] = 0.5f;
  b[2] = 0.5f;
  EXPECT_DOUBLE_EQ(DescriptorDistance(a, b, DescriptorMetric::kChiSquared),
                   1.0);
  EXPECT_DOUBLE_EQ(DescriptorDistance(a, b, DescriptorMetric::kL1), 2.0);
  EXPECT_DOUBLE_EQ(DescriptorDistance(a, b, DescriptorMetric::kL1),
                   DescriptorDistance(b, a, DescriptorMetric::kL1));
  GlobalDescriptor c{};
  c[0] = 0.5f;
  c[1] = 0.5f;
  // (0.5^2 / 1.5 + 0.5^2 / 0.5) / 2.
  EXPECT_NEAR(DescriptorDistance(a, c, DescriptorMetric::kChiSquared),
              (0.25 / 1.5 + 0.25 / 0.5) / 2, 1e-12);
  EXPECT_DOUBLE_EQ(DescriptorDistance(a, c, DescriptorMetric::kL1), 1.0);
}

}  // namespace
}  // namespace objrec
