#include "objrec/synth/object_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>
#include <tuple>

#include "objrec/core/error.h"

namespace objrec {
namespace {

constexpr double kPi = std::numbers::pi;

// BGR colour of an HSV triple (h in [0, 1), s and v in [0, 1]).
cv::Vec3b HsvToBgr(double h, double s, double v) {
  cv::Mat hsv(1, 1, CV_8UC3,
              cv::Scalar(std::fmod(h, 1.0) * 180.0, s * 255.0, v * 255.0));
  cv::Mat bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr.at<cv::Vec3b>(0, 0);
}

std::string HueName(double hue) {
  const double deg = std::fmod(hue, 1.0) * 360.0;
  if (deg < 15) return "red";
  if (deg < 42) return "orange";
  if (deg < 80) return "yellow";
  if (deg < 160) return "green";
  if (deg < 200) return "cyan";
  if (deg < 260) return "blue";
  if (deg < 290) return "purple";
  if (deg < 340) return "magenta";
  return "red";
}

// The name of the colour that dominates `texture` (CV_8UC3 BGR) as a
// person sees it: each pixel is named by its hue (HueName) when it is
// saturated and bright enough to look coloured, else white, grey or black,
// and votes with its brightness, so that a bright stripe outweighs a dark
// one of the same area; the name with the most votes wins, joined by the
// second when that has at least 0.6 times as many ("purple_white"). So that an
// object's label says what its picture shows, also when a printed label
// covers much of its base colour.
std::string DominantColorName(const cv::Mat& texture) {
  cv::Mat hsv;
  cv::cvtColor(texture, hsv, cv::COLOR_BGR2HSV);
  std::map<std::string, double> votes;
  for (int y = 0; y < hsv.rows; ++y) {
    for (int x = 0; x < hsv.cols; ++x) {
      const cv::Vec3b& p = hsv.at<cv::Vec3b>(y, x);
      const double s = p[1] / 255.0, v = p[2] / 255.0;
      if (v < 0.35) {
        votes["black"] += 0.2;
      } else if (s < 0.35) {
        votes[v > 0.75 ? "white" : "grey"] += v;
      } else {
        votes[HueName(p[0] / 180.0)] += v;
      }
    }
  }
  // The two strongest colours; both when they are close (stripes, a
  // checkerboard), e.g. "purple_white".
  std::vector<std::pair<double, std::string>> ranked;
  for (const auto& [name, count] : votes) ranked.emplace_back(count, name);
  std::sort(ranked.rbegin(), ranked.rend());
  if (ranked.empty()) return "grey";
  if (ranked.size() > 1 && ranked[1].first >= 0.6 * ranked[0].first)
    return ranked[0].second + "_" + ranked[1].second;
  return ranked[0].second;
}

// A colour that stands out against `color`: dark or light, whichever is
// farther, with the complementary hue mixed in.
cv::Vec3b ContrastColor(const cv::Vec3b& color) {
  const double luma = 0.114 * color[0] + 0.587 * color[1] + 0.299 * color[2];
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) {
    const double complement = 255.0 - color[c];
    out[c] = cv::saturate_cast<uchar>(luma > 128 ? 0.35 * complement
                                                 : 0.5 * complement + 110);
  }
  return out;
}

cv::Scalar ToScalar(const cv::Vec3b& c) { return cv::Scalar(c[0], c[1], c[2]); }

cv::Vec3b RandomColor(std::mt19937& rng) {
  std::uniform_int_distribution<int> channel(0, 255);
  return cv::Vec3b(channel(rng), channel(rng), channel(rng));
}

void DrawPrintedLabel(cv::Mat& texture, const cv::Vec3b& color,
                      std::mt19937& rng, const TextureOptions& options) {
  const int w = texture.cols;
  const int h = texture.rows;
  std::uniform_int_distribution<int> px(0, w - 1);
  std::uniform_int_distribution<int> py(0, h - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const cv::Vec3b contrast = ContrastColor(color);
  const double scale = std::min(w, h) / 512.0;
  // Shapes first so that text stays readable on top of them.
  for (int i = 0; i < options.num_shapes; ++i) {
    const cv::Scalar fill =
        ToScalar(unit(rng) < 0.5 ? contrast : RandomColor(rng));
    const int kind = static_cast<int>(unit(rng) * 3);
    const cv::Point centre(px(rng), py(rng));
    const int size = static_cast<int>((8 + unit(rng) * 40) * scale) + 2;
    if (kind == 0) {
      cv::circle(texture, centre, size, fill, cv::FILLED, cv::LINE_AA);
    } else if (kind == 1) {
      const cv::Point corner(
          centre.x + static_cast<int>(size * 1.5 * unit(rng)) + 4,
          centre.y + static_cast<int>(size * 1.5 * unit(rng)) + 4);
      cv::rectangle(texture, centre, corner, fill, cv::FILLED);
    } else {
      std::vector<cv::Point> polygon;
      const int corners = 3 + static_cast<int>(unit(rng) * 4);
      for (int k = 0; k < corners; ++k) {
        const double angle = 2 * kPi * (k + 0.6 * unit(rng)) / corners;
        const double radius = size * (0.5 + unit(rng));
        polygon.emplace_back(
            centre.x + static_cast<int>(radius * std::cos(angle)),
            centre.y + static_cast<int>(radius * std::sin(angle)));
      }
      cv::fillPoly(texture, std::vector<std::vector<cv::Point>>{polygon}, fill,
                   cv::LINE_AA);
    }
  }
  const int fonts[] = {cv::FONT_HERSHEY_SIMPLEX, cv::FONT_HERSHEY_DUPLEX,
                       cv::FONT_HERSHEY_TRIPLEX, cv::FONT_HERSHEY_COMPLEX};
  std::uniform_int_distribution<int> letter('A', 'Z');
  for (int i = 0; i < options.num_words; ++i) {
    std::string word;
    const int length = 3 + static_cast<int>(unit(rng) * 6);
    for (int k = 0; k < length; ++k)
      word.push_back(static_cast<char>(letter(rng)));
    const int font = fonts[static_cast<int>(unit(rng) * 4) % 4];
    const double font_scale = (0.7 + unit(rng) * 1.6) * scale;
    const int thickness =
        std::max(1, static_cast<int>((1 + unit(rng) * 3) * scale));
    const cv::Scalar ink = unit(rng) < 0.7
                               ? ToScalar(contrast)
                               : (unit(rng) < 0.5 ? cv::Scalar(0, 0, 0)
                                                  : cv::Scalar(255, 255, 255));
    cv::putText(texture, word, cv::Point(px(rng) - w / 8, py(rng) + 10), font,
                font_scale, ink, thickness, cv::LINE_AA);
  }
}

// Shared by MakeBox / MakeCylinder / MakeSphere.
ObjectModel MakePlain(const std::string& label, ObjectModel::Shape shape,
                      const Eigen::Vector3d& size_m, const cv::Vec3b& color) {
  ObjectModel model;
  model.label = label;
  model.shape = shape;
  model.size_m = size_m;
  model.color = color;
  model.texture_style = TextureStyle::kPlain;
  model.texture = cv::Mat(8, 12, CV_8UC3, ToScalar(color));
  model.Check();
  return model;
}

// Ray / axis-aligned box [lo, hi] slab test; returns the entry parameter and
// axis (0..2) with sign of the entered face, or nullopt.
struct SlabHit {
  double t;
  int axis;
  bool positive_face;
};

std::optional<SlabHit> RaySlab(const Eigen::Vector3d& o,
                               const Eigen::Vector3d& d,
                               const Eigen::Vector3d& lo,
                               const Eigen::Vector3d& hi) {
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  int axis = -1;
  bool positive = false;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (o[k] < lo[k] || o[k] > hi[k]) return std::nullopt;
      continue;
    }
    double t0 = (lo[k] - o[k]) / d[k];
    double t1 = (hi[k] - o[k]) / d[k];
    // The ray enters through the face it meets first.
    bool enters_positive = false;
    if (t0 > t1) {
      std::swap(t0, t1);
      enters_positive = true;
    }
    if (t0 > t_near) {
      t_near = t0;
      axis = k;
      positive = enters_positive;
    }
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return std::nullopt;
  }
  if (axis < 0 || t_near <= 0) return std::nullopt;
  return SlabHit{t_near, axis, positive};
}

