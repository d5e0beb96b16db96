#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace objrec {

// What recognition says about one candidate, in names rather than ids, for
// printing, JSON (io/result_json.h) and annotated images.
struct CandidateResult {
  // Index of the candidate within its input, from 0.
  int id = 0;
  // Where it is: the mask's box in the colour image, pixels, and the mask
  // (crop-sized, for drawing).
  cv::Rect bbox;
  cv::Mat mask;
  // Centroid and oriented-box extent, metres, colour camera frame (and
  // world frame), when the candidate has 3-D points.
  std::optional<Eigen::Vector3d> centroid_m;
  std::optional<Eigen::Vector3d> centroid_world_m;
  std::optional<Eigen::Vector3d> extent_m;

  // The fused answer: the object's name, or nullopt for "unknown" (every
  // hypothesis below the threshold, or nothing could be scored).
  std::optional<std::string> label;
  // Confidence of the best hypothesis (also when rejected), in [0, 1].
  double confidence = 0;
  struct Ranked {
    std::string object;
    double confidence = 0;
  };
  // The best hypotheses, most confident first (at most the requested top N).
  std::vector<Ranked> ranking;

  // What each recognizer said.
  struct RecognizerAnswer {
    std::string recognizer;            // Its spec.
    std::string status;                // "ok", "cannot_score" or "no_evidence".
    std::optional<std::string> named;  // Scores::Named(), as a name.
    bool higher_is_better = true;
    // Its best objects and their raw scores, best first (top N).
    std::vector<std::pair<std::string, double>> top;
    double time_ms = 0;
  };
  std::vector<RecognizerAnswer> recognizers;

  // The pose of the named object, when a recognizer estimated one for it
  // (sift_match): the 6-DoF pose of the matched model view in the colour
  // camera, or a homography from the model view's image.
  struct Pose {
    std::string recognizer;
    int inliers = 0;
    std::optional<Eigen::Isometry3d> camera_from_object;
    std::optional<Eigen::Matrix3d> image_from_model;
  };
  std::optional<Pose> pose;

  // Wall time of recognizing this candidate (recognizers + fusion), ms.
  double time_ms = 0;
};

// Recognition of one input (an RGB-D frame or an image crop).
struct InputResult {
  std::string input;  // The path as given.
  // "ok", or "error" with the one-line message in `error` (a batch goes on
  // past a bad input).
  std::string status = "ok";
  std::string error;
  bool is_scene = false;  // A frame (segmented) rather than a crop.
  std::vector<CandidateResult> candidates;
  double read_ms = 0, segment_ms = 0, recognize_ms = 0;
};

}  // namespace objrec
