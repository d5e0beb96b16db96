#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace objrec {

// A point cloud as stored in a PCD file, in structure-of-arrays form. Point i
// of an organized cloud is pixel (u, v) = (i % width, i / width).
struct PointCloudData {
  int width = 0;           // Points per row (all points when unorganized).
  int height = 0;          // Rows; 1 for an unorganized cloud.
  bool organized = false;  // True when height > 1.
  // Coordinates in metres, width * height each; NaN marks an invalid point.
  std::vector<float> x, y, z;
  // Colour per point, width * height each, or all three empty when the file
  // has no rgb/rgba field.
  std::vector<uint8_t> r, g, b;
  // Ground-truth label per point, or empty when the file has no label field.
  std::vector<int32_t> label;

  // Number of points (width * height).
  size_t size() const { return x.size(); }
  bool HasColor() const { return !r.empty(); }
  bool HasLabels() const { return !label.empty(); }
};

// Reads a PCD file (format version 0.7 and older headers without VERSION):
// DATA ascii, binary or binary_compressed (LZF). Fields x, y, z (F, size 4
// or 8) are required; colour comes from `rgb` (packed float or U32) or `rgba`
// (U32), both 0xAARRGGBB; `label` may be U or I of size 1, 2, 4 or 8 and must
// fit in int32; other fields (normals, curvature, padding "_") are skipped.
// Ascii values must be numbers that fit their field's TYPE and SIZE ("nan"
// and "inf" are valid floats). Sizes are bounded before anything is
// allocated (io/limits.h, docs/limits.md): at most kMaxPcdPoints points,
// kMaxPcdPointBytes bytes per point, kMaxPcdDataBytes of unpacked data and
// a kMaxPcdFileBytes file.
// Throws objrec::Error naming the file for a corrupt or inconsistent header,
// a header beyond the limits, a missing x/y/z field, a bad ascii value,
// truncated data or corrupt compressed data.
PointCloudData ReadPcd(const std::string& path);

// ReadPcd of the content `bytes` of a PCD file; `path` names it in errors.
PointCloudData DecodePcd(const std::vector<uint8_t>& bytes,
                         const std::string& path);

// Writes `cloud` as a binary (uncompressed) PCD v0.7 with fields x y z (F4),
// rgba (U4, alpha 255) when the cloud has colour, and label (I4) when it has
// labels. Throws objrec::Error when the arrays' lengths do not match
// width * height or the file cannot be written.
void WritePcd(const PointCloudData& cloud, const std::string& path);

}  // namespace objrec
