#include "objrec/synth/render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <utility>

#include "objrec/core/error.h"

namespace objrec {
namespace {

// Offset of shadow rays from the surface, metres (well above the double
// rounding error, well below any object size).
constexpr double kShadowEpsilonM = 1e-6;

std::mt19937 MakeRng(uint64_t seed, uint32_t stream) {
  std::seed_seq seq{static_cast<uint32_t>(seed),
                    static_cast<uint32_t>(seed >> 32), stream};
  return std::mt19937(seq);
}

// Directions (x, y, 1) in the camera frame of every pixel centre, row-major.
std::vector<Eigen::Vector3d> PixelRays(const Camera& camera) {
  std::vector<Eigen::Vector3d> rays;
  rays.reserve(static_cast<size_t>(camera.width) * camera.height);
  if (!camera.HasDistortion()) {
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u) {
        rays.emplace_back((u - camera.cx) / camera.fx,
                          (v - camera.cy) / camera.fy, 1.0);
      }
    }
    return rays;
  }
  // One batched undistortion; per-pixel calls are slow.
  std::vector<cv::Point2d> pixels;
  pixels.reserve(rays.capacity());
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) pixels.emplace_back(u, v);
  }
  std::vector<cv::Point2d> normalized;
  cv::undistortPoints(pixels, normalized, cv::Mat(camera.K()),
                      camera.distortion);
  for (const cv::Point2d& n : normalized) rays.emplace_back(n.x, n.y, 1.0);
  return rays;
}

// Mip pyramid of a texture, float BGR in [0, 255].
std::vector<cv::Mat> MipPyramid(const cv::Mat& texture, bool mipmaps) {
  std::vector<cv::Mat> levels(1);
  texture.convertTo(levels[0], CV_32FC3);
  while (mipmaps && levels.back().cols >= 8 && levels.back().rows >= 8) {
    cv::Mat next;
    cv::pyrDown(levels.back(), next);
    levels.push_back(next);
  }
  return levels;
}

// Bilinear lookup at texture coordinates `uv` in [0, 1]^2, staying inside
// `bounds` (u0, v0, u1, v1).
Eigen::Vector3d SampleTexture(const cv::Mat& level, const Eigen::Vector2d& uv,
                              const Eigen::Vector4d& bounds) {
  const int w = level.cols;
  const int h = level.rows;
  const double x_lo = bounds[0] * w;
  const double x_hi = std::max(x_lo, bounds[2] * w - 1.0);
  const double y_lo = bounds[1] * h;
  const double y_hi = std::max(y_lo, bounds[3] * h - 1.0);
  const double x = std::clamp(uv.x() * w - 0.5, x_lo, x_hi);
  const double y = std::clamp(uv.y() * h - 0.5, y_lo, y_hi);
  const int x0 = std::min(static_cast<int>(x), w - 1);
  const int y0 = std::min(static_cast<int>(y), h - 1);
  const int x1 = std::min(x0 + 1, w - 1);
  const int y1 = std::min(y0 + 1, h - 1);
  const double fx = x - x0;
  const double fy = y - y0;
  const cv::Vec3f* r0 = level.ptr<cv::Vec3f>(y0);
  const cv::Vec3f* r1 = level.ptr<cv::Vec3f>(y1);
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c) {
    const double top = r0[x0][c] * (1 - fx) + r0[x1][c] * fx;
    const double bottom = r1[x0][c] * (1 - fx) + r1[x1][c] * fx;
    out[c] = top * (1 - fy) + bottom * fy;
  }
  return out;
}

// Smooth albedo variation of the table: a few long waves, |value| <= 1.
class TablePattern {
 public:
  explicit TablePattern(uint64_t seed) {
    std::mt19937 rng = MakeRng(seed, 7);
    std::uniform_real_distribution<double> frequency(1.0, 9.0);
    std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi);
    double total = 0;
    for (Wave& wave : waves_) {
      const double f = frequency(rng);
      const double direction = angle(rng);
      wave.kx = 2 * std::numbers::pi * f * std::cos(direction);
      wave.ky = 2 * std::numbers::pi * f * std::sin(direction);
      wave.phase = angle(rng);
      wave.amplitude = 1.0 / f;
      total += wave.amplitude;
    }
    for (Wave& wave : waves_) wave.amplitude /= total;
  }

  double operator()(double x, double y) const {
    double value = 0;
    for (const Wave& wave : waves_) {
      value +=
          wave.amplitude * std::sin(wave.kx * x + wave.ky * y + wave.phase);
    }
    return value;
  }

 private:
  struct Wave {
    double kx, ky, phase, amplitude;
  };
  Wave waves_[5];
};

