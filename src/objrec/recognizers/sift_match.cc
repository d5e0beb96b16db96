#include "objrec/recognizers/sift_match.h"

#include <algorithm>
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

#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/recognizers/blob.h"

namespace objrec {
namespace {

constexpr uint32_t kFormatVersion = 1;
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
  w.Write(o.ransac_threshold_px);
  w.Write<int32_t>(o.ransac_iterations);
  w.Write(o.ransac_confidence);
  w.Write<int32_t>(o.min_inliers);
  w.Write<int32_t>(o.max_poses);
  w.Write<uint64_t>(o.seed);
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
  o.ransac_threshold_px = r.Read<double>();
  o.ransac_iterations = r.Read<int32_t>();
  o.ransac_confidence = r.Read<double>();
  o.min_inliers = r.Read<int32_t>();
  o.max_poses = r.Read<int32_t>();
  o.seed = r.Read<uint64_t>();
  return o;
}

// One object's geometric verification against one model view.
struct Verification {
  int inliers = 0;
  ObjectPose pose;
};

}  // namespace

// The feature database of one object: every keypoint of its training views.
struct SiftMatchRecognizer::ObjectModel {
  cv::Mat descriptors;                    // CV_32F, N x 128.
  std::vector<cv::Point2f> image_points;  // Full-image pixel of each feature.
  std::vector<cv::Point3f> points;        // 3-D position; NaN without depth.
  std::vector<int32_t> view_of_feature;   // Index into view_has_3d.
  std::vector<uint8_t> view_has_3d;       // Per view: depth and a camera.
  std::unique_ptr<cv::flann::Index> index;
};

void SiftMatchOptions::Check() const {
  auto fail = [](const std::string& what) {
    throw Error("sift_match: " + what);
  };
  if (max_features < 0) fail("max_features must be >= 0");
  if (!(contrast_threshold > 0)) fail("contrast_threshold must be > 0");
  if (!(edge_threshold > 0)) fail("edge_threshold must be > 0");
  if (mask_erosion_px < 0) fail("mask_erosion_px must be >= 0");
  if (min_keypoints < 1) fail("min_keypoints must be >= 1");
  if (!(ratio > 0 && ratio <= 1)) fail("ratio must be in (0, 1]");
  if (flann_trees < 1) fail("flann_trees must be >= 1");
  if (flann_checks < 1) fail("flann_checks must be >= 1");
  if (!(ransac_threshold_px > 0)) fail("ransac_threshold_px must be > 0");
  if (ransac_iterations < 1) fail("ransac_iterations must be >= 1");
  if (!(ransac_confidence > 0 && ransac_confidence < 1))
    fail("ransac_confidence must be in (0, 1)");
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
  reader.Read("ransac_threshold_px", o.ransac_threshold_px);
  reader.Read("ransac_iterations", o.ransac_iterations);
  reader.Read("ransac_confidence", o.ransac_confidence);
  reader.Read("min_inliers", o.min_inliers);
  reader.Read("max_poses", o.max_poses);
  reader.Read("seed", o.seed);
  reader.Finish();
  return std::make_unique<SiftMatchRecognizer>(o);
}

void SiftMatchRecognizer::Train(const std::vector<View>& views) {
  if (views.empty()) throw Error("sift_match: no training views");
  std::vector<std::string> names;
  for (const View& view : views) names.push_back(view.label);
  LabelSet labels(names);
  std::vector<std::unique_ptr<ObjectModel>> objects;
  for (int i = 0; i < labels.size(); ++i)
    objects.push_back(std::make_unique<ObjectModel>());
  std::vector<std::vector<cv::Mat>> descriptors(labels.size());

  for (size_t v = 0; v < views.size(); ++v) {
    const View& view = views[v];
    const Candidate& c = view.candidate;
    if (c.crop.empty() || (!c.mask.empty() && c.MaskArea() == 0))
      throw Error("sift_match: training view '" + view.source +
                  "' has no object pixels");
    ObjectModel& model = *objects[labels.Id(view.label)];
    const Features features = Extract(c, options_);
    const bool has_3d = c.HasDepth() && c.camera.IsValid();
    const int view_index = static_cast<int>(model.view_has_3d.size());
    model.view_has_3d.push_back(has_3d ? 1 : 0);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (const cv::KeyPoint& kp : features.keypoints) {
      model.image_points.emplace_back(kp.pt.x + c.bbox.x, kp.pt.y + c.bbox.y);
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
      model.points.push_back(point);
      model.view_of_feature.push_back(view_index);
    }
    if (!features.descriptors.empty())
      descriptors[labels.Id(view.label)].push_back(features.descriptors);
    if ((v + 1) % kLogEveryViews == 0 || v + 1 == views.size())
      OBJREC_LOG_INFO("sift_match: features of {}/{} training views", v + 1,
                      views.size());
  }
  for (int i = 0; i < labels.size(); ++i) {
    if (descriptors[i].empty()) {
      objects[i]->descriptors = cv::Mat(0, 128, CV_32F);
    } else {
      cv::vconcat(descriptors[i], objects[i]->descriptors);
    }
  }
  labels_ = std::move(labels);
  objects_ = std::move(objects);
  BuildIndices();
}

