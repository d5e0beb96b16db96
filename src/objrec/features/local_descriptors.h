#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace objrec {

// The local descriptors computed at the dense keypoints (paper B, §3.2).
enum class DescriptorType {
  kGray,      // SIFT on the grey image: 128 values.
  kHsv,       // SIFT on H, S and V, concatenated: 3 x 128.
  kOpponent,  // SIFT on the opponent colour channels O1, O2, O3 (van de
              // Sande et al. 2010): 3 x 128.
  kLab,       // SIFT on CIELAB L, a, b (what paper B's text calls
              // Opponent-SIFT): 3 x 128.
  kCyColor,   // [sin 2 pi H, cos 2 pi H, S] (paper B, §3.2.2): 3 values.
};

// "gray", "hsv", "opponent", "lab", "cycolor".
std::string DescriptorTypeName(DescriptorType type);
// The type named `name`; throws objrec::Error listing the valid names.
DescriptorType ParseDescriptorType(const std::string& name);
// Length of one descriptor of `type` (128, 384 or 3).
int DescriptorLength(DescriptorType type);

// The 8-bit single-channel images that the SIFT descriptors of `type` are
// computed on, from a CV_8UC3 BGR image: kGray -> {grey}; kHsv -> {H, S, V}
// with H scaled to 0..255 over the full circle; kOpponent -> O1 = (R-G)/sqrt2,
// O2 = (R+G-2B)/sqrt6, O3 = (R+G+B)/sqrt3, each mapped linearly from its
// range of values onto 0..255 (O1 and O2 centred on 127.5); kLab -> OpenCV's
// 8-bit L, a, b. Throws objrec::Error for kCyColor (no SIFT channels).
std::vector<cv::Mat> SiftChannels(const cv::Mat& bgr, DescriptorType type);

// CyColor of each keypoint (paper B, §3.2.2): [sin 2 pi H, cos 2 pi H, S]
// with hue H and saturation S in [0, 1] of HSV, averaged over the pixels of
// the keypoint's disc (radius size / 2, at least the nearest pixel; pixels
// outside the image are skipped). Averaging the hue as a unit vector keeps
// it cyclic; the disc makes the four sizes of one grid location describe
// four neighbourhoods instead of one pixel four times. Rows of a CV_32FC1
// matrix, one per keypoint. Depends on H and S only, so it is unchanged
// (up to 8-bit rounding) when the brightness is scaled.
cv::Mat CyColorDescriptors(const cv::Mat& bgr,
                           const std::vector<cv::KeyPoint>& keypoints);

// Where in scale space a SIFT descriptor is sampled.
enum class SiftScale {
  // On the full-resolution image, whatever the keypoint's size: the
  // descriptor window of a large keypoint covers many pixels (slow; paper B
  // does not say, and this was objrec's behaviour first).
  kFullResolution,
  // At the keypoint's own octave and layer of SIFT's Gaussian pyramid, as
  // SIFT does for the keypoints it detects: size = 2 * 1.6 *
  // 2^(octave + layer / 3), octaves from 0 up (smaller keypoints use octave
  // 0, layer 0). The window then covers about the same number of pixels at
  // every size: about 5x faster on COIL's 128 x 128 crops.
  kOctave,
};

// The octave/layer code OpenCV's SIFT expects in KeyPoint::octave for a
// keypoint of diameter `size` pixels under SiftScale::kOctave, in an image
// of `image` pixels (empty: no limit). SIFT halves the image once per octave
// up to the largest keypoint's (rounding down), and OpenCV 4.6 describes a
// keypoint safely only in an octave image at least 1 pixel wide and high
// with a diagonal of at least kMinSiftDiagonalPx (below, it writes past a
// buffer: OpenCV issue 26139, fixed in 4.11). A keypoint beyond the image's
// top such octave gets that octave's top layer (2), and a window larger
// than its image, clipped at the borders.
int SiftOctaveCode(float size, cv::Size image = cv::Size());

// The smallest image diagonal, and keypoint diameter in the pixels of its
// octave, that OpenCV 4.6's SIFT descriptor handles without writing past
// its buffer (its window radius, clipped to the diagonal, must be at least
// 6 pixels). ComputeDescriptors pads smaller images and enlarges smaller
// keypoints to these.
constexpr int kMinSiftDiagonalPx = 6;
constexpr float kMinSiftKeypointPx = 1.05f;

// Descriptors of `type` at `keypoints` (their pt, size and angle are used as
// given) of a CV_8UC3 BGR image: OpenCV's SIFT (cv::SIFT::compute) on each
// channel of SiftChannels(), concatenated, or CyColorDescriptors(). One
// CV_32FC1 row of DescriptorLength(type) values per keypoint, in order.
// `scale` says where SIFT samples (ignored by CyColor). Thread-safe. Throws
// objrec::Error when SIFT drops a keypoint.
cv::Mat ComputeDescriptors(const cv::Mat& bgr,
                           const std::vector<cv::KeyPoint>& keypoints,
                           DescriptorType type,
                           SiftScale scale = SiftScale::kFullResolution);

// RootSIFT (Arandjelovic & Zisserman 2012), in place: every 128-value block
// of each row of `descriptors` (CV_32FC1, a multiple of 128 columns) is
// L1-normalised and square-rooted, then scaled by 512 (the magnitude of
// OpenCV's SIFT values), so each block has L2 norm 512 and L2 between
// descriptors becomes the Hellinger distance. All-zero blocks stay zero.
void ApplyRootSift(cv::Mat& descriptors);

}  // namespace objrec