// An object in one camera's ray-casting frame.
struct PreparedObject {
  const ObjectModel* model = nullptr;
  const std::vector<cv::Mat>* mips = nullptr;
  Eigen::Isometry3d world_from_object;
  Eigen::Isometry3d object_from_world;
  // Camera ray direction (camera frame) to object frame rotation, and the
  // camera centre in the object frame.
  Eigen::Matrix3d object_from_camera;
  Eigen::Vector3d origin;
  // Bounding sphere in the object frame.
  Eigen::Vector3d bound_centre;
  double bound_radius_sq = 0;
};

// Whether the ray o + t d (t > 0) can touch the sphere (centre, r^2).
bool MayHitSphere(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                  const Eigen::Vector3d& centre, double radius_sq) {
  const Eigen::Vector3d oc = centre - o;
  const double along = oc.dot(d);
  const double oc_sq = oc.squaredNorm();
  if (along < 0 && oc_sq > radius_sq) return false;
  return oc_sq - along * along / d.squaredNorm() <= radius_sq;
}

// A room box in one camera's ray-casting frame.
struct PreparedBox {
  const RoomBox* box = nullptr;
  Eigen::Vector3d half_size;
  // Camera ray direction (camera frame) to box frame rotation, and the
  // camera centre in the box frame.
  Eigen::Matrix3d box_from_camera;
  Eigen::Vector3d origin;
};

// Entry of the ray o + t d (t > 0) into the box |p_i| <= half_i: its t, and
// the outward normal of the entry face. Nullopt when the ray misses the box
// or starts inside it.
std::optional<std::pair<double, Eigen::Vector3d>> EnterBox(
    const Eigen::Vector3d& o, const Eigen::Vector3d& d,
    const Eigen::Vector3d& half) {
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) {
      if (std::abs(o[i]) > half[i]) return std::nullopt;
      continue;
    }
    double t0 = (-half[i] - o[i]) / d[i];
    double t1 = (half[i] - o[i]) / d[i];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_near) {
      t_near = t0;
      normal = Eigen::Vector3d::Zero();
      normal[i] = d[i] > 0 ? -1.0 : 1.0;
    }
    t_far = std::min(t_far, t1);
  }
  if (!(t_near <= t_far) || !(t_near > 0)) return std::nullopt;
  return std::make_pair(t_near, normal);
}

struct RayHit {
  double t = std::numeric_limits<double>::infinity();
  int label = kLabelBackground;
  int object = -1;  // Index into the prepared objects, -1 for planes.
  Surface kind = Surface::kNone;
  // Index into the room's walls (kWall) or boxes (kTableBody, kFurniture,
  // kFurnitureObject).
  int room_index = -1;
  SurfaceHit surface;  // Object hits only.
  Eigen::Vector3d normal_world = Eigen::Vector3d::UnitZ();
};

class SceneCaster {
 public:
  SceneCaster(const SceneSpec& spec, const std::vector<ObjectModel>& catalog,
              const std::vector<std::vector<cv::Mat>>& mips,
              const Eigen::Isometry3d& world_from_camera)
      : spec_(spec),
        world_from_camera_(world_from_camera),
        origin_world_(world_from_camera.translation()) {
    for (const PlacedObject& placed : spec.objects) {
      PreparedObject object;
      object.model = &catalog[placed.model];
      object.mips = &mips[placed.model];
      object.world_from_object = placed.world_from_object;
      object.object_from_world = placed.world_from_object.inverse();
      object.object_from_camera =
          object.object_from_world.linear() * world_from_camera.linear();
      object.origin = object.object_from_world * origin_world_;
      const ObjectModel& model = *object.model;
      object.bound_centre = Eigen::Vector3d(0, 0, 0.5 * model.size_m.z());
      double radius = model.shape == ObjectModel::Shape::kSphere
                          ? 0.5 * model.size_m.x()
                          : 0.5 * std::hypot(model.size_m.x(), model.size_m.y(),
                                             model.size_m.z());
      // The handle sticks out of the body's box.
      if (model.shape == ObjectModel::Shape::kMug)
        radius = std::hypot(model.FootprintRadius(), 0.5 * model.size_m.z());
      // A little slack so that the pre-test never rejects a true hit.
      object.bound_radius_sq = radius * radius * 1.0001 + 1e-12;
      objects_.push_back(object);
    }
    for (const RoomBox& room_box : spec.room.boxes) {
      PreparedBox box;
      box.box = &room_box;
      box.half_size = 0.5 * room_box.size_m;
      const Eigen::Isometry3d box_from_world =
          room_box.world_from_box.inverse();
      box.box_from_camera =
          box_from_world.linear() * world_from_camera.linear();
      box.origin = box_from_world * origin_world_;
      boxes_.push_back(box);
    }
  }