bool IsContainer(ObjectModel::Shape shape) {
  return shape == ObjectModel::Shape::kBowl ||
         shape == ObjectModel::Shape::kPot || shape == ObjectModel::Shape::kMug;
}

// Geometry of a bowl: the sphere (centre (0, 0, R), radius R) whose cap of
// height h has the rim radius r, and the rim's inner radius.
struct BowlGeometry {
  double radius;        // R, outer sphere.
  double inner_radius;  // R - wall.
  double rim_outer;     // Rim annulus radii at z = h.
  double rim_inner;
};

BowlGeometry Bowl(const ObjectModel& model) {
  const double r = 0.5 * model.size_m.x(), h = model.size_m.z();
  BowlGeometry g;
  g.radius = (r * r + h * h) / (2 * h);
  g.inner_radius = g.radius - model.wall_m;
  g.rim_outer = r;
  const double below = g.radius - h;  // Centre height above the rim plane.
  g.rim_inner =
      std::sqrt(std::max(0.0, g.inner_radius * g.inner_radius - below * below));
  return g;
}

// Signed distance to the mug handle's torus (axis along y, centre
// (r, 0, h/2)).
double HandleTorusDistance(const ObjectModel& model, const Eigen::Vector3d& p) {
  const double r = 0.5 * model.size_m.x(), h = model.size_m.z();
  const Eigen::Vector3d q = p - Eigen::Vector3d(r, 0, 0.5 * h);
  const double ring = std::hypot(q.x(), q.z()) - 0.3 * h;
  return std::hypot(ring, q.y()) - kMugHandleTubeM;
}

