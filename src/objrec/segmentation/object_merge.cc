// The objects method's second stage: joins the split method's pieces that
// are one physical object (docs/segmentation.md, "objects").

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

#include "objrec/segmentation/segmentation_internal.h"

namespace objrec::internal {
namespace {

constexpr int kHueBins = 12;
constexpr int kGreyBins = 3;
constexpr int kColorBins = 2 * kHueBins + kGreyBins;

// Colour bin of a BGR pixel: 12 hues x 2 saturations, plus 3 grey levels
// for unsaturated pixels. Hue and saturation change little with shading, so
// one surface seen in light and shadow mostly keeps its bins.
int ColorBin(const cv::Vec3b& bgr) {
  const int b = bgr[0], g = bgr[1], r = bgr[2];
  const int hi = std::max({r, g, b}), lo = std::min({r, g, b});
  const int chroma = hi - lo;
  if (hi < 25 || chroma < 0.2 * hi) return 2 * kHueBins + std::min(2, hi / 86);
  double hue;
  if (hi == r)
    hue = std::fmod((g - b) / double(chroma) + 6.0, 6.0);
  else if (hi == g)
    hue = (b - r) / double(chroma) + 2.0;
  else
    hue = (r - g) / double(chroma) + 4.0;
  const int h = std::min(kHueBins - 1, static_cast<int>(hue / 6.0 * kHueBins));
  return 2 * h + (chroma >= 0.55 * hi ? 1 : 0);
}

struct Piece {
  int pixels = 0;
  int u0 = INT32_MAX, v0 = INT32_MAX, u1 = -1, v1 = -1;  // Pixel box.
  std::vector<float> heights;     // Above the plane, metres.
  std::vector<cv::Point2f> feet;  // On the plane, metres.
  std::vector<cv::Point2f> hull;  // Of the feet.
  double hull_area = 0;
  std::vector<double> histogram = std::vector<double>(kColorBins, 0.0);
  std::vector<cv::Point> boundary;      // Image pixels next to other labels.
  std::vector<Eigen::Vector3f> sample;  // Every second point, depth frame.
  float bottom = 0, top = 0;            // 10th and 95th height percentiles.