  const std::vector<PreparedObject>& objects() const { return objects_; }

  // The nearest hit of the camera ray with direction `ray` (camera frame,
  // z = 1, so t is the depth along the optical axis).
  RayHit Cast(const Eigen::Vector3d& ray) const {
    RayHit hit;
    const Eigen::Vector3d d_world = world_from_camera_.linear() * ray;
    if (std::abs(d_world.z()) > 1e-15) {
      const double t = -origin_world_.z() / d_world.z();
      if (t > 0) {
        const Eigen::Vector3d p = origin_world_ + t * d_world;
        if (std::abs(p.x()) <= 0.5 * spec_.table.size_m.x() &&
            std::abs(p.y()) <= 0.5 * spec_.table.size_m.y()) {
          hit.t = t;
          hit.label = kLabelTable;
          hit.kind = Surface::kTableTop;
          hit.normal_world = Eigen::Vector3d::UnitZ();
        }
      }
      if (spec_.table.floor) {
        const double t_floor =
            (spec_.table.floor_z_m - origin_world_.z()) / d_world.z();
        if (t_floor > 0 && t_floor < hit.t) {
          hit.t = t_floor;
          hit.label = kLabelBackground;
          hit.kind = Surface::kFloor;
          hit.normal_world = Eigen::Vector3d::UnitZ();
        }
      }
    }
    CastRoom(ray, d_world, hit);
    for (size_t i = 0; i < objects_.size(); ++i) {
      const PreparedObject& object = objects_[i];
      const Eigen::Vector3d d = object.object_from_camera * ray;
      if (!MayHitSphere(object.origin, d, object.bound_centre,
                        object.bound_radius_sq)) {
        continue;
      }
      const std::optional<SurfaceHit> surface =
          IntersectRay(*object.model, object.origin, d);
      if (surface && surface->t < hit.t) {
        hit.t = surface->t;
        hit.label = kLabelFirstObject + static_cast<int>(i);
        hit.object = static_cast<int>(i);
        hit.kind = Surface::kObject;
        hit.room_index = -1;
        hit.surface = *surface;
        hit.normal_world = object.world_from_object.linear() * surface->normal;
      }
    }
    return hit;
  }

  // Replaces `hit` by a nearer hit with a wall or box of the room.
  void CastRoom(const Eigen::Vector3d& ray, const Eigen::Vector3d& d_world,
                RayHit& hit) const {
    const std::vector<RoomWall>& walls = spec_.room.walls;
    for (size_t i = 0; i < walls.size(); ++i) {
      // Walls are seen from inside the room only.
      const double along = walls[i].normal.dot(d_world);
      if (!(along < 0)) continue;
      const double t =
          (walls[i].offset_m - walls[i].normal.dot(origin_world_)) / along;
      if (t > 0 && t < hit.t) {
        hit.t = t;
        hit.label = kLabelBackground;
        hit.kind = Surface::kWall;
        hit.room_index = static_cast<int>(i);
        hit.normal_world = walls[i].normal;
      }
    }
    for (size_t i = 0; i < boxes_.size(); ++i) {
      const PreparedBox& box = boxes_[i];
      const auto entry =
          EnterBox(box.origin, box.box_from_camera * ray, box.half_size);
      if (entry && entry->first < hit.t) {
        hit.t = entry->first;
        hit.label = kLabelBackground;
        hit.kind = box.box->surface;
        hit.room_index = static_cast<int>(i);
        hit.normal_world = box.box->world_from_box.linear() * entry->second;
      }
    }
  }

