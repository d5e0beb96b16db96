#pragma once

#include <cstdint>

#include "objrec/core/candidate.h"

namespace objrec {

// Random changes of a training view that make extra samples for the
// fusion's out-of-fold training (fusion/stacking.h). Each copy draws every
// change independently from a seeded generator.
struct AugmentOptions {
  // In-plane rotation, uniform in [-max_rotation_deg, max_rotation_deg]
  // (default 180: any angle; recognizers with Radial orientation and colour
  // histograms are rotation invariant, others learn to be).
  double max_rotation_deg = 180.0;
  // Scale factor, log-uniform in [1 / max_scale, max_scale] (default 1.25).
  double max_scale = 1.25;
  // Brightness factor, uniform in [1 - max_brightness, 1 + max_brightness]
  // (default 0.25: the colour's hue and saturation stay).
  double max_brightness = 0.25;
  // With this probability (default 0.5) a band of up to max_occlusion of
  // the mask's width or height (default 0.3) is cut off one random side, as
  // an occluder or the image border would.
  double occlusion_probability = 0.5;
  double max_occlusion = 0.3;

  // Throws objrec::Error when a value is out of range or not finite.
  void Check() const;
};

// A randomly changed copy of `view` (deterministic given `seed`): crop and
// mask are rotated, scaled, brightened and occluded. The 3-D points (and
// centroid, extent) are kept as they are, since they describe the same
// object; the registered depth and the camera are dropped, because the
// crop's pixels no longer match the camera. An occlusion never removes the
// whole mask.
Candidate AugmentCandidate(const Candidate& view, const AugmentOptions& options,
                           uint64_t seed);

}  // namespace objrec