void SiftMatchRecognizer::BuildIndices() {
  for (auto& object : objects_) {
    object->index.reset();
    if (object->descriptors.rows < 2) continue;
    // FLANN chooses its randomized tree splits with the global rand().
    std::srand(static_cast<unsigned>(options_.seed));
    object->index = std::make_unique<cv::flann::Index>(
        object->descriptors, cv::flann::KDTreeIndexParams(options_.flann_trees),
        cvflann::FLANN_DIST_L2);
  }
}

int SiftMatchRecognizer::NumModelFeatures(ObjectId id) const {
  OBJREC_CHECK(id >= 0 && id < static_cast<int>(objects_.size()),
               "object id out of range");
  return objects_[id]->descriptors.rows;
}

Scores SiftMatchRecognizer::Score(const Candidate& candidate) const {
  if (labels_.empty()) throw Error("sift_match: not trained");
  const int n = labels_.size();
  const Features features = Extract(candidate, options_);
  if (static_cast<int>(features.keypoints.size()) < options_.min_keypoints)
    return Scores::CannotScore(n, Polarity::kSimilarity);

  std::vector<cv::Point2f> query_points;
  for (const cv::KeyPoint& kp : features.keypoints)
    query_points.emplace_back(kp.pt.x + candidate.bbox.x,
                              kp.pt.y + candidate.bbox.y);
  const bool query_has_camera = candidate.camera.IsValid();
  const cv::Mat K =
      query_has_camera ? cv::Mat(candidate.camera.K()) : cv::Mat();
  const cv::Mat distortion = DistortionOf(candidate.camera);
  const int min_matches = std::max(kMinimalSample, options_.min_inliers);
  const float ratio2 = static_cast<float>(options_.ratio * options_.ratio);

  Scores scores = Scores::Make(n, Polarity::kSimilarity);
  std::vector<ObjectPose> poses;
  for (ObjectId id = 0; id < n; ++id) {
    const ObjectModel& model = *objects_[id];
    if (!model.index) {
      scores.valid[id] = false;
      continue;
    }
    cv::Mat indices, distances;
    model.index->knnSearch(features.descriptors, indices, distances, 2,
                           cv::flann::SearchParams(options_.flann_checks));
    // Matches grouped by model view: (query feature, model feature).
    std::map<int, std::vector<std::pair<int, int>>> by_view;
    for (int q = 0; q < indices.rows; ++q) {
      const int m = indices.at<int>(q, 0);
      // FLANN's L2 distances are squared.
      if (m < 0 ||
          !(distances.at<float>(q, 0) < ratio2 * distances.at<float>(q, 1)))
        continue;
      by_view[model.view_of_feature[m]].emplace_back(q, m);
    }
    Verification best;
    for (const auto& [view, matches] : by_view) {
      if (static_cast<int>(matches.size()) < min_matches) continue;
      Verification result;
      result.pose.object = id;
      std::vector<cv::Point2f> image_points;
      if (model.view_has_3d[view] && query_has_camera) {
        std::vector<cv::Point3f> object_points;
        for (const auto& [q, m] : matches) {
          if (!std::isfinite(model.points[m].z)) continue;
          object_points.push_back(model.points[m]);
          image_points.push_back(query_points[q]);
        }
        if (static_cast<int>(object_points.size()) < min_matches) continue;
        cv::Mat rvec, tvec;
        std::vector<int> inliers;
        if (!cv::solvePnPRansac(
                object_points, image_points, K, distortion, rvec, tvec, false,
                options_.ransac_iterations,
                static_cast<float>(options_.ransac_threshold_px),
                options_.ransac_confidence, inliers, cv::SOLVEPNP_SQPNP))
          continue;
        result.inliers = static_cast<int>(inliers.size());
        {
          // Levenberg-Marquardt on the inliers' reprojection error (SQPnP
          // minimises an object-space error).
          std::vector<cv::Point3f> inlier_object;
          std::vector<cv::Point2f> inlier_image;
          for (int k : inliers) {
            inlier_object.push_back(object_points[k]);
            inlier_image.push_back(image_points[k]);
          }
          cv::solvePnPRefineLM(inlier_object, inlier_image, K, distortion, rvec,
                               tvec);
        }
        result.pose.camera_from_object = IsometryFromRodrigues(rvec, tvec);
      } else {
        std::vector<cv::Point2f> model_points;
        for (const auto& [q, m] : matches) {
          model_points.push_back(model.image_points[m]);
          image_points.push_back(query_points[q]);
        }
        cv::Mat inlier_mask;
        const cv::Mat H = cv::findHomography(
            model_points, image_points, cv::RANSAC,
            options_.ransac_threshold_px, inlier_mask,
            options_.ransac_iterations, options_.ransac_confidence);
        if (H.empty()) continue;
        result.inliers = cv::countNonZero(inlier_mask);
        Eigen::Matrix3d h;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) h(r, c) = H.at<double>(r, c);
        result.pose.image_from_model = h;
      }
      result.pose.inliers = result.inliers;
      // Ties keep the earlier view.
      if (result.inliers > best.inliers) best = result;
    }
    if (best.inliers >= options_.min_inliers) {
      scores.values[id] = best.inliers;
      poses.push_back(best.pose);
    }
  }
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
  writer.WriteStrings(labels_.labels());
  for (const auto& object : objects_) {
    const int rows = static_cast<int>(object->image_points.size());
    cv::Mat image_points(rows, 2, CV_32F), points(rows, 3, CV_32F);
    for (int r = 0; r < rows; ++r) {
      image_points.at<float>(r, 0) = object->image_points[r].x;
      image_points.at<float>(r, 1) = object->image_points[r].y;
      points.at<float>(r, 0) = object->points[r].x;
      points.at<float>(r, 1) = object->points[r].y;
      points.at<float>(r, 2) = object->points[r].z;
    }
    writer.WriteMat(object->descriptors);
    writer.WriteMat(image_points);
    writer.WriteMat(points);
    writer.WriteVector(object->view_of_feature);
    writer.WriteVector(object->view_has_3d);
  }
  return writer.Finish();
}

