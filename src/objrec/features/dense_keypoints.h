#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace objrec {

// How the keypoints of the dense grid are oriented (paper B, §3.2.1).
enum class KeypointOrientation {
  kFixed,   // Every keypoint points up in the image.
  kLocal,   // The dominant local gradient direction, as SIFT assigns it.
  kRadial,  // Away from the mask centre (paper B's contribution).
};

// "fixed", "local", "radial".
std::string KeypointOrientationName(KeypointOrientation orientation);
// The orientation named `name` (one of the above); throws objrec::Error
// listing the valid names otherwise.
KeypointOrientation ParseKeypointOrientation(const std::string& name);

// What the grid step and the keypoint sizes scale with.
enum class SizeReference {
  // The mask's bounding-box diagonal (paper B's ΔD). Not rotation
  // invariant: a square turned by 45 degrees gets a box sqrt(2) larger.
  kBoundingBox,
  // sqrt(12 * trace of the covariance of the mask's pixel coordinates):
  // equal to the box diagonal for an upright rectangle, and unchanged by
  // in-plane rotation (our addition).
  kMoments,
};

// Options of the dense keypoint grid (paper B, §3.2.1).
struct DenseGridOptions {
  // Default kBoundingBox (paper B).
  SizeReference size_reference = SizeReference::kBoundingBox;
  // Grid step = mask diagonal / d_step, pixels (default 14, paper B).
  double d_step = 14.0;
  // Keypoint sizes (OpenCV KeyPoint::size, the diameter in pixels) are
  // diagonal / size_divisor * size_factor^l for l = 0 .. num_sizes-1
  // (defaults 80, 2.5 and 4, paper B).
  double size_divisor = 80.0;
  double size_factor = 2.5;
  int num_sizes = 4;

  // Keypoint size l for a mask of size D = `reference`:
  // reference / size_divisor * size_factor^l (before kMinKeypointSize).
  double KeypointSize(double reference, int l) const;
  // The largest over D, KeypointSize(1, num_sizes - 1) (0.195 by default).
  double LargestSizeOverReference() const {
    return KeypointSize(1.0, num_sizes - 1);
  }
  static constexpr double kMaxSizeOverReference = 4.0;

  // Throws objrec::Error when a value is out of range or not finite
  // (d_step in [1, 200], size_divisor in (0, 10000], size_factor in
  // [1, 16], num_sizes in [1, 16], and the largest keypoint at most
  // kMaxSizeOverReference times D).
  void Check() const;
};

// Where the object is in its mask.
struct MaskGeometry {
  // Bounding box of the mask's nonzero pixels.
  cv::Rect bbox;
  // Diagonal of `bbox`: sqrt(width^2 + height^2), pixels (paper B's ΔD).
  double diagonal = 0.0;
  // Centroid of the mask's nonzero pixels (pixel centres at integer
  // coordinates). We use the centroid rather than the box centre as "the
  // middle of the mask" because it moves with the object under rotation.
  cv::Point2d centre;
  // Number of nonzero pixels; 0 for an empty mask (then the rest is zero).
  int area = 0;
  // sqrt(12 * (var x + var y)) of the nonzero pixels (SizeReference::kMoments).
  double moment_diagonal = 0.0;
};

// The geometry of `mask` (CV_8UC1, nonzero = object).
MaskGeometry ComputeMaskGeometry(const cv::Mat& mask);

// `bands` horizontal bands of `mask` (CV_8UC1, nonzero = object) that hold
// about equal numbers of its pixels, top to bottom, as bands + 1 row
// indices: band b is the rows [limits[b], limits[b + 1]). Rows are taken
// from the top while fewer than (b + 1) / bands of the pixels are, so a
// band can be empty (a mask of fewer rows than bands, or an empty mask) and
// the rows below the last object pixel are in no band. Throws
// objrec::Error unless bands >= 1.
std::vector<int> MaskRowBands(const cv::Mat& mask, int bands);

// Smallest keypoint size the grid produces, pixels: OpenCV 4.6's SIFT
// descriptor writes out of its buffers for keypoints below 1 px (seen with
// valgrind on ~0.8 px keypoints of small masks), so smaller sizes are
// raised to this.
constexpr float kMinKeypointSize = 1.0f;

// The dense keypoints of `mask` (CV_8UC1, nonzero = object): the grid
// points centre + (i, j) * step (integers i, j; step = D / d_step, D the
// diagonal or moment_diagonal as options.size_reference says)
// whose nearest pixel is inside the mask, each at num_sizes sizes
// (location-major: the sizes of one location are consecutive, smallest
// first; never below kMinKeypointSize). The grid is anchored at the centroid so
// that it moves with the object. Angles are 0 (call OrientKeypoints). Empty for
// an empty mask. Throws objrec::Error for invalid options.
std::vector<cv::KeyPoint> DenseGridKeypoints(const cv::Mat& mask,
                                             const DenseGridOptions& options);

// The angle of the direction from `centre` to `point` in OpenCV's keypoint
// convention: degrees in [0, 360), atan2(dy, dx) with y pointing down (so
// clockwise on screen); 0 when the two coincide.
float RadialAngleDeg(const cv::Point2d& centre, const cv::Point2f& point);

// Angle of "up" (-y) in OpenCV's convention: 270 degrees.
constexpr float kFixedAngleDeg = 270.0f;

// The dominant gradient orientation of `gray` (CV_8UC1 or CV_32FC1) around
// each keypoint, as SIFT's detector assigns it (Lowe 2004, §5): the image
// is smoothed with sigma = size / 2, gradients are weighted by a Gaussian
// of 1.5 sigma within a radius of 3 * 1.5 sigma, voted into a 36-bin
// histogram with linear interpolation, the histogram is smoothed and its
// highest peak refined by a parabola. Only the dominant peak is kept (no
// extra keypoints for secondary peaks). Degrees in [0, 360), OpenCV's
// convention. A keypoint without gradient gets 0.
std::vector<float> LocalOrientationsDeg(
    const cv::Mat& gray, const std::vector<cv::KeyPoint>& keypoints);

// Sets the angle of every keypoint by `orientation`: kFixed ->
// kFixedAngleDeg, kRadial -> RadialAngleDeg(geometry.centre, pt), kLocal ->
// LocalOrientationsDeg(gray, keypoints). `gray` is only read for kLocal.
void OrientKeypoints(KeypointOrientation orientation, const cv::Mat& gray,
                     const MaskGeometry& geometry,
                     std::vector<cv::KeyPoint>& keypoints);

}  // namespace objrec
