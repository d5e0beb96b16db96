#include "objrec/recognizers/hs_histogram.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "objrec/core/blob.h"
#include "objrec/core/error.h"
#include "objrec/features/dense_keypoints.h"

namespace objrec {
namespace {
// Version 2 added v_bins; version 1 blobs load with v_bins 1. Version 3
// added blend_neighbours and holds root histograms; older blobs hold the
// histograms (their roots are taken on loading) and load with
// blend_neighbours 0 (no blends), as they were trained. Version 4 added
// bands; older blobs load with 1.
constexpr uint32_t kFormatVersion = 4;
constexpr int kMaxBins = 1 << 20;
}  // namespace

void HsHistogramOptions::Check() const {
  RequireInRange("hs_histogram: h_bins", h_bins, 1, 256);
  RequireInRange("hs_histogram: s_bins", s_bins, 1, 256);
  RequireInRange("hs_histogram: v_bins", v_bins, 1, 256);
  RequireInRange("hs_histogram: blend_neighbours", blend_neighbours, 0, 16);
  RequireInRange("hs_histogram: bands", bands, 1, 16);
  if (static_cast<int64_t>(h_bins) * s_bins * v_bins * bands > kMaxBins)
    throw Error(
        "hs_histogram: h_bins x s_bins x v_bins x bands must be at most " +
        std::to_string(kMaxBins));
}

cv::Mat HueSaturationHistogram(const cv::Mat& bgr, const cv::Mat& mask,
                               int h_bins, int s_bins, int v_bins) {
  OBJREC_CHECK(bgr.type() == CV_8UC3, "expects a CV_8UC3 BGR image");
  OBJREC_CHECK(
      mask.empty() || (mask.type() == CV_8UC1 && mask.size() == bgr.size()),
      "the mask must be CV_8UC1 of the image's size");
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  const int channels[] = {0, 1, 2};
  const int sizes[] = {h_bins, s_bins, v_bins};
  const float hue_range[] = {0, 180};
  const float byte_range[] = {0, 256};
  const float* ranges[] = {hue_range, byte_range, byte_range};
  const int dims = v_bins == 1 ? 2 : 3;
  cv::Mat histogram;
  cv::calcHist(&hsv, 1, channels, mask, histogram, dims, sizes, ranges);
  if (dims == 3) histogram = histogram.reshape(1, {h_bins, s_bins * v_bins});
  // NORM_L1 turns counts into a distribution; an all-zero histogram stays 0.
  cv::normalize(histogram, histogram, 1.0, 0.0, cv::NORM_L1);
  return histogram;
}

cv::Mat BandedHistogram(const cv::Mat& bgr, const cv::Mat& mask, int h_bins,
                        int s_bins, int v_bins, int bands) {
  OBJREC_CHECK(bands >= 1, "bands must be at least 1");
  if (bands == 1)
    return HueSaturationHistogram(bgr, mask, h_bins, s_bins, v_bins);
  OBJREC_CHECK(
      mask.empty() || (mask.type() == CV_8UC1 && mask.size() == bgr.size()),
      "the mask must be CV_8UC1 of the image's size");
  const cv::Mat all =
      mask.empty() ? cv::Mat(bgr.size(), CV_8UC1, cv::Scalar(255)) : mask;
  const std::vector<int> limits = MaskRowBands(all, bands);
  cv::Mat stacked(bands * h_bins, s_bins * v_bins, CV_32FC1, cv::Scalar(0));
  for (int b = 0; b < bands; ++b) {
    const cv::Range band(limits[b], limits[b + 1]);
    if (band.empty()) continue;  // No rows left for this band.
    const cv::Mat h = HueSaturationHistogram(
        bgr.rowRange(band), all.rowRange(band), h_bins, s_bins, v_bins);
    cv::Mat rows = stacked.rowRange(b * h_bins, (b + 1) * h_bins);
    h.convertTo(rows, CV_32F, 1.0 / bands);
  }
  return stacked;
}

HsHistogramRecognizer::HsHistogramRecognizer(const HsHistogramOptions& options)
    : options_(options) {
  options_.Check();
}

std::unique_ptr<Recognizer> HsHistogramRecognizer::Create(
    const RecognizerOptionMap& map) {
  HsHistogramOptions options;
  OptionReader reader("hs_histogram", map);
  reader.Read("h_bins", options.h_bins);
  reader.Read("s_bins", options.s_bins);
  reader.Read("v_bins", options.v_bins);
  reader.Read("blend_neighbours", options.blend_neighbours);
  reader.Read("bands", options.bands);
  reader.Finish();
  return std::make_unique<HsHistogramRecognizer>(options);
}

std::optional<cv::Mat> HsHistogramRecognizer::Describe(
    const Candidate& candidate) const {
  if (candidate.crop.empty() || candidate.MaskArea() == 0) return std::nullopt;
  cv::Mat root;
  cv::sqrt(BandedHistogram(candidate.crop, candidate.mask, options_.h_bins,
                           options_.s_bins, options_.v_bins, options_.bands),
           root);
  return root;
}

double HsHistogramRecognizer::Distance(const cv::Mat& query,
                                       const cv::Mat& view) const {
  // The Bhattacharyya coefficient of two normalised histograms, at most 1
  // (rounding may pass it by a little).
  const double coefficient = query.dot(view);
  return std::sqrt(std::max(0.0, 1.0 - coefficient));
}

cv::Mat HsHistogramRecognizer::Blend(const cv::Mat& a, const cv::Mat& b) const {
  cv::Mat mean = 0.5 * (a.mul(a) + b.mul(b));
  cv::sqrt(mean, mean);
  return mean;
}

std::vector<uint8_t> HsHistogramRecognizer::Save() const {
  BlobWriter writer(Name(), kFormatVersion);
  writer.Write<int32_t>(options_.h_bins);
  writer.Write<int32_t>(options_.s_bins);
  writer.Write<int32_t>(options_.v_bins);
  writer.Write<int32_t>(options_.blend_neighbours);
  writer.Write<int32_t>(options_.bands);
  WriteViews(writer);
  return writer.Finish();
}

void HsHistogramRecognizer::Load(const std::vector<uint8_t>& blob) {
  BlobReader reader(blob, Name(), 1, kFormatVersion);
  HsHistogramOptions options;
  options.h_bins = reader.Read<int32_t>();
  options.s_bins = reader.Read<int32_t>();
  if (reader.version() >= 2) options.v_bins = reader.Read<int32_t>();
  options.blend_neighbours = reader.version() >= 3 ? reader.Read<int32_t>() : 0;
  options.bands = reader.version() >= 4 ? reader.Read<int32_t>() : 1;
  options.Check();
  NearestViews<cv::Mat> views = ReadViews(reader, [&](const cv::Mat& h) {
    return h.type() == CV_32FC1 && h.rows == options.h_bins * options.bands &&
           h.cols == options.s_bins * options.v_bins;
  });
  reader.Finish();
  if (reader.version() < 3) {
    // Histograms, not yet their roots.
    std::vector<cv::Mat> roots;
    for (const cv::Mat& h : views.descriptors()) {
      cv::Mat root;
      cv::sqrt(cv::max(h, 0.0f), root);
      roots.push_back(root);
    }
    views.Set(views.labels().labels(), std::move(roots), views.objects(),
              Name() + " model");
  }
  options_ = options;
  SetLoadedViews(std::move(views));
}

}  // namespace objrec
