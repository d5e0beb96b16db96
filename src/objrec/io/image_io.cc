#include "objrec/io/image_io.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "objrec/core/error.h"
#include "objrec/io/file_internal.h"
#include "objrec/io/limits.h"
#include "objrec/io/output.h"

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

uint32_t ReadValue(const uint8_t* p, int bytes, bool little_endian) {
  uint32_t value = 0;
  for (int i = 0; i < bytes; ++i)
    value |= uint32_t{p[little_endian ? i : bytes - 1 - i]} << (8 * i);
  return value;
}

[[noreturn]] void FailHeader(const std::string& path, const char* format,
                             const std::string& problem) {
  throw Error(path + ": corrupt " + format + " header (" + problem + ")");
}

// PNG: the IHDR chunk must come first (PNG spec, 5.2).
cv::Size PngSize(const std::vector<uint8_t>& bytes, const std::string& path) {
  if (bytes.size() < 24 ||
      !std::equal(&bytes[12], &bytes[16],
                  reinterpret_cast<const uint8_t*>("IHDR")))
    FailHeader(path, "PNG", "no IHDR chunk first");
  const uint32_t width = ReadBigEndian32(&bytes[16]);
  const uint32_t height = ReadBigEndian32(&bytes[20]);
  if (width == 0 || height == 0 || width > 0x7fffffff || height > 0x7fffffff)
    FailHeader(path, "PNG",
               "size " + std::to_string(width) + "x" + std::to_string(height));
  return {static_cast<int>(std::min<uint32_t>(width, 1u << 30)),
          static_cast<int>(std::min<uint32_t>(height, 1u << 30))};
}

// JPEG: the size is in the first start-of-frame marker (SOF0..SOF15 except
// DHT C4, JPG C8 and DAC CC), found by walking the marker segments.
cv::Size JpegSize(const std::vector<uint8_t>& bytes, const std::string& path) {
  size_t offset = 2;
  while (true) {
    while (offset < bytes.size() && bytes[offset] != 0xFF) ++offset;
    while (offset < bytes.size() && bytes[offset] == 0xFF) ++offset;
    if (offset + 3 > bytes.size())
      FailHeader(path, "JPEG", "no frame header before the end of the file");
    const uint8_t marker = bytes[offset];
    ++offset;
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7))
      continue;  // Segments without a length.
    if (marker == 0xD9 || marker == 0xDA)
      FailHeader(path, "JPEG", "no frame header before the image data");
    const size_t length = (size_t{bytes[offset]} << 8) | bytes[offset + 1];
    if (length < 2 || offset + length > bytes.size())
      FailHeader(path, "JPEG", "a marker segment runs past the end");
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 &&
        marker != 0xCC) {
      if (length < 7) FailHeader(path, "JPEG", "short frame header");
      const int height = (bytes[offset + 3] << 8) | bytes[offset + 4];
      const int width = (bytes[offset + 5] << 8) | bytes[offset + 6];
      if (width == 0 || height == 0)
        FailHeader(
            path, "JPEG",
            "size " + std::to_string(width) + "x" + std::to_string(height));
      return {width, height};
    }
    offset += length;
  }
}

// BMP: BITMAPCOREHEADER (12 bytes, 16-bit sizes) or a later DIB header
// (32-bit signed sizes; a negative height means top-down rows).
cv::Size BmpSize(const std::vector<uint8_t>& bytes, const std::string& path) {
  if (bytes.size() < 26) FailHeader(path, "BMP", "too short");
  const uint32_t header_size = ReadValue(&bytes[14], 4, true);
  int64_t width = 0, height = 0;
  if (header_size == 12) {
    width = ReadValue(&bytes[18], 2, true);
    height = ReadValue(&bytes[20], 2, true);
  } else {
    width = static_cast<int32_t>(ReadValue(&bytes[18], 4, true));
    height = static_cast<int32_t>(ReadValue(&bytes[22], 4, true));
    height = height < 0 ? -height : height;
  }
  if (width <= 0 || height <= 0 || width > (1 << 30) || height > (1 << 30))
    FailHeader(path, "BMP",
               "size " + std::to_string(width) + "x" + std::to_string(height));
  return {static_cast<int>(width), static_cast<int>(height)};
}

