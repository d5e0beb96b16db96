#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "objrec/core/candidate.h"

namespace objrec {

// Every reader below reads the image's size from its header first and
// refuses an image of more than limits::kMaxImagePixels pixels or a file of
// more than limits::kMaxImageFileBytes bytes (docs/limits.md) before
// decoding it; only PNG, JPEG, BMP and TIFF content is decoded, whatever the
// extension says.

// The size an image file declares, read from its header without decoding:
// PNG (IHDR), JPEG (the first frame header), BMP (the DIB header) or TIFF
// (the first directory). Throws objrec::Error naming `path` for other
// content, a corrupt header or more than limits::kMaxImagePixels pixels.
cv::Size ReadImageSize(const std::vector<uint8_t>& bytes,
                       const std::string& path);

// Reads a colour image (.png, .jpg, .jpeg, .bmp, .tif, .tiff) as CV_8UC3 in
// OpenCV's BGR order; grey images are expanded to 3 channels, an alpha
// channel is dropped and 16-bit images are scaled to 8 bits. Throws
// objrec::Error naming the file when it is missing, cannot be decoded, or is
// a truncated PNG or JPEG (OpenCV alone would return a partly decoded image).
cv::Mat ReadColorImage(const std::string& path);

// Reads a depth image as CV_16UC1 raw sensor units (a 16-bit grey PNG or
// TIFF). Throws objrec::Error naming the file when it is missing, truncated,
// undecodable, or not 16-bit single-channel.
cv::Mat ReadDepthImage(const std::string& path);

// Reads a ground-truth label image (8- or 16-bit single-channel PNG or TIFF)
// as CV_32SC1; 0 means "no label". Throws objrec::Error naming the file when
// it is missing, truncated, undecodable or has another pixel type.
cv::Mat ReadLabelImage(const std::string& path);

// Writes `image` to `path`; the format follows the extension (16-bit
// single-channel images need .png or .tif). Throws objrec::Error naming the
// file when OpenCV cannot encode it (unsupported extension or pixel type) or
// the file cannot be written (missing folder, no permission, disk full).
void WriteImage(const std::string& path, const cv::Mat& image);

// How ReadCrop finds the object in an image without a mask file.
struct CropOptions {
  // A pixel is object when max(B, G, R) > mask_threshold. Default 40, from
  // the 2366 coil100_15deg images: their "black" background is dark grey
  // with noise (max(B, G, R) is never below 10 and peaks at 25), so a
  // threshold near 0 keeps the whole image; at 20 masks still cover 86-100%
  // of the image, at 30 the background is mostly gone but up to 100% remain
  // in some images; at 40 the median mask covers 50% (obj5: 44%) and the
  // largest 97%, and going higher only trims dark object pixels (median 48%
  // at 50, 46% at 60).
  int mask_threshold = 40;
  // Radius in pixels of the square kernel of a morphological opening then
  // closing applied to the thresholded mask: removes isolated noise pixels
  // and fills pinholes. 0 disables the clean-up. Default 1 (3x3 kernel).
  int clean_up_radius_px = 1;
  // When true the whole image is the object (no threshold, no mask file).
  bool whole_image = false;

  // Throws objrec::Error when a field is out of range (threshold outside
  // [0, 254], radius outside [0, 100]).
  void Check() const;
};

// Reads an image-only candidate from the colour image at `path`. The object
// mask comes from `<stem>_mask.png` beside the image when that file exists
// (nonzero = object; it must have the image's size), else from
// options.whole_image, else from the threshold of `options`. Returns a
// Candidate with id 0, bbox = bounding box of the mask in the image, crop =
// the image inside bbox (CV_8UC3 BGR), mask = the mask inside bbox (CV_8UC1,
// 0/255); no depth, no points, invalid camera. Throws objrec::Error naming the
// file for unreadable images, a mask of the wrong size, or a mask with no
// object pixels.
Candidate ReadCrop(const std::string& path, const CropOptions& options = {});

}  // namespace objrec
