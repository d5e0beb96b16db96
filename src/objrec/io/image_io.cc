#include "objrec/io/image_io.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "objrec/core/error.h"
#include "objrec/io/file_internal.h"

namespace objrec {
namespace {

uint32_t ReadBigEndian32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) |
         (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

bool IsPng(const std::vector<uint8_t>& bytes) {
  static const uint8_t kSignature[8] = {0x89, 'P',  'N', 'G',
                                        '\r', '\n', 26,  '\n'};
  return bytes.size() >= 8 &&
         std::equal(kSignature, kSignature + 8, bytes.begin());
}

bool IsJpeg(const std::vector<uint8_t>& bytes) {
  return bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 &&
         bytes[2] == 0xFF;
}

// libpng and libjpeg only warn about missing data and OpenCV then returns
// the partly decoded image, so truncation is detected from the file layout.
void CheckNotTruncated(const std::vector<uint8_t>& bytes,
                       const std::string& path) {
  if (IsPng(bytes)) {
    // Walk the chunks (length, type, data, CRC) up to IEND.
    size_t offset = 8;
    while (true) {
      if (offset + 12 > bytes.size())
        throw Error(path + ": truncated PNG file (ends before its IEND chunk)");
      const uint32_t length = ReadBigEndian32(&bytes[offset]);
      const bool is_end = std::equal(&bytes[offset + 4], &bytes[offset + 8],
                                     reinterpret_cast<const uint8_t*>("IEND"));
      if (uint64_t{length} + 12 > bytes.size() - offset)
        throw Error(path + ": truncated PNG file (a chunk runs past the end)");
      if (is_end) return;
      offset += uint64_t{length} + 12;
    }
  }
  if (IsJpeg(bytes)) {
    // The end-of-image marker FFD9 ends the stream; some writers append a
    // few bytes after it.
    const size_t stop = bytes.size() > 4096 ? bytes.size() - 4096 : 1;
    for (size_t i = bytes.size() - 1; i >= stop; --i) {
      if (bytes[i - 1] == 0xFF && bytes[i] == 0xD9) return;
    }
    throw Error(path + ": truncated JPEG file (no end-of-image marker)");
  }
}

cv::Mat DecodeImage(const std::string& path, int flags) {
  const std::vector<uint8_t> bytes = io_internal::ReadFileBytes(path);
  if (bytes.empty()) throw Error(path + ": empty file, not an image");
  CheckNotTruncated(bytes, path);
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, flags);
  } catch (const cv::Exception& e) {
    throw Error(path + ": cannot decode the image (" + e.msg + ")");
  }
  if (image.empty())
    throw Error(path +
                ": cannot decode the image (not a PNG, JPEG, BMP or TIFF, or "
                "corrupt)");
  return image;
}

}  // namespace

cv::Mat ReadColorImage(const std::string& path) {
  cv::Mat image = DecodeImage(path, cv::IMREAD_COLOR);
  OBJREC_CHECK(image.type() == CV_8UC3,
               "IMREAD_COLOR gave type " << image.type());
  return image;
}

cv::Mat ReadDepthImage(const std::string& path) {
  cv::Mat image = DecodeImage(path, cv::IMREAD_UNCHANGED);
  if (image.type() != CV_16UC1)
    throw Error(path + ": depth image must be 16-bit single-channel, got " +
                std::to_string(image.elemSize1() * 8) + "-bit with " +
                std::to_string(image.channels()) + " channel(s)");
  return image;
}

cv::Mat ReadLabelImage(const std::string& path) {
  const cv::Mat image = DecodeImage(path, cv::IMREAD_UNCHANGED);
  if (image.type() != CV_16UC1 && image.type() != CV_8UC1)
    throw Error(path +
                ": label image must be 8- or 16-bit single-channel, got " +
                std::to_string(image.elemSize1() * 8) + "-bit with " +
                std::to_string(image.channels()) + " channel(s)");
  cv::Mat labels;
  image.convertTo(labels, CV_32SC1);
  return labels;
}

void WriteImage(const std::string& path, const cv::Mat& image) {
  if (image.empty()) throw Error(path + ": cannot write an empty image");
  bool written = false;
  try {
    written = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw Error(path + ": cannot write the image (" + e.msg + ")");
  }
  if (!written)
    throw Error(path +
                ": cannot write the image (missing folder, no permission, or "
                "an extension/pixel type OpenCV cannot write)");
}

void CropOptions::Check() const {
  if (mask_threshold < 0 || mask_threshold > 254)
    throw Error("crop options: mask_threshold must be in [0, 254], got " +
                std::to_string(mask_threshold));
  if (clean_up_radius_px < 0)
    throw Error("crop options: clean_up_radius_px must be >= 0, got " +
                std::to_string(clean_up_radius_px));
}

Candidate ReadCrop(const std::string& path, const CropOptions& options) {
  options.Check();
  const cv::Mat image = ReadColorImage(path);
  const std::filesystem::path image_path(path);
  const std::filesystem::path mask_path =
      image_path.parent_path() / (image_path.stem().string() + "_mask.png");
  cv::Mat mask;
  std::error_code error;
  const bool has_mask_file = std::filesystem::is_regular_file(mask_path, error);
  if (has_mask_file) {
    const cv::Mat mask_image =
        DecodeImage(mask_path.string(), cv::IMREAD_GRAYSCALE);
    if (mask_image.size() != image.size())
      throw Error(
          mask_path.string() + ": mask is " + std::to_string(mask_image.cols) +
          "x" + std::to_string(mask_image.rows) + " but " +
          image_path.filename().string() + " is " + std::to_string(image.cols) +
          "x" + std::to_string(image.rows));
    mask = mask_image != 0;
  } else if (options.whole_image) {
    mask = cv::Mat(image.size(), CV_8UC1, cv::Scalar(255));
  } else {
    std::vector<cv::Mat> channels;
    cv::split(image, channels);
    cv::Mat brightest = cv::max(cv::max(channels[0], channels[1]), channels[2]);
    mask = brightest > options.mask_threshold;
    if (options.clean_up_radius_px > 0) {
      const int side = 2 * options.clean_up_radius_px + 1;
      const cv::Mat kernel =
          cv::getStructuringElement(cv::MORPH_RECT, cv::Size(side, side));
      cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel);
      cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel);
    }
  }
  if (cv::countNonZero(mask) == 0) {
    const std::string why = has_mask_file
                                ? mask_path.filename().string() + " is all zero"
                                : "no pixel has max(B,G,R) > mask_threshold " +
                                      std::to_string(options.mask_threshold);
    throw Error(path + ": no object pixels (" + why + ")");
  }
  Candidate candidate;
  candidate.bbox = cv::boundingRect(mask);
  candidate.crop = image(candidate.bbox).clone();
  candidate.mask = mask(candidate.bbox).clone();
  return candidate;
}

}  // namespace objrec