// TIFF and BigTIFF: ImageWidth (256) and ImageLength (257) of the first
// image file directory; TileWidth (322) and TileLength (323) are bounded
// too, as the decoder allocates a whole tile.
cv::Size TiffSize(const std::vector<uint8_t>& bytes, const std::string& path) {
  const bool little = bytes[0] == 'I';
  const uint32_t version = ReadValue(&bytes[2], 2, little);
  const bool big = version == 43;
  if (!big && version != 42) FailHeader(path, "TIFF", "unknown version");
  const auto read64 = [&](size_t at) -> uint64_t {
    const uint64_t lo = ReadValue(&bytes[at + (little ? 0 : 4)], 4, little);
    const uint64_t hi = ReadValue(&bytes[at + (little ? 4 : 0)], 4, little);
    return (hi << 32) | lo;
  };
  const size_t need = big ? 16 : 8;
  if (bytes.size() < need) FailHeader(path, "TIFF", "too short");
  const uint64_t ifd = big ? read64(8) : ReadValue(&bytes[4], 4, little);
  const size_t count_bytes = big ? 8 : 2, entry_bytes = big ? 20 : 12;
  if (ifd > bytes.size() || bytes.size() - ifd < count_bytes)
    FailHeader(path, "TIFF", "the first directory lies past the end");
  const uint64_t entries =
      big ? read64(ifd) : ReadValue(&bytes[ifd], 2, little);
  if (entries > (bytes.size() - ifd - count_bytes) / entry_bytes)
    FailHeader(path, "TIFF", "the first directory runs past the end");
  int64_t width = 0, height = 0, tile_width = 0, tile_height = 0;
  for (uint64_t i = 0; i < entries; ++i) {
    const size_t at = ifd + count_bytes + i * entry_bytes;
    const uint32_t tag = ReadValue(&bytes[at], 2, little);
    const uint32_t type = ReadValue(&bytes[at + 2], 2, little);
    const size_t value_at = at + (big ? 12 : 8);
    int64_t value = -1;
    if (type == 3) value = ReadValue(&bytes[value_at], 2, little);  // SHORT
    if (type == 4) value = ReadValue(&bytes[value_at], 4, little);  // LONG
    // LONG8 exists in BigTIFF only; a classic entry's value has 4 bytes
    // (reading 8 ran past the end of a file that ends with the directory;
    // found by fuzz_image_crop).
    if (type == 16 && big) value = static_cast<int64_t>(read64(value_at) >> 1);
    if (tag == 256) width = value;
    if (tag == 257) height = value;
    if (tag == 322) tile_width = value;
    if (tag == 323) tile_height = value;
  }
  if (width <= 0 || height <= 0 || width > (1 << 30) || height > (1 << 30))
    FailHeader(path, "TIFF", "no valid ImageWidth and ImageLength");
  if (tile_width < 0 || tile_height < 0 || tile_width > (1 << 16) ||
      tile_height > (1 << 16) ||
      tile_width * tile_height > limits::kMaxImagePixels)
    FailHeader(path, "TIFF", "invalid or too large tiles");
  return {static_cast<int>(width), static_cast<int>(height)};
}

cv::Mat DecodeImage(const std::string& path, int flags) {
  const std::vector<uint8_t> bytes =
      io_internal::ReadFileBytes(path, limits::kMaxImageFileBytes);
  if (bytes.empty()) throw Error(path + ": empty file, not an image");
  const cv::Size size = ReadImageSize(bytes, path);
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
  // EXIF orientation may swap the sides of a JPEG.
  if (image.size() != size && image.size() != cv::Size(size.height, size.width))
    throw Error(path + ": decoded image is " + std::to_string(image.cols) +
                "x" + std::to_string(image.rows) + " but its header says " +
                std::to_string(size.width) + "x" + std::to_string(size.height));
  return image;
}

}  // namespace

cv::Size ReadImageSize(const std::vector<uint8_t>& bytes,
                       const std::string& path) {
  cv::Size size;
  if (IsPng(bytes)) {
    size = PngSize(bytes, path);
  } else if (IsJpeg(bytes)) {
    size = JpegSize(bytes, path);
  } else if (bytes.size() >= 2 && bytes[0] == 'B' && bytes[1] == 'M') {
    size = BmpSize(bytes, path);
  } else if (bytes.size() >= 4 && ((bytes[0] == 'I' && bytes[1] == 'I') ||
                                   (bytes[0] == 'M' && bytes[1] == 'M'))) {
    size = TiffSize(bytes, path);
  } else {
    throw Error(path + ": not a PNG, JPEG, BMP or TIFF image");
  }
  if (int64_t{size.width} * size.height > limits::kMaxImagePixels)
    throw Error(path + ": image is " + std::to_string(size.width) + "x" +
                std::to_string(size.height) + ", more than the limit of " +
                std::to_string(limits::kMaxImagePixels) +
                " pixels (docs/limits.md)");
  return size;
}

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
  const std::string ext = io_internal::LowerExtension(path);
  std::vector<uint8_t> bytes;
  bool encoded = false;
  try {
    encoded = !ext.empty() && cv::imencode(ext, image, bytes);
  } catch (const cv::Exception& e) {
    throw Error(path + ": cannot write the image (" + e.msg + ")");
  }
  if (!encoded)
    throw Error(path +
                ": cannot write the image (an extension or pixel type OpenCV "
                "cannot write)");
  WriteOutputFile(path, bytes);
}

void CropOptions::Check() const {
  RequireInRange("crop options: mask_threshold", mask_threshold, 0, 254);
  RequireInRange("crop options: clean_up_radius_px", clean_up_radius_px, 0,
                 100);
}

Candidate ReadCrop(const std::string& path, const CropOptions& options) {
  options.Check();
  const cv::Mat image = ReadColorImage(path);
  const std::filesystem::path image_path(path);
  const std::filesystem::path mask_path =
      image_path.parent_path() / (image_path.stem().string() + "_mask.png");
  cv::Mat mask;
  const bool has_mask_file = io_internal::PathExists(mask_path.string());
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
