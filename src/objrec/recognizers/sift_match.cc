#include "objrec/recognizers/sift_match.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <numeric>
#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/flann.hpp>
#include <opencv2/imgproc.hpp>
#include <tuple>

#include "objrec/core/blob.h"
#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/recognizers/kd_tree_internal.h"

namespace objrec {
namespace {

constexpr uint32_t kFormatVersion = 2;
constexpr int kLogEveryViews = 100;
// PnP and homographies need at least 4 correspondences.
constexpr int kMinimalSample = 4;

struct Features {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;  // CV_32F, one row per keypoint.
};

Features Extract(const Candidate& candidate, const SiftMatchOptions& options) {
  Features features;
  if (candidate.crop.empty()) return features;
  cv::Mat grey;
  cv::cvtColor(candidate.crop, grey, cv::COLOR_BGR2GRAY);
  cv::Mat mask;
  if (!candidate.mask.empty() && options.mask_erosion_px > 0) {
    const int size = 2 * options.mask_erosion_px + 1;
    // Pixels outside the crop count as object here: a mask that fills the
    // crop (a whole-image view) keeps its border.
    cv::erode(candidate.mask, mask,
              cv::getStructuringElement(cv::MORPH_RECT, {size, size}));
  } else {
    mask = candidate.mask;
  }
  auto sift =
      cv::SIFT::create(options.max_features, 3, options.contrast_threshold,
                       options.edge_threshold, 1.6);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  sift->detectAndCompute(grey, mask, keypoints, descriptors);
  // SIFT gathers keypoints from its worker threads in no fixed order; sort
  // them so that matching and RANSAC see the same sequence every time.
  std::vector<int> order(keypoints.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int i, int j) {
    const cv::KeyPoint &a = keypoints[i], &b = keypoints[j];
    return std::tie(a.pt.y, a.pt.x, a.size, a.angle, a.response, a.octave) <
           std::tie(b.pt.y, b.pt.x, b.size, b.angle, b.response, b.octave);
  });
  features.descriptors.create(static_cast<int>(order.size()), descriptors.cols,
                              CV_32F);
  for (size_t k = 0; k < order.size(); ++k) {
    features.keypoints.push_back(keypoints[order[k]]);
    descriptors.row(order[k]).copyTo(
        features.descriptors.row(static_cast<int>(k)));
  }
  return features;
}

cv::Mat DistortionOf(const Camera& camera) {
  if (!camera.HasDistortion()) return cv::Mat();
  return cv::Mat(camera.distortion, true).reshape(1, 1);
}

Eigen::Isometry3d IsometryFromRodrigues(const cv::Mat& rvec,
                                        const cv::Mat& tvec) {
  cv::Mat rotation;
  cv::Rodrigues(rvec, rotation);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pose.linear()(r, c) = rotation.at<double>(r, c);
    pose.translation()(r) = tvec.at<double>(r);
  }
  return pose;
}

// Field by field, so that the blob holds no padding bytes.
void WriteOptions(const SiftMatchOptions& o, BlobWriter& w) {
  w.Write<int32_t>(o.max_features);
  w.Write(o.contrast_threshold);
  w.Write(o.edge_threshold);
  w.Write<int32_t>(o.mask_erosion_px);
  w.Write<int32_t>(o.min_keypoints);
  w.Write(o.ratio);
  w.Write<int32_t>(o.flann_trees);
  w.Write<int32_t>(o.flann_checks);
  w.Write<int32_t>(o.match_neighbors);
  w.Write(o.ransac_threshold_px);
  w.Write<int32_t>(o.ransac_iterations);
  w.Write(o.ransac_confidence);
  w.Write<int32_t>(o.min_inliers);
  w.Write<int32_t>(o.max_poses);
}

SiftMatchOptions ReadOptions(BlobReader& r) {
  SiftMatchOptions o;
  o.max_features = r.Read<int32_t>();
  o.contrast_threshold = r.Read<double>();
  o.edge_threshold = r.Read<double>();
  o.mask_erosion_px = r.Read<int32_t>();
  o.min_keypoints = r.Read<int32_t>();
  o.ratio = r.Read<double>();
  o.flann_trees = r.Read<int32_t>();
  o.flann_checks = r.Read<int32_t>();
  o.match_neighbors = r.Read<int32_t>();
  o.ransac_threshold_px = r.Read<double>();
  o.ransac_iterations = r.Read<int32_t>();
  o.ransac_confidence = r.Read<double>();
  o.min_inliers = r.Read<int32_t>();
  o.max_poses = r.Read<int32_t>();
  return o;
}

}  // namespace

