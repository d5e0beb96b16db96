#include "objrec/recognizers/hs_histogram.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "objrec/core/blob.h"
#include "objrec/core/error.h"

namespace objrec {
namespace {
constexpr uint32_t kFormatVersion = 1;
}  // namespace

void HsHistogramOptions::Check() const {
  if (h_bins < 1 || h_bins > 256)
    throw Error("hs_histogram: h_bins must be in [1, 256], got " +
                std::to_string(h_bins));
  if (s_bins < 1 || s_bins > 256)
    throw Error("hs_histogram: s_bins must be in [1, 256], got " +
                std::to_string(s_bins));
}

cv::Mat HueSaturationHistogram(const cv::Mat& bgr, const cv::Mat& mask,
                               int h_bins, int s_bins) {
  OBJREC_CHECK(bgr.type() == CV_8UC3, "expects a CV_8UC3 BGR image");
  OBJREC_CHECK(
      mask.empty() || (mask.type() == CV_8UC1 && mask.size() == bgr.size()),
      "the mask must be CV_8UC1 of the image's size");
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  const int channels[] = {0, 1};
  const int sizes[] = {h_bins, s_bins};
  const float hue_range[] = {0, 180};
  const float saturation_range[] = {0, 256};
  const float* ranges[] = {hue_range, saturation_range};
  cv::Mat histogram;
  cv::calcHist(&hsv, 1, channels, mask, histogram, 2, sizes, ranges);
  // NORM_L1 turns counts into a distribution; an all-zero histogram stays 0.
  cv::normalize(histogram, histogram, 1.0, 0.0, cv::NORM_L1);
  return histogram;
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
  reader.Finish();
  return std::make_unique<HsHistogramRecognizer>(options);
}

void HsHistogramRecognizer::DoTrain(const std::vector<View>& views,
                                    const TrainingContext& context) {
  Learn(views, context, /*from_scratch=*/true);
}

bool HsHistogramRecognizer::DoAdd(const std::vector<View>& views,
                                  const TrainingContext& context) {
  Learn(views, context, /*from_scratch=*/false);
  return true;
}

void HsHistogramRecognizer::Learn(const std::vector<View>& views,
                                  const TrainingContext& context,
                                  bool from_scratch) {
  for (const View& view : views) {
    const Candidate& c = view.candidate;
    if (c.crop.empty() || c.MaskArea() == 0)
      throw Error("hs_histogram: training view '" + view.source +
                  "' has no object pixels");
  }
  std::vector<std::vector<cv::Mat>> histograms(views.size());
  context.ParallelFor(static_cast<int>(views.size()), [&](int i) {
    const Candidate& c = views[i].candidate;
    histograms[i] = {HueSaturationHistogram(c.crop, c.mask, options_.h_bins,
                                            options_.s_bins)};
  });
  views_.Learn(views, std::move(histograms), from_scratch);
}

Scores HsHistogramRecognizer::Score(const Candidate& candidate) const {
  if (views_.empty()) throw Error("hs_histogram: not trained");
  if (candidate.crop.empty() || candidate.MaskArea() == 0)
    return Scores::CannotScore(views_.labels().size(), Polarity::kDistance);
  const cv::Mat histogram = HueSaturationHistogram(
      candidate.crop, candidate.mask, options_.h_bins, options_.s_bins);
  // Bhattacharyya distances, in [0, 1].
  return views_.Nearest([&](const cv::Mat& view) {
    return cv::compareHist(histogram, view, cv::HISTCMP_BHATTACHARYYA);
  });
}

std::vector<uint8_t> HsHistogramRecognizer::Save() const {
  if (views_.empty()) throw Error("hs_histogram: not trained");
  BlobWriter writer(Name(), kFormatVersion);
  writer.Write<int32_t>(options_.h_bins);
  writer.Write<int32_t>(options_.s_bins);
  writer.WriteStrings(views_.labels().labels());
  writer.WriteVector(views_.objects());
  for (const cv::Mat& histogram : views_.descriptors())
    writer.WriteMat(histogram);
  return writer.Finish();
}

void HsHistogramRecognizer::Load(const std::vector<uint8_t>& blob) {
  BlobReader reader(blob, Name(), kFormatVersion);
  HsHistogramOptions options;
  options.h_bins = reader.Read<int32_t>();
  options.s_bins = reader.Read<int32_t>();
  options.Check();
  const std::vector<std::string> names = reader.ReadStrings();
  std::vector<ObjectId> view_objects = reader.ReadVector<ObjectId>();
  std::vector<cv::Mat> histograms;
  for (size_t i = 0; i < view_objects.size(); ++i) {
    cv::Mat histogram = reader.ReadMat();
    if (histogram.type() != CV_32FC1 || histogram.rows != options.h_bins ||
        histogram.cols != options.s_bins)
      throw Error("hs_histogram model: corrupt view " + std::to_string(i));
    histograms.push_back(histogram);
  }
  reader.Finish();
  views_.Set(names, std::move(histograms), std::move(view_objects),
             "hs_histogram model");
  options_ = options;
}

}  // namespace objrec