  // True when the segment from world point `p` towards the light meets an
  // object other than `skip`.
  bool InShadow(const Eigen::Vector3d& p, const Eigen::Vector3d& to_light,
                int skip) const {
    for (size_t i = 0; i < objects_.size(); ++i) {
      if (static_cast<int>(i) == skip) continue;
      const PreparedObject& object = objects_[i];
      const Eigen::Vector3d o = object.object_from_world * p;
      const Eigen::Vector3d d = object.object_from_world.linear() * to_light;
      if (!MayHitSphere(o, d, object.bound_centre, object.bound_radius_sq)) {
        continue;
      }
      if (IntersectRay(*object.model, o, d)) return true;
    }
    return false;
  }

 private:
  const SceneSpec& spec_;
  Eigen::Isometry3d world_from_camera_;
  Eigen::Vector3d origin_world_;
  std::vector<PreparedObject> objects_;
  std::vector<PreparedBox> boxes_;
};

// Renders colour and labels of one camera, and when `depth_m` is given also
// what RenderDepth renders (for a registered camera: one cast per pixel).
void RenderColor(const SceneSpec& spec, const SceneCaster& caster,
                 const Camera& camera,
                 const Eigen::Isometry3d& world_from_camera,
                 const RenderOptions& options, cv::Mat& color, cv::Mat& labels,
                 cv::Mat* depth_m = nullptr, cv::Mat* cosine = nullptr,
                 cv::Mat* surfaces = nullptr) {
  const std::vector<Eigen::Vector3d> rays = PixelRays(camera);
  color.create(camera.height, camera.width, CV_8UC3);
  labels.create(camera.height, camera.width, CV_32SC1);
  if (depth_m) {
    depth_m->create(camera.height, camera.width, CV_64FC1);
    cosine->create(camera.height, camera.width, CV_64FC1);
    surfaces->create(camera.height, camera.width, CV_8UC1);
  }
  const TablePattern pattern(spec.table.texture_seed);
  const Lighting& light = spec.lighting;
  const Eigen::Vector3d origin = world_from_camera.translation();
  const double focal = 0.5 * (camera.fx + camera.fy);
  std::mt19937 rng = MakeRng(spec.noise_seed, 11);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  const Eigen::Vector3d background(spec.table.background_color[0],
                                   spec.table.background_color[1],
                                   spec.table.background_color[2]);
  size_t index = 0;
  for (int v = 0; v < camera.height; ++v) {
    cv::Vec3b* color_row = color.ptr<cv::Vec3b>(v);
    int* label_row = labels.ptr<int>(v);
    for (int u = 0; u < camera.width; ++u, ++index) {
      const Eigen::Vector3d& ray = rays[index];
      const RayHit hit = caster.Cast(ray);
      label_row[u] = hit.label;
      if (depth_m) {
        surfaces->at<uint8_t>(v, u) = static_cast<uint8_t>(hit.kind);
        const bool surface = std::isfinite(hit.t);
        depth_m->at<double>(v, u) = surface ? hit.t : 0.0;
        cosine->at<double>(v, u) =
            surface ? std::abs(hit.normal_world.dot(
                          (world_from_camera.linear() * ray).normalized()))
                    : 0.0;
      }
      Eigen::Vector3d value = background;
      if (std::isfinite(hit.t)) {
        const Eigen::Vector3d p =
            origin + hit.t * (world_from_camera.linear() * ray);
        Eigen::Vector3d albedo;
        if (hit.object >= 0) {
          const PreparedObject& object = caster.objects()[hit.object];
          const std::vector<cv::Mat>& mips = *object.mips;
          int level = 0;
          if (mips.size() > 1) {
            const Eigen::Vector3d d_unit =
                (world_from_camera.linear() * ray).normalized();
            const double cosine =
                std::max(std::abs(hit.normal_world.dot(d_unit)), 0.5);
            const double footprint_m = hit.t * ray.norm() / (focal * cosine);
            const double texels = hit.surface.texels_per_m * footprint_m;
            // The finer of the two nearest levels: sharp rather than blurry
            // (features need the texture's corners).
            if (texels > 1.0) {
              level = std::min(static_cast<int>(std::log2(texels)),
                               static_cast<int>(mips.size()) - 1);
            }
          }
          albedo =
              SampleTexture(mips[level], hit.surface.uv, hit.surface.uv_bounds);
        } else if (hit.kind == Surface::kFloor) {
          const cv::Vec3b& c = spec.table.floor_color;
          albedo = Eigen::Vector3d(c[0], c[1], c[2]);
        } else if (hit.kind != Surface::kTableTop) {
          const cv::Vec3b& c = hit.kind == Surface::kWall
                                   ? spec.room.walls[hit.room_index].color
                                   : spec.room.boxes[hit.room_index].color;
          albedo = Eigen::Vector3d(c[0], c[1], c[2]);
        } else {
          const cv::Vec3b& c = spec.table.color;
          const double gain =
              1.0 + spec.table.texture_contrast * pattern(p.x(), p.y());
          albedo = gain * Eigen::Vector3d(c[0], c[1], c[2]);
        }
        double diffuse = std::max(0.0, hit.normal_world.dot(light.direction));
        if (diffuse > 0 && options.shadows &&
            caster.InShadow(p + kShadowEpsilonM * hit.normal_world,
                            light.direction, hit.object)) {
          diffuse = 0;
        }
        const double intensity = light.ambient + light.diffuse * diffuse;
        value = albedo.cwiseProduct(light.color_bgr) * intensity;
      }
      for (int c = 0; c < 3; ++c) {
        double level = value[c];
        if (options.color_noise_sigma > 0) {
          level += options.color_noise_sigma * gaussian(rng);
        }
        color_row[u][c] = cv::saturate_cast<uchar>(level);
      }
    }
  }
}

