// The PCL parts of segmentation: RANSAC plane, voxel grid, Euclidean
// clustering, nearest-neighbour distances. PCL stays inside this file.

#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "objrec/segmentation/segmentation_internal.h"

namespace objrec::internal {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToCloud(
    const std::vector<Eigen::Vector3f>& points) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    (*cloud)[i] = pcl::PointXYZ(points[i].x(), points[i].y(), points[i].z());
  }
  return cloud;
}

}  // namespace

std::optional<PlaneFit> FitPlane(const std::vector<Eigen::Vector3f>& points,
                                 double threshold_m, int max_iterations) {
  if (points.size() < 3) return std::nullopt;
  auto cloud = ToCloud(points);
  pcl::SACSegmentation<pcl::PointXYZ> sac;
  sac.setModelType(pcl::SACMODEL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(threshold_m);
  sac.setMaxIterations(max_iterations);
  sac.setOptimizeCoefficients(true);
  sac.setInputCloud(cloud);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  sac.segment(inliers, coefficients);
  if (inliers.indices.size() < 3 || coefficients.values.size() != 4)
    return std::nullopt;
  Eigen::Vector4d plane(coefficients.values[0], coefficients.values[1],
                        coefficients.values[2], coefficients.values[3]);
  plane /= plane.head<3>().norm();
  // The camera sits at the origin: make its side the positive one.
  if (plane[3] < 0) plane = -plane;
  return PlaneFit{plane, static_cast<int>(inliers.indices.size())};
}

std::vector<Eigen::Vector3f> Downsample(
    const std::vector<Eigen::Vector3f>& points, double voxel_size_m) {
  auto cloud = ToCloud(points);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  const float leaf = static_cast<float>(voxel_size_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setInputCloud(cloud);
  pcl::PointCloud<pcl::PointXYZ> voxels;
  grid.filter(voxels);
  std::vector<Eigen::Vector3f> out;
  out.reserve(voxels.size());
  for (const auto& p : voxels) out.emplace_back(p.x, p.y, p.z);
  return out;
}

VoxelClusters ClusterVoxels(const std::vector<Eigen::Vector3f>& points,
                            const SegmentationOptions& options) {
  VoxelClusters result;
  result.point_cluster.assign(points.size(), -1);
  if (points.empty()) return result;
  auto cloud = ToCloud(points);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  const float leaf = static_cast<float>(options.voxel_size_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setSaveLeafLayout(true);
  grid.setInputCloud(cloud);
  auto voxels = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  grid.filter(*voxels);

  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(voxels);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(options.cluster_tolerance_m);
  extraction.setMinClusterSize(options.min_cluster_voxels);
  extraction.setMaxClusterSize(std::numeric_limits<int>::max());
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(voxels);
  std::vector<pcl::PointIndices> clusters;
  extraction.extract(clusters);

  std::vector<int> voxel_cluster(voxels->size(), -1);
  result.cluster_voxels.resize(clusters.size());
  for (size_t c = 0; c < clusters.size(); ++c) {
    for (int index : clusters[c].indices) {
      voxel_cluster[index] = static_cast<int>(c);
      const auto& p = (*voxels)[index];
      result.cluster_voxels[c].emplace_back(p.x, p.y, p.z);
    }
  }
  for (size_t i = 0; i < points.size(); ++i) {
    const int voxel = grid.getCentroidIndex((*cloud)[i]);
    if (voxel >= 0 && voxel < static_cast<int>(voxel_cluster.size())) {
      result.point_cluster[i] = voxel_cluster[voxel];
    }
  }
  return result;
}

double MeanNearestNeighborDistance(const std::vector<Eigen::Vector3f>& points) {
  if (points.size() < 2) return 0.0;
  auto cloud = ToCloud(points);
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<int> indices(2);
  std::vector<float> squared(2);
  double sum = 0.0;
  for (const auto& p : *cloud) {
    tree.nearestKSearch(p, 2, indices, squared);
    sum += std::sqrt(squared[1]);
  }
  return sum / points.size();
}

}  // namespace objrec::internal
