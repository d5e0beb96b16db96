#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace objrec {

// How an object's albedo texture looks.
enum class TextureStyle {
  kPlain,         // One uniform colour: no texture corners at all.
  kStripes,       // Two-colour stripes (horizontal, vertical or diagonal).
  kCheckerboard,  // Two-colour checkerboard.
  kPrintedLabel,  // Random words and filled shapes, high contrast: many
                  // corners for SIFT-like detectors.
};

// The name of a style: "plain", "stripes", "checkerboard", "printed_label".
std::string TextureStyleName(TextureStyle style);

// A synthetic object: an analytic primitive with an albedo texture.
//
// Object frame: metres, origin at the centre of the base (the point that
// rests on the table), z up. The primitive occupies
//   box:      [-x/2, x/2] x [-y/2, y/2] x [0, z]      (size_m = side lengths)
//   cylinder: radius size_m.x()/2 around the z axis, z in [0, size_m.z()]
//             (size_m = diameter, diameter, height)
//   sphere:   centre (0, 0, r), radius r = size_m.x()/2 (size_m = diameter x3)
//   bowl:     a spherical cap shell open at the top: the outer surface is the
//             part z in [0, size_m.z()] of the sphere through the base point
//             whose rim circle at z = size_m.z() has diameter size_m.x(); the
//             inner surface is the same sphere shrunk by wall_m, joined to the
//             outer one by a flat rim annulus (size_m = rim diameter x2,
//             height; height <= diameter / 2)
//   pot:      an open cylinder: outer side of radius size_m.x()/2, inner side
//             of radius size_m.x()/2 - wall_m down to an inner bottom at
//             z = wall_m, a flat rim annulus at z = size_m.z()
//   mug:      a pot with a handle: half a torus in the x-z plane outside the
//             body (centre (r, 0, h/2), major radius 0.3 h, tube radius
//             kMugHandleTubeM), sticking out along +x by 0.3 h + the tube
//             radius
//
// Texture mapping (u right, v down in the texture image):
//   box:      the texture is an atlas of 3 x 2 cells; face k (+x, -x, +y, -y,
//             +z, -z) uses cell (k % 3, k / 3), mapped non-mirrored as seen
//             from outside, the top of each side face at the cell's top row.
//   cylinder: side by (angle around z / 2 pi, (height - z) / height) over the
//             whole texture; the caps by a planar map of the whole texture.
//   sphere:   by (longitude / 2 pi, colatitude / pi).
//   bowl, pot, mug: every surface by (angle around z / 2 pi,
//             (height - z) / height) over the whole texture, the flat ones
//             (rim, bottom) by the planar map of the cylinder's caps.
struct ObjectModel {
  enum class Shape { kBox, kCylinder, kSphere, kBowl, kPot, kMug };

  // Unique name, e.g. "box_red_00".
  std::string label;
  Shape shape = Shape::kBox;
  // Dimensions in metres; see above. Cylinders, bowls, pots and mugs need
  // x == y, spheres x == y == z.
  Eigen::Vector3d size_m = Eigen::Vector3d(0.1, 0.1, 0.1);
  // Wall thickness of bowls, pots and mugs, metres (default 5 mm); must be
  // below the radius and the height. Unused by the other shapes.
  double wall_m = 0.005;
  // Albedo map, CV_8UC3 BGR, at least 2 x 2 pixels.
  cv::Mat texture;
  // The object's dominant colour (BGR), the colour of a plain texture.
  cv::Vec3b color = cv::Vec3b(128, 128, 128);
  // How `texture` was made (informational).
  TextureStyle texture_style = TextureStyle::kPlain;

  // Throws objrec::Error naming the label when the size is not positive, a
  // cylinder or sphere is not round, or the texture is not CV_8UC3.
  void Check() const;

  // Radius of the smallest sphere around the object frame's origin that
  // contains the primitive, metres.
  double BoundingRadius() const;
  // Radius of the primitive's footprint on the table (a circle around the
  // origin that contains it), metres.
  double FootprintRadius() const;
};

// Tube radius of a mug's handle, metres.
constexpr double kMugHandleTubeM = 0.007;

// The name of a shape: "box", "cylinder", "sphere", "bowl", "pot", "mug".
std::string ShapeName(ObjectModel::Shape shape);

// Options of MakeTexture.
struct TextureOptions {
  // Texture image size in pixels. Default 768 x 512 (a box face gets a
  // 256 x 256 cell).
  int width = 768;
  int height = 512;
  // Printed label: number of random words (default 24) and of random filled
  // circles / rectangles / polygons (default 30).
  int num_words = 24;
  int num_shapes = 30;