void SiftMatchRecognizer::Load(const std::vector<uint8_t>& blob) {
  BlobReader reader(blob, Name(), kFormatVersion);
  const SiftMatchOptions options = ReadOptions(reader);
  options.Check();
  LabelSet labels(reader.ReadStrings());
  if (labels.empty()) throw Error("sift_match model: no objects");
  std::vector<std::unique_ptr<ObjectModel>> objects;
  for (int i = 0; i < labels.size(); ++i) {
    auto object = std::make_unique<ObjectModel>();
    object->descriptors = reader.ReadMat();
    const cv::Mat image_points = reader.ReadMat();
    const cv::Mat points = reader.ReadMat();
    object->view_of_feature = reader.ReadVector<int32_t>();
    object->view_has_3d = reader.ReadVector<uint8_t>();
    const int rows = object->descriptors.rows;
    const bool consistent =
        object->descriptors.type() == CV_32F &&
        object->descriptors.cols == 128 && image_points.type() == CV_32F &&
        image_points.rows == rows && image_points.cols == 2 &&
        points.type() == CV_32F && points.rows == rows && points.cols == 3 &&
        static_cast<int>(object->view_of_feature.size()) == rows &&
        std::all_of(object->view_of_feature.begin(),
                    object->view_of_feature.end(), [&](int v) {
                      return v >= 0 &&
                             v < static_cast<int>(object->view_has_3d.size());
                    });
    if (!consistent)
      throw Error("sift_match model: corrupt feature database of '" +
                  labels.Label(i) + "'");
    for (int r = 0; r < rows; ++r) {
      object->image_points.emplace_back(image_points.at<float>(r, 0),
                                        image_points.at<float>(r, 1));
      object->points.emplace_back(points.at<float>(r, 0),
                                  points.at<float>(r, 1),
                                  points.at<float>(r, 2));
    }
    objects.push_back(std::move(object));
  }
  reader.Finish();
  options_ = options;
  labels_ = std::move(labels);
  objects_ = std::move(objects);
  BuildIndices();
}

}  // namespace objrec
