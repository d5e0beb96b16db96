// Global 3-D descriptors through PCL. PCL stays inside this file.

#include "objrec/features/global_descriptor.h"

#include <pcl/features/cvfh.h>
#include <pcl/features/normal_3d.h>
#include <pcl/features/our_cvfh.h>
#include <pcl/features/vfh.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <numbers>

#include "objrec/core/error.h"

namespace objrec {
namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;
using Normals = pcl::PointCloud<pcl::Normal>;
using Signatures = pcl::PointCloud<pcl::VFHSignature308>;

double DegToRad(double deg) { return deg * std::numbers::pi / 180.0; }

Cloud::Ptr FiniteCloud(const std::vector<Eigen::Vector3f>& points) {
  auto cloud = std::make_shared<Cloud>();
  cloud->reserve(points.size());
  for (const Eigen::Vector3f& p : points) {
    if (p.allFinite()) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  return cloud;
}

Cloud::Ptr Downsample(const Cloud::Ptr& cloud, double voxel_size_m) {
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  const float leaf = static_cast<float>(voxel_size_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setInputCloud(cloud);
  auto voxels = std::make_shared<Cloud>();
  grid.filter(*voxels);
  return voxels;
}

// Computes the estimator's signatures on `cloud` with `normals`; the settings
// shared by CVFH and OUR-CVFH come from the options.
template <typename Estimator>
Signatures RegionDescriptors(Estimator& estimator, const Cloud::Ptr& cloud,
                             const Normals::Ptr& normals,
                             const GlobalDescriptorOptions& options) {
  estimator.setInputCloud(cloud);
  estimator.setInputNormals(normals);
  estimator.setSearchMethod(
      std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  estimator.setViewPoint(0.f, 0.f, 0.f);
  estimator.setRadiusNormals(static_cast<float>(options.normal_radius_m));
  estimator.setClusterTolerance(
      static_cast<float>(options.cluster_tolerance_m));
  estimator.setEPSAngleThreshold(
      static_cast<float>(DegToRad(options.eps_angle_deg)));
  estimator.setCurvatureThreshold(
      static_cast<float>(options.curvature_threshold));
  estimator.setMinPoints(static_cast<size_t>(options.min_region_points));
  estimator.setNormalizeBins(false);
  Signatures signatures;
  estimator.compute(signatures);
  return signatures;
}

Signatures Vfh(const Cloud::Ptr& cloud, const Normals::Ptr& normals) {
  pcl::VFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308> vfh;
  vfh.setInputCloud(cloud);
  vfh.setInputNormals(normals);
  vfh.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
  vfh.setViewPoint(0.f, 0.f, 0.f);
  // PCL leaves VFH's distance block empty by default; filled and scaled by
  // the largest distance to the centroid, as CVFH does, it tells flat-sided
  // boxes from round shapes and stays independent of the object's size.
  vfh.setFillSizeComponent(true);
  vfh.setNormalizeDistance(true);
  Signatures signatures;
  vfh.compute(signatures);
  return signatures;
}

}  // namespace

GlobalDescriptorType ParseGlobalDescriptorType(const std::string& name) {
  if (name == "vfh") return GlobalDescriptorType::kVfh;
  if (name == "cvfh") return GlobalDescriptorType::kCvfh;
  if (name == "ourcvfh") return GlobalDescriptorType::kOurCvfh;
  throw Error("unknown global descriptor '" + name +
              "' (valid: vfh, cvfh, ourcvfh)");
}

const char* GlobalDescriptorTypeName(GlobalDescriptorType type) {
  switch (type) {
    case GlobalDescriptorType::kVfh:
      return "vfh";
    case GlobalDescriptorType::kCvfh:
      return "cvfh";
    case GlobalDescriptorType::kOurCvfh:
      return "ourcvfh";
  }
  return "?";
}

void GlobalDescriptorOptions::Check() const {
  if (!(voxel_size_m >= 0.0) || !std::isfinite(voxel_size_m))
    throw Error("global descriptor: voxel_size_m must be >= 0, got " +
                std::to_string(voxel_size_m));
  if (normal_k < 0)
    throw Error("global descriptor: normal_k must be >= 0, got " +
                std::to_string(normal_k));
  if (normal_k == 0 &&
      (!(normal_radius_m > 0.0) || !std::isfinite(normal_radius_m)))
    throw Error("global descriptor: normal_radius_m must be > 0, got " +
                std::to_string(normal_radius_m));
  if (normal_k > 0 && normal_k < 3)
    throw Error("global descriptor: normal_k must be 0 or >= 3, got " +
                std::to_string(normal_k));
  if (min_points < 3)
    throw Error("global descriptor: min_points must be >= 3, got " +
                std::to_string(min_points));
  if (type != GlobalDescriptorType::kVfh) {
    // CVFH re-estimates normals by radius even when normal_k is used.
    if (!(normal_radius_m > 0.0) || !std::isfinite(normal_radius_m))
      throw Error(
          std::string("global descriptor: ") + GlobalDescriptorTypeName(type) +
          " needs normal_radius_m > 0, got " + std::to_string(normal_radius_m));
    if (!(cluster_tolerance_m > 0.0) || !std::isfinite(cluster_tolerance_m))
      throw Error("global descriptor: cluster_tolerance_m must be > 0, got " +
                  std::to_string(cluster_tolerance_m));
    RequireInRange("global descriptor: eps_angle_deg", eps_angle_deg, 0.0,
                   180.0, Ends::kOpen);
    if (!(curvature_threshold > 0.0) || !std::isfinite(curvature_threshold))
      throw Error("global descriptor: curvature_threshold must be > 0, got " +
                  std::to_string(curvature_threshold));
    if (min_region_points < 3)
      throw Error("global descriptor: min_region_points must be >= 3, got " +
                  std::to_string(min_region_points));
  }
}

std::vector<GlobalDescriptor> ComputeGlobalDescriptors(
    const std::vector<Eigen::Vector3f>& points,
    const GlobalDescriptorOptions& options) {
  options.Check();
  const size_t min_points = static_cast<size_t>(options.min_points);
  Cloud::Ptr cloud = FiniteCloud(points);
  if (cloud->size() < min_points) return {};
  if (options.voxel_size_m > 0.0) {
    cloud = Downsample(cloud, options.voxel_size_m);
    if (cloud->size() < min_points) return {};
  }

  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> normal_estimation;
  normal_estimation.setInputCloud(cloud);
  normal_estimation.setSearchMethod(tree);
  normal_estimation.setViewPoint(0.f, 0.f, 0.f);
  if (options.normal_k > 0) {
    normal_estimation.setKSearch(options.normal_k);
  } else {
    normal_estimation.setRadiusSearch(options.normal_radius_m);
  }
  Normals all_normals;
  normal_estimation.compute(all_normals);

  // Isolated points get NaN normals, which would poison every histogram.
  auto kept = std::make_shared<Cloud>();
  auto normals = std::make_shared<Normals>();
  kept->reserve(cloud->size());
  normals->reserve(cloud->size());
  for (size_t i = 0; i < cloud->size(); ++i) {
    const pcl::Normal& n = all_normals[i];
    if (!std::isfinite(n.normal_x) || !std::isfinite(n.normal_y) ||
        !std::isfinite(n.normal_z) || !std::isfinite(n.curvature))
      continue;
    kept->push_back((*cloud)[i]);
    normals->push_back(n);
  }
  if (kept->size() < min_points) return {};

  Signatures signatures;
  switch (options.type) {
    case GlobalDescriptorType::kVfh:
      signatures = Vfh(kept, normals);
      break;
    case GlobalDescriptorType::kCvfh: {
      pcl::CVFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308>
          cvfh;
      signatures = RegionDescriptors(cvfh, kept, normals, options);
      break;
    }
    case GlobalDescriptorType::kOurCvfh: {
      pcl::OURCVFHEstimation<pcl::PointXYZ, pcl::Normal, pcl::VFHSignature308>
          ourcvfh;
      // PCL narrows every smooth region to the points whose normal lies
      // within refine * eps_angle of the region's mean normal. On a curved
      // region (a sphere) that can leave one point; PCL 1.13 then takes the
      // region's reference frame from an SVD of a NaN matrix, which Eigen
      // leaves uninitialised: descriptors that change from call to call, or
      // an out-of-range histogram index that aborts. A factor that makes
      // the bound exceed pi keeps every region whole.
      ourcvfh.setRefineClusters(
          static_cast<float>(4.0 / DegToRad(options.eps_angle_deg)));
      signatures = RegionDescriptors(ourcvfh, kept, normals, options);
      break;
    }
  }

  std::vector<GlobalDescriptor> descriptors;
  descriptors.reserve(signatures.size());
  for (const pcl::VFHSignature308& signature : signatures) {
    double sum = 0.0;
    bool finite = true;
    for (float bin : signature.histogram) {
      finite = finite && std::isfinite(bin) && bin >= 0.f;
      sum += bin;
    }
    if (!finite || !(sum > 0.0)) continue;
    GlobalDescriptor descriptor;
    for (int i = 0; i < kGlobalDescriptorSize; ++i) {
      descriptor[i] = static_cast<float>(signature.histogram[i] / sum);
    }
    descriptors.push_back(descriptor);
  }
  return descriptors;
}

DescriptorMetric ParseDescriptorMetric(const std::string& name) {
  if (name == "chi2") return DescriptorMetric::kChiSquared;
  if (name == "l1") return DescriptorMetric::kL1;
  throw Error("unknown descriptor metric '" + name + "' (valid: chi2, l1)");
}

const char* DescriptorMetricName(DescriptorMetric metric) {
  switch (metric) {
    case DescriptorMetric::kChiSquared:
      return "chi2";
    case DescriptorMetric::kL1:
      return "l1";
  }
  return "?";
}

double DescriptorDistance(const GlobalDescriptor& a, const GlobalDescriptor& b,
                          DescriptorMetric metric) {
  double distance = 0.0;
  if (metric == DescriptorMetric::kL1) {
    for (int i = 0; i < kGlobalDescriptorSize; ++i) {
      distance += std::abs(double(a[i]) - double(b[i]));
    }
    return distance;
  }
  for (int i = 0; i < kGlobalDescriptorSize; ++i) {
    const double sum = double(a[i]) + double(b[i]);
    if (sum <= 0.0) continue;
    const double diff = double(a[i]) - double(b[i]);
    distance += diff * diff / sum;
  }
  return 0.5 * distance;
}

}  // namespace objrec