// The feature database: every keypoint of every training view.
struct SiftMatchRecognizer::Database {
  cv::Mat descriptors;                    // CV_32F, one row per feature.
  std::vector<cv::Point2f> image_points;  // Full-image pixel of each feature.
  std::vector<cv::Point3f> points;        // 3-D position; NaN without depth.
  std::vector<int32_t> feature_view;      // View of each feature.
  std::vector<int32_t> view_object;       // Object of each view.
  std::vector<uint8_t> view_has_3d;       // Per view: depth and a camera.
  std::vector<int> object_features;       // Per object: its feature count.

  // Counts the features per object of `num_objects` and fixes the trees and
  // seed of the index that Index() builds. Once per database, after its
  // last feature.
  void PrepareIndex(int num_objects, int trees, uint64_t seed) {
    object_features.assign(num_objects, 0);
    for (int32_t view : feature_view) ++object_features[view_object[view]];
    index_trees = trees;
    index_seed = seed;
  }

  // The k-d trees over `descriptors` (null with fewer than 2 rows), built
  // on the first search.
  cv::flann::Index* Index() const {
    return trees.Get(descriptors, index_trees, index_seed);
  }

  // A copy of the features without the index (PrepareIndex comes next).
  // The descriptor matrix is shared, not cloned: no database writes into
  // its descriptors, AppendToDatabase replaces them by a new matrix.
  std::unique_ptr<Database> CopyFeatures() const {
    auto copy = std::make_unique<Database>();
    copy->descriptors = descriptors;
    copy->image_points = image_points;
    copy->points = points;
    copy->feature_view = feature_view;
    copy->view_object = view_object;
    copy->view_has_3d = view_has_3d;
    return copy;
  }

 private:
  int index_trees = 1;
  uint64_t index_seed = 0;
  internal::LazyKdTrees trees;
};

void SiftMatchOptions::Check() const {
  auto fail = [](const std::string& what) {
    throw Error("sift_match: " + what);
  };
  if (max_features < 0) fail("max_features must be >= 0");
  if (!(contrast_threshold > 0)) fail("contrast_threshold must be > 0");
  if (!(edge_threshold > 0)) fail("edge_threshold must be > 0");
  // A bound that keeps the erosion's structuring element small (a corrupt
  // blob's asked for 16 GB: fuzz_load_sift_match).
  RequireInRange("sift_match: mask_erosion_px", mask_erosion_px, 0, 255);
  if (min_keypoints < 1) fail("min_keypoints must be >= 1");
  RequireInRange("sift_match: ratio", ratio, 0.0, 1.0, Ends::kOpenLow);
  RequireInRange("sift_match: flann_trees", flann_trees, 1, 64);
  RequireInRange("sift_match: flann_checks", flann_checks, 1, 1000000);
  RequireInRange("sift_match: match_neighbors", match_neighbors, 2, 1000);
  if (!(ransac_threshold_px > 0)) fail("ransac_threshold_px must be > 0");
  RequireInRange("sift_match: ransac_iterations", ransac_iterations, 1, 100000);
  RequireInRange("sift_match: ransac_confidence", ransac_confidence, 0.0, 1.0,
                 Ends::kOpen);
  if (min_inliers < kMinimalSample) fail("min_inliers must be >= 4");
  if (max_poses < 0) fail("max_poses must be >= 0");
}

SiftMatchRecognizer::SiftMatchRecognizer(const SiftMatchOptions& options)
    : options_(options) {
  options_.Check();
}

SiftMatchRecognizer::~SiftMatchRecognizer() = default;

std::unique_ptr<Recognizer> SiftMatchRecognizer::Create(
    const RecognizerOptionMap& map) {
  SiftMatchOptions o;
  OptionReader reader("sift_match", map);
  reader.Read("max_features", o.max_features);
  reader.Read("contrast_threshold", o.contrast_threshold);
  reader.Read("edge_threshold", o.edge_threshold);
  reader.Read("mask_erosion_px", o.mask_erosion_px);
  reader.Read("min_keypoints", o.min_keypoints);
  reader.Read("ratio", o.ratio);
  reader.Read("flann_trees", o.flann_trees);
  reader.Read("flann_checks", o.flann_checks);
  reader.Read("match_neighbors", o.match_neighbors);
  reader.Read("ransac_threshold_px", o.ransac_threshold_px);
  reader.Read("ransac_iterations", o.ransac_iterations);
  reader.Read("ransac_confidence", o.ransac_confidence);
  reader.Read("min_inliers", o.min_inliers);
  reader.Read("max_poses", o.max_poses);
  reader.Finish();
  return std::make_unique<SiftMatchRecognizer>(o);
}

