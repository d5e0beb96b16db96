#pragma once

// Pieces shared by the segmentation .cc files; not installed.

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "objrec/segmentation/segmenter.h"

namespace objrec::internal {

struct PlaneFit {
  Eigen::Vector4d plane;  // Unit normal towards the camera origin.
  int inliers = 0;
};

// RANSAC plane (PCL) through `points`, refined by least squares on its
// inliers. Empty when fewer than 3 points or no model was found.
std::optional<PlaneFit> FitPlane(const std::vector<Eigen::Vector3f>& points,
                                 double threshold_m, int max_iterations);

// Paper pipeline on the foreground points: voxel grid, then Euclidean
// clustering of the voxels. Returns, per input point, its cluster (0-based)
// or -1, plus the voxel centroids of each cluster (for the mask growing).
struct VoxelClusters {
  std::vector<int> point_cluster;
  std::vector<std::vector<Eigen::Vector3f>> cluster_voxels;
};
VoxelClusters ClusterVoxels(const std::vector<Eigen::Vector3f>& points,
                            const SegmentationOptions& options);

// Voxel-grid downsampling (PCL) of `points`.
std::vector<Eigen::Vector3f> Downsample(
    const std::vector<Eigen::Vector3f>& points, double voxel_size_m);

// Mean distance from each point to its nearest other point (k-d tree).
double MeanNearestNeighborDistance(const std::vector<Eigen::Vector3f>& points);

}  // namespace objrec::internal