// Renders depth (metres, noise-free) and labels of the depth camera, and the
// |cos| of the angle between ray and surface normal.
void RenderDepth(const SceneCaster& caster, const Camera& camera,
                 const Eigen::Isometry3d& world_from_camera, cv::Mat& depth_m,
                 cv::Mat& labels, cv::Mat& cosine, cv::Mat& surfaces) {
  const std::vector<Eigen::Vector3d> rays = PixelRays(camera);
  depth_m.create(camera.height, camera.width, CV_64FC1);
  labels.create(camera.height, camera.width, CV_32SC1);
  cosine.create(camera.height, camera.width, CV_64FC1);
  surfaces.create(camera.height, camera.width, CV_8UC1);
  size_t index = 0;
  for (int v = 0; v < camera.height; ++v) {
    double* depth_row = depth_m.ptr<double>(v);
    int* label_row = labels.ptr<int>(v);
    double* cosine_row = cosine.ptr<double>(v);
    for (int u = 0; u < camera.width; ++u, ++index) {
      const RayHit hit = caster.Cast(rays[index]);
      label_row[u] = hit.label;
      surfaces.at<uint8_t>(v, u) = static_cast<uint8_t>(hit.kind);
      depth_row[u] = std::isfinite(hit.t) ? hit.t : 0.0;
      cosine_row[u] =
          std::isfinite(hit.t)
              ? std::abs(hit.normal_world.dot(
                    (world_from_camera.linear() * rays[index]).normalized()))
              : 0.0;
    }
  }
}