  cv::Rect Box() const {
    return pixels > 0 ? cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1) : cv::Rect();
  }
};

float Percentile(std::vector<float> values, double q) {
  if (values.empty()) return 0.f;
  const size_t k =
      std::min(values.size() - 1, static_cast<size_t>(q * (values.size() - 1)));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

// Adds the pixels of `labels` within `window` to their pieces, in raster
// order; with `wanted` (one flag per label), only those of the flagged
// labels.
void AccumulatePieces(const cv::Mat& labels, const cv::Mat& points,
                      const cv::Mat& colors, const Eigen::Vector4d& plane,
                      const cv::Rect& window, const std::vector<char>* wanted,
                      std::vector<Piece>& pieces) {
  const Eigen::Vector3d n = plane.head<3>();
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  const int last_row = labels.rows - 1, last_col = labels.cols - 1;
  for (int v = window.y; v < window.y + window.height; ++v) {
    const int* row = labels.ptr<int>(v);
    const int* above = v > 0 ? labels.ptr<int>(v - 1) : nullptr;
    const int* below = v < last_row ? labels.ptr<int>(v + 1) : nullptr;
    const cv::Vec3f* row_points = points.ptr<cv::Vec3f>(v);
    const cv::Vec3b* row_colors = colors.ptr<cv::Vec3b>(v);
    for (int u = window.x; u < window.x + window.width; ++u) {
      const int label = row[u];
      if (label < 0 || (wanted && !(*wanted)[label])) continue;
      Piece& piece = pieces[label];
      const cv::Vec3f& q = row_points[u];
      piece.pixels++;
      piece.u0 = std::min(piece.u0, u);
      piece.u1 = std::max(piece.u1, u);
      piece.v0 = std::min(piece.v0, v);
      piece.v1 = v;
      // Every second pixel is plenty for percentiles and hulls.
      if (((u ^ v) & 1) == 0) {
        const Eigen::Vector3d p(q[0], q[1], q[2]);
        piece.heights.push_back(static_cast<float>(n.dot(p) + plane[3]));
        piece.sample.emplace_back(q[0], q[1], q[2]);
        piece.feet.emplace_back(e1.dot(p), e2.dot(p));
      }
      piece.histogram[ColorBin(row_colors[u])] += 1.0;
      // A boundary pixel: the image border or another label beside it.
      const bool edge = u == 0 || u == last_col || !above || !below ||
                        row[u - 1] != label || row[u + 1] != label ||
                        above[u] != label || below[u] != label;
      if (edge) piece.boundary.emplace_back(u, v);
    }
  }
}

// Turns a piece's sums into its statistics.
void FinishPiece(Piece& piece) {
  if (piece.pixels == 0) return;
  for (double& h : piece.histogram) h /= piece.pixels;
  if (piece.feet.size() >= 3) {
    cv::convexHull(HullCandidates(piece.feet), piece.hull);
    piece.hull_area = cv::contourArea(piece.hull);
  }
  piece.bottom = Percentile(piece.heights, 0.10);
  piece.top = Percentile(piece.heights, 0.95);
}

// Per-label statistics of the labels 0..num-1.
std::vector<Piece> PieceStats(const cv::Mat& labels, const cv::Mat& points,
                              const cv::Mat& colors,
                              const Eigen::Vector4d& plane, int num) {
  std::vector<Piece> pieces(num);
  AccumulatePieces(labels, points, colors, plane,
                   cv::Rect(0, 0, labels.cols, labels.rows), nullptr, pieces);
  for (Piece& piece : pieces) FinishPiece(piece);
  return pieces;
}

// The statistics of `labels` after ApplyGroups gave the old label i the new
// label new_label[i] (-1 for a label without pixels): a piece that was not
// joined to another keeps its statistics, as its pixels and their order
// did not change (nor its boundary: its neighbours still have other
// labels); the joined ones are counted again within their box. The same
// values as PieceStats, at a fraction of the cost.
std::vector<Piece> RegroupedPieceStats(std::vector<Piece>&& old_pieces,
                                       const std::vector<int>& new_label,
                                       const cv::Mat& labels,
                                       const cv::Mat& points,
                                       const cv::Mat& colors,
                                       const Eigen::Vector4d& plane, int num) {
  std::vector<int> members(num, 0);
  for (int label : new_label)
    if (label >= 0) ++members[label];
  std::vector<Piece> pieces(num);
  std::vector<char> recount(num, 0);
  cv::Rect window;
  for (size_t i = 0; i < old_pieces.size(); ++i) {
    const int label = new_label[i];
    if (label < 0) continue;
    if (members[label] == 1) {
      pieces[label] = std::move(old_pieces[i]);
    } else {
      recount[label] = 1;
      window |= old_pieces[i].Box();
    }
  }
  if (window.area() > 0) {
    AccumulatePieces(labels, points, colors, plane, window, &recount, pieces);
    for (int i = 0; i < num; ++i)
      if (recount[i]) FinishPiece(pieces[i]);
  }
  return pieces;
}

// Share of `points` within `distance_m` of `plane`.
double ShareNear(const std::vector<Eigen::Vector3f>& points,
                 const Eigen::Vector4d& plane, double distance_m) {
  if (points.empty()) return 0.0;
  int near = 0;
  for (const Eigen::Vector3f& p : points)
    near +=
        std::abs(plane.head<3>().dot(p.cast<double>()) + plane[3]) < distance_m;
  return double(near) / points.size();
}

// Whether the dominant plane of each piece holds a good share of the other:
// two pieces of one face, or of one box's faces.
bool OnePlane(const Piece& a, const Piece& b) {
  const auto fit_a = FitPlane(a.sample, 0.005, 100);
  const auto fit_b = FitPlane(b.sample, 0.005, 100);
  if (!fit_a || !fit_b) return false;
  return ShareNear(b.sample, fit_a->plane, 0.01) >= 0.3 &&
         ShareNear(a.sample, fit_b->plane, 0.01) >= 0.3;
}

double ColorSimilarity(const Piece& a, const Piece& b) {
  double sum = 0;
  for (int i = 0; i < kColorBins; ++i)
    sum += std::min(a.histogram[i], b.histogram[i]);
  return sum;
}

// Share of the smaller footprint that the two footprints have in common,
// counted on a 2 mm raster of the plane: cv::intersectConvexConvex returns
// the whole of one hull for hulls that touch along an edge (two boxes side
// by side) or have repeated corners.
double FootprintOverlap(const Piece& a, const Piece& b) {
  if (a.hull.size() < 3 || b.hull.size() < 3) return 0.0;
  constexpr float kCell = 0.002f;
  const cv::Rect2f box = cv::boundingRect(a.hull) & cv::boundingRect(b.hull);
  if (box.width <= 0 || box.height <= 0) return 0.0;
  const cv::Rect2f all = cv::boundingRect(a.hull) | cv::boundingRect(b.hull);
  const cv::Size size(static_cast<int>(all.width / kCell) + 2,
                      static_cast<int>(all.height / kCell) + 2);
  const auto raster = [&](const std::vector<cv::Point2f>& hull) {
    std::vector<cv::Point> cells;
    for (const auto& p : hull)
      cells.emplace_back(cvRound((p.x - all.x) / kCell),
                         cvRound((p.y - all.y) / kCell));
    cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
    cv::fillConvexPoly(mask, cells, cv::Scalar(1));
    return mask;
  };
  const cv::Mat ma = raster(a.hull), mb = raster(b.hull);
  const int smaller = std::min(cv::countNonZero(ma), cv::countNonZero(mb));
  return smaller > 0 ? double(cv::countNonZero(ma & mb)) / smaller : 0.0;
}

// Whether pieces a and b are the inside and outside of one open container
// that leave no 3-D contact (a thin or far rim): their rim points (within
// kRimBand of each piece's top, at least kRimMinPoints each) lie on one
// circle on the plane, within `max_residual` times its radius (RMS), each
// piece's rim covers at least kRimMinArcBins of the circle's kSectors
// sectors and both together kRimMinBins, and kRimMinInside of the feet of
// both lie inside it (at most kRimBand beyond its radius). Open rims only:
// a box's or can's top face fills its outline and fits no circle, two
// objects' rims fit no one circle.
bool OneRim(const Piece& a, const Piece& b, double max_residual) {
  constexpr double kRimBand = 0.01;
  constexpr int kSectors = 36;
  constexpr int kRimMinArcBins = 6;
  constexpr int kRimMinBins = 24;
  constexpr double kRimMinInside = 0.95;
  constexpr size_t kRimMinPoints = 10;
  const auto rim = [&](const Piece& piece) {
    std::vector<cv::Point2f> points;
    for (size_t k = 0; k < piece.heights.size(); ++k)
      if (piece.heights[k] >= piece.top - kRimBand)
        points.push_back(piece.feet[k]);
    return points;
  };
  const std::vector<cv::Point2f> rim_a = rim(a), rim_b = rim(b);
  if (rim_a.size() < kRimMinPoints || rim_b.size() < kRimMinPoints)
    return false;
  // Algebraic circle fit: x^2 + y^2 + d x + e y + f = 0 in least squares.
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const auto* points : {&rim_a, &rim_b})
    for (const cv::Point2f& p : *points) {
      const Eigen::Vector3d row(p.x, p.y, 1.0);
      normal += row * row.transpose();
      rhs -= row * (double(p.x) * p.x + double(p.y) * p.y);
    }
  const Eigen::Vector3d x = normal.ldlt().solve(rhs);
  const Eigen::Vector2d centre(-x[0] / 2, -x[1] / 2);
  const double radius_squared = centre.squaredNorm() - x[2];
  if (!(radius_squared > 0) || !std::isfinite(radius_squared)) return false;
  const double radius = std::sqrt(radius_squared);
  const auto distance = [&](const cv::Point2f& p) {
    return (Eigen::Vector2d(p.x, p.y) - centre).norm();
  };
  double sum = 0;
  for (const auto* points : {&rim_a, &rim_b})
    for (const cv::Point2f& p : *points) {
      const double d = distance(p) - radius;
      sum += d * d;
    }
  if (std::sqrt(sum / (rim_a.size() + rim_b.size())) > max_residual * radius)
    return false;
  // The sectors of the circle that each rim covers.
  const auto sectors = [&](const std::vector<cv::Point2f>& points) {
    std::vector<char> covered(kSectors, 0);
    for (const cv::Point2f& p : points) {
      const double angle = std::atan2(p.y - centre.y(), p.x - centre.x());
      const int sector =
          static_cast<int>((angle + M_PI) / (2 * M_PI) * kSectors);
      covered[std::clamp(sector, 0, kSectors - 1)] = 1;
    }
    return covered;
  };
  const std::vector<char> sectors_a = sectors(rim_a),
                          sectors_b = sectors(rim_b);
  int arc_a = 0, arc_b = 0, both = 0;
  for (int k = 0; k < kSectors; ++k) {
    arc_a += sectors_a[k];
    arc_b += sectors_b[k];
    both += sectors_a[k] || sectors_b[k];
  }
  if (arc_a < kRimMinArcBins || arc_b < kRimMinArcBins || both < kRimMinBins)
    return false;
  size_t inside = 0;
  for (const auto* piece : {&a, &b})
    for (const cv::Point2f& p : piece->feet)
      inside += distance(p) <= radius + kRimBand;
  return inside >= kRimMinInside * (a.feet.size() + b.feet.size());
}

// Whether the pixel boxes of a and b are at most `margin` pixels apart.
bool BoxesMeet(const Piece& a, const Piece& b, int margin) {
  const cv::Rect grown =
      a.Box() - cv::Point(margin, margin) + cv::Size(2 * margin, 2 * margin);
  return (grown & b.Box()).area() > 0;
}

bool OnTopOf(const Piece& upper, const Piece& lower, double tolerance_m) {
  return upper.bottom >= lower.top - tolerance_m;
}

// Relabels `labels` by the roots of `sets`, compacted to 0..n-1; returns n.
// (New labels in the order of their first pixel.) With `new_label`, also
// gives each old label its new one (-1 for labels without pixels).
int ApplyGroups(DisjointSets& sets, cv::Mat& labels,
                std::vector<int>* new_label = nullptr) {
  std::vector<int> compact(sets.size(), -1);
  int count = 0;
  for (int v = 0; v < labels.rows; ++v) {
    int* row = labels.ptr<int>(v);
    for (int u = 0; u < labels.cols; ++u) {
      if (row[u] < 0) continue;
      int& entry = compact[sets.Find(row[u])];
      if (entry < 0) entry = count++;
      row[u] = entry;
    }
  }
  if (new_label) {
    new_label->resize(sets.size());
    for (int i = 0; i < sets.size(); ++i)
      (*new_label)[i] = compact[sets.Find(i)];
  }
  return count;
}

// Pixels of contact between the labels 0..num-1 in 3-D (neighbours closer
// than the join distance), per pair (a < b), in increasing pair order.
std::vector<std::pair<std::pair<int, int>, int>> Contacts(
    const SegmentationOptions& options, const cv::Mat& labels,
    const cv::Mat& points, int num) {
  // One key a * num + b per contact pixel, counted after sorting.
  std::vector<int64_t> keys;
  const int offsets[4][2] = {{1, 0}, {0, 1}, {2, 0}, {0, 2}};
  for (int v = 0; v < labels.rows; ++v) {
    const int* row = labels.ptr<int>(v);
    const cv::Vec3f* row_points = points.ptr<cv::Vec3f>(v);
    for (int u = 0; u < labels.cols; ++u) {
      const int a = row[u];
      if (a < 0) continue;
      const cv::Vec3f& p = row_points[u];
      const double limit =
          2.0 * (options.neighbor_distance_m +
                 options.neighbor_distance_slope_per_m * p[2] * p[2]);
      for (const auto& o : offsets) {
        const int un = u + o[0], vn = v + o[1];
        if (un >= labels.cols || vn >= labels.rows) continue;
        const int b = labels.at<int>(vn, un);
        if (b < 0 || b == a) continue;
        if (cv::norm(points.at<cv::Vec3f>(vn, un) - p) >= limit) continue;
        keys.push_back(int64_t{std::min(a, b)} * num + std::max(a, b));
      }
    }
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::pair<std::pair<int, int>, int>> contacts;
  for (size_t i = 0; i < keys.size();) {
    size_t j = i;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    contacts.push_back(
        {{static_cast<int>(keys[i] / num), static_cast<int>(keys[i] % num)},
         static_cast<int>(j - i)});
    i = j;
  }
  return contacts;
}

// Whether the image gap between pieces a and b is covered by nearer
// surfaces of other candidates (an occluder), looked at along the segment
// between their closest boundary pixels.
bool GapCoveredByOccluder(const SegmentationOptions& options,
                          const cv::Mat& labels, const cv::Mat& points,
                          const Piece& a, const Piece& b, int label_a,
                          int label_b) {
  if (a.boundary.empty() || b.boundary.empty()) return false;
  const size_t step_a = std::max<size_t>(1, a.boundary.size() / 300);
  const size_t step_b = std::max<size_t>(1, b.boundary.size() / 300);
  double best = 1e30;
  cv::Point pa, pb;
  for (size_t i = 0; i < a.boundary.size(); i += step_a)
    for (size_t j = 0; j < b.boundary.size(); j += step_b) {
      const cv::Point d = a.boundary[i] - b.boundary[j];
      const double dist = d.dot(d);
      if (dist < best) {
        best = dist;
        pa = a.boundary[i];
        pb = b.boundary[j];
      }
    }
  const cv::Vec3f qa = points.at<cv::Vec3f>(pa), qb = points.at<cv::Vec3f>(pb);
  if (cv::norm(qa - qb) > options.objects_max_gap_m) return false;
  int covered = 0, open = 0;
  cv::LineIterator line(labels, pa, pb, 8);
  for (int i = 0; i < line.count; ++i, ++line) {
    const cv::Point p = line.pos();
    const int label = labels.at<int>(p);
    if (label == label_a || label == label_b) continue;
    const cv::Vec3f& q = points.at<cv::Vec3f>(p);
    if (!std::isfinite(q[2])) continue;  // No measurement: no evidence.
    const double t = line.count > 1 ? double(i) / (line.count - 1) : 0.0;
    const double behind = (1 - t) * qa[2] + t * qb[2];
    // A nearer surface of a candidate: the occluder. The table or a surface
    // behind the pieces: a real gap.
    if (label >= 0 && q[2] < behind - 0.01)
      ++covered;
    else
      ++open;
  }
  return covered > 0 && covered >= options.objects_min_gap_cover *
                                       static_cast<double>(covered + open);
}

// The share of the lower region's pixels that must look up (within 25
// degrees of the plane normal) for a flush split of one region above the
// other.
constexpr double kFlushLowerTopShare = 0.1;

// Two colours of a flush split differ by at least this in chromaticity.
constexpr double kFlushChromaticityGap = 0.1;

// The chromaticity (r, g) = (R, G) / (R + G + B) of a BGR pixel: unchanged
// when shading scales the colour, so that one box's lit and shaded faces
// are one colour (CIELAB's a*, b* are not: they shrink in the shade).
cv::Vec2f Chromaticity(const cv::Vec3b& bgr) {
  const float sum = float(bgr[0]) + float(bgr[1]) + float(bgr[2]);
  if (sum <= 0.f) return cv::Vec2f(1.f / 3, 1.f / 3);
  return cv::Vec2f(bgr[2] / sum, bgr[1] / sum);
}

// Whether `x` lies nearer `c1` than `c0`.
bool NearerSecond(const cv::Vec2f& x, const cv::Vec2f& c0,
                  const cv::Vec2f& c1) {
  const cv::Vec2f d0 = x - c0, d1 = x - c1;
  return d1.dot(d1) < d0.dot(d0);
}

// The two centres of a two-means of the colour values, started from the
// value farthest from their mean and the value farthest from that one
// (deterministic).
void TwoMeans(const std::vector<cv::Vec2f>& values, cv::Vec2f& c0,
              cv::Vec2f& c1) {
  cv::Vec2f mean(0, 0);
  for (const cv::Vec2f& x : values) mean += x;
  mean /= static_cast<float>(values.size());
  const auto farthest = [&](const cv::Vec2f& from) {
    float best = -1;
    cv::Vec2f at = from;
    for (const cv::Vec2f& x : values) {
      const cv::Vec2f d = x - from;
      if (d.dot(d) > best) {
        best = d.dot(d);
        at = x;
      }
    }
    return at;
  };
  c0 = farthest(mean);
  c1 = farthest(c0);
  for (int iteration = 0; iteration < 10; ++iteration) {
    cv::Vec2f sum[2] = {cv::Vec2f(0, 0), cv::Vec2f(0, 0)};
    int count[2] = {0, 0};
    for (const cv::Vec2f& x : values) {
      const int k = NearerSecond(x, c0, c1) ? 1 : 0;
      sum[k] += x;
      ++count[k];
    }
    if (count[0] == 0 || count[1] == 0) break;
    c0 = sum[0] / static_cast<float>(count[0]);
    c1 = sum[1] / static_cast<float>(count[1]);
  }
}

// Splits the pieces that are two objects of different colour whose faces
// meet flush, without a crease to cut (two boxes pushed together, fronts in
// one plane): a piece whose chromaticity falls into two clusters more than
// kFlushChromaticityGap apart, each of them one connected region of at
// least objects_flush_min_share of the piece, and whose two regions stand
// as two objects do: side by side (neither on top of the other, footprints
// overlapping by less than objects_ambiguous_overlap), or one on the other
// (only one of them above the other, footprints overlapping by at least
// objects_footprint_overlap, the upper one rising objects_height_tolerance_m
// above the lower one) with the lower one showing its top
// (kFlushLowerTopShare of its pixels look up). The print on one box fails the
// test: its regions are not one region each, the print's footprint lies within
// the box's, or a lower colour band has no face looking up. Returns the new
// number of pieces.
int SplitFlushPieces(const SegmentationOptions& options, const cv::Mat& points,
                     const cv::Mat& colors, const cv::Mat& normals,
                     const Eigen::Vector4d& plane, cv::Mat& labels, int num) {
  const cv::Vec3f up(static_cast<float>(plane[0]), static_cast<float>(plane[1]),
                     static_cast<float>(plane[2]));
  const float cos_up = static_cast<float>(std::cos(25.0 * M_PI / 180.0));
  std::vector<cv::Rect> boxes(num);
  for (int v = 0; v < labels.rows; ++v) {
    const int* row = labels.ptr<int>(v);
    for (int u = 0; u < labels.cols; ++u)
      if (row[u] >= 0) boxes[row[u]] |= cv::Rect(u, v, 1, 1);
  }
  const int count = num;
  for (int i = 0; i < count; ++i) {
    const cv::Rect box = boxes[i];
    std::vector<cv::Point> pixels;
    std::vector<cv::Vec2f> values;
    for (int v = box.y; v < box.y + box.height; ++v)
      for (int u = box.x; u < box.x + box.width; ++u)
        if (labels.at<int>(v, u) == i) {
          pixels.emplace_back(u, v);
          values.push_back(Chromaticity(colors.at<cv::Vec3b>(v, u)));
        }
    if (static_cast<int>(pixels.size()) < 2 * options.min_cluster_pixels)
      continue;
    // Two colours that far apart, each with at least the minimum share p,
    // give the colours a variance of at least p (1 - p) gap^2: a piece of
    // one colour is passed over without clustering.
    const double delta_sq = kFlushChromaticityGap * kFlushChromaticityGap;
    {
      cv::Vec2d sum(0, 0), sum_sq(0, 0);
      for (const cv::Vec2f& x : values) {
        sum += cv::Vec2d(x[0], x[1]);
        sum_sq += cv::Vec2d(double(x[0]) * x[0], double(x[1]) * x[1]);
      }
      const double n = static_cast<double>(values.size());
      const double variance = (sum_sq[0] + sum_sq[1]) / n -
                              (sum[0] * sum[0] + sum[1] * sum[1]) / (n * n);
      const double share = options.objects_flush_min_share;
      if (variance < share * (1 - share) * delta_sq) continue;
    }
    // The centres from every fourth pixel, then every pixel to its nearer.
    std::vector<cv::Vec2f> subsample;
    for (size_t k = 0; k < values.size(); k += 4)
      subsample.push_back(values[k]);
    cv::Vec2f c0, c1;
    TwoMeans(subsample, c0, c1);
    const cv::Vec2f gap = c0 - c1;
    if (gap.dot(gap) <= delta_sq) continue;
    std::vector<uint8_t> cluster(values.size());
    for (size_t k = 0; k < values.size(); ++k)
      cluster[k] = NearerSecond(values[k], c0, c1) ? 1 : 0;
    // Each colour's largest 8-connected region, in the piece's box.
    cv::Mat mask[2] = {cv::Mat::zeros(box.size(), CV_8UC1),
                       cv::Mat::zeros(box.size(), CV_8UC1)};
    int total[2] = {0, 0};
    for (size_t k = 0; k < pixels.size(); ++k) {
      mask[cluster[k]].at<uint8_t>(pixels[k] - box.tl()) = 1;
      ++total[cluster[k]];
    }
    cv::Mat regions[2];
    int largest[2] = {0, 0}, largest_size[2] = {0, 0};
    bool one_region_each = true;
    for (int c = 0; c < 2; ++c) {
      cv::Mat stats, centroids;
      const int n = cv::connectedComponentsWithStats(mask[c], regions[c], stats,
                                                     centroids, 8);
      for (int r = 1; r < n; ++r)
        if (stats.at<int>(r, cv::CC_STAT_AREA) > largest_size[c]) {
          largest_size[c] = stats.at<int>(r, cv::CC_STAT_AREA);
          largest[c] = r;
        }
      one_region_each =
          one_region_each &&
          largest_size[c] >= options.objects_flush_min_share * pixels.size() &&
          largest_size[c] >= 0.9 * total[c];
    }
    if (!one_region_each) continue;
    // The two regions as pieces of their own, to test them as objects.
    cv::Mat halves(box.size(), CV_32SC1, cv::Scalar(-1));
    for (int c = 0; c < 2; ++c) halves.setTo(c, regions[c] == largest[c]);
    std::vector<Piece> two(2);
    AccumulatePieces(halves, points(box), colors(box), plane,
                     cv::Rect(cv::Point(), box.size()), nullptr, two);
    for (Piece& piece : two) FinishPiece(piece);
    const bool first_on_top =
        OnTopOf(two[0], two[1], options.objects_stack_tolerance_m);
    const bool second_on_top =
        OnTopOf(two[1], two[0], options.objects_stack_tolerance_m);
    if (first_on_top && second_on_top) continue;  // Flat, not stacked.
    const double overlap = FootprintOverlap(two[0], two[1]);
    if (first_on_top || second_on_top) {
      // One above the other: a box on a box, or one box printed in two
      // colours, one above the other. The upper box stands within the
      // lower one's footprint, and only the lower box shows a face that
      // looks up (its top, beside the upper box); a two-colour print's
      // lower colour lies on the side faces.
      const int lower = first_on_top ? 1 : 0;
      // An object on another rises above it; a can's lid or a box's top
      // print of another colour is flat.
      if (overlap < options.objects_footprint_overlap ||
          two[1 - lower].top - two[lower].top <
              options.objects_height_tolerance_m)
        continue;
      int facing_up = 0;
      for (int v = 0; v < box.height; ++v)
        for (int u = 0; u < box.width; ++u)
          if (halves.at<int>(v, u) == lower &&
              normals.at<cv::Vec3f>(box.y + v, box.x + u).dot(up) > cos_up)
            ++facing_up;
      if (facing_up < kFlushLowerTopShare * two[lower].pixels) continue;
    } else if (overlap >= options.objects_ambiguous_overlap) {
      continue;
    }
    // Colour 1's region becomes a new piece; its stray pixels stay.
    const cv::Mat moved = regions[1] == largest[1];
    labels(box).setTo(num, moved);
    ++num;
  }
  return num;
}

}  // namespace

int MergeObjectPieces(const SegmentationOptions& options, const cv::Mat& points,
                      const cv::Mat& colors, const cv::Mat& normals,
                      const std::optional<Eigen::Vector4d>& plane,
                      cv::Mat& labels, int num) {
  // Without a support plane there are no footprints and heights to reason
  // with: the pieces stay as they are.
  if (!plane) return num;
  // 0. One piece that is two objects standing flush.
  if (options.objects_flush_split && !normals.empty() && num > 0)
    num =
        SplitFlushPieces(options, points, colors, normals, *plane, labels, num);
  if (num < 2) return num;

  // 1. Pieces of one object that touch: a container's inside and outside
  // (their footprints overlap, neither stands on the other), a small
  // same-coloured attachment such as a handle.
  std::vector<Piece> pieces = PieceStats(labels, points, colors, *plane, num);
  {
    DisjointSets sets(num);
    for (const auto& [pair, count] : Contacts(options, labels, points, num)) {
      const auto [i, j] = pair;
      const Piece& a = pieces[i];
      const Piece& b = pieces[j];
      if (count < 3) continue;
      if (OnTopOf(a, b, options.objects_stack_tolerance_m) ||
          OnTopOf(b, a, options.objects_stack_tolerance_m))
        continue;
      const double overlap = FootprintOverlap(a, b);
      const double color = ColorSimilarity(a, b);
      const bool same_color = color >= options.objects_color_similarity;
      const bool inside = overlap >= options.objects_footprint_overlap;
      // Geometry alone cannot tell a container's two surfaces from two
      // objects whose footprints overlap a little: colour decides.
      const bool ambiguous =
          overlap >= options.objects_ambiguous_overlap && same_color;
      const bool attachment =
          std::min(a.pixels, b.pixels) <=
              options.objects_attachment_ratio * std::max(a.pixels, b.pixels) &&
          same_color && overlap > 0;
      if (inside || ambiguous || attachment) sets.Union(i, j);
    }
    std::vector<int> new_label;
    num = ApplyGroups(sets, labels, &new_label);
    pieces = RegroupedPieceStats(std::move(pieces), new_label, labels, points,
                                 colors, *plane, num);
  }

  // 2. Pieces of one object that do not touch in 3-D, tops at one height:
  // a container's inside and outside whose rims form one circle, or an
  // object that a nearer one splits (similar colour or one plane, and the
  // gap between them covered by a nearer candidate).
  {
    DisjointSets sets(num);
    for (int i = 0; i < num; ++i) {
      for (int j = i + 1; j < num; ++j) {
        const Piece& a = pieces[i];
        const Piece& b = pieces[j];
        if (a.pixels == 0 || b.pixels == 0) continue;
        if (std::abs(a.top - b.top) > options.objects_height_tolerance_m)
          continue;
        // Neither may stand on the other: occluded pieces lie behind the
        // occluder, not on top of each other. A piece that shows no height
        // of its own (only a top face, its sides hidden by the occluder or
        // a lying object's thin top) tells nothing about what it stands
        // on: its bottom is out of view.
        const double tolerance = options.objects_stack_tolerance_m;
        const auto stands_on = [&](const Piece& upper, const Piece& lower) {
          return OnTopOf(upper, lower, tolerance) &&
                 upper.top - upper.bottom >= tolerance;
        };
        if (stands_on(a, b) || stands_on(b, a)) continue;
        // A container's inside and outside that meet in the image but not
        // in 3-D.
        if (options.objects_rim_residual > 0 && BoxesMeet(a, b, 2) &&
            OneRim(a, b, options.objects_rim_residual)) {
          sets.Union(i, j);
          continue;
        }
        if (!GapCoveredByOccluder(options, labels, points, a, b, i, j))
          continue;
        // Colour first: the plane fits cost more.
        if (ColorSimilarity(a, b) < options.objects_color_similarity &&
            !OnePlane(a, b))
          continue;
        sets.Union(i, j);
      }
    }
    num = ApplyGroups(sets, labels);
  }
  return num;
}

}  // namespace objrec::internal