Eigen::Vector3d HandleNormal(const ObjectModel& model,
                             const Eigen::Vector3d& p) {
  const double r = 0.5 * model.size_m.x(), h = model.size_m.z();
  const Eigen::Vector3d q = p - Eigen::Vector3d(r, 0, 0.5 * h);
  const double in_plane = std::hypot(q.x(), q.z());
  if (in_plane < 1e-12) return Eigen::Vector3d::UnitX();
  const Eigen::Vector3d ring_point =
      Eigen::Vector3d(q.x(), 0, q.z()) * (0.3 * h / in_plane);
  const Eigen::Vector3d n = q - ring_point;
  return n.norm() > 1e-12 ? Eigen::Vector3d(n.normalized())
                          : Eigen::Vector3d::UnitX();
}

// Distance from (rho, z) to the segment rho = radius, z in [z0, z1].
double SideDistance(double rho, double z, double radius, double z0, double z1) {
  return std::hypot(rho - radius, std::max({0.0, z0 - z, z - z1}));
}

// Distance from (rho, z) to the annulus z = z0, rho in [a, b].
double AnnulusDistance(double rho, double z, double z0, double a, double b) {
  return std::hypot(z - z0, std::max({0.0, a - rho, rho - b}));
}

// Distance from p to the part z <= h of the sphere (centre c, radius R),
// whose boundary circle at z = h has radius rim.
double CapDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& c,
                   double radius, double h, double rim) {
  const Eigen::Vector3d d = p - c;
  const double n = d.norm();
  if (n > 1e-12 && c.z() + radius * d.z() / n <= h) return std::abs(n - radius);
  return std::hypot(std::hypot(p.x(), p.y()) - rim, p.z() - h);
}

double ContainerDistance(const ObjectModel& model, const Eigen::Vector3d& p) {
  const double r = 0.5 * model.size_m.x(), h = model.size_m.z();
  const double w = model.wall_m;
  const double rho = std::hypot(p.x(), p.y());
  if (model.shape == ObjectModel::Shape::kBowl) {
    const BowlGeometry g = Bowl(model);
    const Eigen::Vector3d c(0, 0, g.radius);
    return std::min({CapDistance(p, c, g.radius, h, g.rim_outer),
                     CapDistance(p, c, g.inner_radius, h, g.rim_inner),
                     AnnulusDistance(rho, p.z(), h, g.rim_inner, g.rim_outer)});
  }
  double d = std::min({SideDistance(rho, p.z(), r, 0, h),
                       SideDistance(rho, p.z(), r - w, w, h),
                       AnnulusDistance(rho, p.z(), h, r - w, r),
                       AnnulusDistance(rho, p.z(), w, 0, r - w),
                       AnnulusDistance(rho, p.z(), 0, 0, r)});
  if (model.shape == ObjectModel::Shape::kMug && p.x() >= 0 && rho >= r)
    d = std::min(d, std::abs(HandleTorusDistance(model, p)));
  return d;
}

// Roots t of |(o + t d).xy|^2 = radius^2 (both, ascending), false when none.
bool CylinderRoots(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                   double radius, double& t0, double& t1) {
  const double qa = d.x() * d.x() + d.y() * d.y();
  if (qa < 1e-18) return false;
  const double qb = o.x() * d.x() + o.y() * d.y();
  const double qc = o.x() * o.x() + o.y() * o.y() - radius * radius;
  const double disc = qb * qb - qa * qc;
  if (disc < 0) return false;
  const double s = std::sqrt(disc);
  t0 = (-qb - s) / qa;
  t1 = (-qb + s) / qa;
  return true;
}

bool SphereRoots(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                 const Eigen::Vector3d& c, double radius, double& t0,
                 double& t1) {
  const Eigen::Vector3d oc = o - c;
  const double qa = d.squaredNorm();
  const double qb = oc.dot(d);
  const double qc = oc.squaredNorm() - radius * radius;
  const double disc = qb * qb - qa * qc;
  if (disc < 0) return false;
  const double s = std::sqrt(disc);
  t0 = (-qb - s) / qa;
  t1 = (-qb + s) / qa;
  return true;
}

