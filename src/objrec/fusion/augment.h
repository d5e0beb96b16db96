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
  // (default 0.1; the colour's hue and saturation stay). In [0, 0.9]. A
  // grey view's histograms see nothing but its brightness: with 0.25 the
  // grey-level histogram named 0.36 of the copies of single grey views of
  // COIL-100 and 0.52 of their new views, so the fusion learned to distrust
  // it. On COIL-100's objects 2-31, with 1 view, 0.25 / 0.1 / 0.05 / 0 gave
  // fusion top-1 0.824 / 0.830 / 0.836 / 0.836 (grey, view 0), 0.761 /
  // 0.772 / 0.771 / 0.773 (grey, two random draws) and 0.933 / 0.934 /
  // 0.933 / 0.931 (colour, view 0); 0.1 was level or ahead with 2 and 4
  // views (bench/results.md, "Milder brightness in the augmented copies").
  double max_brightness = 0.1;
  // With this probability (default 0.5) a band of up to max_occlusion of
  // the mask's width or height (default 0.3) is cut off one random side, as
  // an occluder or the image border would.
  double occlusion_probability = 0.5;
  double max_occlusion = 0.3;
  // Horizontal squash before the in-plane rotation: the upright crop's
  // width times a factor uniform in [1 - max_squash, 1] (default 0.5; 0 is
  // off). A crude stand-in for a turn of the object about its vertical axis,
  // which narrows what faces the camera as cos(angle) does (a factor 0.7 is
  // about 45 degrees). Chosen on COIL-100's objects 2-31 with 1 grey view
  // (0.3 / 0.5 / 0.7: fusion top-1 0.825 / 0.840 / 0.837, 0.803 without);
  // on all of COIL-100 it lifts the fusion by up to 3 points with 1 and 2
  // views (bench/results.md, "Squashed copies"). In [0, 0.9].
  double max_squash = 0.5;

  // Throws objrec::Error when a value is out of range or not finite.
  void Check() const;
};

// A randomly changed copy of `view` (deterministic given `seed`): crop and
// mask are squashed, rotated, scaled, brightened and occluded. The 3-D points
// (and centroid, extent) are kept as they are, since they describe the same
// object; the registered depth and the camera are dropped, because the
// crop's pixels no longer match the camera. An occlusion never removes the
// whole mask.
Candidate AugmentCandidate(const Candidate& view, const AugmentOptions& options,
                           uint64_t seed);

// `view` with its crop and mask squashed horizontally to `factor` times
// their width (at least 1 pixel; the height is kept), and nothing else
// changed: what a turn of a flat face by acos(factor) about the vertical
// axis does to it. The 3-D points are kept, the registered depth and the
// camera are dropped (as in AugmentCandidate). The crop and mask stay as
// they are when there is no crop or the squash would leave no mask pixel.
// Throws objrec::Error unless 0 < factor <= 1.
Candidate SquashCandidate(const Candidate& view, double factor);

}  // namespace objrec
