#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "objrec/recognizers/nearest_views.h"
#include "objrec/recognizers/recognizer.h"
#include "objrec/recognizers/registry.h"

namespace objrec {

// Options of the silhouette recognizer. Every field is also a key of
// `--recognizer silhouette:key=value`.
struct SilhouetteOptions {
  // The outline is resampled at `contour_samples` points equally spaced
  // along its length (default 128, in [16, 4096]); the descriptor keeps the
  // magnitudes of the first `fourier_coefficients` harmonics of their
  // distances to the centroid (default 16, in [1, contour_samples / 2]).
  int contour_samples = 128;
  int fourier_coefficients = 16;
  // Weight of the four region features against the Fourier magnitudes in
  // the distance (default 1).
  double region_weight = 1.0;

  // Throws objrec::Error naming the first field out of range.
  void Check() const;
};

// The 2-D shape of a mask (our addition: for image-only galleries such as
// COIL-100 the silhouette is the shape cue that `shape` gets from 3-D
// points): the centroid-distance Fourier descriptor of the outer outline of
// the largest blob (magnitudes |R_k| / |R_0|, k = 1..K: invariant to
// position, scale, in-plane rotation, mirroring and the outline's start
// point), then elongation sqrt(minor / major second moment), solidity
// (area / convex hull area), extent (area / minimum-area rectangle) and
// circularity (4 pi area / perimeter^2), each in [0, 1], scaled by
// region_weight. Empty when the mask has fewer than 3 outline pixels.
std::vector<float> SilhouetteDescriptor(const cv::Mat& mask,
                                        const SilhouetteOptions& options);

// Shape recognizer on the mask alone: one SilhouetteDescriptor per training
// view; the score of an object is the smallest L2 distance between the
// candidate's descriptor and any of its views' (Polarity::kDistance).
// Colour and texture play no part, so it tells apart objects of one
// colour and texture by their outline (the white and the wooden objects of
// COIL-100). A candidate without a usable mask gets Scores::CannotScore.
class SilhouetteRecognizer : public NearestViewRecognizer<std::vector<float>> {
 public:
  // Throws objrec::Error when the options are invalid.
  explicit SilhouetteRecognizer(const SilhouetteOptions& options = {});

  // The registry factory (keys: the field names of SilhouetteOptions).
  static std::unique_ptr<Recognizer> Create(const RecognizerOptionMap& options);

  const SilhouetteOptions& options() const { return options_; }

  std::string Name() const override { return "silhouette"; }
  RecognizerInputs Inputs() const override { return {}; }
  std::unique_ptr<Recognizer> NewUntrained() const override {
    return std::make_unique<SilhouetteRecognizer>(options_);
  }
  // The blob holds the options; Load() replaces this recognizer's options.
  std::vector<uint8_t> Save() const override;
  void Load(const std::vector<uint8_t>& blob) override;

 protected:
  // The SilhouetteDescriptor; none for a mask without a usable outline (a
  // training view without one is refused).
  std::optional<std::vector<float>> Describe(
      const Candidate& candidate) const override;
  // L2 distance.
  double Distance(const std::vector<float>& query,
                  const std::vector<float>& view) const override;
  std::string NoDescriptorReason() const override {
    return "has no usable mask outline";
  }

 private:
  SilhouetteOptions options_;
};

}  // namespace objrec
