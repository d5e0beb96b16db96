#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "objrec/core/frame.h"
#include "objrec/synth/object_model.h"
#include "objrec/synth/scene.h"

namespace objrec {

// Label image convention (CV_32SC1) of every synthetic scene:
//   0      no surface, or any surface that is neither the table top nor a
//          scene object: the floor, and all of the room (SceneSpec::room:
//          walls, the table's edges and legs, background furniture and the
//          boxes on it)
//   1      the table top
//   2 + i  scene object i (SceneSpec::objects[i])
constexpr int kLabelBackground = 0;
constexpr int kLabelTable = 1;
constexpr int kLabelFirstObject = 2;

// How the depth image is stored.
enum class DepthFormat {
  kMillimetres16U,  // CV_16UC1, 1 mm per unit (depth_scale_m = 0.001).
  kMetres32F,       // CV_32FC1 metres, not quantized (depth_scale_m = 1).
};

// Options of Render.
struct RenderOptions {
  // Simulated Kinect depth noise (default on; turn off for exact tests):
  // axial Gaussian noise of standard deviation DepthNoiseSigma(z), truncated
  // at +-3 sigma, dropout where the surface is seen at a grazing angle and
  // randomly at depth discontinuities. Quantization follows depth_format
  // whether or not noise is on.
  bool depth_noise = true;
  // Pixels whose |cos(angle between surface normal and ray)| is below this
  // get no depth when depth_noise is on (default 0.12, about 83 degrees).
  double grazing_cos_threshold = 0.12;
  // A pixel next to a 4-neighbour whose true depth differs by more than
  // discontinuity_jump_m (default 0.02) loses its depth with probability
  // discontinuity_dropout (default 0.5) when depth_noise is on.
  double discontinuity_jump_m = 0.02;
  double discontinuity_dropout = 0.5;
  // Depths outside [min_range_m, max_range_m] (default 0.3 to 6.0 m) are
  // reported as 0, with or without noise.
  double min_range_m = 0.3;
  double max_range_m = 6.0;
  DepthFormat depth_format = DepthFormat::kMillimetres16U;
  // Gaussian colour noise, standard deviation in 8-bit levels (default 2.0;
  // 0 turns it off).
  double color_noise_sigma = 2.0;
  // Shadows of objects on the table and on each other (default on).
  bool shadows = true;
  // Texture minification filtering with a mip pyramid (default on).
  bool mipmaps = true;

  // Throws objrec::Error when a value is out of range.
  void Check() const;
};

// Axial depth noise of a Kinect at distance z (metres), as a standard
// deviation in metres: sigma(z) = 0.0012 + 0.0019 * (z - 0.4)^2
// (C. V. Nguyen, S. Izadi, D. Lovell, "Modeling Kinect sensor noise for
// improved 3D reconstruction and tracking", 3DIMPVT 2012, eq. for sigma_z).
double DepthNoiseSigma(double z_m);

// Ground truth of one scene object.
struct ObjectGroundTruth {
  // The model's label and index in the catalog.
  std::string label;
  int model = 0;
  // Value of this object in the label images (kLabelFirstObject + index).
  int label_value = kLabelFirstObject;
  Eigen::Isometry3d world_from_object = Eigen::Isometry3d::Identity();
  // Pose in the colour camera's frame (= Frame::world_from_camera^-1 *
  // world_from_object) and in the depth camera's frame.
  Eigen::Isometry3d camera_from_object = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d depth_camera_from_object = Eigen::Isometry3d::Identity();
  // Visible (unoccluded, in-image) pixels in the depth grid and the colour
  // grid, from the noise-free ray cast (depth may still be 0 at some of them
  // through dropout).
  int visible_pixels = 0;
  int visible_color_pixels = 0;
  // Bounding boxes of the visible pixels in the depth and colour images
  // (empty when not visible).
  cv::Rect bbox;
  cv::Rect color_bbox;
};

// One rendered scene with exact ground truth.
struct RenderedScene {
  // color: CV_8UC3 BGR of the colour camera; depth: see
  // RenderOptions::depth_format, in the depth camera's grid; cameras and
  // color_from_depth as in the spec; world_from_camera = the COLOUR camera's
  // pose in the world; labels: CV_32SC1 in the depth grid (see the label
  // convention above); source empty.
  Frame frame;
  // Labels in the colour camera's grid, CV_32SC1 (equal to frame.labels
  // when registered).
  cv::Mat color_labels;
  // Pose of the depth camera in the world.
  Eigen::Isometry3d world_from_depth_camera = Eigen::Isometry3d::Identity();
  // One entry per scene object, in SceneSpec::objects order.
  std::vector<ObjectGroundTruth> objects;
  // Part ground truth in the depth grid: VisiblePieces(frame.labels), the
  // geometrically disjoint visible pieces of each object (an object half
  // hidden behind a nearer one has two).
  cv::Mat part_labels;
  // What each depth pixel shows (CV_8UC1 of Surface values, depth grid,
  // noise-free like the labels): tells the room's walls, floor, table body
  // and furniture apart where the labels say kLabelBackground.
  cv::Mat surfaces;
};

// The visible pieces of the objects of a label image (CV_32SC1, the label
// convention above): CV_32SC1, 0 where no object, else
// kPartsPerObject * label_value + k for the k-th 8-connected piece of that
// object's pixels (k = 0 the largest; pieces smaller than min_pixels are
// not parts and get 0). Object of a part: part / kPartsPerObject.
constexpr int kPartsPerObject = 100;
cv::Mat VisiblePieces(const cv::Mat& labels, int min_pixels = 20);

// Ray-casts `spec` with the models of `catalog`: one ray per pixel centre
// (pixel (u, v) at integer coordinates, direction Camera::Unproject(u, v, 1)
// in the camera frame), nearest hit among the table rectangle, the floor,
// the room's walls and boxes, and the objects' primitives. Depth is z in the
// depth camera's frame. Colour is albedo (bilinear texture lookup) x lighting,
// clamped to [0, 255], plus noise. Deterministic: the same spec and options
// give bit-identical images. Single-threaded; thread-safe (no shared state).
// Throws objrec::Error when the spec or the options are invalid.
RenderedScene Render(const SceneSpec& spec,
                     const std::vector<ObjectModel>& catalog,
                     const RenderOptions& options = {});

// Renders TrainingViewScene(catalog, model, seed, scene_options): the object
// alone on the table (label kLabelFirstObject).
RenderedScene RenderTrainingView(const std::vector<ObjectModel>& catalog,
                                 int model, uint64_t seed,
                                 const SceneOptions& scene_options = {},
                                 const RenderOptions& render_options = {});

// The mask (CV_8UC1, 255 where labels == label_value) of one label in a label
// image.
cv::Mat LabelMask(const cv::Mat& labels, int label_value);

}  // namespace objrec
