#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "objrec/recognizers/nearest_views.h"
#include "objrec/recognizers/recognizer.h"
#include "objrec/recognizers/registry.h"

namespace objrec {

// Options of the hs_histogram recognizer. Every field is also a key of
// `--recognizer hs_histogram:key=value`.
struct HsHistogramOptions {
  // Bins along hue (OpenCV's 8-bit hue range [0, 180)) and saturation
  // ([0, 256)). Defaults 45 x 16. Measured on the COIL-100 4-view protocol
  // (train on the 0/90/180/270 degree views, rank the other 1970; top-1,
  // bench/results.md): h_bins 8 / 16 / 30 / 45 / 60 / 90 / 180 with s_bins
  // 16 give 0.953 / 0.961 / 0.964 / 0.970 / 0.971 / 0.970 / 0.968; s_bins 8
  // or 32 move these by at most 0.5 points. 45 x 16 sits in the middle of
  // the plateau (the best, 90 x 8, is 0.973) rather than at its noisy top,
  // and 4-degree hue bins (8 degrees of real hue) still tolerate lighting
  // tints.
  int h_bins = 45;
  int s_bins = 16;
  // Bins along value ([0, 256)). Default 1: value ignored, as paper A does.
  // More bins tell apart objects of one hue and saturation but another
  // brightness (white from grey), at the price of sensitivity to shading.
  int v_bins = 1;
  // Each training view is also blended with its `blend_neighbours` nearest
  // other views of the same object (by this recognizer's distance; its
  // turned views count as views): the mean of the two descriptors is kept
  // as one more descriptor of the object. A view between two learned ones
  // shows parts of both, and its histogram is close to their mean.
  // Default 7 (every pair of 4 views with their turned views), in [0, 16];
  // 0 blends nothing. Measured on the tuning subset
  // (bench/results.md, "Blends of neighbouring views"). Blends are not
  // saved: Load() makes them again from the views.
  int blend_neighbours = 7;
  // Horizontal bands (ours): the mask is cut top to bottom into this many
  // bands of whole image rows holding about equal numbers of its pixels,
  // and each band gets its own histogram, weighted 1 / bands. An object
  // turned about its vertical axis keeps which colours lie at which height
  // (a cap above a label above a base), which one histogram of the whole
  // mask forgets. Assumes upright candidates, as a camera looking at a
  // table sees them: an in-plane rotation moves colours between bands.
  // Default 1 (one histogram, paper A); in [1, 16].
  int bands = 1;

  // Throws objrec::Error when a bin count is outside [1, 256], the
  // histogram would have more than 2^20 bins (bands included),
  // blend_neighbours is outside [0, 16] or bands outside [1, 16].
  void Check() const;
};

// The hue-saturation histogram of the masked pixels of a BGR image (paper A
// §III-C): HSV with the value channel ignored when v_bins is 1, a 2-D
// CV_32FC1 matrix of h_bins rows and s_bins x v_bins columns (column
// s * v_bins + v), normalised to sum 1 (OpenCV calcHist + normalize). `mask`
// is CV_8UC1 of the image's size (nonzero = use the pixel) or empty for
// every pixel. Returns an all-zero histogram when the mask selects no pixel.
cv::Mat HueSaturationHistogram(const cv::Mat& bgr, const cv::Mat& mask,
                               int h_bins, int s_bins, int v_bins = 1);

// The histograms of `bands` horizontal bands of the mask (see
// HsHistogramOptions::bands), each normalised to sum 1 / bands and stacked
// top band first: a CV_32FC1 matrix of bands x h_bins rows and s_bins x
// v_bins columns, summing to 1 (bands = 1: HueSaturationHistogram). Band b
// takes the next rows from the top while fewer than (b + 1) / bands of the
// mask's pixels are taken; a band that gets no pixel (a mask of fewer rows
// than bands) is all zeros, and so is every band of an empty mask.
cv::Mat BandedHistogram(const cv::Mat& bgr, const cv::Mat& mask, int h_bins,
                        int s_bins, int v_bins, int bands);

// Colour recognizer of paper A §III-C: one hue-saturation histogram per
// training view (or one per band, HsHistogramOptions::bands); the score of an
// object is the smallest Bhattacharyya distance, in [0, 1], between the
// candidate's histogram and any of the object's view histograms or their blends
// (Polarity::kDistance, lower is better). The histograms are kept as their
// square roots r = sqrt(h), so that the distance sqrt(1 - sum_i sqrt(p_i q_i))
// is a dot product, sqrt(1 - r_p . r_q): the value of OpenCV's compareHist
// HISTCMP_BHATTACHARYYA for normalised histograms, up to rounding, at a
// fraction of its cost. A candidate without mask
// pixels gets Scores::CannotScore. Needs colour only.
class HsHistogramRecognizer : public NearestViewRecognizer<cv::Mat> {
 public:
  // Throws objrec::Error when the options are invalid.
  explicit HsHistogramRecognizer(const HsHistogramOptions& options = {});

  // The registry factory: options from `--recognizer hs_histogram:...` keys
  // (the field names of HsHistogramOptions). Throws objrec::Error for an
  // unknown key (listing the valid ones) or a bad value.
  static std::unique_ptr<Recognizer> Create(const RecognizerOptionMap& options);

  const HsHistogramOptions& options() const { return options_; }

  std::string Name() const override { return "hs_histogram"; }
  RecognizerInputs Inputs() const override { return {}; }
  std::unique_ptr<Recognizer> NewUntrained() const override {
    return std::make_unique<HsHistogramRecognizer>(options_);
  }
  // The blob holds the options too: Load() replaces this recognizer's
  // options with the saved ones.
  std::vector<uint8_t> Save() const override;
  void Load(const std::vector<uint8_t>& blob) override;

 protected:
  // The square root of the histogram, bin by bin; none for a candidate
  // without a crop or mask pixels (a training view without them is
  // refused).
  std::optional<cv::Mat> Describe(const Candidate& candidate) const override;
  // Bhattacharyya distance of two root histograms, in [0, 1].
  double Distance(const cv::Mat& query, const cv::Mat& view) const override;
  // The root of the mean of the two histograms.
  cv::Mat Blend(const cv::Mat& a, const cv::Mat& b) const override;
  std::string NoDescriptorReason() const override {
    return "has no object pixels";
  }
  int BlendNeighbours() const override { return options_.blend_neighbours; }

 private:
  HsHistogramOptions options_;
};

}  // namespace objrec
