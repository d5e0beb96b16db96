#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "objrec/core/candidate.h"
#include "objrec/core/frame.h"

namespace objrec {

// How object candidates are cut out of a frame.
enum class SegmentationMethod {
  // Paper B §3.1 / paper A §III-D with PCL: voxel grid, RANSAC support plane,
  // Euclidean clustering. The reference implementation.
  kPaper,
  // Image-space fast path for organized frames: RANSAC plane on a pixel
  // subsample, connected components on the pixel grid with a 3-D distance
  // test. No voxel grid, no k-d tree.
  kOrganized,
  // kOrganized plus cuts along concave creases of the surface, which splits
  // objects that touch or stand on each other.
  kSplit,
  // kSplit plus joining the pieces that are one object: a container's inside
  // and outside, a handle, and the visible pieces of an object that a nearer
  // one splits in two (docs/segmentation.md).
  kObjects,
};

// "paper", "organized", "split", "objects"; throws objrec::Error listing the
// valid names.
SegmentationMethod ParseSegmentationMethod(const std::string& name);
const char* SegmentationMethodName(SegmentationMethod method);

struct SegmentationOptions {
  // kObjects: candidates are whole objects (bench/results.md, issue 11).
  SegmentationMethod method = SegmentationMethod::kObjects;

  // Workspace: depth range of the points used, metres along the optical axis.
  double min_depth_m = 0.2;
  double max_depth_m = 3.5;

  // Support plane (all methods): RANSAC inlier threshold (paper B: 5 mm),
  // iterations, and the smallest share of the valid points the plane must
  // hold to count as the support surface. PCL's RANSAC samples with its
  // own fixed seed, so the result is deterministic.
  double plane_threshold_m = 0.005;
  int plane_max_iterations = 500;
  double plane_min_inlier_ratio = 0.05;
  // ... and cover at least this area (convex hull of its inliers, square
  // metres): smaller planes are faces of objects.
  double plane_min_area_m2 = 0.06;
  // Points are object points when they lie higher than min_height_m (+ the
  // slope term below) above the plane (paper: everything outside the 5 mm
  // inlier band) and lower than max_height_m.
  double min_height_m = 0.005;
  // ... plus this times z^2 (z in metres), because the sensor's depth noise
  // grows with z^2 (0 = the paper's fixed band).
  double min_height_slope_per_m = 0.002;
  double max_height_m = 0.6;
  // Only points whose foot on the plane lies inside the convex hull of the
  // plane's inliers, grown by this margin, are kept (the "region around the
  // plane's inliers").
  double hull_margin_m = 0.02;
  // The support surface is the region of the plane's inliers that holds
  // the most of them, inliers closer than support_join_gap_m (metres)
  // joining unless the gap is seen to be empty (rays pass through the plane
  // there, to the floor beyond): a gap that nearer objects hide joins, a
  // coplanar surface apart from the table (a second table, a window sill)
  // is not support. Its convex hull is the support polygon.
  double support_join_gap_m = 0.3;
  // A candidate must stand inside the support polygon: at least
  // support_min_inside_share of its points have their foot more than
  // support_rim_band_m (metres) inside the polygon. A wall or cupboard that
  // rises from the table's rim has its feet on the rim and is dropped
  // (0 = keep everything).
  double support_rim_band_m = 0.03;
  double support_min_inside_share = 0.2;
  // A candidate must not hang in the air at the rim: one whose bottom (5th
  // height percentile) is more than support_max_gap_m (metres) above the
  // plane, with no other candidate below it in the image (the table, a wall
  // or nothing is), is dropped: a shelf board, a ledge on the wall. Objects
  // on objects and objects whose bottom a nearer one hides mostly stay
  // (0 = keep everything).
  double support_max_gap_m = 0.05;
  // ... when most of its feet lie within support_floating_rim_m (metres) of
  // the polygon's rim: a ledge or shelf stands out from a wall, while an
  // object whose bottom is hidden can stand anywhere.
  double support_floating_rim_m = 0.15;

  // Paper pipeline: voxel size (paper B: 5 mm) and Euclidean cluster
  // tolerance (paper B: 4 cm).
  double voxel_size_m = 0.005;
  double cluster_tolerance_m = 0.04;
  // Smallest candidate, in voxels for the paper pipeline and in depth pixels
  // for the organized methods. Smaller clusters are dropped as noise.
  int min_cluster_voxels = 40;
  int min_cluster_pixels = 150;

  // Organized path: pixel step of the plane-fitting subsample, and the 3-D
  // distance below which neighbouring pixels join: base + slope * z^2, which
  // follows the Kinect's depth quantization (it grows with z^2).
  int plane_subsample_step = 4;
  double neighbor_distance_m = 0.006;
  double neighbor_distance_slope_per_m = 0.004;

  // Split method: normals from central differences over this distance
  // (metres, turned into 2 to 16 pixels at each point's depth), and the angle
  // (degrees) between the normals on both sides of a concave crease above
  // which the crease cuts.
  double normal_radius_m = 0.006;
  double crease_angle_deg = 35.0;
  // Split method: pieces smaller than this (square metres of surface) that
  // touch a neighbour across a crease join that neighbour.
  double min_piece_area_m2 = 0.0015;

