#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "objrec/recognizers/nearest_views.h"
#include "objrec/recognizers/recognizer.h"
#include "objrec/recognizers/registry.h"

namespace objrec {

// Options of the correlogram recognizer. Every field is also a key of
// `--recognizer correlogram:key=value`.
struct CorrelogramOptions {
  // Colours: HSV quantised into h_bins x s_bins x v_bins cells (hue over
  // OpenCV's [0, 180), saturation and value over [0, 256)). Defaults
  // 8 x 4 x 4 = 128 colours; each count in [1, 64], at most 4096 colours.
  int h_bins = 8;
  int s_bins = 4;
  int v_bins = 4;
  // Pixel distances 1, 3, ..., 2 * distances - 1 (default 4: Huang et al.'s
  // 1, 3, 5, 7), in [1, 16], measured after the object is scaled so that
  // its mask's bounding box has a diagonal of `size_px` pixels (default 128,
  // in [16, 1024]): the same object near and far gets the same correlogram.
  int distances = 4;
  int size_px = 128;
  // Each training view is also blended with its `blend_neighbours` nearest
  // other views of the same object (by this recognizer's distance; its
  // turned views count as views): the mean of the two descriptors is kept
  // as one more descriptor of the object. A view between two learned ones
  // shows parts of both, and its correlogram is close to their mean.
  // Default 7 (every pair of 4 views with their turned views), in [0, 16];
  // 0 blends nothing. Measured on the tuning subset
  // (bench/results.md, "Blends of neighbouring views"). Blends are not
  // saved: Load() makes them again from the views.
  int blend_neighbours = 7;
  // Horizontal bands (ours; as HsHistogramOptions::bands): the scaled mask
  // is cut top to bottom into this many bands of whole rows holding about
  // equal numbers of its pixels, and each band gets its own correlogram
  // (a pixel's neighbour pairs count in the pixel's band). What lies at
  // which height stays when the object turns about its vertical axis.
  // Assumes upright candidates. Default 1 (one correlogram); in [1, 16].
  int bands = 1;

  // Throws objrec::Error naming the first field out of range.
  void Check() const;
};

// The colour auto-correlogram of the masked pixels of a BGR image (Huang et
// al., CVPR 1997; paper A lists colour correlograms as future work): for
// every colour c and distance d, the probability that a masked pixel at
// distance d (in the 8 compass directions, chessboard distance) from a
// masked pixel of colour c has colour c too. Where a histogram only counts
// colours, this sees how they are laid out: a striped and a plain object
// of the same colours differ. Returned as colours x distances values in
// [0, 1], colour-major (0 where a colour has no masked neighbour pair); with
// options.bands > 1 one such block per band, top band first. `mask` is
// CV_8UC1 of the image's size (nonzero = object) or empty for every pixel.
// Empty when the mask selects no pixel.
std::vector<float> ColorAutoCorrelogram(const cv::Mat& bgr, const cv::Mat& mask,
                                        const CorrelogramOptions& options);

// Colour-layout recognizer: one ColorAutoCorrelogram per training view; the
// score of an object is the smallest d1 distance (Huang et al.: the sum of
// |a - b| / (1 + a + b)) between the candidate's correlogram and any of its
// views' or their blends' (Polarity::kDistance). A candidate without mask
// pixels gets Scores::CannotScore. Needs colour only.
class CorrelogramRecognizer : public NearestViewRecognizer<std::vector<float>> {
 public:
  // Throws objrec::Error when the options are invalid.
  explicit CorrelogramRecognizer(const CorrelogramOptions& options = {});

  // The registry factory (keys: the field names of CorrelogramOptions).
  static std::unique_ptr<Recognizer> Create(const RecognizerOptionMap& options);

  const CorrelogramOptions& options() const { return options_; }

  std::string Name() const override { return "correlogram"; }
  RecognizerInputs Inputs() const override { return {}; }
  std::unique_ptr<Recognizer> NewUntrained() const override {
    return std::make_unique<CorrelogramRecognizer>(options_);
  }
  // The blob holds the options; Load() replaces this recognizer's options.
  std::vector<uint8_t> Save() const override;
  void Load(const std::vector<uint8_t>& blob) override;

 protected:
  // The ColorAutoCorrelogram; none for a candidate without a crop or mask
  // pixels, or without any left once its mask is scaled to size_px (a
  // training view without one is refused).
  std::optional<std::vector<float>> Describe(
      const Candidate& candidate) const override;
  // Huang et al.'s d1 distance.
  double Distance(const std::vector<float>& query,
                  const std::vector<float>& view) const override;
  std::string NoDescriptorReason() const override;
  int BlendNeighbours() const override { return options_.blend_neighbours; }

 private:
  CorrelogramOptions options_;
};

}  // namespace objrec
