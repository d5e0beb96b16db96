#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "objrec/recognizers/recognizer.h"
#include "objrec/recognizers/registry.h"

namespace objrec {

// Options of the sift_match recognizer. Every field is also a key of
// `--recognizer sift_match:key=value`.
struct SiftMatchOptions {
  // SIFT detector (OpenCV cv::SIFT): the strongest max_features keypoints
  // per image (0 = all; default 0), contrast threshold (default 0.04) and
  // edge threshold (default 10), OpenCV's own defaults.
  int max_features = 0;
  double contrast_threshold = 0.04;
  double edge_threshold = 10.0;
  // The mask is eroded by this many pixels before detection (default 2, at
  // most 255), so that keypoints on the silhouette, whose descriptors mostly
  // see the background, are not used.
  int mask_erosion_px = 2;
  // A candidate with fewer keypoints than this is "textureless": Score()
  // returns Scores::CannotScore (default 10).
  int min_keypoints = 10;

  // Matching: approximate nearest neighbours with OpenCV's FLANN
  // (randomized k-d trees: flann_trees, default 4; flann_checks leaves
  // visited, default 128) in one database of all objects' features, the
  // match_neighbors nearest per query feature (default 8). Lowe's ratio
  // test (default 0.8) compares the nearest model feature with the nearest
  // one that cannot show the same physical point: a feature of another
  // object, or another feature of the same view (the same object's other
  // views see the same points again and do not count; each of them gets its
  // own nearest feature as a match, also within the ratio). When all
  // match_neighbors neighbours are such repeats, the farthest of them is the
  // reference.
  double ratio = 0.8;
  int flann_trees = 4;
  int flann_checks = 128;
  int match_neighbors = 8;

  // Geometric verification by RANSAC against each model view: PnP
  // (solvePnPRansac, reprojection threshold in pixels) when the view has 3-D
  // feature positions and the candidate has a camera, else a homography
  // (findHomography, same threshold). PnP hypotheses come from AP3P on samples
  // of four (about 4x faster per view than SQPnP, whose RANSAC spent most of
  // a scene's time on views with few true matches; as accurate on the
  // synthetic box pose) and the winner is refined by Levenberg-Marquardt on
  // its inliers. Defaults 2 px, at most 2000 iterations (at most 100000
  // allowed), confidence 0.999. On the graffiti pair img1 -> img3 (40
  // degrees of viewpoint change; a parked car and the wall's foot form a
  // second, almost consistent group of ~200 matches) these put the corners
  // 2.7-3.4 px from the true homography's; a 4 px threshold, or a confidence
  // of 0.995 that stops the search early, can settle on a blend of both
  // groups (8-9 px). OpenCV's RANSAC draws from its own fixed-seed
  // generator, so the result is deterministic.
  double ransac_threshold_px = 2.0;
  int ransac_iterations = 2000;
  double ransac_confidence = 0.999;
  // Fewer verified inliers than this count as no match (score 0, no pose);
  // default 6.
  int min_inliers = 6;
  // Poses are returned for at most this many objects, best first (default 5).
  int max_poses = 5;

  // Throws objrec::Error naming the first field out of range.
  void Check() const;
};

// Texture recognizer of paper A §III-B, MOPED-style: a database of SIFT
// features per object from its training views (with the 3-D position of
// every feature where the view has depth), matched by approximate nearest
// neighbours with the ratio test and verified geometrically by RANSAC.
//
// The score of an object is the largest number of verified inliers over its
// views (Polarity::kSimilarity; 0 when below min_inliers). A candidate with
// fewer than min_keypoints keypoints gets Scores::CannotScore; an object
// without any model feature is not valid.
//
// Poses (Scores::poses, best objects first, inliers >= min_inliers):
//  * camera_from_object when the best view has 3-D feature positions and the
//    candidate has a valid camera. The OBJECT FRAME is the colour-camera
//    frame of the matched model view: the pose maps points expressed in the
//    model view's camera frame into the candidate's colour-camera frame.
//  * image_from_model otherwise: a homography from the model view's full
//    colour image (pixel coordinates of the image the view was cut from, so
//    crop coordinates plus its bbox offset) to the candidate's full colour
//    image (crop coordinates plus its bbox offset).
//
// 3-D positions of model features: pixel (u, v) of the crop with depth z =
// crop_depth(v, u) > 0 is camera.Unproject(u + bbox.x, v + bbox.y, z), in
// the view's colour-camera frame.
class SiftMatchRecognizer : public Recognizer {
 public:
  // Throws objrec::Error when the options are invalid.
  explicit SiftMatchRecognizer(const SiftMatchOptions& options = {});
  ~SiftMatchRecognizer() override;

