#include "objrec/recognizers/silhouette.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "objrec/core/blob.h"
#include "objrec/core/error.h"

namespace objrec {
namespace {

constexpr uint32_t kFormatVersion = 1;

// `n` points equally spaced along the closed polygon `contour`.
std::vector<cv::Point2d> Resample(const std::vector<cv::Point>& contour,
                                  int n) {
  std::vector<double> cumulative = {0};
  for (size_t i = 0; i < contour.size(); ++i) {
    const cv::Point d = contour[(i + 1) % contour.size()] - contour[i];
    cumulative.push_back(cumulative.back() + std::hypot(d.x, d.y));
  }
  const double length = cumulative.back();
  std::vector<cv::Point2d> out;
  size_t segment = 0;
  for (int k = 0; k < n; ++k) {
    const double at = length * k / n;
    while (segment + 1 < contour.size() && cumulative[segment + 1] < at)
      ++segment;
    const double span = cumulative[segment + 1] - cumulative[segment];
    const double t = span > 0 ? (at - cumulative[segment]) / span : 0.0;
    const cv::Point2d a = contour[segment],
                      b = contour[(segment + 1) % contour.size()];
    out.push_back(a + t * (b - a));
  }
  return out;
}

}  // namespace

void SilhouetteOptions::Check() const {
  RequireInRange("silhouette: contour_samples", contour_samples, 16, 4096);
  if (fourier_coefficients < 1 || fourier_coefficients > contour_samples / 2)
    throw Error(
        "silhouette: fourier_coefficients must be in [1, contour_samples / 2]");
  RequireInRange("silhouette: region_weight", region_weight, 0.0, 1000.0);
}

std::vector<float> SilhouetteDescriptor(const cv::Mat& mask,
                                        const SilhouetteOptions& options) {
  if (mask.empty() || mask.type() != CV_8UC1) return {};
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL,
                   cv::CHAIN_APPROX_NONE);
  if (contours.empty()) return {};
  const auto largest = std::max_element(
      contours.begin(), contours.end(), [](const auto& a, const auto& b) {
        return std::abs(cv::contourArea(a)) < std::abs(cv::contourArea(b));
      });
  const std::vector<cv::Point>& contour = *largest;
  const double area = std::abs(cv::contourArea(contour));
  if (contour.size() < 3 || area <= 0) return {};

  const cv::Moments m = cv::moments(contour);
  const cv::Point2d centre(m.m10 / m.m00, m.m01 / m.m00);
  const int n = options.contour_samples;
  cv::Mat radius(1, n, CV_64F);
  const std::vector<cv::Point2d> samples = Resample(contour, n);
  for (int k = 0; k < n; ++k)
    radius.at<double>(k) = cv::norm(samples[k] - centre);
  cv::Mat spectrum;
  cv::dft(radius, spectrum, cv::DFT_COMPLEX_OUTPUT);
  const double r0 = std::abs(spectrum.at<cv::Vec2d>(0)[0]);
  std::vector<float> descriptor;
  for (int k = 1; k <= options.fourier_coefficients; ++k) {
    const cv::Vec2d c = spectrum.at<cv::Vec2d>(k);
    descriptor.push_back(
        r0 > 0 ? static_cast<float>(std::hypot(c[0], c[1]) / r0) : 0.0f);
  }
  // Region features, each in [0, 1].
  const double mu20 = m.mu20 / m.m00, mu02 = m.mu02 / m.m00,
               mu11 = m.mu11 / m.m00;
  const double spread =
      std::sqrt(4 * mu11 * mu11 + (mu20 - mu02) * (mu20 - mu02));
  const double major = (mu20 + mu02 + spread) / 2,
               minor = (mu20 + mu02 - spread) / 2;
  std::vector<cv::Point> hull;
  cv::convexHull(contour, hull);
  const double hull_area = std::abs(cv::contourArea(hull));
  const cv::RotatedRect box = cv::minAreaRect(contour);
  const double perimeter = cv::arcLength(contour, true);
  const double w = options.region_weight;
  descriptor.push_back(static_cast<float>(
      w * (major > 0 ? std::sqrt(std::max(0.0, minor) / major) : 0.0)));
  descriptor.push_back(
      static_cast<float>(w * (hull_area > 0 ? area / hull_area : 0.0)));
  descriptor.push_back(static_cast<float>(
      w * std::min(1.0, area / std::max(1.0, static_cast<double>(
                                                 box.size.area())))));
  descriptor.push_back(static_cast<float>(
      w *
      std::min(1.0, 4 * M_PI * area / std::max(1.0, perimeter * perimeter))));
  return descriptor;
}

SilhouetteRecognizer::SilhouetteRecognizer(const SilhouetteOptions& options)
    : options_(options) {
  options_.Check();
}

std::unique_ptr<Recognizer> SilhouetteRecognizer::Create(
    const RecognizerOptionMap& map) {
  SilhouetteOptions options;
  OptionReader reader("silhouette", map);
  reader.Read("contour_samples", options.contour_samples);
  reader.Read("fourier_coefficients", options.fourier_coefficients);
  reader.Read("region_weight", options.region_weight);
  reader.Finish();
  return std::make_unique<SilhouetteRecognizer>(options);
}

std::optional<std::vector<float>> SilhouetteRecognizer::Describe(
    const Candidate& candidate) const {
  std::vector<float> descriptor =
      SilhouetteDescriptor(candidate.mask, options_);
  if (descriptor.empty()) return std::nullopt;
  return descriptor;
}

double SilhouetteRecognizer::Distance(const std::vector<float>& query,
                                      const std::vector<float>& view) const {
  double d2 = 0;
  for (size_t j = 0; j < query.size(); ++j) {
    const double diff = query[j] - view[j];
    d2 += diff * diff;
  }
  return std::sqrt(d2);
}

std::vector<uint8_t> SilhouetteRecognizer::Save() const {
  BlobWriter writer(Name(), kFormatVersion);
  writer.Write<int32_t>(options_.contour_samples);
  writer.Write<int32_t>(options_.fourier_coefficients);
  writer.Write(options_.region_weight);
  WriteViews(writer);
  return writer.Finish();
}

void SilhouetteRecognizer::Load(const std::vector<uint8_t>& blob) {
  BlobReader reader(blob, Name(), kFormatVersion);
  SilhouetteOptions options;
  options.contour_samples = reader.Read<int32_t>();
  options.fourier_coefficients = reader.Read<int32_t>();
  options.region_weight = reader.Read<double>();
  options.Check();
  NearestViews<std::vector<float>> views =
      ReadViews(reader, [&](const std::vector<float>& d) {
        return d.size() ==
               static_cast<size_t>(options.fourier_coefficients + 4);
      });
  reader.Finish();
  options_ = options;
  SetLoadedViews(std::move(views));
}

}  // namespace objrec