void SiftMatchRecognizer::DoTrain(const std::vector<View>& views,
                                  const TrainingContext& context) {
  CheckTrainingViews(views);
  auto db = std::make_unique<Database>();
  db->descriptors = cv::Mat(0, 128, CV_32F);
  LabelSet labels;
  AppendToDatabase(views, ExtractAll(views, context, true), *db, labels);
  db->PrepareIndex(labels.size(), options_.flann_trees, context.seed);
  labels_ = std::move(labels);
  db_ = std::move(db);
  seed_ = context.seed;
}

bool SiftMatchRecognizer::DoAdd(const std::vector<View>& views,
                                const TrainingContext& context) {
  CheckTrainingViews(views);
  std::unique_ptr<Database> db = db_->CopyFeatures();
  LabelSet labels = labels_;
  AppendToDatabase(views, ExtractAll(views, context, true), *db, labels);
  db->PrepareIndex(labels.size(), options_.flann_trees, seed_);
  labels_ = std::move(labels);
  db_ = std::move(db);
  return true;
}

std::vector<Scores> SiftMatchRecognizer::DoTrainOutOfFold(
    const std::vector<View>& views, const FoldPlan& plan,
    const TrainingContext& context) {
  std::vector<View> train_views;
  for (size_t i = 0; i < views.size(); ++i)
    if (plan.train[i]) train_views.push_back(views[i]);
  CheckTrainingViews(train_views);
  // Every view's features once, for all fold models and the final one.
  const std::vector<ViewFeatures> features = ExtractAll(views, context, false);
  auto model_of = [&](const std::vector<int>& indices, uint64_t seed,
                      LabelSet& labels) {
    std::vector<View> subset;
    std::vector<ViewFeatures> subset_features;
    for (int i : indices) {
      subset.push_back(views[i]);
      subset_features.push_back(features[i]);
    }
    auto db = std::make_unique<Database>();
    db->descriptors = cv::Mat(0, 128, CV_32F);
    AppendToDatabase(subset, subset_features, *db, labels);
    db->PrepareIndex(labels.size(), options_.flann_trees, seed);
    return db;
  };
  std::vector<int> all;
  for (int i = 0; i < static_cast<int>(views.size()); ++i)
    if (plan.train[i]) all.push_back(i);
  LabelSet final_labels;
  std::unique_ptr<Database> final_db =
      model_of(all, context.seed, final_labels);
  std::vector<Scores> scores(
      views.size(),
      Scores::CannotScore(final_labels.size(), Polarity::kSimilarity));
  context.ParallelFor(plan.num_folds, [&](int f) {
    std::vector<int> train, test;
    for (int i = 0; i < static_cast<int>(views.size()); ++i) {
      if (plan.train[i] && plan.fold[i] != f) train.push_back(i);
      if (plan.fold[i] == f) test.push_back(i);
    }
    LabelSet labels;
    const std::unique_ptr<Database> db =
        model_of(train, context.Derive(kFoldSeed, f).seed, labels);
    context.ParallelFor(static_cast<int>(test.size()), [&](int t) {
      const int i = test[t];
      scores[i] =
          MapScores(ScoreWith(*db, labels, features[i], views[i].candidate),
                    labels, final_labels);
    });
  });
  labels_ = std::move(final_labels);
  db_ = std::move(final_db);
  seed_ = context.seed;
  return scores;
}

void SiftMatchRecognizer::CheckTrainingViews(
    const std::vector<View>& views) const {
  for (const View& view : views) {
    const Candidate& c = view.candidate;
    if (c.crop.empty() || (!c.mask.empty() && c.MaskArea() == 0))
      throw Error("sift_match: training view '" + view.source +
                  "' has no object pixels");
  }
}

std::vector<SiftMatchRecognizer::ViewFeatures> SiftMatchRecognizer::ExtractAll(
    const std::vector<View>& views, const TrainingContext& context,
    bool log_progress) const {
  std::vector<ViewFeatures> features(views.size());
  std::atomic<int> done{0};
  context.ParallelFor(static_cast<int>(views.size()), [&](int v) {
    Features f = Extract(views[v].candidate, options_);
    features[v].keypoints = std::move(f.keypoints);
    features[v].descriptors = std::move(f.descriptors);
    const int n = ++done;
    if (log_progress &&
        (n % kLogEveryViews == 0 || n == static_cast<int>(views.size())))
      OBJREC_LOG_INFO("sift_match: features of {}/{} training views", n,
                      views.size());
  });
  return features;
}