  // The registry factory: options from `--recognizer sift_match:...` keys
  // (the field names of SiftMatchOptions). Throws objrec::Error for an
  // unknown key (listing the valid ones) or a bad value.
  static std::unique_ptr<Recognizer> Create(const RecognizerOptionMap& options);

  const SiftMatchOptions& options() const { return options_; }

  std::string Name() const override { return "sift_match"; }
  // Colour; depth is used when present (3-D model points, PnP).
  RecognizerInputs Inputs() const override { return {}; }
  std::unique_ptr<Recognizer> NewUntrained() const override {
    return std::make_unique<SiftMatchRecognizer>(options_);
  }
  const LabelSet& Labels() const override { return labels_; }
  // Scores::NoEvidence when no object reaches min_inliers verified matches.
  Scores Score(const Candidate& candidate) const override;
  // The blob holds the options, the training seed and the feature
  // database; Load() rebuilds the FLANN indices with the saved seed, so
  // scores are identical.
  std::vector<uint8_t> Save() const override;
  void Load(const std::vector<uint8_t>& blob) override;

  // Number of model features of object `id` (for tests and reports).
  int NumModelFeatures(ObjectId id) const;

 protected:
  // Extracts the views' features in parallel on context.pool; the FLANN
  // index's randomised trees are seeded with context.seed. Throws
  // objrec::Error when a view has no crop or no mask pixels. Logs progress
  // every 100 views.
  void DoTrain(const std::vector<View>& views,
               const TrainingContext& context) override;
  // Exact: appends the new views' features and rebuilds the index with the
  // seed of the first training, which gives the model Train() on the old
  // views followed by the new ones would give.
  bool DoAdd(const std::vector<View>& views,
             const TrainingContext& context) override;
  // Extracts every view's features once for all fold models.
  std::vector<Scores> DoTrainOutOfFold(const std::vector<View>& views,
                                       const FoldPlan& plan,
                                       const TrainingContext& context) override;

 private:
  struct Database;
  // The SIFT keypoints and descriptors of one view or candidate.
  struct ViewFeatures {
    std::vector<cv::KeyPoint> keypoints;
    cv::Mat descriptors;  // CV_32F, one row per keypoint.
  };
  // Throws objrec::Error for a view without object pixels.
  void CheckTrainingViews(const std::vector<View>& views) const;
  // The features of every view, extracted in parallel on context.pool.
  std::vector<ViewFeatures> ExtractAll(const std::vector<View>& views,
                                       const TrainingContext& context,
                                       bool log_progress) const;
  // Appends `views` with their `features` to `db`, merging their labels
  // into `labels` (and renumbering db's objects to the merged set).
  void AppendToDatabase(const std::vector<View>& views,
                        const std::vector<ViewFeatures>& features, Database& db,
                        LabelSet& labels) const;
  // Score() of a candidate's features against `db` of `labels`.
  Scores ScoreWith(const Database& db, const LabelSet& labels,
                   const ViewFeatures& features,
                   const Candidate& candidate) const;
  // Query feature -> model feature matches that pass the ratio test,
  // grouped by model view.
  std::map<int, std::vector<std::pair<int, int>>> MatchToViews(
      const Database& db, const cv::Mat& descriptors) const;
  // RANSAC verification of the matches with one model view: PnP with the
  // view's 3-D points when it has them and the query has a camera, else a
  // homography. nullopt when too few matches or RANSAC fails.
  std::optional<ObjectPose> VerifyView(
      const Database& db, int view,
      const std::vector<std::pair<int, int>>& matches,
      const std::vector<cv::Point2f>& query_points,
      const Camera& query_camera) const;

  SiftMatchOptions options_;
  uint64_t seed_ = 1;  // Of the FLANN trees (from the training context).
  LabelSet labels_;
  std::unique_ptr<Database> db_;
};

}  // namespace objrec