// The nearest surface hit of a bowl, pot or mug: every surface of the closed
// shell is tested, so the nearest one is the visible one.
std::optional<SurfaceHit> IntersectContainer(const ObjectModel& model,
                                             const Eigen::Vector3d& o,
                                             const Eigen::Vector3d& d) {
  const double r = 0.5 * model.size_m.x(), h = model.size_m.z();
  const double w = model.wall_m;
  constexpr double kMinT = 1e-9;
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  bool flat = false;
  auto consider = [&](double t, const Eigen::Vector3d& n, bool is_flat) {
    if (t > kMinT && t < best) {
      best = t;
      normal = n;
      flat = is_flat;
    }
  };
  auto plane_hit = [&](double z0, double a, double b, double nz) {
    if (std::abs(d.z()) < 1e-15) return;
    const double t = (z0 - o.z()) / d.z();
    const Eigen::Vector3d p = o + t * d;
    const double rho = std::hypot(p.x(), p.y());
    if (rho >= a && rho <= b) consider(t, Eigen::Vector3d(0, 0, nz), true);
  };
  if (model.shape == ObjectModel::Shape::kBowl) {
    const BowlGeometry g = Bowl(model);
    const Eigen::Vector3d c(0, 0, g.radius);
    double t0, t1;
    for (const auto& [radius, sign] :
         {std::pair{g.radius, 1.0}, std::pair{g.inner_radius, -1.0}}) {
      if (!SphereRoots(o, d, c, radius, t0, t1)) continue;
      for (double t : {t0, t1}) {
        const Eigen::Vector3d p = o + t * d;
        if (p.z() <= h) consider(t, sign * (p - c) / radius, false);
      }
    }
    plane_hit(h, g.rim_inner, g.rim_outer, 1.0);
  } else {
    double t0, t1;
    for (const auto& [radius, sign, z0] :
         {std::tuple{r, 1.0, 0.0}, std::tuple{r - w, -1.0, w}}) {
      if (!CylinderRoots(o, d, radius, t0, t1)) continue;
      for (double t : {t0, t1}) {
        const Eigen::Vector3d p = o + t * d;
        if (p.z() >= z0 && p.z() <= h)
          consider(t, sign * Eigen::Vector3d(p.x(), p.y(), 0) / radius, false);
      }
    }
    plane_hit(h, r - w, r, 1.0);
    plane_hit(w, 0, r - w, 1.0);
    plane_hit(0, 0, r, -1.0);
    if (model.shape == ObjectModel::Shape::kMug) {
      // Sphere tracing through the handle's bounding sphere; the half of the
      // torus inside the body is not part of the handle.
      const Eigen::Vector3d centre(r, 0, 0.5 * h);
      const double bound = 0.3 * h + kMugHandleTubeM + 1e-4;
      if (SphereRoots(o, d, centre, bound, t0, t1) && t1 > kMinT) {
        const double speed = d.norm();
        double t = std::max(t0, kMinT);
        for (int i = 0; i < 200 && t < std::min(t1, best); ++i) {
          const Eigen::Vector3d p = o + t * d;
          const double rho = std::hypot(p.x(), p.y());
          const double f = std::max(HandleTorusDistance(model, p), r - rho);
          if (f < 1e-7) {
            if (rho >= r - 1e-6) consider(t, HandleNormal(model, p), false);
            break;
          }
          t += f / speed;
        }
      }
    }
  }
  if (!std::isfinite(best)) return std::nullopt;
  SurfaceHit hit;
  hit.t = best;
  hit.normal = normal.normalized();
  const Eigen::Vector3d p = o + best * d;
  const double tex_w = model.texture.cols, tex_h = model.texture.rows;
  if (flat) {
    hit.uv =
        Eigen::Vector2d(std::clamp(p.x() / model.size_m.x() + 0.5, 0.0, 1.0),
                        std::clamp(0.5 - p.y() / model.size_m.x(), 0.0, 1.0));
    hit.texels_per_m = std::max(tex_w, tex_h) / model.size_m.x();
  } else {
    double angle = std::atan2(p.y(), p.x());
    if (angle < 0) angle += 2 * kPi;
    hit.uv = Eigen::Vector2d(angle / (2 * kPi),
                             std::clamp((h - p.z()) / h, 0.0, 1.0));
    hit.texels_per_m = std::max(tex_w / (kPi * model.size_m.x()), tex_h / h);
  }
  return hit;
}

}  // namespace

std::string TextureStyleName(TextureStyle style) {
  switch (style) {
    case TextureStyle::kPlain:
      return "plain";
    case TextureStyle::kStripes:
      return "stripes";
    case TextureStyle::kCheckerboard:
      return "checkerboard";
    case TextureStyle::kPrintedLabel:
      return "printed_label";
  }
  return "unknown";
}

std::string ShapeName(ObjectModel::Shape shape) {
  switch (shape) {
    case ObjectModel::Shape::kBox:
      return "box";
    case ObjectModel::Shape::kCylinder:
      return "cylinder";
    case ObjectModel::Shape::kSphere:
      return "sphere";
    case ObjectModel::Shape::kBowl:
      return "bowl";
    case ObjectModel::Shape::kPot:
      return "pot";
    case ObjectModel::Shape::kMug:
      return "mug";
  }
  return "unknown";
}