// Turns the true depth into the sensor's depth image.
cv::Mat SensorDepth(const cv::Mat& true_depth, const cv::Mat& cosine,
                    uint64_t noise_seed, const RenderOptions& options) {
  cv::Mat measured = true_depth.clone();
  if (options.depth_noise) {
    std::mt19937 rng = MakeRng(noise_seed, 21);
    std::normal_distribution<double> gaussian(0.0, 1.0);
    std::mt19937 drop_rng = MakeRng(noise_seed, 22);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int v = 0; v < true_depth.rows; ++v) {
      const double* row = true_depth.ptr<double>(v);
      double* out = measured.ptr<double>(v);
      const double* cos_row = cosine.ptr<double>(v);
      for (int u = 0; u < true_depth.cols; ++u) {
        const double z = row[u];
        if (z <= 0) continue;
        // Noise is drawn for every surface pixel so that dropout decisions
        // never shift the noise of other pixels.
        const double noise =
            std::clamp(gaussian(rng), -3.0, 3.0) * DepthNoiseSigma(z);
        const double jump_draw = unit(drop_rng);
        bool drop = cos_row[u] < options.grazing_cos_threshold;
        if (!drop && jump_draw < options.discontinuity_dropout) {
          const int du[4] = {-1, 1, 0, 0};
          const int dv[4] = {0, 0, -1, 1};
          for (int k = 0; k < 4 && !drop; ++k) {
            const int nu = u + du[k];
            const int nv = v + dv[k];
            if (nu < 0 || nv < 0 || nu >= true_depth.cols ||
                nv >= true_depth.rows) {
              continue;
            }
            const double neighbour = true_depth.at<double>(nv, nu);
            // A missing neighbour (background) also counts as a jump.
            drop = neighbour <= 0 ||
                   std::abs(neighbour - z) > options.discontinuity_jump_m;
          }
        }
        out[u] = drop ? 0.0 : z + noise;
      }
    }
  }
  for (int v = 0; v < measured.rows; ++v) {
    double* out = measured.ptr<double>(v);
    for (int u = 0; u < measured.cols; ++u) {
      if (out[u] < options.min_range_m || out[u] > options.max_range_m)
        out[u] = 0;
    }
  }
  cv::Mat depth;
  if (options.depth_format == DepthFormat::kMillimetres16U) {
    depth.create(measured.size(), CV_16UC1);
    for (int v = 0; v < measured.rows; ++v) {
      const double* in = measured.ptr<double>(v);
      uint16_t* out = depth.ptr<uint16_t>(v);
      for (int u = 0; u < measured.cols; ++u) {
        out[u] = static_cast<uint16_t>(
            std::clamp(std::lround(in[u] * 1000.0), 0L, 65535L));
      }
    }
  } else {
    measured.convertTo(depth, CV_32FC1);
  }
  return depth;
}

cv::Rect MaskBox(const cv::Mat& labels, int value, int* count) {
  int min_u = labels.cols, min_v = labels.rows, max_u = -1, max_v = -1;
  *count = 0;
  for (int v = 0; v < labels.rows; ++v) {
    const int* row = labels.ptr<int>(v);
    for (int u = 0; u < labels.cols; ++u) {
      if (row[u] != value) continue;
      ++*count;
      min_u = std::min(min_u, u);
      max_u = std::max(max_u, u);
      min_v = std::min(min_v, v);
      max_v = std::max(max_v, v);
    }
  }
  if (*count == 0) return {};
  return cv::Rect(min_u, min_v, max_u - min_u + 1, max_v - min_v + 1);
}

}  // namespace

void RenderOptions::Check() const {
  RequireInRange("RenderOptions: grazing_cos_threshold", grazing_cos_threshold,
                 0.0, 1.0, Ends::kOpenHigh);
  if (!(discontinuity_jump_m > 0)) {
    throw Error("RenderOptions: discontinuity_jump_m must be > 0");
  }
  RequireInRange("RenderOptions: discontinuity_dropout", discontinuity_dropout,
                 0.0, 1.0);
  if (!(min_range_m >= 0) || !(max_range_m > min_range_m)) {
    throw Error("RenderOptions: need 0 <= min_range_m < max_range_m");
  }
  if (depth_format == DepthFormat::kMillimetres16U && max_range_m > 65.535) {
    throw Error(
        "RenderOptions: max_range_m above 65.535 m does not fit 16 bits");
  }
  if (!(color_noise_sigma >= 0)) {
    throw Error("RenderOptions: color_noise_sigma must be >= 0");
  }
}

double DepthNoiseSigma(double z_m) {
  const double offset = z_m - 0.4;
  return 0.0012 + 0.0019 * offset * offset;
}