void SiftMatchRecognizer::AppendToDatabase(
    const std::vector<View>& views, const std::vector<ViewFeatures>& features,
    Database& db, LabelSet& labels) const {
  std::vector<std::string> names = labels.labels();
  for (const View& view : views) names.push_back(view.label);
  LabelSet merged(names);
  for (int32_t& object : db.view_object)
    object = merged.Id(labels.Label(object));
  labels = std::move(merged);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<cv::Mat> descriptors = {db.descriptors};
  for (size_t v = 0; v < views.size(); ++v) {
    const Candidate& c = views[v].candidate;
    const bool has_3d = c.HasDepth() && c.camera.IsValid();
    const int32_t view_index = static_cast<int32_t>(db.view_object.size());
    db.view_object.push_back(labels.Id(views[v].label));
    db.view_has_3d.push_back(has_3d ? 1 : 0);
    for (const cv::KeyPoint& kp : features[v].keypoints) {
      db.image_points.emplace_back(kp.pt.x + c.bbox.x, kp.pt.y + c.bbox.y);
      cv::Point3f point(nan, nan, nan);
      if (has_3d) {
        const int u = std::clamp(static_cast<int>(std::lround(kp.pt.x)), 0,
                                 c.crop_depth.cols - 1);
        const int w = std::clamp(static_cast<int>(std::lround(kp.pt.y)), 0,
                                 c.crop_depth.rows - 1);
        const float z = c.crop_depth.at<float>(w, u);
        if (z > 0 && std::isfinite(z)) {
          const Eigen::Vector3d p =
              c.camera.Unproject(kp.pt.x + c.bbox.x, kp.pt.y + c.bbox.y, z);
          point = cv::Point3f(p.x(), p.y(), p.z());
        }
      }
      db.points.push_back(point);
      db.feature_view.push_back(view_index);
    }
    if (!features[v].descriptors.empty())
      descriptors.push_back(features[v].descriptors);
  }
  // Into a new matrix (one copy): the old one may be shared (CopyFeatures).
  if (descriptors.size() > 1) cv::vconcat(descriptors, db.descriptors);
}

int SiftMatchRecognizer::NumModelFeatures(ObjectId id) const {
  OBJREC_CHECK(
      db_ && id >= 0 && id < static_cast<int>(db_->object_features.size()),
      "object id out of range");
  return db_->object_features[id];
}

std::map<int, std::vector<std::pair<int, int>>>
SiftMatchRecognizer::MatchToViews(const Database& db,
                                  const cv::Mat& descriptors) const {
  const int k = std::min(options_.match_neighbors, db.descriptors.rows);
  cv::Mat indices, distances;
  internal::KnnSearch(db.Index(), db.descriptors, descriptors, k,
                      options_.flann_checks, indices, distances);
  // FLANN's L2 distances are squared.
  const float ratio2 = static_cast<float>(options_.ratio * options_.ratio);

  // Lowe's ratio test compares the nearest neighbour with the nearest one
  // that cannot be the same physical point: a feature of another object or
  // another feature of the same view. Features of the same object in other
  // views are the same point seen again, so they are not competitors; each
  // such view gets its own nearest feature as a match.
  std::map<int, std::vector<std::pair<int, int>>> by_view;
  for (int q = 0; q < indices.rows; ++q) {
    const int* idx = indices.ptr<int>(q);
    const float* dist = distances.ptr<float>(q);
    if (idx[0] < 0) continue;
    const int view0 = db.feature_view[idx[0]];
    const int object = db.view_object[view0];
    int competitor = k - 1;
    for (int j = 1; j < k; ++j) {
      if (idx[j] < 0) break;
      const int view = db.feature_view[idx[j]];
      if (view == view0 || db.view_object[view] != object) {
        competitor = j;
        break;
      }
    }
    const float limit = ratio2 * dist[competitor];
    std::vector<int> views_seen;
    for (int j = 0; j < competitor; ++j) {
      if (idx[j] < 0 || !(dist[j] < limit)) break;
      const int view = db.feature_view[idx[j]];
      if (std::find(views_seen.begin(), views_seen.end(), view) !=
          views_seen.end())
        continue;
      views_seen.push_back(view);
      by_view[view].emplace_back(q, idx[j]);
    }
  }
  return by_view;
}