void ObjectModel::Check() const {
  if (!(size_m.minCoeff() > 0) || !size_m.allFinite()) {
    throw Error("object '" + label + "': sizes must be positive metres");
  }
  if (shape == Shape::kCylinder && std::abs(size_m.x() - size_m.y()) > 1e-9) {
    throw Error("object '" + label +
                "': a cylinder needs size_m.x() == size_m.y() (diameter)");
  }
  if (shape == Shape::kSphere && (std::abs(size_m.x() - size_m.y()) > 1e-9 ||
                                  std::abs(size_m.x() - size_m.z()) > 1e-9)) {
    throw Error("object '" + label +
                "': a sphere needs size_m.x() == y() == z() (diameter)");
  }
  if (IsContainer(shape)) {
    if (std::abs(size_m.x() - size_m.y()) > 1e-9)
      throw Error("object '" + label +
                  "': a bowl, pot or mug needs size_m.x() == size_m.y()");
    if (!(wall_m > 0) || !std::isfinite(wall_m) || wall_m >= 0.5 * size_m.x() ||
        wall_m >= size_m.z())
      throw Error("object '" + label +
                  "': wall_m must be positive and below the radius and the "
                  "height");
    if (shape == Shape::kBowl && size_m.z() > 0.5 * size_m.x() + 1e-12)
      throw Error("object '" + label +
                  "': a bowl may be at most half its diameter high");
  }
  if (texture.type() != CV_8UC3 || texture.cols < 2 || texture.rows < 2) {
    throw Error("object '" + label +
                "': texture must be a CV_8UC3 image of at least 2 x 2 pixels");
  }
}

double ObjectModel::BoundingRadius() const {
  switch (shape) {
    case Shape::kBox:
      return std::hypot(0.5 * size_m.x(), 0.5 * size_m.y(), size_m.z());
    case Shape::kCylinder:
      return std::hypot(0.5 * size_m.x(), size_m.z());
    case Shape::kSphere:
      return size_m.x();
    case Shape::kBowl:
    case Shape::kPot:
      return std::hypot(0.5 * size_m.x(), size_m.z());
    case Shape::kMug:
      return std::hypot(FootprintRadius(), size_m.z());
  }
  return size_m.norm();
}

double ObjectModel::FootprintRadius() const {
  if (shape == Shape::kBox) return 0.5 * std::hypot(size_m.x(), size_m.y());
  if (shape == Shape::kMug)
    return 0.5 * size_m.x() + 0.3 * size_m.z() + kMugHandleTubeM;
  return 0.5 * size_m.x();
}

void TextureOptions::Check() const {
  if (width < 16 || height < 16) {
    throw Error("TextureOptions: width and height must be at least 16 pixels");
  }
  if (num_words < 0 || num_shapes < 0) {
    throw Error("TextureOptions: num_words and num_shapes must be >= 0");
  }
}

cv::Mat MakeTexture(TextureStyle style, const cv::Vec3b& color, uint64_t seed,
                    const TextureOptions& options) {
  options.Check();
  std::seed_seq seq{static_cast<uint32_t>(seed),
                    static_cast<uint32_t>(seed >> 32), 0x7e57u};
  std::mt19937 rng(seq);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  cv::Mat texture(options.height, options.width, CV_8UC3, ToScalar(color));
  const cv::Vec3b second = ContrastColor(color);
  switch (style) {
    case TextureStyle::kPlain:
      break;
    case TextureStyle::kStripes: {
      const int period = 40 + static_cast<int>(unit(rng) * 60);
      const int direction = static_cast<int>(unit(rng) * 3);  // h, v, diagonal
      for (int y = 0; y < texture.rows; ++y) {
        for (int x = 0; x < texture.cols; ++x) {
          const int coordinate =
              direction == 0 ? y : (direction == 1 ? x : x + y);
          if ((coordinate / (period / 2)) % 2 == 1) {
            texture.at<cv::Vec3b>(y, x) = second;
          }
        }
      }
      break;
    }
    case TextureStyle::kCheckerboard: {
      const int square = 32 + static_cast<int>(unit(rng) * 48);
      for (int y = 0; y < texture.rows; ++y) {
        for (int x = 0; x < texture.cols; ++x) {
          if ((x / square + y / square) % 2 == 1) {
            texture.at<cv::Vec3b>(y, x) = second;
          }
        }
      }
      break;
    }
    case TextureStyle::kPrintedLabel:
      DrawPrintedLabel(texture, color, rng, options);
      break;
  }
  return texture;
}

