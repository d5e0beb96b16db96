#pragma once

#include <cstdint>

// The largest inputs objrec's readers accept (docs/limits.md). Each reader
// compares what a file's header declares with these limits, and with the
// bytes the file really holds, before it allocates anything for the data;
// a larger input is refused with an objrec::Error naming the file.
namespace objrec::limits {

// Pixels (width x height) of one decoded image: colour, depth, label or mask
// image and image crops. 2^25 = 33.5 Mpx, e.g. 8192 x 4096 or 6000 x 5000.
inline constexpr int64_t kMaxImagePixels = int64_t{1} << 25;
// Bytes of one image file (PNG, JPEG, BMP or TIFF): 512 MiB.
inline constexpr int64_t kMaxImageFileBytes = int64_t{1} << 29;

// Points (WIDTH x HEIGHT) of one PCD file: 2^26 = 67 million.
inline constexpr int64_t kMaxPcdPoints = int64_t{1} << 26;
// Bytes of one point (the sum of SIZE x COUNT of the FIELDS): 64 KiB.
inline constexpr int64_t kMaxPcdPointBytes = int64_t{1} << 16;
// Bytes of a PCD's unpacked binary data (points x bytes per point), which
// is also the largest binary_compressed unpacked size: 1 GiB.
inline constexpr int64_t kMaxPcdDataBytes = int64_t{1} << 30;
// Bytes of one PCD file (ascii data takes more room than binary): 2 GiB.
inline constexpr int64_t kMaxPcdFileBytes = int64_t{1} << 31;

// Bytes of a text file objrec reads: camera.json, labels.csv and --config
// files: 16 MiB (a labels.csv of 100 000 entries takes about 5 MiB).
inline constexpr int64_t kMaxTextFileBytes = int64_t{1} << 24;

// Bytes of a model file objrec reads (a saved fusion or recognizer model):
// 4 GiB (an NBNN model of a large gallery keeps every descriptor).
inline constexpr int64_t kMaxModelFileBytes = int64_t{1} << 32;

}  // namespace objrec::limits