  // Throws objrec::Error when a value is out of range.
  void Check() const;
};

// A texture of `style` built around `color` (BGR). Deterministic per seed.
// Throws objrec::Error on invalid options.
cv::Mat MakeTexture(TextureStyle style, const cv::Vec3b& color, uint64_t seed,
                    const TextureOptions& options = {});

// Hand-built objects with a plain texture of `color` (pass a texture
// afterwards to change it). Sizes in metres; throws objrec::Error when not
// positive.
ObjectModel MakeBox(const std::string& label, const Eigen::Vector3d& size_m,
                    const cv::Vec3b& color = cv::Vec3b(128, 128, 128));
ObjectModel MakeCylinder(const std::string& label, double diameter_m,
                         double height_m,
                         const cv::Vec3b& color = cv::Vec3b(128, 128, 128));
ObjectModel MakeSphere(const std::string& label, double diameter_m,
                       const cv::Vec3b& color = cv::Vec3b(128, 128, 128));
// Containers open at the top (see ObjectModel for their geometry); wall_m is
// the wall thickness. Throw objrec::Error when a size is not positive, the
// wall does not fit, or a bowl is higher than half its diameter.
ObjectModel MakeBowl(const std::string& label, double diameter_m,
                     double height_m,
                     const cv::Vec3b& color = cv::Vec3b(128, 128, 128),
                     double wall_m = 0.005);
ObjectModel MakePot(const std::string& label, double diameter_m,
                    double height_m,
                    const cv::Vec3b& color = cv::Vec3b(128, 128, 128),
                    double wall_m = 0.005);
ObjectModel MakeMug(const std::string& label, double diameter_m,
                    double height_m,
                    const cv::Vec3b& color = cv::Vec3b(128, 128, 128),
                    double wall_m = 0.005);

// Options of MakeCatalog.
struct CatalogOptions {
  // Range of the object dimensions, metres (default 4 to 20 cm). Cylinder
  // and sphere diameters stay within [min_size_m, 0.6 * max_size_m] so that
  // they remain graspable-looking.
  double min_size_m = 0.04;
  double max_size_m = 0.20;
  // Fraction of objects with a non-plain texture (default 0.75); the rest
  // are plain. Among the textured ones every second is a printed label, the
  // others stripes or checkerboards.
  double textured_fraction = 0.75;
  // Shapes to draw from; each appears equally often (default all three).
  std::vector<ObjectModel::Shape> shapes = {ObjectModel::Shape::kBox,
                                            ObjectModel::Shape::kCylinder,
                                            ObjectModel::Shape::kSphere};
  TextureOptions texture;

  // Throws objrec::Error when a value is out of range.
  void Check() const;
};

// `num_objects` distinct objects: shapes cycled in a shuffled order, hues
// spread around the colour wheel (golden-ratio steps), sizes in the option
// range, labels "<shape>_<colour>_<index as 2 digits>", e.g.
// "cylinder_blue_01", where the colour names what dominates the texture (a
// hue name, or white, grey or black; two joined, "box_purple_white_04",
// for two-tone textures). Deterministic per seed. Throws
// objrec::Error when num_objects < 0 or the options are invalid.
std::vector<ObjectModel> MakeCatalog(int num_objects, uint64_t seed,
                                     const CatalogOptions& options = {});

// Unsigned distance from a point (object frame, metres) to the surface of
// the object's primitive, metres. 0 on the surface, positive inside and
// outside.
double DistanceToSurface(const ObjectModel& model,
                         const Eigen::Vector3d& point_in_object_frame);

// Where a ray meets a primitive.
struct SurfaceHit {
  // Ray parameter: hit point = origin + t * direction (direction need not be
  // unit length).
  double t = 0;
  // Outward unit normal in the object frame.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  // Texture coordinates in [0, 1]^2 of the whole texture image.
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  // Texture pixels per metre of surface at the hit (for choosing a mip
  // level).
  double texels_per_m = 1.0;
  // Bounds of the texture region the hit's face maps into, in [0, 1] (the
  // sampler stays inside them so that box faces do not bleed).
  Eigen::Vector4d uv_bounds = Eigen::Vector4d(0, 0, 1, 1);
};

// The first intersection with t > 0 of the ray origin + t * direction
// (object frame) with the primitive's surface; nullopt when it misses or the
// origin is inside the primitive. `direction` must be non-zero.
std::optional<SurfaceHit> IntersectRay(const ObjectModel& model,
                                       const Eigen::Vector3d& origin,
                                       const Eigen::Vector3d& direction);

}  // namespace objrec