std::optional<ObjectPose> SiftMatchRecognizer::VerifyView(
    const Database& db, int view,
    const std::vector<std::pair<int, int>>& matches,
    const std::vector<cv::Point2f>& query_points,
    const Camera& query_camera) const {
  const int min_matches = std::max(kMinimalSample, options_.min_inliers);
  if (static_cast<int>(matches.size()) < min_matches) return std::nullopt;
  ObjectPose pose;
  pose.object = db.view_object[view];
  std::vector<cv::Point2f> image_points;
  if (db.view_has_3d[view] && query_camera.IsValid()) {
    const cv::Mat K(query_camera.K());
    const cv::Mat distortion = DistortionOf(query_camera);
    std::vector<cv::Point3f> object_points;
    for (const auto& [q, m] : matches) {
      if (!std::isfinite(db.points[m].z)) continue;
      object_points.push_back(db.points[m]);
      image_points.push_back(query_points[q]);
    }
    if (static_cast<int>(object_points.size()) < min_matches)
      return std::nullopt;
    cv::Mat rvec, tvec;
    std::vector<int> inliers;
    if (!cv::solvePnPRansac(object_points, image_points, K, distortion, rvec,
                            tvec, false, options_.ransac_iterations,
                            static_cast<float>(options_.ransac_threshold_px),
                            options_.ransac_confidence, inliers,
                            cv::SOLVEPNP_AP3P))
      return std::nullopt;
    pose.inliers = static_cast<int>(inliers.size());
    // Levenberg-Marquardt on the inliers' reprojection error refines
    // RANSAC's estimate.
    std::vector<cv::Point3f> inlier_object;
    std::vector<cv::Point2f> inlier_image;
    for (int i : inliers) {
      inlier_object.push_back(object_points[i]);
      inlier_image.push_back(image_points[i]);
    }
    cv::solvePnPRefineLM(inlier_object, inlier_image, K, distortion, rvec,
                         tvec);
    pose.camera_from_object = IsometryFromRodrigues(rvec, tvec);
    return pose;
  }
  std::vector<cv::Point2f> model_points;
  for (const auto& [q, m] : matches) {
    model_points.push_back(db.image_points[m]);
    image_points.push_back(query_points[q]);
  }
  cv::Mat inlier_mask;
  const cv::Mat H = cv::findHomography(
      model_points, image_points, cv::RANSAC, options_.ransac_threshold_px,
      inlier_mask, options_.ransac_iterations, options_.ransac_confidence);
  if (H.empty()) return std::nullopt;
  pose.inliers = cv::countNonZero(inlier_mask);
  Eigen::Matrix3d h;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) h(r, c) = H.at<double>(r, c);
  pose.image_from_model = h;
  return pose;
}

Scores SiftMatchRecognizer::Score(const Candidate& candidate) const {
  if (labels_.empty()) throw Error("sift_match: not trained");
  Features f = Extract(candidate, options_);
  ViewFeatures features;
  features.keypoints = std::move(f.keypoints);
  features.descriptors = std::move(f.descriptors);
  return ScoreWith(*db_, labels_, features, candidate);
}

Scores SiftMatchRecognizer::ScoreWith(const Database& db,
                                      const LabelSet& labels,
                                      const ViewFeatures& features,
                                      const Candidate& candidate) const {
  const int n = labels.size();
  if (static_cast<int>(features.keypoints.size()) < options_.min_keypoints ||
      db.Index() == nullptr)
    return Scores::CannotScore(n, Polarity::kSimilarity);

  std::vector<cv::Point2f> query_points;
  for (const cv::KeyPoint& kp : features.keypoints)
    query_points.emplace_back(kp.pt.x + candidate.bbox.x,
                              kp.pt.y + candidate.bbox.y);
  // The best verified view of each object; views come in order, so ties
  // keep the earlier view.
  std::vector<ObjectPose> best(n);
  for (const auto& [view, matches] : MatchToViews(db, features.descriptors)) {
    const std::optional<ObjectPose> pose =
        VerifyView(db, view, matches, query_points, candidate.camera);
    if (pose && pose->inliers > best[pose->object].inliers)
      best[pose->object] = *pose;
  }

  Scores scores = Scores::Make(n, Polarity::kSimilarity);
  std::vector<ObjectPose> poses;
  for (ObjectId id = 0; id < n; ++id) {
    scores.valid[id] = db.object_features[id] > 0;
    if (best[id].inliers < options_.min_inliers) continue;
    scores.values[id] = best[id].inliers;
    poses.push_back(best[id]);
  }
  // Not one verified match: no evidence for any object (a row of zeros
  // would be an invented ranking).
  if (poses.empty()) return Scores::NoEvidence(n, Polarity::kSimilarity);
  std::stable_sort(poses.begin(), poses.end(),
                   [](const ObjectPose& a, const ObjectPose& b) {
                     return a.inliers > b.inliers;
                   });
  if (static_cast<int>(poses.size()) > options_.max_poses)
    poses.resize(options_.max_poses);
  scores.poses = std::move(poses);
  return scores;
}