RenderedScene Render(const SceneSpec& spec,
                     const std::vector<ObjectModel>& catalog,
                     const RenderOptions& options) {
  options.Check();
  spec.Check(static_cast<int>(catalog.size()));
  std::vector<std::vector<cv::Mat>> mips(catalog.size());
  for (const PlacedObject& placed : spec.objects) {
    catalog[placed.model].Check();
    if (mips[placed.model].empty()) {
      mips[placed.model] =
          MipPyramid(catalog[placed.model].texture, options.mipmaps);
    }
  }

  RenderedScene scene;
  Frame& frame = scene.frame;
  frame.depth_camera = spec.depth_camera;
  frame.color_camera = spec.ColorCamera();
  frame.color_from_depth = spec.color_from_depth;
  const Eigen::Isometry3d world_from_color = spec.WorldFromColorCamera();
  frame.world_from_camera = world_from_color;
  scene.world_from_depth_camera = spec.world_from_depth_camera;
  frame.depth_scale_m =
      options.depth_format == DepthFormat::kMillimetres16U ? 0.001 : 1.0;

  const SceneCaster depth_caster(spec, catalog, mips,
                                 spec.world_from_depth_camera);
  cv::Mat true_depth, cosine;
  if (spec.color_camera) {
    RenderDepth(depth_caster, spec.depth_camera, spec.world_from_depth_camera,
                true_depth, frame.labels, cosine, scene.surfaces);
    const SceneCaster color_caster(spec, catalog, mips, world_from_color);
    RenderColor(spec, color_caster, *spec.color_camera, world_from_color,
                options, frame.color, scene.color_labels);
  } else {
    RenderColor(spec, depth_caster, spec.depth_camera,
                spec.world_from_depth_camera, options, frame.color,
                scene.color_labels, &true_depth, &cosine, &scene.surfaces);
    // The same grid: the depth labels are a copy of the colour labels.
    frame.labels = scene.color_labels.clone();
  }
  frame.depth = SensorDepth(true_depth, cosine, spec.noise_seed, options);

  const Eigen::Isometry3d color_from_world = world_from_color.inverse();
  const Eigen::Isometry3d depth_from_world =
      spec.world_from_depth_camera.inverse();
  for (size_t i = 0; i < spec.objects.size(); ++i) {
    const PlacedObject& placed = spec.objects[i];
    ObjectGroundTruth truth;
    truth.label = catalog[placed.model].label;
    truth.model = placed.model;
    truth.label_value = kLabelFirstObject + static_cast<int>(i);
    truth.world_from_object = placed.world_from_object;
    truth.camera_from_object = color_from_world * placed.world_from_object;
    truth.depth_camera_from_object =
        depth_from_world * placed.world_from_object;
    truth.bbox =
        MaskBox(frame.labels, truth.label_value, &truth.visible_pixels);
    truth.color_bbox = MaskBox(scene.color_labels, truth.label_value,
                               &truth.visible_color_pixels);
    scene.objects.push_back(truth);
  }
  scene.part_labels = VisiblePieces(frame.labels);
  return scene;
}

cv::Mat VisiblePieces(const cv::Mat& labels, int min_pixels) {
  OBJREC_CHECK(labels.type() == CV_32SC1, "labels must be CV_32SC1");
  cv::Mat parts = cv::Mat::zeros(labels.size(), CV_32SC1);
  double max_label = 0;
  cv::minMaxLoc(labels, nullptr, &max_label);
  for (int value = kLabelFirstObject; value <= static_cast<int>(max_label);
       ++value) {
    const cv::Mat mask = labels == value;
    cv::Mat components, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, components, stats,
                                                   centroids, 8, CV_32S);
    // Largest piece first, ties by component number (scan order).
    std::vector<std::pair<int, int>> order;
    for (int k = 1; k < n; ++k) {
      const int area = stats.at<int>(k, cv::CC_STAT_AREA);
      if (area >= min_pixels) order.emplace_back(-area, k);
    }
    std::sort(order.begin(), order.end());
    std::vector<int> part(n, 0);
    for (size_t i = 0; i < order.size() && i < kPartsPerObject; ++i)
      part[order[i].second] = kPartsPerObject * value + static_cast<int>(i);
    for (int v = 0; v < labels.rows; ++v)
      for (int u = 0; u < labels.cols; ++u) {
        const int k = components.at<int>(v, u);
        if (k > 0 && part[k]) parts.at<int>(v, u) = part[k];
      }
  }
  return parts;
}

RenderedScene RenderTrainingView(const std::vector<ObjectModel>& catalog,
                                 int model, uint64_t seed,
                                 const SceneOptions& scene_options,
                                 const RenderOptions& render_options) {
  return Render(TrainingViewScene(catalog, model, seed, scene_options), catalog,
                render_options);
}

cv::Mat LabelMask(const cv::Mat& labels, int label_value) {
  OBJREC_CHECK(labels.type() == CV_32SC1, "labels must be CV_32SC1");
  cv::Mat mask = labels == label_value;
  return mask;
}

}  // namespace objrec
