#include "objrec/segmentation/segmenter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "objrec/core/error.h"
#include "objrec/segmentation/segmentation_internal.h"

namespace objrec {
namespace {

using internal::DisjointSets;

inline Eigen::Vector3f At(const cv::Mat& points, int u, int v) {
  const cv::Vec3f& p = points.at<cv::Vec3f>(v, u);
  return {p[0], p[1], p[2]};
}

inline bool Finite(const cv::Vec3f& p) { return std::isfinite(p[2]); }

double Height(const Eigen::Vector4d& plane, const Eigen::Vector3f& p) {
  return plane.head<3>().dot(p.cast<double>()) + plane[3];
}

// Two unit vectors spanning the plane.
void PlaneBasis(const Eigen::Vector4d& plane, Eigen::Vector3d& e1,
                Eigen::Vector3d& e2) {
  const Eigen::Vector3d n = plane.head<3>();
  e1 = n.unitOrthogonal();
  e2 = n.cross(e1);
}

// Per-pixel state of one segmentation run.
struct Workspace {
  cv::Mat points;           // CV_32FC3, depth camera frame, NaN = invalid.
  cv::Mat foreground;       // CV_8UC1, 1 = object point candidate.
  cv::Rect foreground_box;  // The box of the foreground pixels.
  // The support region, when there is a plane: a point's foot on the plane
  // has plane coordinates (e1.p, e2.p); `polygon` is the support polygon in
  // those coordinates and `inside_distance` (CV_32FC1, on a kSupportCell
  // grid whose cell (0, 0) is at `origin`) each cell's distance inside the
  // polygon in metres (0 outside).
  // `base` is the plane's point nearest the camera (-d n).
  Eigen::Vector3d e1, e2, base;
  std::vector<cv::Point2f> polygon;
  cv::Point2f origin;
  cv::Mat inside_distance;

