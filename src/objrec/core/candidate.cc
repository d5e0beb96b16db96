#include "objrec/core/candidate.h"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace objrec {

int Candidate::MaskArea() const {
  return mask.empty() ? 0 : cv::countNonZero(mask);
}

void ComputeCentroidAndExtent(Candidate& candidate) {
  const auto& points = candidate.points;
  if (points.size() < 3) return;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p.cast<double>();
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p.cast<double>() - mean;
    covariance += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  // Eigenvalues come in increasing order; the longest axis goes first.
  Eigen::Matrix3d axes = solver.eigenvectors().rowwise().reverse();
  if (axes.determinant() < 0) axes.col(2) = -axes.col(2);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(-1e30);
  for (const auto& p : points) {
    const Eigen::Vector3d q = axes.transpose() * (p.cast<double>() - mean);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  candidate.centroid = mean;
  candidate.extent = hi - lo;
  candidate.extent_axes = axes;
}

}  // namespace objrec