std::vector<uint8_t> SiftMatchRecognizer::Save() const {
  if (labels_.empty()) throw Error("sift_match: not trained");
  BlobWriter writer(Name(), kFormatVersion);
  WriteOptions(options_, writer);
  writer.Write<uint64_t>(seed_);
  writer.WriteStrings(labels_.labels());
  const int rows = static_cast<int>(db_->image_points.size());
  cv::Mat image_points(rows, 2, CV_32F), points(rows, 3, CV_32F);
  for (int r = 0; r < rows; ++r) {
    image_points.at<float>(r, 0) = db_->image_points[r].x;
    image_points.at<float>(r, 1) = db_->image_points[r].y;
    points.at<float>(r, 0) = db_->points[r].x;
    points.at<float>(r, 1) = db_->points[r].y;
    points.at<float>(r, 2) = db_->points[r].z;
  }
  writer.WriteMat(db_->descriptors);
  writer.WriteMat(image_points);
  writer.WriteMat(points);
  writer.WriteVector(db_->feature_view);
  writer.WriteVector(db_->view_object);
  writer.WriteVector(db_->view_has_3d);
  return writer.Finish();
}

void SiftMatchRecognizer::Load(const std::vector<uint8_t>& blob) {
  BlobReader reader(blob, Name(), kFormatVersion);
  const SiftMatchOptions options = ReadOptions(reader);
  options.Check();
  const uint64_t seed = reader.Read<uint64_t>();
  LabelSet labels(reader.ReadStrings());
  if (labels.empty()) throw Error("sift_match model: no objects");
  auto db = std::make_unique<Database>();
  db->descriptors = reader.ReadMat();
  const cv::Mat image_points = reader.ReadMat();
  const cv::Mat points = reader.ReadMat();
  db->feature_view = reader.ReadVector<int32_t>();
  db->view_object = reader.ReadVector<int32_t>();
  db->view_has_3d = reader.ReadVector<uint8_t>();
  reader.Finish();
  const int rows = db->descriptors.rows;
  const int num_views = static_cast<int>(db->view_object.size());
  const bool consistent =
      db->descriptors.type() == CV_32F && db->descriptors.cols == 128 &&
      image_points.type() == CV_32F && image_points.rows == rows &&
      image_points.cols == 2 && points.type() == CV_32F &&
      points.rows == rows && points.cols == 3 &&
      static_cast<int>(db->feature_view.size()) == rows &&
      static_cast<int>(db->view_has_3d.size()) == num_views &&
      std::all_of(db->feature_view.begin(), db->feature_view.end(),
                  [&](int v) { return v >= 0 && v < num_views; }) &&
      std::all_of(db->view_object.begin(), db->view_object.end(),
                  [&](int o) { return o >= 0 && o < labels.size(); }) &&
      // OpenCV's SIFT descriptors are unit vectors scaled by 512, so every
      // value lies in [0, 512]. Others (NaN, inf, -2.7e36:
      // fuzz_load_sift_match) overflow the squared distances and break the k-d
      // tree search.
      (rows == 0 ||
       (cv::checkRange(db->descriptors, true, nullptr, 0.0, 512.5) &&
        cv::checkRange(image_points)));
  if (!consistent) throw Error("sift_match model: corrupt feature database");
  for (int r = 0; r < rows; ++r) {
    db->image_points.emplace_back(image_points.at<float>(r, 0),
                                  image_points.at<float>(r, 1));
    db->points.emplace_back(points.at<float>(r, 0), points.at<float>(r, 1),
                            points.at<float>(r, 2));
  }
  db->PrepareIndex(labels.size(), options.flann_trees, seed);
  options_ = options;
  seed_ = seed;
  labels_ = std::move(labels);
  db_ = std::move(db);
}

}  // namespace objrec
