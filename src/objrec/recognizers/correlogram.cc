#include "objrec/recognizers/correlogram.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "objrec/core/blob.h"
#include "objrec/core/error.h"
#include "objrec/features/dense_keypoints.h"

namespace objrec {
namespace {

// Version 2 added blend_neighbours; version 1 blobs load with 0 (no
// blends), as they were trained. Version 3 added bands; older blobs load
// with 1.
constexpr uint32_t kFormatVersion = 3;
constexpr int kMaxColours = 4096;

void RequireIn(const char* name, int value, int low, int high) {
  RequireInRange(std::string("correlogram: ") + name, value, low, high);
}

int Colours(const CorrelogramOptions& options) {
  return options.h_bins * options.s_bins * options.v_bins;
}

}  // namespace

void CorrelogramOptions::Check() const {
  RequireIn("h_bins", h_bins, 1, 64);
  RequireIn("s_bins", s_bins, 1, 64);
  RequireIn("v_bins", v_bins, 1, 64);
  if (Colours(*this) > kMaxColours)
    throw Error("correlogram: h_bins x s_bins x v_bins must be at most " +
                std::to_string(kMaxColours) + ", got " +
                std::to_string(Colours(*this)));
  RequireIn("distances", distances, 1, 16);
  RequireIn("size_px", size_px, 16, 1024);
  RequireIn("blend_neighbours", blend_neighbours, 0, 16);
  RequireIn("bands", bands, 1, 16);
}

std::vector<float> ColorAutoCorrelogram(const cv::Mat& bgr, const cv::Mat& mask,
                                        const CorrelogramOptions& options) {
  OBJREC_CHECK(bgr.type() == CV_8UC3, "expects a CV_8UC3 BGR image");
  OBJREC_CHECK(
      mask.empty() || (mask.type() == CV_8UC1 && mask.size() == bgr.size()),
      "the mask must be CV_8UC1 of the image's size");
  const cv::Mat full_mask =
      mask.empty() ? cv::Mat(bgr.size(), CV_8UC1, cv::Scalar(255)) : mask;
  const cv::Rect box = cv::boundingRect(full_mask);
  if (box.area() == 0) return {};
  // Scale the mask's bounding box to a diagonal of size_px.
  const double scale = options.size_px / std::hypot(box.width, box.height);
  const cv::Size size(
      std::max(1, static_cast<int>(std::lround(box.width * scale))),
      std::max(1, static_cast<int>(std::lround(box.height * scale))));
  cv::Mat image, object;
  cv::resize(bgr(box), image, size, 0, 0,
             scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::resize(full_mask(box), object, size, 0, 0, cv::INTER_NEAREST);
  cv::Mat hsv;
  cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);

  // Colour index per pixel, -1 outside the mask.
  std::array<int, 256> h_of{}, s_of{}, v_of{};
  for (int i = 0; i < 256; ++i) {
    h_of[i] = std::min(options.h_bins - 1, i * options.h_bins / 180);
    s_of[i] = i * options.s_bins / 256;
    v_of[i] = i * options.v_bins / 256;
  }
  cv::Mat colour(size, CV_32SC1, cv::Scalar(-1));
  bool any = false;
  for (int y = 0; y < size.height; ++y) {
    const cv::Vec3b* p = hsv.ptr<cv::Vec3b>(y);
    const uint8_t* m = object.ptr<uint8_t>(y);
    int* c = colour.ptr<int>(y);
    for (int x = 0; x < size.width; ++x) {
      if (!m[x]) continue;
      c[x] = (h_of[p[x][0]] * options.s_bins + s_of[p[x][1]]) * options.v_bins +
             v_of[p[x][2]];
      any = true;
    }
  }
  if (!any) return {};

  // Band of each row (rows below the last object pixel have no pixel to
  // count and stay in band 0).
  std::vector<int> band_of(size.height, 0);
  const std::vector<int> limits = MaskRowBands(object, options.bands);
  for (int b = 0; b < options.bands; ++b)
    for (int y = limits[b]; y < limits[b + 1]; ++y) band_of[y] = b;

  const int k_count = options.distances;
  const size_t per_band = static_cast<size_t>(Colours(options)) * k_count;
  std::vector<double> total(per_band * options.bands, 0);
  std::vector<double> same(total.size(), 0);
  for (int k = 0; k < k_count; ++k) {
    const int d = 2 * k + 1;
    const int offsets[8][2] = {{d, 0}, {-d, 0}, {0, d},  {0, -d},
                               {d, d}, {d, -d}, {-d, d}, {-d, -d}};
    for (int y = 0; y < size.height; ++y) {
      const int* row = colour.ptr<int>(y);
      for (int x = 0; x < size.width; ++x) {
        const int c = row[x];
        if (c < 0) continue;
        const size_t at =
            band_of[y] * per_band + static_cast<size_t>(c) * k_count + k;
        for (const auto& o : offsets) {
          const int nx = x + o[0], ny = y + o[1];
          if (nx < 0 || ny < 0 || nx >= size.width || ny >= size.height)
            continue;
          const int n = colour.at<int>(ny, nx);
          if (n < 0) continue;
          total[at] += 1;
          if (n == c) same[at] += 1;
        }
      }
    }
  }
  std::vector<float> out(total.size(), 0.0f);
  for (size_t i = 0; i < out.size(); ++i)
    if (total[i] > 0) out[i] = static_cast<float>(same[i] / total[i]);
  return out;
}

CorrelogramRecognizer::CorrelogramRecognizer(const CorrelogramOptions& options)
    : options_(options) {
  options_.Check();
}

std::unique_ptr<Recognizer> CorrelogramRecognizer::Create(
    const RecognizerOptionMap& map) {
  CorrelogramOptions options;
  OptionReader reader("correlogram", map);
  reader.Read("h_bins", options.h_bins);
  reader.Read("s_bins", options.s_bins);
  reader.Read("v_bins", options.v_bins);
  reader.Read("distances", options.distances);
  reader.Read("size_px", options.size_px);
  reader.Read("blend_neighbours", options.blend_neighbours);
  reader.Read("bands", options.bands);
  reader.Finish();
  return std::make_unique<CorrelogramRecognizer>(options);
}

std::optional<std::vector<float>> CorrelogramRecognizer::Describe(
    const Candidate& candidate) const {
  if (candidate.crop.empty() || candidate.MaskArea() == 0) return std::nullopt;
  std::vector<float> correlogram =
      ColorAutoCorrelogram(candidate.crop, candidate.mask, options_);
  // A sparse mask in a large box can lose every pixel when scaled down.
  if (correlogram.empty()) return std::nullopt;
  return correlogram;
}

double CorrelogramRecognizer::Distance(const std::vector<float>& query,
                                       const std::vector<float>& view) const {
  float sum = 0;
  for (size_t i = 0; i < query.size(); ++i)
    sum += std::abs(query[i] - view[i]) / (1.0f + query[i] + view[i]);
  return sum;
}

std::string CorrelogramRecognizer::NoDescriptorReason() const {
  return "has no object pixels (or none is left at size_px " +
         std::to_string(options_.size_px) + ")";
}

std::vector<uint8_t> CorrelogramRecognizer::Save() const {
  BlobWriter writer(Name(), kFormatVersion);
  writer.Write<int32_t>(options_.h_bins);
  writer.Write<int32_t>(options_.s_bins);
  writer.Write<int32_t>(options_.v_bins);
  writer.Write<int32_t>(options_.distances);
  writer.Write<int32_t>(options_.size_px);
  writer.Write<int32_t>(options_.blend_neighbours);
  writer.Write<int32_t>(options_.bands);
  WriteViews(writer);
  return writer.Finish();
}

void CorrelogramRecognizer::Load(const std::vector<uint8_t>& blob) {
  BlobReader reader(blob, Name(), 1, kFormatVersion);
  CorrelogramOptions options;
  options.h_bins = reader.Read<int32_t>();
  options.s_bins = reader.Read<int32_t>();
  options.v_bins = reader.Read<int32_t>();
  options.distances = reader.Read<int32_t>();
  options.size_px = reader.Read<int32_t>();
  options.blend_neighbours = reader.version() >= 2 ? reader.Read<int32_t>() : 0;
  options.bands = reader.version() >= 3 ? reader.Read<int32_t>() : 1;
  options.Check();
  const size_t length =
      static_cast<size_t>(Colours(options)) * options.distances * options.bands;
  NearestViews<std::vector<float>> views =
      ReadViews(reader, [&](const std::vector<float>& d) {
        // Values in [0, 1]; the comparison is also false for NaN.
        return d.size() == length &&
               std::all_of(d.begin(), d.end(),
                           [](float v) { return v >= 0.0f && v <= 1.0f; });
      });
  reader.Finish();
  options_ = options;
  SetLoadedViews(std::move(views));
}

}  // namespace objrec
