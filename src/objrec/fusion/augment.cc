#include "objrec/fusion/augment.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "objrec/core/error.h"
#include "objrec/features/image_rotation.h"

namespace objrec {
namespace {

// Resizes `c`'s crop (with `interpolation`) and mask (nearest neighbour) to
// fx times their width and fy times their height, at least 1 pixel each;
// the box keeps its top-left corner.
void ResizeCrop(Candidate& c, double fx, double fy, int interpolation) {
  const cv::Size size(std::max(1, static_cast<int>(c.crop.cols * fx)),
                      std::max(1, static_cast<int>(c.crop.rows * fy)));
  cv::resize(c.crop, c.crop, size, 0, 0, interpolation);
  cv::resize(c.mask, c.mask, size, 0, 0, cv::INTER_NEAREST);
  c.bbox = cv::Rect(c.bbox.tl(), size);
}

// `view` squashed horizontally to `factor` of its width, or `view` when
// that would leave no mask pixel.
Candidate Squashed(const Candidate& view, double factor) {
  Candidate squashed = view;
  if (factor != 1.0 && !view.crop.empty()) {
    ResizeCrop(squashed, factor, 1.0, cv::INTER_AREA);
    if (cv::countNonZero(squashed.mask) == 0) squashed = view;
  }
  return squashed;
}

}  // namespace

void AugmentOptions::Check() const {
  RequireInRange("augment: max_rotation_deg", max_rotation_deg, 0.0, 180.0);
  RequireInRange("augment: max_scale", max_scale, 1.0, 4.0);
  RequireInRange("augment: max_brightness", max_brightness, 0.0, 0.9);
  RequireInRange("augment: occlusion_probability", occlusion_probability, 0.0,
                 1.0);
  RequireInRange("augment: max_occlusion", max_occlusion, 0.0, 0.9);
  RequireInRange("augment: max_squash", max_squash, 0.0, 0.9);
}

Candidate AugmentCandidate(const Candidate& view, const AugmentOptions& options,
                           uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double angle = (2 * unit(rng) - 1) * options.max_rotation_deg;
  const double scale =
      std::exp((2 * unit(rng) - 1) * std::log(options.max_scale));
  const double brightness = 1 + (2 * unit(rng) - 1) * options.max_brightness;
  const bool occlude = unit(rng) < options.occlusion_probability;
  const int side = static_cast<int>(unit(rng) * 4) % 4;
  const double band = unit(rng) * options.max_occlusion;
  // Drawn last, and only when on, so that the other changes stay those of
  // the same seed without it.
  const double squash =
      options.max_squash > 0 ? 1 - unit(rng) * options.max_squash : 1.0;

  const Candidate squashed = Squashed(view, squash);
  Candidate out = angle != 0 ? RotateCandidate(squashed, angle) : squashed;
  out.crop = out.crop.clone();
  out.mask = out.mask.clone();
  if (scale != 1.0 && !out.crop.empty())
    ResizeCrop(out, scale, scale, cv::INTER_LINEAR);
  out.crop.convertTo(out.crop, -1, brightness, 0);
  if (occlude && !out.mask.empty()) {
    const cv::Rect box = cv::boundingRect(out.mask);
    cv::Rect cut = box;
    if (side < 2) {
      cut.width = static_cast<int>(box.width * band);
      if (side == 1) cut.x = box.x + box.width - cut.width;
    } else {
      cut.height = static_cast<int>(box.height * band);
      if (side == 3) cut.y = box.y + box.height - cut.height;
    }
    cv::Mat occluded = out.mask.clone();
    if (cut.area() > 0) occluded(cut).setTo(0);
    if (cv::countNonZero(occluded) > 0) out.mask = occluded;
  }
  out.crop_depth.release();
  out.camera = Camera();
  out.points = view.points;
  out.point_colors = view.point_colors;
  out.centroid = view.centroid;
  out.centroid_world = view.centroid_world;
  out.extent = view.extent;
  out.extent_axes = view.extent_axes;
  return out;
}

Candidate SquashCandidate(const Candidate& view, double factor) {
  RequireInRange("augment: a squash factor", factor, 0.0, 1.0, Ends::kOpenLow);
  Candidate out = Squashed(view, factor);
  // Unsquashed (factor 1, or nothing left): pixels of its own all the same.
  if (out.crop.data == view.crop.data) out.crop = out.crop.clone();
  if (out.mask.data == view.mask.data) out.mask = out.mask.clone();
  out.crop_depth.release();
  out.camera = Camera();
  return out;
}

}  // namespace objrec