ObjectModel MakeBox(const std::string& label, const Eigen::Vector3d& size_m,
                    const cv::Vec3b& color) {
  return MakePlain(label, ObjectModel::Shape::kBox, size_m, color);
}

ObjectModel MakeCylinder(const std::string& label, double diameter_m,
                         double height_m, const cv::Vec3b& color) {
  return MakePlain(label, ObjectModel::Shape::kCylinder,
                   Eigen::Vector3d(diameter_m, diameter_m, height_m), color);
}

ObjectModel MakeSphere(const std::string& label, double diameter_m,
                       const cv::Vec3b& color) {
  return MakePlain(label, ObjectModel::Shape::kSphere,
                   Eigen::Vector3d::Constant(diameter_m), color);
}

namespace {

ObjectModel MakeContainer(const std::string& label, ObjectModel::Shape shape,
                          double diameter_m, double height_m,
                          const cv::Vec3b& color, double wall_m) {
  ObjectModel model;
  model.label = label;
  model.shape = shape;
  model.size_m = Eigen::Vector3d(diameter_m, diameter_m, height_m);
  model.wall_m = wall_m;
  model.color = color;
  model.texture = cv::Mat(8, 12, CV_8UC3, ToScalar(color));
  model.Check();
  return model;
}

}  // namespace

ObjectModel MakeBowl(const std::string& label, double diameter_m,
                     double height_m, const cv::Vec3b& color, double wall_m) {
  return MakeContainer(label, ObjectModel::Shape::kBowl, diameter_m, height_m,
                       color, wall_m);
}

ObjectModel MakePot(const std::string& label, double diameter_m,
                    double height_m, const cv::Vec3b& color, double wall_m) {
  return MakeContainer(label, ObjectModel::Shape::kPot, diameter_m, height_m,
                       color, wall_m);
}

ObjectModel MakeMug(const std::string& label, double diameter_m,
                    double height_m, const cv::Vec3b& color, double wall_m) {
  return MakeContainer(label, ObjectModel::Shape::kMug, diameter_m, height_m,
                       color, wall_m);
}

void CatalogOptions::Check() const {
  if (!(min_size_m > 0) || !(max_size_m >= min_size_m)) {
    throw Error("CatalogOptions: need 0 < min_size_m <= max_size_m");
  }
  RequireInRange("CatalogOptions: textured_fraction", textured_fraction, 0.0,
                 1.0);
  if (shapes.empty()) throw Error("CatalogOptions: shapes must not be empty");
  texture.Check();
}