  // Objects method, cutting by colour where the geometry alone cannot: a
  // fold of at least objects_color_crease_angle_deg (degrees, at most
  // crease_angle_deg; 0 = also flat joints such as two flush boxes) that is
  // not clearly convex ((n1 - n2).(p1 - p2) <= 0.25 |n1 - n2| |p1 - p2|)
  // cuts when the CIELAB chroma (a*, b*, of the colour smoothed over 5 x 5
  // pixels) on its two sides differs by more than objects_color_cut_delta
  // (0 = never cut by colour). Pieces so cut off a face rejoin it in the
  // touching-pieces pass when their footprints overlap.
  double objects_color_crease_angle_deg = 15.0;
  double objects_color_cut_delta = 20.0;
  // Objects method, joining touching pieces: two pieces of which neither
  // stands on the other (the lower one's 95th height percentile is more
  // than objects_stack_tolerance_m above the upper one's 10th, metres) join
  // when the convex hulls of their feet on the plane share at least
  // objects_footprint_overlap of the smaller hull (a container's inside and
  // outside), or at least objects_ambiguous_overlap and their colours are
  // alike. A piece at most objects_attachment_ratio the pixels of a touching
  // neighbour of alike colour, whose footprint meets the neighbour's, joins
  // it too (a handle).
  double objects_footprint_overlap = 0.5;
  double objects_ambiguous_overlap = 0.2;
  double objects_attachment_ratio = 0.15;
  double objects_stack_tolerance_m = 0.015;
  // Objects method: colours are alike when the histogram intersection of
  // the two pieces' hue/saturation histograms (12 hues x 2 saturations + 3
  // grey levels) is at least this, in [0, 1].
  double objects_color_similarity = 0.5;
  // Objects method, joining pieces that do not touch (an object split by a
  // nearer one): colours alike or one plane (the RANSAC plane of each,
  // 5 mm threshold, holds at least 30% of the other's points within 1 cm),
  // tops (95th height percentile) within
  // objects_height_tolerance_m, the closest points of the two at most
  // objects_max_gap_m apart in 3-D, and at least objects_min_gap_cover of
  // the measured pixels on the image segment between them belonging to a
  // candidate more than 1 cm nearer than the pieces.
  double objects_height_tolerance_m = 0.02;
  double objects_max_gap_m = 0.3;
  double objects_min_gap_cover = 0.8;
  // Objects method, joining a container's inside and outside that meet in
  // the image but not in 3-D (a thin rim seen from afar): two pieces whose
  // pixel boxes meet, tops within objects_height_tolerance_m, neither
  // standing on the other, whose rim points (within 1 cm of each piece's
  // top) fit one circle on the plane with an RMS residual of at most
  // objects_rim_residual times its radius, each piece's rim covering at
  // least 60 degrees of the circle and the two together 240, and 95% of
  // both pieces' feet inside it (docs/segmentation.md, "one rim"). 0 = off.
  double objects_rim_residual = 0.1;
  // Objects method, splitting a piece that is two objects of different
  // colour standing flush (no crease between them): its chromaticity falls
  // into two clusters, each one connected region of at least
  // objects_flush_min_share of the piece, and the two regions stand side by
  // side or one on the other as objects do (docs/segmentation.md, "flush
  // split"). Off with objects_flush_split false.
  bool objects_flush_split = true;
  double objects_flush_min_share = 0.2;

  // Mask projection into a colour camera that differs from the depth camera:
  // every point paints a disc whose radius is this factor times the mean
  // distance to its nearest same-label neighbour (paper B's growing), seen
  // from the colour camera. A point hidden behind a nearer surface by more
  // than occlusion_tolerance_m paints nothing.
  double mask_growth_factor = 0.75;
  double occlusion_tolerance_m = 0.015;

  // Throws objrec::Error naming the first option that is out of range.
  void Check() const;
};

// What a frame's segmentation found.
struct SegmentationResult {
  // The support plane in the colour camera's frame: a·x + b·y + c·z + d = 0,
  // unit normal pointing towards the camera. Empty when none was found.
  std::optional<Eigen::Vector4d> plane;
  // The support polygon (see support_join_gap_m): the convex hull of the
  // support surface's inliers, corners on the plane in the colour camera's
  // frame, in order around the hull. Empty when there is no plane.
  std::vector<Eigen::Vector3d> support_polygon;
  // The candidates, ids 0..n-1, largest first.
  std::vector<Candidate> candidates;
  // Candidate of every depth pixel: CV_32SC1 in the depth grid, 0 for
  // background and id + 1 for candidate id.
  cv::Mat labels;
  // Wall time of the segmentation (without building crops), milliseconds.
  double time_ms = 0.0;
};

// Cuts object candidates out of RGB-D frames. Thread-safe: Segment() may be
// called concurrently.
class Segmenter {
 public:
  // Throws objrec::Error when the options are invalid.
  explicit Segmenter(const SegmentationOptions& options = {});

  const SegmentationOptions& options() const { return options_; }

  // Segments one frame. A frame without objects gives zero candidates; a
  // frame without a support plane gives the clusters of all points in the
  // workspace and no plane. Throws objrec::Error (naming frame.source) when
  // the frame has no depth image or no valid depth at all.
  SegmentationResult Segment(const Frame& frame) const;

 private:
  SegmentationOptions options_;
};

}  // namespace objrec
