#pragma once

// Pieces shared by the segmentation .cc files; not installed.

#include <Eigen/Core>
#include <algorithm>
#include <numeric>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "objrec/segmentation/segmenter.h"

namespace objrec::internal {

// Union-find over small integer ids (pixel indices, piece numbers).
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int Find(int i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];
      i = parent_[i];
    }
    return i;
  }
  int size() const { return static_cast<int>(parent_.size()); }
  void Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<int> parent_;
};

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

// The points of `points` that can be vertices of their convex hull: all but
// those lying more than a micrometre inside the polygon of the extreme
// points in eight directions (the Akl-Toussaint filter). cv::convexHull and
// cv::minAreaRect give the same answer on the result as on `points`, and
// far faster when most points lie inside, as the feet of a surface do.
std::vector<cv::Point2f> HullCandidates(const std::vector<cv::Point2f>& points);

// cv::dilate of `src` (CV_8UC1) by the elliptic structuring element of
// size (2 radius + 1)^2, with the same result, built from one horizontal
// dilation per row width: the work grows with the radius, not its square.
cv::Mat DilateDisc(const cv::Mat& src, int radius);

// Voxel-grid downsampling (PCL) of `points`.
std::vector<Eigen::Vector3f> Downsample(
    const std::vector<Eigen::Vector3f>& points, double voxel_size_m);

// Mean distance from each point to its nearest other point (k-d tree).
double MeanNearestNeighborDistance(const std::vector<Eigen::Vector3f>& points);

// The objects method's second stage (object_merge.cc): splits the pieces
// of `labels` (CV_32SC1 in the depth grid, pieces 0..num-1, -1 none) that
// are two objects standing flush and joins those that are one object, using
// the points (CV_32FC3, depth camera frame), the colour of every depth pixel
// (CV_8UC3, depth grid), the unit normals towards the camera (CV_32FC3, 0 =
// none; empty = no flush split) and the support plane (depth camera frame).
// Relabels in place to 0..n-1 and returns n. Without a plane nothing is
// split or joined.
int MergeObjectPieces(const SegmentationOptions& options, const cv::Mat& points,
                      const cv::Mat& colors, const cv::Mat& normals,
                      const std::optional<Eigen::Vector4d>& plane,
                      cv::Mat& labels, int num);

}  // namespace objrec::internal