std::vector<ObjectModel> MakeCatalog(int num_objects, uint64_t seed,
                                     const CatalogOptions& options) {
  if (num_objects < 0) throw Error("MakeCatalog: num_objects must be >= 0");
  options.Check();
  std::seed_seq seq{static_cast<uint32_t>(seed),
                    static_cast<uint32_t>(seed >> 32), 0xca7au};
  std::mt19937 rng(seq);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  // Shapes: whole cycles of the option list, each cycle shuffled.
  std::vector<ObjectModel::Shape> shapes;
  while (static_cast<int>(shapes.size()) < num_objects) {
    std::vector<ObjectModel::Shape> cycle = options.shapes;
    std::shuffle(cycle.begin(), cycle.end(), rng);
    shapes.insert(shapes.end(), cycle.begin(), cycle.end());
  }
  // Textures: the first `num_textured` of a shuffled order are textured.
  const int num_textured =
      static_cast<int>(std::lround(options.textured_fraction * num_objects));
  std::vector<int> order(num_objects);
  for (int i = 0; i < num_objects; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<TextureStyle> styles(num_objects, TextureStyle::kPlain);
  for (int k = 0; k < num_textured; ++k) {
    styles[order[k]] = k % 2 == 0   ? TextureStyle::kPrintedLabel
                       : k % 4 == 1 ? TextureStyle::kStripes
                                    : TextureStyle::kCheckerboard;
  }

  const double hue_offset = unit(rng);
  const double golden = 0.6180339887498949;
  const double lo = options.min_size_m;
  const double hi = options.max_size_m;
  const double round_hi = std::max(lo, 0.6 * hi);
  std::vector<ObjectModel> catalog;
  catalog.reserve(num_objects);
  for (int i = 0; i < num_objects; ++i) {
    const double hue = std::fmod(hue_offset + i * golden, 1.0);
    const cv::Vec3b color =
        HsvToBgr(hue, 0.65 + 0.3 * unit(rng), 0.6 + 0.35 * unit(rng));
    ObjectModel model;
    model.shape = shapes[i];
    switch (model.shape) {
      case ObjectModel::Shape::kBox:
        model.size_m = Eigen::Vector3d(lo + (hi - lo) * unit(rng),
                                       lo + (hi - lo) * unit(rng),
                                       lo + (hi - lo) * unit(rng));
        break;
      case ObjectModel::Shape::kCylinder: {
        const double diameter = lo + (round_hi - lo) * unit(rng);
        model.size_m =
            Eigen::Vector3d(diameter, diameter, lo + (hi - lo) * unit(rng));
        break;
      }
      case ObjectModel::Shape::kSphere:
        model.size_m =
            Eigen::Vector3d::Constant(lo + (round_hi - lo) * unit(rng));
        break;
      case ObjectModel::Shape::kBowl:
      case ObjectModel::Shape::kPot:
      case ObjectModel::Shape::kMug: {
        const double diameter = lo + (round_hi - lo) * unit(rng);
        double height = lo + (hi - lo) * unit(rng);
        if (model.shape == ObjectModel::Shape::kBowl)
          height = std::min(height, 0.5 * diameter);
        model.size_m = Eigen::Vector3d(diameter, diameter, height);
        model.wall_m = std::min(0.005, 0.25 * std::min(diameter, height));
        break;
      }
    }
    model.color = color;
    model.texture_style = styles[i];
    const uint64_t texture_seed = (static_cast<uint64_t>(rng()) << 32) | rng();
    model.texture =
        MakeTexture(styles[i], color, texture_seed, options.texture);
    char index[16];
    std::snprintf(index, sizeof(index), "%02d", i);
    model.label = ShapeName(model.shape) + "_" +
                  DominantColorName(model.texture) + "_" + index;
    model.Check();
    catalog.push_back(std::move(model));
  }
  return catalog;
}

double DistanceToSurface(const ObjectModel& model, const Eigen::Vector3d& p) {
  const Eigen::Vector3d& s = model.size_m;
  // Signed distance of a 2-D or 3-D axis-aligned box from its per-axis
  // excesses q (|p - centre| - half size).
  auto box_distance = [](const auto& q) {
    const double outside = q.cwiseMax(0.0).norm();
    const double inside = std::min(q.maxCoeff(), 0.0);
    return std::abs(outside + inside);
  };
  switch (model.shape) {
    case ObjectModel::Shape::kBox: {
      const Eigen::Vector3d centre(0, 0, 0.5 * s.z());
      const Eigen::Vector3d q = (p - centre).cwiseAbs() - 0.5 * s;
      return box_distance(q);
    }
    case ObjectModel::Shape::kCylinder: {
      const Eigen::Vector2d q(std::hypot(p.x(), p.y()) - 0.5 * s.x(),
                              std::abs(p.z() - 0.5 * s.z()) - 0.5 * s.z());
      return box_distance(q);
    }
    case ObjectModel::Shape::kSphere: {
      const double r = 0.5 * s.x();
      return std::abs((p - Eigen::Vector3d(0, 0, r)).norm() - r);
    }
    case ObjectModel::Shape::kBowl:
    case ObjectModel::Shape::kPot:
    case ObjectModel::Shape::kMug:
      return ContainerDistance(model, p);
  }
  return 0.0;
}

std::optional<SurfaceHit> IntersectRay(const ObjectModel& model,
                                       const Eigen::Vector3d& o,
                                       const Eigen::Vector3d& d) {
  if (IsContainer(model.shape)) return IntersectContainer(model, o, d);
  const Eigen::Vector3d& s = model.size_m;
  const double tex_w = model.texture.cols;
  const double tex_h = model.texture.rows;
  SurfaceHit hit;
  switch (model.shape) {
    case ObjectModel::Shape::kBox: {
      const Eigen::Vector3d hi(0.5 * s.x(), 0.5 * s.y(), s.z());
      const Eigen::Vector3d lo(-hi.x(), -hi.y(), 0.0);
      const std::optional<SlabHit> slab = RaySlab(o, d, lo, hi);
      if (!slab) return std::nullopt;
      hit.t = slab->t;
      const Eigen::Vector3d p = o + hit.t * d;
      hit.normal.setZero();
      hit.normal[slab->axis] = slab->positive_face ? 1.0 : -1.0;
      const int face = 2 * slab->axis + (slab->positive_face ? 0 : 1);
      // Face coordinates (a right, b down) as seen from outside.
      double a = 0, b = 0, face_u = 1, face_v = 1;
      const double down = (s.z() - p.z()) / s.z();
      switch (face) {
        case 0:  // +x
          a = (p.y() + hi.y()) / s.y(), b = down, face_u = s.y(),
          face_v = s.z();
          break;
        case 1:  // -x
          a = (hi.y() - p.y()) / s.y(), b = down, face_u = s.y(),
          face_v = s.z();
          break;
        case 2:  // +y
          a = (hi.x() - p.x()) / s.x(), b = down, face_u = s.x(),
          face_v = s.z();
          break;
        case 3:  // -y
          a = (p.x() + hi.x()) / s.x(), b = down, face_u = s.x(),
          face_v = s.z();
          break;
        case 4:  // +z
          a = (p.x() + hi.x()) / s.x(), b = (hi.y() - p.y()) / s.y();
          face_u = s.x(), face_v = s.y();
          break;
        default:  // -z
          a = (p.x() + hi.x()) / s.x(), b = (p.y() + hi.y()) / s.y();
          face_u = s.x(), face_v = s.y();
          break;
      }
      a = std::clamp(a, 0.0, 1.0);
      b = std::clamp(b, 0.0, 1.0);
      const double col = face % 3;
      const double row = face / 3;
      hit.uv = Eigen::Vector2d((col + a) / 3.0, (row + b) / 2.0);
      hit.uv_bounds = Eigen::Vector4d(col / 3.0, row / 2.0, (col + 1) / 3.0,
                                      (row + 1) / 2.0);
      hit.texels_per_m = std::max(tex_w / 3.0 / face_u, tex_h / 2.0 / face_v);
      return hit;
    }
    case ObjectModel::Shape::kCylinder: {
      const double r = 0.5 * s.x();
      const double h = s.z();
      double best = std::numeric_limits<double>::infinity();
      bool side = false;
      // Side: |(o + t d).xy| = r, the smaller root is the entry point.
      const double qa = d.x() * d.x() + d.y() * d.y();
      if (qa > 1e-18) {
        const double qb = o.x() * d.x() + o.y() * d.y();
        const double qc = o.x() * o.x() + o.y() * o.y() - r * r;
        const double disc = qb * qb - qa * qc;
        if (disc >= 0) {
          const double t = (-qb - std::sqrt(disc)) / qa;
          const double z = o.z() + t * d.z();
          if (t > 0 && z >= 0 && z <= h) {
            best = t;
            side = true;
          }
        }
      }
      // Caps: the plane facing the ray's origin.
      int cap = 0;  // +1 top, -1 bottom
      if (std::abs(d.z()) > 1e-15) {
        const double plane = o.z() > h ? h : (o.z() < 0 ? 0.0 : -1.0);
        if (plane >= 0) {
          const double t = (plane - o.z()) / d.z();
          const Eigen::Vector3d p = o + t * d;
          if (t > 0 && t < best && p.x() * p.x() + p.y() * p.y() <= r * r) {
            best = t;
            side = false;
            cap = plane > 0 ? 1 : -1;
          }
        }
      }
      if (!std::isfinite(best) || (!side && cap == 0)) return std::nullopt;
      hit.t = best;
      const Eigen::Vector3d p = o + best * d;
      if (side) {
        hit.normal = Eigen::Vector3d(p.x(), p.y(), 0).normalized();
        double angle = std::atan2(p.y(), p.x());
        if (angle < 0) angle += 2 * kPi;
        hit.uv = Eigen::Vector2d(angle / (2 * kPi),
                                 std::clamp((h - p.z()) / h, 0.0, 1.0));
        hit.texels_per_m = std::max(tex_w / (kPi * s.x()), tex_h / h);
        // The seam wraps around, so the sampler may use the whole width.
      } else {
        hit.normal = Eigen::Vector3d(0, 0, cap);
        hit.uv =
            Eigen::Vector2d(std::clamp(p.x() / s.x() + 0.5, 0.0, 1.0),
                            std::clamp(0.5 - cap * p.y() / s.x(), 0.0, 1.0));
        hit.texels_per_m = std::max(tex_w, tex_h) / s.x();
      }
      return hit;
    }
    case ObjectModel::Shape::kSphere: {
      const double r = 0.5 * s.x();
      const Eigen::Vector3d oc = o - Eigen::Vector3d(0, 0, r);
      const double qa = d.squaredNorm();
      const double qb = oc.dot(d);
      const double qc = oc.squaredNorm() - r * r;
      const double disc = qb * qb - qa * qc;
      if (disc < 0 || qc <= 0) return std::nullopt;
      const double t = (-qb - std::sqrt(disc)) / qa;
      if (t <= 0) return std::nullopt;
      hit.t = t;
      hit.normal = (oc + t * d) / r;
      hit.normal.normalize();
      double longitude = std::atan2(hit.normal.y(), hit.normal.x());
      if (longitude < 0) longitude += 2 * kPi;
      const double colatitude =
          std::acos(std::clamp(hit.normal.z(), -1.0, 1.0));
      hit.uv = Eigen::Vector2d(longitude / (2 * kPi), colatitude / kPi);
      hit.texels_per_m = std::max(tex_w / (2 * kPi * r), tex_h / (kPi * r));
      return hit;
    }
    case ObjectModel::Shape::kBowl:
    case ObjectModel::Shape::kPot:
    case ObjectModel::Shape::kMug:
      break;  // Handled above.
  }
  return std::nullopt;
}

}  // namespace objrec