  // The grid cell (column, row) of the foot of `p`.
  cv::Point Cell(const Eigen::Vector3d& p) const;
  // The point on the plane at plane coordinates `q`.
  Eigen::Vector3d OnPlane(const cv::Point2f& q) const {
    return base + double(q.x) * e1 + double(q.y) * e2;
  }
  // How far the foot of `p` lies inside the support polygon, metres (0
  // outside it or without a polygon).
  float InsideDistance(const Eigen::Vector3d& p) const;
};

constexpr double kSupportCell = 0.005;

cv::Point Workspace::Cell(const Eigen::Vector3d& p) const {
  return {cvRound((e1.dot(p) - origin.x) / kSupportCell),
          cvRound((e2.dot(p) - origin.y) / kSupportCell)};
}

float Workspace::InsideDistance(const Eigen::Vector3d& p) const {
  const cv::Point c = Cell(p);
  if (!cv::Rect(0, 0, inside_distance.cols, inside_distance.rows).contains(c))
    return 0.f;
  return inside_distance.at<float>(c);
}

// The plane inliers that form the support surface: the inliers' feet are
// rasterized on a 1 cm grid, cells closer than options.support_join_gap_m
// join unless the gap between them is seen to be empty (`free`: where rays
// pass through the plane to a point beyond it, such as the floor between
// two tables), and the connected region holding the most inliers wins. A
// gap that a nearer object hides joins; a second table at the same height
// or a window sill apart from the table is not support.
std::vector<cv::Point2f> SupportInliers(const SegmentationOptions& options,
                                        const std::vector<cv::Point2f>& feet,
                                        const std::vector<cv::Point2f>& free) {
  if (feet.size() < 3) return feet;
  constexpr double kCell = 0.01;
  const cv::Rect2f box = cv::boundingRect(feet);
  const int pad =
      static_cast<int>(std::ceil(options.support_join_gap_m / 2 / kCell)) + 1;
  const int cols = static_cast<int>(box.width / kCell) + 2 * pad + 1;
  const int rows = static_cast<int>(box.height / kCell) + 2 * pad + 1;
  const auto cell_of = [&](const cv::Point2f& p) {
    return cv::Point(static_cast<int>((p.x - box.x) / kCell) + pad,
                     static_cast<int>((p.y - box.y) / kCell) + pad);
  };
  cv::Mat occupied = cv::Mat::zeros(rows, cols, CV_8UC1);
  for (const auto& p : feet) occupied.at<uint8_t>(cell_of(p)) = 1;
  cv::Mat empty = cv::Mat::zeros(rows, cols, CV_8UC1);
  for (const auto& p : free) {
    const cv::Point c = cell_of(p);
    if (c.x >= 0 && c.y >= 0 && c.x < cols && c.y < rows)
      empty.at<uint8_t>(c) = 1;
  }
  cv::Mat joined = occupied;
  const int grow = pad - 1;
  if (grow > 0) {
    joined = internal::DilateDisc(occupied, grow);
    // No bridge comes near empty space: it could not go around the end of
    // a gap seen to be empty (where the view of the gap ends). Inliers that
    // near it are no support either (they are dropped below, with label 0):
    // a table's rim seen against the floor.
    empty = internal::DilateDisc(empty, grow);
    joined.setTo(0, empty);
  }
  cv::Mat components;
  const int n = cv::connectedComponents(joined, components, 8, CV_32S);
  if (n <= 2) return feet;  // One region (label 0 is empty space).
  std::vector<int> count(n, 0);
  for (const auto& p : feet) ++count[components.at<int>(cell_of(p))];
  const int best = static_cast<int>(
      std::max_element(count.begin() + 1, count.end()) - count.begin());
  std::vector<cv::Point2f> support;
  for (const auto& p : feet)
    if (components.at<int>(cell_of(p)) == best) support.push_back(p);
  return support;
}

// Marks the object points above the plane and inside the table's hull.
void MarkForeground(const SegmentationOptions& options, const Camera& camera,
                    std::optional<Eigen::Vector4d>& plane, Workspace& ws) {
  const cv::Mat& points = ws.points;
  ws.foreground = cv::Mat::zeros(points.size(), CV_8UC1);
  if (!plane) {
    for (int v = 0; v < points.rows; ++v)
      for (int u = 0; u < points.cols; ++u)
        ws.foreground.at<uint8_t>(v, u) = Finite(points.at<cv::Vec3f>(v, u));
    return;
  }
  Eigen::Vector3d& e1 = ws.e1;
  Eigen::Vector3d& e2 = ws.e2;
  PlaneBasis(*plane, e1, e2);
  ws.base = -(*plane)[3] * plane->head<3>();
  std::vector<cv::Point2f> inliers, free;
  const double below = -std::max(3 * options.plane_threshold_m, 0.02);
  for (int v = 0; v < points.rows; v += 2) {
    for (int u = 0; u < points.cols; u += 2) {
      const cv::Vec3f& q = points.at<cv::Vec3f>(v, u);
      if (!Finite(q)) continue;
      const Eigen::Vector3f p(q[0], q[1], q[2]);
      const double h = Height(*plane, p);
      if (std::abs(h) < options.plane_threshold_m) {
        inliers.emplace_back(e1.dot(p.cast<double>()),
                             e2.dot(p.cast<double>()));
      } else if (h < below) {
        // The ray to p crossed the plane at t p, t = -d / (n . p), in
        // (0, 1): there the plane is empty.
        const Eigen::Vector3d pd = p.cast<double>();
        const double np = plane->head<3>().dot(pd);
        if (std::abs(np) < 1e-9) continue;
        const double t = -(*plane)[3] / np;
        if (t > 0 && t < 1) free.emplace_back(e1.dot(t * pd), e2.dot(t * pd));
      }
    }
  }
  inliers = SupportInliers(options, inliers, free);
  std::vector<cv::Point2f> hull;
  if (inliers.size() >= 3)
    cv::convexHull(internal::HullCandidates(inliers), hull);
  // A support surface is large: a plane that covers less is an object's face
  // (a frame without the table), not what the objects stand on.
  if (hull.size() < 3 || cv::contourArea(hull) < options.plane_min_area_m2) {
    plane.reset();
    MarkForeground(options, camera, plane, ws);
    return;
  }
  // The hull grown by the margin, rasterized on a 5 mm grid of the plane:
  // one lookup per pixel instead of a polygon distance test.
  constexpr double kCell = kSupportCell;
  cv::Mat inside;
  cv::Point2f& origin = ws.origin;
  ws.polygon = hull;
  if (hull.size() >= 3) {
    const cv::Rect2f box = cv::boundingRect(hull);
    // Room beyond the polygon for the rim distances (they matter up to
    // support_floating_rim_m).
    const float pad = static_cast<float>(
        std::max(options.hull_margin_m, std::max(options.support_floating_rim_m,
                                                 options.support_rim_band_m)) +
        kCell);
    origin = {box.x - pad - float(kCell), box.y - pad - float(kCell)};
    const int cols = static_cast<int>((box.width + 2 * pad) / kCell) + 3;
    const int rows = static_cast<int>((box.height + 2 * pad) / kCell) + 3;
    inside = cv::Mat::zeros(rows, cols, CV_8UC1);
    const auto cell_of = [&](const cv::Point2f& p) {
      return cv::Point(cvRound((p.x - origin.x) / kCell),
                       cvRound((p.y - origin.y) / kCell));
    };
    std::vector<cv::Point> cells;
    for (const auto& p : hull) cells.push_back(cell_of(p));
    cv::fillConvexPoly(inside, cells, cv::Scalar(1));
    // Distances to the rim count only the edges where the table ends in
    // view: beyond a real edge the sensor sees something (a wall, the
    // floor); beyond the image border or a cloud's crop it sees nothing, and
    // the table may go on. Those edges are pushed out before measuring.
    cv::Mat rim = inside.clone();
    const cv::Point2f centre =
        std::accumulate(hull.begin(), hull.end(), cv::Point2f(0, 0)) /
        static_cast<float>(hull.size());
    for (size_t i = 0; i < hull.size(); ++i) {
      const cv::Point2f a = hull[i], b = hull[(i + 1) % hull.size()];
      const cv::Point2f along = b - a;
      const float length = std::hypot(along.x, along.y);
      if (length < 1e-6f) continue;
      cv::Point2f out(along.y / length, -along.x / length);
      if (out.dot(a - centre) < 0) out = -out;
      constexpr int kSamples = 10;
      int seen = 0;
      for (int k = 0; k < kSamples; ++k) {
        const cv::Point2f q = a + along * ((k + 0.5f) / kSamples) + out * 0.04f;
        const Eigen::Vector3d x = ws.OnPlane(q);
        if (!(x.z() > 0)) continue;
        const int u = cvRound(camera.fx * x.x() / x.z() + camera.cx);
        const int v = cvRound(camera.fy * x.y() / x.z() + camera.cy);
        if (u >= 0 && v >= 0 && u < points.cols && v < points.rows &&
            Finite(points.at<cv::Vec3f>(v, u)))
          ++seen;
      }
      if (2 * seen >= kSamples) continue;
      const std::vector<cv::Point> beyond = {cell_of(a), cell_of(b),
                                             cell_of(b + out * pad),
                                             cell_of(a + out * pad)};
      cv::fillConvexPoly(rim, beyond, cv::Scalar(1));
    }
    cv::distanceTransform(rim, ws.inside_distance, cv::DIST_L2,
                          cv::DIST_MASK_PRECISE);
    ws.inside_distance *= kCell;
    ws.inside_distance.setTo(0, inside == 0);
    const int grow = static_cast<int>(std::ceil(options.hull_margin_m / kCell));
    if (grow > 0) inside = internal::DilateDisc(inside, grow);
  }
  for (int v = 0; v < points.rows; ++v) {
    for (int u = 0; u < points.cols; ++u) {
      const cv::Vec3f& q = points.at<cv::Vec3f>(v, u);
      if (!Finite(q)) continue;
      const Eigen::Vector3f p(q[0], q[1], q[2]);
      const double h = Height(*plane, p);
      // Kinect noise grows with z^2: so does the band above the plane that
      // still counts as the plane.
      const double min_height =
          options.min_height_m + options.min_height_slope_per_m * q[2] * q[2];
      if (h <= min_height || h >= options.max_height_m) continue;
      if (!inside.empty()) {
        const cv::Point c = ws.Cell(p.cast<double>());
        if (!cv::Rect(0, 0, inside.cols, inside.rows).contains(c) ||
            !inside.at<uint8_t>(c))
          continue;
      }
      ws.foreground.at<uint8_t>(v, u) = 1;
    }
  }
}

// The colour of every depth pixel (CV_8UC3, depth grid): the colour image
// itself when registered, else the colour where the pixel's point projects
// (black outside the colour image).
cv::Mat DepthGridColors(const Frame& frame, const cv::Mat& points) {
  if (frame.IsRegistered() && frame.color.size() == points.size())
    return frame.color;
  cv::Mat colors(points.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  if (frame.color.empty()) return colors;
  for (int v = 0; v < points.rows; ++v)
    for (int u = 0; u < points.cols; ++u) {
      const cv::Vec3f& q = points.at<cv::Vec3f>(v, u);
      if (!Finite(q)) continue;
      const Eigen::Vector3d pc =
          frame.color_from_depth * Eigen::Vector3d(q[0], q[1], q[2]);
      if (pc.z() <= 0) continue;
      const Eigen::Vector2d uv = frame.color_camera.Project(pc);
      if (!frame.color_camera.Contains(uv)) continue;
      colors.at<cv::Vec3b>(v, u) =
          frame.color.at<cv::Vec3b>(static_cast<int>(std::lround(uv.y())),
                                    static_cast<int>(std::lround(uv.x())));
    }
  return colors;
}

// a*, b* of CIELAB (CV_32FC2) of a BGR image, smoothed over 5 x 5 pixels so
// that single noisy pixels and blurred edges do not count as colours.
// Computed only within `roi` (0 elsewhere); the smoothing there still sees
// the pixels around it, so the values are those of the whole image.
cv::Mat Chroma(const cv::Mat& bgr, const cv::Rect& roi) {
  cv::Mat ab(bgr.size(), CV_32FC2, cv::Scalar(0, 0));
  if (roi.area() == 0) return ab;
  cv::Mat smooth, lab;
  cv::blur(bgr(roi), smooth, cv::Size(5, 5));
  smooth.convertTo(smooth, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(smooth, lab, cv::COLOR_BGR2Lab);
  const int from_to[] = {1, 0, 2, 1};
  cv::Mat ab_roi = ab(roi);
  cv::mixChannels(&lab, 1, &ab_roi, 1, from_to, 2);
  return ab;
}

// Pixels on concave creases between two surfaces (split method).
// With `chroma` (CV_32FC2, the a*, b* of CIELAB per depth pixel, smoothed;
// objects method), a weaker crease also cuts where the colours on both sides
// differ: a fold of at least objects_color_crease_angle_deg that is not
// clearly convex, between surfaces whose chroma differs by more than
// objects_color_cut_delta.
//
// With `normals_out`, also returns the unit normals (CV_32FC3, towards the
// camera; 0 where there is none).
cv::Mat ConcaveCreases(const SegmentationOptions& options, const Workspace& ws,
                       double focal_px, const cv::Mat& chroma = cv::Mat(),
                       cv::Mat* normals_out = nullptr) {
  const cv::Mat& points = ws.points;
  // The normals' support is fixed in metres, so their noise does not grow
  // when objects come closer and pixels get smaller.
  auto radius_px = [&](float z) {
    return std::clamp(
        static_cast<int>(std::lround(options.normal_radius_m * focal_px / z)),
        2, 16);
  };
  auto fg = [&](int u, int v) {
    return u >= 0 && v >= 0 && u < points.cols && v < points.rows &&
           ws.foreground.at<uint8_t>(v, u);
  };
  cv::Mat normals(points.size(), CV_32FC3, cv::Scalar(0, 0, 0));
  cv::Mat radii(points.size(), CV_32SC1, cv::Scalar(0));
  // Only the box of the foreground holds work.
  const cv::Rect box = ws.foreground_box;
  for (int v = box.y; v < box.y + box.height; ++v) {
    for (int u = box.x; u < box.x + box.width; ++u) {
      if (!fg(u, v)) continue;
      const int r = radius_px(points.at<cv::Vec3f>(v, u)[2]);
      radii.at<int>(v, u) = r;
      // Differences only between object points: normals that mix in table
      // points would mark every object's foot as a crease. Next to the
      // table the difference becomes one-sided.
      const int ul = fg(u - r, v) ? u - r : u, ur = fg(u + r, v) ? u + r : u;
      const int vt = fg(u, v - r) ? v - r : v, vb = fg(u, v + r) ? v + r : v;
      if (ur - ul < r || vb - vt < r) continue;
      const Eigen::Vector3f dx = At(points, ur, v) - At(points, ul, v);
      const Eigen::Vector3f dy = At(points, u, vb) - At(points, u, vt);
      Eigen::Vector3f n = dx.cross(dy);
      const float norm = n.norm();
      if (norm <= 0.f) continue;
      n /= norm;
      if (n.dot(At(points, u, v)) > 0) n = -n;
      normals.at<cv::Vec3f>(v, u) = {n.x(), n.y(), n.z()};
    }
  }
  const float cos_limit =
      static_cast<float>(std::cos(options.crease_angle_deg * M_PI / 180.0));
  // Rounding can put the cosine of two equal normals above 1.
  const float cos_color_limit =
      options.objects_color_crease_angle_deg > 0
          ? static_cast<float>(
                std::cos(options.objects_color_crease_angle_deg * M_PI / 180.0))
          : 2.f;
  const float color_delta_sq = static_cast<float>(
      options.objects_color_cut_delta * options.objects_color_cut_delta);
  const bool use_color = !chroma.empty();
  const int steps[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  cv::Mat creases = cv::Mat::zeros(points.size(), CV_8UC1);
  for (int v = box.y; v < box.y + box.height; ++v) {
    for (int u = box.x; u < box.x + box.width; ++u) {
      if (!fg(u, v)) continue;
      const int k = radii.at<int>(v, u) + 1;
      for (const auto& s : steps) {
        const int ua = u - k * s[0], va = v - k * s[1];
        const int ub = u + k * s[0], vb = v + k * s[1];
        if (!fg(ua, va) || !fg(ub, vb)) continue;
        const cv::Vec3f& na = normals.at<cv::Vec3f>(va, ua);
        const cv::Vec3f& nb = normals.at<cv::Vec3f>(vb, ub);
        if (na[2] == 0.f || nb[2] == 0.f) continue;
        const Eigen::Vector3f n1(na[0], na[1], na[2]), n2(nb[0], nb[1], nb[2]);
        const float cosine = n1.dot(n2);
        if (cosine > cos_limit && !(use_color && cosine <= cos_color_limit))
          continue;
        const Eigen::Vector3f p1 = At(points, ua, va), p2 = At(points, ub, vb);
        // A depth jump is an occlusion edge, not a crease.
        const float reach = 2.f * k * points.at<cv::Vec3f>(v, u)[2] /
                            static_cast<float>(focal_px);
        if ((p1 - p2).norm() > 3.f * reach + 0.01f) continue;
        // Convex when the normals open away from each other (LCCP's test).
        const float convexity = (n1 - n2).dot(p1 - p2);
        if (cosine <= cos_limit && convexity < 0.f) {
          creases.at<uint8_t>(v, u) = 1;
          break;
        }
        // Not clearly convex: a box's own edge between faces of different
        // print stays whole, a flush or concave joint may be cut.
        if (use_color &&
            convexity <= 0.25f * (n1 - n2).norm() * (p1 - p2).norm()) {
          const cv::Vec2f d =
              chroma.at<cv::Vec2f>(va, ua) - chroma.at<cv::Vec2f>(vb, ub);
          if (d.dot(d) > color_delta_sq) {
            creases.at<uint8_t>(v, u) = 1;
            break;
          }
        }
      }
    }
  }
  // Isolated crease pixels are noise on flat faces; real creases are bands.
  cv::morphologyEx(creases, creases, cv::MORPH_OPEN,
                   cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3)));
  if (normals_out) *normals_out = normals;
  return creases;
}

// Connected components of the foreground pixels (minus `blocked`) where
// neighbours are closer in 3-D than the distance threshold; returns labels
// (-1 = none) before size filtering.
//
// With `chroma` (objects method), neighbours also stay apart when the
// chroma 2 pixels beyond each of them (outside the 5 x 5 smoothing) differs
// by more than objects_color_cut_delta: a colour edge is not crossed.
cv::Mat ConnectedComponents3d(const SegmentationOptions& options,
                              const Workspace& ws, const cv::Mat& blocked,
                              const cv::Mat& chroma = cv::Mat()) {
  const cv::Mat& points = ws.points;
  const int width = points.cols, height = points.rows;
  DisjointSets sets(width * height);
  cv::Mat usable_mask = ws.foreground.clone();
  if (!blocked.empty()) usable_mask.setTo(0, blocked);
  auto usable = [&](int u, int v) { return usable_mask.at<uint8_t>(v, u); };
  // Only the box of the foreground holds work.
  const cv::Rect box = ws.foreground_box;
  const float color_delta_sq = static_cast<float>(
      options.objects_color_cut_delta * options.objects_color_cut_delta);
  // Neighbours ahead in scan order; the 2-pixel steps bridge single missing
  // pixels.
  const int offsets[6][2] = {{1, 0}, {0, 1}, {1, 1}, {-1, 1}, {2, 0}, {0, 2}};
  for (int v = box.y; v < box.y + box.height; ++v) {
    for (int u = box.x; u < box.x + box.width; ++u) {
      if (!usable(u, v)) continue;
      const Eigen::Vector3f p = At(points, u, v);
      const double limit =
          options.neighbor_distance_m +
          options.neighbor_distance_slope_per_m * p.z() * p.z();
      for (const auto& o : offsets) {
        const int un = u + o[0], vn = v + o[1];
        if (un < 0 || un >= width || vn >= height || !usable(un, vn)) continue;
        const double reach = (o[0] == 2 || o[1] == 2) ? 2.0 : 1.0;
        if (!chroma.empty()) {
          const int sx = o[0] > 0 ? 1 : (o[0] < 0 ? -1 : 0);
          const int sy = o[1] > 0 ? 1 : 0;
          const int ua = std::clamp(u - 2 * sx, 0, width - 1);
          const int va = std::clamp(v - 2 * sy, 0, height - 1);
          const int ub = std::clamp(un + 2 * sx, 0, width - 1);
          const int vb = std::clamp(vn + 2 * sy, 0, height - 1);
          const cv::Vec2f d =
              chroma.at<cv::Vec2f>(va, ua) - chroma.at<cv::Vec2f>(vb, ub);
          if (d.dot(d) > color_delta_sq) continue;
        }
        if ((At(points, un, vn) - p).norm() < limit * reach) {
          sets.Union(v * width + u, vn * width + un);
        }
      }
    }
  }
  cv::Mat labels(points.size(), CV_32SC1, cv::Scalar(-1));
  for (int v = box.y; v < box.y + box.height; ++v)
    for (int u = box.x; u < box.x + box.width; ++u)
      if (usable(u, v)) labels.at<int>(v, u) = sets.Find(v * width + u);
  return labels;
}

// Gives blocked foreground pixels the label of the nearest labelled pixel
// they connect to (breadth first over the pixel grid).
void GrowIntoBlocked(const SegmentationOptions& options, const Workspace& ws,
                     cv::Mat& labels) {
  const int width = labels.cols, height = labels.rows;
  const int offsets[8][2] = {{1, 0}, {-1, 0},  {0, 1},  {0, -1},
                             {1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
  // The queue starts with the labelled pixels in raster order. Those with
  // no unlabelled foreground neighbour cannot grow (labels are only ever
  // added), so leaving them out changes nothing but the work.
  std::vector<std::pair<int, int>> queue;
  for (int v = 0; v < height; ++v) {
    const int* row = labels.ptr<int>(v);
    for (int u = 0; u < width; ++u) {
      if (row[u] < 0) continue;
      bool can_grow = false;
      for (const auto& o : offsets) {
        const int un = u + o[0], vn = v + o[1];
        if (un < 0 || un >= width || vn < 0 || vn >= height) continue;
        if (ws.foreground.at<uint8_t>(vn, un) && labels.at<int>(vn, un) < 0) {
          can_grow = true;
          break;
        }
      }
      if (can_grow) queue.emplace_back(u, v);
    }
  }
  for (size_t head = 0; head < queue.size(); ++head) {
    const auto [u, v] = queue[head];
    const Eigen::Vector3f p = At(ws.points, u, v);
    const double limit = options.neighbor_distance_m +
                         options.neighbor_distance_slope_per_m * p.z() * p.z();
    for (const auto& o : offsets) {
      const int un = u + o[0], vn = v + o[1];
      if (un < 0 || un >= width || vn < 0 || vn >= height) continue;
      if (!ws.foreground.at<uint8_t>(vn, un) || labels.at<int>(vn, un) >= 0)
        continue;
      if ((At(ws.points, un, vn) - p).norm() >= limit) continue;
      labels.at<int>(vn, un) = labels.at<int>(v, u);
      queue.emplace_back(un, vn);
    }
  }
}

// Merges pieces smaller than options.min_piece_area_m2 (metric area of their
// pixels) into the neighbouring piece they touch most in 3-D: a crease cut
// them off a larger surface (a can's recessed lid, a cup's rim), they are not
// objects of their own. Pieces that touch nothing stay.
void MergeSmallPieces(const SegmentationOptions& options, const Workspace& ws,
                      double focal_px, cv::Mat& labels) {
  // Per label: its metric area and the box of its pixels (a merged piece's
  // box grows by the boxes merged into it), so that each small piece's
  // contacts are counted in its box, not over the whole image.
  std::unordered_map<int, double> area;
  std::unordered_map<int, cv::Rect> box;
  for (int v = 0; v < labels.rows; ++v) {
    const int* row = labels.ptr<int>(v);
    const cv::Vec3f* points = ws.points.ptr<cv::Vec3f>(v);
    for (int u = 0; u < labels.cols; ++u) {
      const int label = row[u];
      if (label < 0) continue;
      const double side = points[u][2] / focal_px;
      area[label] += side * side;
      box[label] |= cv::Rect(u, v, 1, 1);  // An empty box becomes the pixel.
    }
  }
  std::vector<std::pair<double, int>> small;
  for (const auto& [label, a] : area)
    if (a < options.min_piece_area_m2) small.emplace_back(a, label);
  if (small.empty()) return;
  std::sort(small.begin(), small.end());
  std::unordered_map<int, int> merged_into;
  auto resolve = [&](int label) {
    auto it = merged_into.find(label);
    while (it != merged_into.end()) {
      label = it->second;
      it = merged_into.find(label);
    }
    return label;
  };
  const cv::Rect inner(1, 1, labels.cols - 2, labels.rows - 2);
  for (const auto& [a, label] : small) {
    std::unordered_map<int, int> contacts;
    const cv::Rect scan = box.at(label) & inner;
    for (int v = scan.y; v < scan.y + scan.height; ++v) {
      for (int u = scan.x; u < scan.x + scan.width; ++u) {
        if (resolve(labels.at<int>(v, u)) != label) continue;
        const Eigen::Vector3f p = At(ws.points, u, v);
        const double limit =
            2.0 * (options.neighbor_distance_m +
                   options.neighbor_distance_slope_per_m * p.z() * p.z());
        for (int dv = -1; dv <= 1; ++dv)
          for (int du = -1; du <= 1; ++du) {
            const int other = labels.at<int>(v + dv, u + du);
            if (other < 0) continue;
            const int root = resolve(other);
            if (root == label ||
                (At(ws.points, u + du, v + dv) - p).norm() >= limit)
              continue;
            contacts[root]++;
          }
      }
    }
    int best = -1, best_count = 0;
    for (const auto& [other, count] : contacts)
      if (count > best_count || (count == best_count && other < best)) {
        best = other;
        best_count = count;
      }
    if (best >= 0) {
      merged_into[label] = best;
      box.at(best) |= box.at(label);
    }
  }
  for (int v = 0; v < labels.rows; ++v) {
    int* row = labels.ptr<int>(v);
    for (int u = 0; u < labels.cols; ++u)
      if (row[u] >= 0) row[u] = resolve(row[u]);
  }
}

// The label DropRimPieces gives the pixels of the pieces it drops, so that
// DropFloatingPieces sees them; ForgetRimPieces turns them into -1.
constexpr int kRimLabel = -2;

void ForgetRimPieces(cv::Mat& labels) { labels.setTo(-1, labels == kRimLabel); }

// The largest label of `labels` (CV_32SC1), -1 when there is none.
int MaxLabel(const cv::Mat& labels) {
  double max = -1;
  cv::minMaxLoc(labels, nullptr, &max);
  return std::max(-1, static_cast<int>(max));
}

// Drops the pieces of `labels` (-1 = none) that do not stand inside the
// support polygon: fewer than options.support_min_inside_share of their
// points have a foot at least options.support_rim_band_m inside it. Those
// rise from the polygon's rim: a wall or cupboard behind the table's far
// edge, furniture beside it. Nothing is dropped without a support polygon.
void DropRimPieces(const SegmentationOptions& options, const Workspace& ws,
                   cv::Mat& labels) {
  if (ws.inside_distance.empty() || options.support_min_inside_share <= 0)
    return;
  std::vector<std::pair<int, int>> counts(MaxLabel(labels) + 1);  // (in, all)
  for (int v = 0; v < labels.rows; ++v) {
    const int* row = labels.ptr<int>(v);
    for (int u = 0; u < labels.cols; ++u) {
      const int label = row[u];
      if (label < 0) continue;
      auto& [inside, all] = counts[label];
      ++all;
      if (ws.InsideDistance(At(ws.points, u, v).cast<double>()) >=
          options.support_rim_band_m)
        ++inside;
    }
  }
  std::vector<char> drop(counts.size());
  for (size_t label = 0; label < counts.size(); ++label)
    drop[label] = counts[label].first <
                  options.support_min_inside_share * counts[label].second;
  for (int v = 0; v < labels.rows; ++v) {
    int* row = labels.ptr<int>(v);
    for (int u = 0; u < labels.cols; ++u)
      if (row[u] >= 0 && drop[row[u]]) row[u] = kRimLabel;
  }
}

// Drops the pieces of `labels` (-1 = none, kRimLabel = a piece rising from
// the rim) that hang in the air near the rim: their bottom (5th percentile
// of their heights above `plane`) is more than options.support_max_gap_m
// above it, most of their feet lie within options.support_floating_rim_m of
// a real rim, and below them in the image (along the plane normal's image
// direction) lies mostly the table itself or a piece rising from the rim,
// rarely another piece. An object on another object, or one whose bottom a
// nearer object hides, has a piece or an unknown surface below it instead.
// A shelf board or a ledge on the wall above the table is what this drops.
void DropFloatingPieces(const SegmentationOptions& options,
                        const std::optional<Eigen::Vector4d>& plane,
                        const Camera& camera, const Workspace& ws,
                        cv::Mat& labels) {
  if (!plane || options.support_max_gap_m <= 0 || ws.inside_distance.empty())
    return;
  const Eigen::Vector3d n = plane->head<3>();
  struct Piece {
    std::vector<float> heights;
    std::vector<float> inside;  // Distances of the feet inside the polygon.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int open = 0, held = 0;
  };
  std::vector<Piece> pieces(MaxLabel(labels) + 1);
  for (int v = 0; v < labels.rows; ++v)
    for (int u = 0; u < labels.cols; ++u) {
      const int label = labels.at<int>(v, u);
      if (label < 0) continue;
      const Eigen::Vector3f p = At(ws.points, u, v);
      Piece& piece = pieces[label];
      piece.heights.push_back(static_cast<float>(Height(*plane, p)));
      piece.sum += p.cast<double>();
      piece.inside.push_back(ws.InsideDistance(p.cast<double>()));
    }
  // Image direction of -n, per piece that may float (else none).
  std::vector<std::optional<cv::Point2d>> down(pieces.size());
  bool any_down = false;
  for (size_t label = 0; label < pieces.size(); ++label) {
    Piece& piece = pieces[label];
    if (piece.heights.empty()) continue;
    auto nth = piece.heights.begin() + piece.heights.size() / 20;
    std::nth_element(piece.heights.begin(), nth, piece.heights.end());
    if (*nth <= options.support_max_gap_m) continue;
    // Only near the rim, where walls and shelves are: most of the feet
    // within support_floating_rim_m of it.
    auto mid = piece.inside.begin() + piece.inside.size() / 2;
    std::nth_element(piece.inside.begin(), mid, piece.inside.end());
    if (*mid > options.support_floating_rim_m) continue;
    const Eigen::Vector3d c = piece.sum / piece.heights.size();
    const Eigen::Vector3d below = c - 0.05 * n;
    if (!(c.z() > 0 && below.z() > 0)) continue;
    const cv::Point2d a(camera.fx * c.x() / c.z(), camera.fy * c.y() / c.z());
    const cv::Point2d b(camera.fx * below.x() / below.z(),
                        camera.fy * below.y() / below.z());
    const double length = cv::norm(b - a);
    if (length > 1e-9) {
      down[label] = (b - a) / length;
      any_down = true;
    }
  }
  if (!any_down) return;
  constexpr int kSearchPx = 6;
  for (int v = 0; v < labels.rows; ++v)
    for (int u = 0; u < labels.cols; ++u) {
      const int label = labels.at<int>(v, u);
      if (label < 0 || !down[label]) continue;
      const cv::Point2d d = *down[label];
      // Bottom pixels only: the next pixel down is not of this piece.
      for (int step = 1; step <= kSearchPx; ++step) {
        const int x = cvRound(u + step * d.x), y = cvRound(v + step * d.y);
        if (x < 0 || y < 0 || x >= labels.cols || y >= labels.rows) break;
        const int other = labels.at<int>(y, x);
        if (other == label) break;
        if (other >= 0) {
          ++pieces[label].held;
          break;
        }
        if (other == kRimLabel) {
          ++pieces[label].open;
          break;
        }
        const cv::Vec3f& q = ws.points.at<cv::Vec3f>(y, x);
        if (Finite(q)) {
          // The table in view right below: open; anything else (an object
          // outside the polygon, the room) tells nothing.
          if (std::abs(Height(*plane, Eigen::Vector3f(q[0], q[1], q[2]))) <
              options.plane_threshold_m)
            ++pieces[label].open;
          break;
        }
      }
    }
  for (int v = 0; v < labels.rows; ++v)
    for (int u = 0; u < labels.cols; ++u) {
      int& label = labels.at<int>(v, u);
      if (label < 0 || !down[label]) continue;
      const Piece& piece = pieces[label];
      if (piece.open >= 10 && piece.open > 2 * piece.held) label = -1;
    }
}

// Renumbers raw labels to 0..n-1 by decreasing size, dropping those smaller
// than `min_size`; -1 stays background. Raw labels are pixel indices (union-
// find roots) or small cluster numbers, so all lie in [0, labels.total()).
int RelabelBySize(cv::Mat& labels, int min_size) {
  CV_Assert(labels.isContinuous() && labels.type() == CV_32SC1);
  int* data = labels.ptr<int>();
  const size_t n = labels.total();
  // Tables as large as the largest label, which after the first renumbering
  // is small.
  const size_t size = static_cast<size_t>(MaxLabel(labels) + 1);
  std::vector<int> counts(size, 0);
  for (size_t i = 0; i < n; ++i)
    if (data[i] >= 0) counts[data[i]]++;
  std::vector<std::pair<int, int>> order;  // (count, label)
  for (size_t label = 0; label < size; ++label)
    if (counts[label] >= min_size)
      order.emplace_back(counts[label], static_cast<int>(label));
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  std::vector<int> remap(size, -1);
  for (size_t i = 0; i < order.size(); ++i)
    remap[order[i].second] = static_cast<int>(i);
  for (size_t i = 0; i < n; ++i)
    if (data[i] >= 0) data[i] = remap[data[i]];
  return static_cast<int>(order.size());
}

// Mean 3-D distance from each labelled pixel to its nearest same-label
// 8-neighbour, per label.
std::vector<double> MeanNeighborSpacing(const cv::Mat& labels,
                                        const cv::Mat& points, int num_labels) {
  std::vector<double> sum(num_labels, 0.0);
  std::vector<int> count(num_labels, 0);
  for (int v = 0; v < labels.rows; ++v) {
    for (int u = 0; u < labels.cols; ++u) {
      const int label = labels.at<int>(v, u);
      if (label < 0) continue;
      const Eigen::Vector3f p = At(points, u, v);
      float best = std::numeric_limits<float>::max();
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const int un = u + du, vn = v + dv;
          if ((du == 0 && dv == 0) || un < 0 || vn < 0 || un >= labels.cols ||
              vn >= labels.rows || labels.at<int>(vn, un) != label)
            continue;
          best = std::min(best, (At(points, un, vn) - p).norm());
        }
      }
      if (best < std::numeric_limits<float>::max()) {
        sum[label] += best;
        count[label]++;
      }
    }
  }
  for (int i = 0; i < num_labels; ++i)
    sum[i] = count[i] ? sum[i] / count[i] : 0.0;
  return sum;
}

// Paints each labelled depth pixel into the colour camera as a disc grown by
// its label's spacing, behind a z-buffer of every valid depth pixel.
// Returns colour-grid labels (-1 = none) and the z-buffer (metres, 0 = none).
void ProjectLabels(const Frame& frame, const cv::Mat& points,
                   const cv::Mat& labels, const std::vector<double>& spacing,
                   const SegmentationOptions& options, cv::Mat& color_labels,
                   cv::Mat& zbuffer) {
  const Camera& camera = frame.color_camera;
  zbuffer = cv::Mat(camera.height, camera.width, CV_32FC1, cv::Scalar(0));
  color_labels = cv::Mat(camera.height, camera.width, CV_32SC1, cv::Scalar(-1));
  const double default_spacing =
      1.0 / frame.depth_camera.fx;  // Per metre of depth.
  struct Splat {
    float u, v, z, radius;
    int label;
  };
  std::vector<Splat> splats;
  splats.reserve(points.total());
  for (int v = 0; v < points.rows; ++v) {
    for (int u = 0; u < points.cols; ++u) {
      const cv::Vec3f& q = points.at<cv::Vec3f>(v, u);
      if (!Finite(q)) continue;
      const Eigen::Vector3d pc =
          frame.color_from_depth * Eigen::Vector3d(q[0], q[1], q[2]);
      if (pc.z() <= 0) continue;
      const Eigen::Vector2d uv = camera.Project(pc);
      const int label = labels.at<int>(v, u);
      const double s = label >= 0 && spacing[label] > 0
                           ? spacing[label]
                           : default_spacing * q[2];
      const double radius = options.mask_growth_factor * s * camera.fx / pc.z();
      splats.push_back({static_cast<float>(uv.x()), static_cast<float>(uv.y()),
                        static_cast<float>(pc.z()), static_cast<float>(radius),
                        label});
    }
  }
  auto for_disc = [&](const Splat& s, auto&& paint) {
    const float r = std::max(s.radius, 0.5f);
    const int u0 = std::max(0, static_cast<int>(std::floor(s.u - r + 0.5f)));
    const int u1 = std::min(camera.width - 1,
                            static_cast<int>(std::floor(s.u + r + 0.5f)));
    const int v0 = std::max(0, static_cast<int>(std::floor(s.v - r + 0.5f)));
    const int v1 = std::min(camera.height - 1,
                            static_cast<int>(std::floor(s.v + r + 0.5f)));
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        const float du = u - s.u, dv = v - s.v;
        if (du * du + dv * dv <= r * r + 0.25f) paint(u, v);
      }
  };
  for (const Splat& s : splats) {
    for_disc(s, [&](int u, int v) {
      float& z = zbuffer.at<float>(v, u);
      if (z == 0.f || s.z < z) z = s.z;
    });
  }
  for (const Splat& s : splats) {
    if (s.label < 0) continue;
    for_disc(s, [&](int u, int v) {
      if (s.z <= zbuffer.at<float>(v, u) + options.occlusion_tolerance_m) {
        color_labels.at<int>(v, u) = s.label;
      }
    });
  }
}

void FillExtent(const std::optional<Eigen::Vector4d>& plane_color,
                Candidate& candidate) {
  ComputeCentroidAndExtent(candidate);
  if (!plane_color || candidate.points.size() < 3) return;
  // Objects stand on the plane: the box's vertical axis is the plane normal
  // and its footprint the smallest rectangle around the points' feet.
  Eigen::Vector3d e1, e2;
  PlaneBasis(*plane_color, e1, e2);
  const Eigen::Vector3d n = plane_color->head<3>();
  std::vector<cv::Point2f> feet;
  double lo = 1e30, hi = -1e30;
  for (const auto& p : candidate.points) {
    const Eigen::Vector3d q = p.cast<double>();
    feet.emplace_back(e1.dot(q), e2.dot(q));
    const double h = n.dot(q);
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  const cv::RotatedRect rect = cv::minAreaRect(internal::HullCandidates(feet));
  const double angle = rect.angle * M_PI / 180.0;
  Eigen::Vector3d a1 = std::cos(angle) * e1 + std::sin(angle) * e2;
  Eigen::Vector3d a2 = n.cross(a1);
  double l1 = rect.size.width, l2 = rect.size.height;
  if (l2 > l1) {
    std::swap(l1, l2);
    std::swap(a1, a2);
  }
  Eigen::Matrix3d axes;
  axes << a1, a2, n;
  candidate.extent = Eigen::Vector3d(l1, l2, hi - lo);
  candidate.extent_axes = axes;
}

}  // namespace

namespace internal {

cv::Mat DilateDisc(const cv::Mat& src, int radius) {
  CV_Assert(src.type() == CV_8UC1 && radius >= 0);
  const cv::Mat kernel = cv::getStructuringElement(
      cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
  // Each row of the ellipse is one run centred on the anchor: its half
  // width, or -1 for an empty row.
  std::vector<int> half(kernel.rows, -1);
  for (int i = 0; i < kernel.rows; ++i) {
    const int count = cv::countNonZero(kernel.row(i));
    if (count == 0) continue;
    CV_Assert(count % 2 == 1 && kernel.at<uint8_t>(i, radius) != 0 &&
              kernel.at<uint8_t>(i, radius - count / 2) != 0 &&
              kernel.at<uint8_t>(i, radius + count / 2) != 0);
    half[i] = count / 2;
  }
  // wide[w]: `src` dilated horizontally by w pixels to each side.
  const int cols = src.cols, rows = src.rows;
  std::vector<cv::Mat> wide(radius + 1);
  wide[0] = src;
  for (int w = 1; w <= radius; ++w) {
    wide[w] = wide[w - 1].clone();
    if (cols < 2) continue;
    cv::Mat left = wide[w].colRange(0, cols - 1);
    cv::Mat right = wide[w].colRange(1, cols);
    cv::max(left, wide[w - 1].colRange(1, cols), left);
    cv::max(right, wide[w - 1].colRange(0, cols - 1), right);
  }
  cv::Mat dst = cv::Mat::zeros(src.size(), CV_8UC1);
  for (int i = 0; i < kernel.rows; ++i) {
    if (half[i] < 0) continue;
    // dst(y) = max over kernel rows of wide(y + dy).
    const int dy = i - radius;
    const int y0 = std::max(0, -dy), y1 = std::min(rows, rows - dy);
    if (y0 >= y1) continue;
    cv::Mat target = dst.rowRange(y0, y1);
    cv::max(target, wide[half[i]].rowRange(y0 + dy, y1 + dy), target);
  }
  return dst;
}

std::vector<cv::Point2f> HullCandidates(
    const std::vector<cv::Point2f>& points) {
  if (points.size() < 16) return points;
  // Extreme points in eight directions, counter-clockwise: they lie on the
  // hull in that order, so their polygon is convex and inside the hull.
  // The directions x, x + y, y, y - x and their opposites, found in one
  // pass: the first point with the largest and with the smallest value of
  // each of x, y, x + y and x - y.
  constexpr int kDirections = 8;
  double high[4], low[4];
  std::fill(high, high + 4, -std::numeric_limits<double>::infinity());
  std::fill(low, low + 4, std::numeric_limits<double>::infinity());
  cv::Point2f at_high[4], at_low[4];
  for (const cv::Point2f& p : points) {
    const double x = p.x, y = p.y;
    const double values[4] = {x, y, x + y, x - y};
    for (int i = 0; i < 4; ++i) {
      if (values[i] > high[i]) {
        high[i] = values[i];
        at_high[i] = p;
      }
      if (values[i] < low[i]) {
        low[i] = values[i];
        at_low[i] = p;
      }
    }
  }
  // Counter-clockwise: x, x + y, y, y - x, -x, -x - y, -y, x - y.
  const cv::Point2d extreme[kDirections] = {at_high[0], at_high[2], at_high[1],
                                            at_low[3],  at_low[0],  at_low[2],
                                            at_low[1],  at_high[3]};
  // Edges as (a, inward unit normal): p is inside an edge when
  // normal . (p - a) exceeds the margin.
  struct Edge {
    cv::Point2d a, normal;
  };
  std::vector<Edge> edges;
  for (int k = 0; k < kDirections; ++k) {
    const cv::Point2d a = extreme[k], b = extreme[(k + 1) % kDirections];
    const cv::Point2d d = b - a;
    const double length = std::hypot(d.x, d.y);
    if (length == 0) continue;
    edges.push_back({a, cv::Point2d(-d.y, d.x) / length});
  }
  if (edges.size() < 3) return points;
  // Well above the rounding of float coordinates in metres, far below any
  // distance that matters.
  constexpr double kMargin = 1e-6;
  std::vector<cv::Point2f> kept;
  for (const cv::Point2f& p : points) {
    bool inside = true;
    for (const Edge& e : edges) {
      if (e.normal.dot(cv::Point2d(p) - e.a) <= kMargin) {
        inside = false;
        break;
      }
    }
    if (!inside) kept.push_back(p);
  }
  return kept;
}

}  // namespace internal

SegmentationMethod ParseSegmentationMethod(const std::string& name) {
  if (name == "paper") return SegmentationMethod::kPaper;
  if (name == "organized") return SegmentationMethod::kOrganized;
  if (name == "split") return SegmentationMethod::kSplit;
  if (name == "objects") return SegmentationMethod::kObjects;
  throw Error("unknown segmentation method '" + name +
              "' (valid: paper, organized, split, objects)");
}

const char* SegmentationMethodName(SegmentationMethod method) {
  switch (method) {
    case SegmentationMethod::kPaper:
      return "paper";
    case SegmentationMethod::kOrganized:
      return "organized";
    case SegmentationMethod::kSplit:
      return "split";
    case SegmentationMethod::kObjects:
      return "objects";
  }
  return "?";
}

void SegmentationOptions::Check() const {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw Error(std::string("segmentation option ") + what);
  };
  const std::pair<const char*, double> reals[] = {
      {"min_depth_m", min_depth_m},
      {"max_depth_m", max_depth_m},
      {"plane_threshold_m", plane_threshold_m},
      {"plane_min_inlier_ratio", plane_min_inlier_ratio},
      {"plane_min_area_m2", plane_min_area_m2},
      {"min_height_m", min_height_m},
      {"min_height_slope_per_m", min_height_slope_per_m},
      {"max_height_m", max_height_m},
      {"hull_margin_m", hull_margin_m},
      {"support_join_gap_m", support_join_gap_m},
      {"support_rim_band_m", support_rim_band_m},
      {"support_min_inside_share", support_min_inside_share},
      {"support_max_gap_m", support_max_gap_m},
      {"support_floating_rim_m", support_floating_rim_m},
      {"voxel_size_m", voxel_size_m},
      {"cluster_tolerance_m", cluster_tolerance_m},
      {"neighbor_distance_m", neighbor_distance_m},
      {"neighbor_distance_slope_per_m", neighbor_distance_slope_per_m},
      {"normal_radius_m", normal_radius_m},
      {"crease_angle_deg", crease_angle_deg},
      {"min_piece_area_m2", min_piece_area_m2},
      {"objects_color_crease_angle_deg", objects_color_crease_angle_deg},
      {"objects_color_cut_delta", objects_color_cut_delta},
      {"objects_footprint_overlap", objects_footprint_overlap},
      {"objects_ambiguous_overlap", objects_ambiguous_overlap},
      {"objects_color_similarity", objects_color_similarity},
      {"objects_attachment_ratio", objects_attachment_ratio},
      {"objects_stack_tolerance_m", objects_stack_tolerance_m},
      {"objects_height_tolerance_m", objects_height_tolerance_m},
      {"objects_max_gap_m", objects_max_gap_m},
      {"objects_min_gap_cover", objects_min_gap_cover},
      {"objects_rim_residual", objects_rim_residual},
      {"objects_flush_min_share", objects_flush_min_share},
      {"mask_growth_factor", mask_growth_factor},
      {"occlusion_tolerance_m", occlusion_tolerance_m}};
  for (const auto& [name, value] : reals)
    if (!std::isfinite(value))
      throw Error(std::string("segmentation option ") + name +
                  " must be a finite number");
  require(min_depth_m >= 0 && max_depth_m > min_depth_m,
          "max_depth_m must exceed min_depth_m >= 0");
  require(plane_threshold_m > 0, "plane_threshold_m must be positive");
  require(max_height_m > min_height_m, "max_height_m must exceed min_height_m");
  require(cluster_tolerance_m > 0, "cluster_tolerance_m must be positive");
  require(neighbor_distance_m > 0, "neighbor_distance_m must be positive");
  require(normal_radius_m > 0, "normal_radius_m must be positive");
  const std::string option = "segmentation option ";
  RequireInRange(option + "crease_angle_deg", crease_angle_deg, 0.0, 180.0,
                 Ends::kOpen);
  require(objects_color_crease_angle_deg >= 0 &&
              objects_color_crease_angle_deg <= crease_angle_deg,
          "objects_color_crease_angle_deg must be in [0, crease_angle_deg]");
  require(
      objects_ambiguous_overlap >= 0 &&
          objects_ambiguous_overlap <= objects_footprint_overlap,
      "objects_ambiguous_overlap must be in [0, objects_footprint_overlap]");
  RequireInRange(option + "objects_flush_min_share", objects_flush_min_share,
                 0.0, 0.5, Ends::kOpenLow);
  // Every closed range with constant bounds (the checks above are open or
  // relative ones): fractions, and the bounds that keep the work finite:
  // grids PCL and the rasters can index, searches that end (docs/limits.md).
  struct Range {
    const char* name;
    double value, lo, hi;
  };
  const Range ranges[] = {
      {"max_depth_m", max_depth_m, 0, 100},
      {"plane_threshold_m", plane_threshold_m, 0, 0.5},
      {"plane_max_iterations", double(plane_max_iterations), 1, 1e6},
      {"plane_min_area_m2", plane_min_area_m2, 0, 100},
      {"min_height_m", min_height_m, -0.5, 1},
      {"min_height_slope_per_m", min_height_slope_per_m, 0, 1},
      {"max_height_m", max_height_m, -0.5, 10},
      {"hull_margin_m", hull_margin_m, 0, 1},
      {"support_join_gap_m", support_join_gap_m, 0, 2},
      {"support_rim_band_m", support_rim_band_m, 0, 1},
      {"support_min_inside_share", support_min_inside_share, 0, 1},
      {"support_max_gap_m", support_max_gap_m, 0, 2},
      {"support_floating_rim_m", support_floating_rim_m, 0, 5},
      {"voxel_size_m", voxel_size_m, 0.003, 0.5},
      {"cluster_tolerance_m", cluster_tolerance_m, 0, 1},
      {"min_cluster_voxels", double(min_cluster_voxels), 1, 1e7},
      {"min_cluster_pixels", double(min_cluster_pixels), 1, 1e8},
      {"plane_subsample_step", double(plane_subsample_step), 1, 64},
      {"neighbor_distance_m", neighbor_distance_m, 0, 1},
      {"neighbor_distance_slope_per_m", neighbor_distance_slope_per_m, 0, 1},
      {"normal_radius_m", normal_radius_m, 0, 0.5},
      {"min_piece_area_m2", min_piece_area_m2, 0, 10},
      {"mask_growth_factor", mask_growth_factor, 0, 10},
      {"occlusion_tolerance_m", occlusion_tolerance_m, 0, 10},
      {"plane_min_inlier_ratio", plane_min_inlier_ratio, 0, 1},
      {"objects_color_cut_delta", objects_color_cut_delta, 0, 200},
      {"objects_footprint_overlap", objects_footprint_overlap, 0, 1},
      {"objects_color_similarity", objects_color_similarity, 0, 1},
      {"objects_attachment_ratio", objects_attachment_ratio, 0, 1},
      {"objects_stack_tolerance_m", objects_stack_tolerance_m, 0, 0.2},
      {"objects_height_tolerance_m", objects_height_tolerance_m, 0, 0.2},
      {"objects_max_gap_m", objects_max_gap_m, 0, 2},
      {"objects_min_gap_cover", objects_min_gap_cover, 0, 1},
      {"objects_rim_residual", objects_rim_residual, 0, 0.5},
  };
  for (const Range& r : ranges)
    RequireInRange(option + r.name, r.value, r.lo, r.hi);
}

Segmenter::Segmenter(const SegmentationOptions& options) : options_(options) {
  options_.Check();
}

SegmentationResult Segmenter::Segment(const Frame& frame) const {
  const std::string where = frame.source.empty() ? "frame" : frame.source;
  if (!frame.HasDepth()) throw Error(where + ": no depth image to segment");
  const auto start = std::chrono::steady_clock::now();

  Workspace ws;
  ws.points = frame.DepthPoints();
  int valid = 0;
  cv::Vec3f* all_points = ws.points.ptr<cv::Vec3f>();
  const size_t num_points = ws.points.total();
  for (size_t i = 0; i < num_points; ++i) {
    cv::Vec3f& p = all_points[i];
    if (!Finite(p)) continue;
    if (p[2] < options_.min_depth_m || p[2] > options_.max_depth_m) {
      p = cv::Vec3f::all(std::numeric_limits<float>::quiet_NaN());
      continue;
    }
    ++valid;
  }
  if (valid == 0) {
    throw Error(where + ": no valid depth between " +
                std::to_string(options_.min_depth_m) + " and " +
                std::to_string(options_.max_depth_m) + " m");
  }

  // Support plane.
  std::vector<Eigen::Vector3f> sample;
  const bool paper = options_.method == SegmentationMethod::kPaper;
  const int step = paper ? 1 : options_.plane_subsample_step;
  for (int v = 0; v < ws.points.rows; v += step)
    for (int u = 0; u < ws.points.cols; u += step)
      if (Finite(ws.points.at<cv::Vec3f>(v, u)))
        sample.push_back(At(ws.points, u, v));
  if (paper) sample = internal::Downsample(sample, options_.voxel_size_m);
  std::optional<Eigen::Vector4d> plane;
  if (auto fit = internal::FitPlane(sample, options_.plane_threshold_m,
                                    options_.plane_max_iterations)) {
    if (fit->inliers >= options_.plane_min_inlier_ratio * sample.size() &&
        fit->inliers >= 50) {
      plane = fit->plane;
    }
  }
  MarkForeground(options_, frame.depth_camera, plane, ws);
  ws.foreground_box = cv::boundingRect(ws.foreground);

  cv::Mat raw;
  std::vector<double> spacing;
  int num = 0;
  if (paper) {
    std::vector<Eigen::Vector3f> fg_points;
    std::vector<int> fg_pixels;
    for (int v = 0; v < ws.points.rows; ++v)
      for (int u = 0; u < ws.points.cols; ++u)
        if (ws.foreground.at<uint8_t>(v, u)) {
          fg_points.push_back(At(ws.points, u, v));
          fg_pixels.push_back(v * ws.points.cols + u);
        }
    const internal::VoxelClusters clusters =
        internal::ClusterVoxels(fg_points, options_);
    raw = cv::Mat(ws.points.size(), CV_32SC1, cv::Scalar(-1));
    for (size_t i = 0; i < fg_pixels.size(); ++i) {
      raw.at<int>(fg_pixels[i] / ws.points.cols,
                  fg_pixels[i] % ws.points.cols) = clusters.point_cluster[i];
    }
    // Clusters are already size-filtered in voxels; keep them all, ordered by
    // pixel count.
    std::vector<double> voxel_spacing(clusters.cluster_voxels.size());
    for (size_t c = 0; c < clusters.cluster_voxels.size(); ++c)
      voxel_spacing[c] =
          internal::MeanNearestNeighborDistance(clusters.cluster_voxels[c]);
    DropRimPieces(options_, ws, raw);
    DropFloatingPieces(options_, plane, frame.depth_camera, ws, raw);
    ForgetRimPieces(raw);
    cv::Mat before = raw.clone();
    num = RelabelBySize(raw, 1);
    spacing.assign(num, 0.0);
    for (int v = 0; v < raw.rows; ++v)
      for (int u = 0; u < raw.cols; ++u)
        if (raw.at<int>(v, u) >= 0)
          spacing[raw.at<int>(v, u)] = voxel_spacing[before.at<int>(v, u)];
  } else {
    const bool objects = options_.method == SegmentationMethod::kObjects;
    cv::Mat blocked;
    cv::Mat colors;
    if (objects) colors = DepthGridColors(frame, ws.points);
    if (options_.method == SegmentationMethod::kSplit)
      blocked = ConcaveCreases(options_, ws, frame.depth_camera.fx);
    cv::Mat chroma;
    if (objects && options_.objects_color_cut_delta > 0) {
      // The cuts read the chroma of foreground pixels and of pixels up to
      // four beyond them (ConnectedComponents3d).
      constexpr int kChromaMargin = 4;
      const cv::Rect& box = ws.foreground_box;
      chroma =
          Chroma(colors, cv::Rect(box.x - kChromaMargin, box.y - kChromaMargin,
                                  box.width + 2 * kChromaMargin,
                                  box.height + 2 * kChromaMargin) &
                             cv::Rect(cv::Point(), colors.size()));
    }
    cv::Mat normals;
    if (objects)
      blocked =
          ConcaveCreases(options_, ws, frame.depth_camera.fx, chroma, &normals);
    // Flat joints are cut by colour only when asked for (angle 0): on
    // printed boxes every colour edge would cut.
    raw = ConnectedComponents3d(
        options_, ws, blocked,
        options_.objects_color_crease_angle_deg == 0 ? chroma : cv::Mat());
    if (!blocked.empty()) {
      // Tiny pieces between creases are not objects: drop them before
      // growing so that they join their neighbours.
      RelabelBySize(raw, std::max(1, options_.min_cluster_pixels / 4));
      GrowIntoBlocked(options_, ws, raw);
      MergeSmallPieces(options_, ws, frame.depth_camera.fx, raw);
    }
    if (objects) {
      const int pieces = RelabelBySize(raw, 1);
      internal::MergeObjectPieces(options_, ws.points, colors, normals, plane,
                                  raw, pieces);
    }
    // Small pieces go first so that the rim test sees whole candidates.
    RelabelBySize(raw, options_.min_cluster_pixels);
    DropRimPieces(options_, ws, raw);
    DropFloatingPieces(options_, plane, frame.depth_camera, ws, raw);
    ForgetRimPieces(raw);
    num = RelabelBySize(raw, 1);
    // Only the projection into a separate colour camera needs the spacing.
    if (!frame.IsRegistered())
      spacing = MeanNeighborSpacing(raw, ws.points, num);
  }

  SegmentationResult result;
  result.labels = raw + 1;  // -1 (none) becomes 0.
  result.labels.convertTo(result.labels, CV_32SC1);
  if (plane) {
    const Eigen::Matrix3d R = frame.color_from_depth.rotation();
    const Eigen::Vector3d n = R * plane->head<3>();
    const double d = (*plane)[3] - n.dot(frame.color_from_depth.translation());
    result.plane = Eigen::Vector4d(n.x(), n.y(), n.z(), d);
    for (const cv::Point2f& corner : ws.polygon)
      result.support_polygon.push_back(frame.color_from_depth *
                                       ws.OnPlane(corner));
  }
  const auto segmented = std::chrono::steady_clock::now();
  result.time_ms =
      std::chrono::duration<double, std::milli>(segmented - start).count();

  // Masks in the colour image.
  cv::Mat color_labels, color_depth;
  cv::Mat no_depth;
  if (frame.IsRegistered()) {
    color_labels = raw;
    color_depth = frame.DepthMetres();
    no_depth = color_depth == 0.f;
  } else {
    ProjectLabels(frame, ws.points, raw, spacing, options_, color_labels,
                  color_depth);
  }
  result.candidates.resize(num);
  for (int i = 0; i < num; ++i) result.candidates[i].id = i;
  for (int v = 0; v < raw.rows; ++v) {
    for (int u = 0; u < raw.cols; ++u) {
      const int label = raw.at<int>(v, u);
      if (label < 0) continue;
      const cv::Vec3f& q = ws.points.at<cv::Vec3f>(v, u);
      const Eigen::Vector3d pc =
          frame.color_from_depth * Eigen::Vector3d(q[0], q[1], q[2]);
      result.candidates[label].points.push_back(pc.cast<float>());
    }
  }
  // Each candidate's box in the colour labels: its mask is made in a window
  // around it, not over the whole image. The 5 x 5 closing below reaches 2
  // pixels beyond the mask and looks 2 further, so a margin of 6 gives the
  // same mask as the whole image would.
  std::vector<cv::Rect> boxes(num);
  for (int v = 0; v < color_labels.rows; ++v) {
    const int* row = color_labels.ptr<int>(v);
    for (int u = 0; u < color_labels.cols; ++u)
      if (row[u] >= 0 && row[u] < num) boxes[row[u]] |= cv::Rect(u, v, 1, 1);
  }
  constexpr int kMaskMargin = 6;
  const cv::Rect image(0, 0, color_labels.cols, color_labels.rows);
  for (int i = 0; i < num; ++i) {
    Candidate& c = result.candidates[i];
    const cv::Rect window =
        boxes[i].area() > 0
            ? cv::Rect(boxes[i].x - kMaskMargin, boxes[i].y - kMaskMargin,
                       boxes[i].width + 2 * kMaskMargin,
                       boxes[i].height + 2 * kMaskMargin) &
                  image
            : cv::Rect();
    cv::Mat mask = (color_labels(window) == i);
    if (frame.IsRegistered() && window.area() > 0) {
      // Sensors drop depth at object edges; pixels without depth that the
      // closed mask covers belong to the object, as no other point can claim
      // them.
      cv::Mat closed;
      cv::morphologyEx(
          mask, closed, cv::MORPH_CLOSE,
          cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
      mask |= closed & no_depth(window);
    }
    c.camera = frame.color_camera;
    const cv::Rect inner =
        window.area() > 0 ? cv::boundingRect(mask) : cv::Rect();
    c.bbox = inner.area() > 0 ? inner + window.tl() : cv::Rect();
    if (c.bbox.area() > 0) {
      c.mask = mask(inner).clone();
      c.crop = frame.color(c.bbox).clone();
      c.crop_depth = cv::Mat::zeros(c.bbox.size(), CV_32FC1);
      color_depth(c.bbox).copyTo(c.crop_depth, c.mask);
    }
    c.point_colors.reserve(c.points.size());
    for (const auto& p : c.points) {
      const Eigen::Vector2d uv = frame.color_camera.Project(p.cast<double>());
      if (frame.color_camera.Contains(uv)) {
        c.point_colors.push_back(
            frame.color.at<cv::Vec3b>(static_cast<int>(std::lround(uv.y())),
                                      static_cast<int>(std::lround(uv.x()))));
      } else {
        c.point_colors.push_back(cv::Vec3b(0, 0, 0));
      }
    }
    FillExtent(result.plane, c);
    if (frame.world_from_camera && c.centroid) {
      c.centroid_world = *frame.world_from_camera * *c.centroid;
    }
  }
  return result;
}

}  // namespace objrec
