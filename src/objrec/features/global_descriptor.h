#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace objrec {

// Which PCL global 3-D descriptor describes a point cloud. All three are
// 308-bin histograms computed from the points and their normals, seen from
// the camera at the origin of the points' frame.
enum class GlobalDescriptorType {
  // Viewpoint Feature Histogram (Rusu et al., IROS 2010): one descriptor per
  // cloud, with its distance block filled (normalised by the largest
  // distance to the centroid), which PCL leaves empty by default.
  kVfh,
  // Clustered VFH (Aldoma et al., ICCV workshops 2011): one descriptor per
  // smooth region of the cloud (one for the whole cloud when there is none).
  kCvfh,
  // Oriented, Unique and Repeatable CVFH (Aldoma et al., DAGM 2012): CVFH
  // with a shape distribution in a per-region reference frame; one or more
  // descriptors per smooth region. Unlike PCL's default, regions are not
  // narrowed to the points near their mean normal: on curved regions PCL
  // 1.13 narrows them to a point and then reads uninitialised memory (see
  // global_descriptor.cc). Without any region, one VFH of the whole cloud
  // (without the distance block), as in PCL.
  kOurCvfh,
};

// "vfh", "cvfh", "ourcvfh"; throws objrec::Error listing the valid names.
GlobalDescriptorType ParseGlobalDescriptorType(const std::string& name);
const char* GlobalDescriptorTypeName(GlobalDescriptorType type);

// Number of bins of every global descriptor (PCL's VFHSignature308).
constexpr int kGlobalDescriptorSize = 308;

// One global descriptor, L1-normalised: non-negative bins that sum to 1.
using GlobalDescriptor = std::array<float, kGlobalDescriptorSize>;

// How ComputeGlobalDescriptors turns points into descriptors.
struct GlobalDescriptorOptions {
  GlobalDescriptorType type = GlobalDescriptorType::kVfh;

  // Edge of the voxel grid the points are reduced to first, metres (default
  // 5 mm, paper B's grid). 0 turns downsampling off; keep it on for large
  // clouds (a 100k-point candidate takes seconds without it).
  double voxel_size_m = 0.005;

  // Normals (PCL NormalEstimation, oriented towards the camera): from the
  // neighbours within normal_radius_m (default 15 mm, three 5 mm voxels),
  // or, when normal_k > 0, from the normal_k nearest neighbours instead
  // (default 0: radius). Points without a valid normal are left out.
  double normal_radius_m = 0.015;
  int normal_k = 0;

  // Clouds with fewer points than this after downsampling and dropping
  // points without a normal get no descriptor (default 30).
  int min_points = 30;

  // CVFH and OUR-CVFH region growing: neighbours closer than
  // cluster_tolerance_m (default 15 mm) whose normals differ by less than
  // eps_angle_deg (default 7.2 degrees, PCL's 0.125 rad) join one smooth
  // region; points with a curvature above curvature_threshold (default
  // 0.03, PCL's) are left out of the regions; regions need
  // min_region_points points (default 50, PCL's).
  double cluster_tolerance_m = 0.015;
  double eps_angle_deg = 7.2;
  double curvature_threshold = 0.03;
  int min_region_points = 50;

  // Throws objrec::Error naming the first option that is out of range.
  void Check() const;
};

// The global descriptors of a cloud (points in the camera's frame, metres;
// the camera at the origin is the viewpoint): one for VFH, one or more for
// CVFH and OUR-CVFH. Empty when fewer than options.min_points usable points
// remain. Non-finite points are ignored. Deterministic and thread-safe.
// Throws objrec::Error when the options are invalid.
std::vector<GlobalDescriptor> ComputeGlobalDescriptors(
    const std::vector<Eigen::Vector3f>& points,
    const GlobalDescriptorOptions& options = {});

// How two global descriptors are compared.
enum class DescriptorMetric {
  // Chi-squared distance 1/2 * sum (a - b)^2 / (a + b) over the bins where
  // a + b > 0; in [0, 1] for L1-normalised descriptors.
  kChiSquared,
  // L1 distance sum |a - b|; in [0, 2] for L1-normalised descriptors.
  kL1,
};

// "chi2", "l1"; throws objrec::Error listing the valid names.
DescriptorMetric ParseDescriptorMetric(const std::string& name);
const char* DescriptorMetricName(DescriptorMetric metric);

// The distance between two descriptors under `metric`: 0 for equal ones,
// symmetric.
double DescriptorDistance(const GlobalDescriptor& a, const GlobalDescriptor& b,
                          DescriptorMetric metric);

}  // namespace objrec
