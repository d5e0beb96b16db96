#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace objrec {

// Objects are named by string labels. An ObjectId is the dense index of a
// label in a gallery's sorted label list (see LabelSet).
using ObjectId = int32_t;

// The sorted, duplicate-free list of object labels a gallery or recognizer
// knows; maps labels to ObjectIds and back.
class LabelSet {
 public:
  LabelSet() = default;
  // Sorts and de-duplicates `labels`.
  explicit LabelSet(std::vector<std::string> labels);

  int size() const { return static_cast<int>(labels_.size()); }
  bool empty() const { return labels_.empty(); }
  const std::vector<std::string>& labels() const { return labels_; }

  // The id of `label`; throws objrec::Error naming the label (and the known
  // ones) when it is unknown.
  ObjectId Id(const std::string& label) const;
  // The id of `label`, or -1 when it is unknown.
  ObjectId Find(const std::string& label) const;
  // The label of `id`; throws objrec::Error when out of range.
  const std::string& Label(ObjectId id) const;

  bool operator==(const LabelSet& other) const = default;

 private:
  std::vector<std::string> labels_;
};

// Whether a recognizer's score grows or shrinks with the match quality.
enum class Polarity { kSimilarity, kDistance };

// Where a recognizer found an object in a candidate (texture matching).
struct ObjectPose {
  ObjectId object = -1;
  // 6-DoF pose of the object's model in the colour camera's frame, when the
  // model has 3-D points.
  std::optional<Eigen::Isometry3d> camera_from_object;
  // Homography from the model view's image to the full colour image, when
  // the model is 2-D only.
  std::optional<Eigen::Matrix3d> image_from_model;
  int inliers = 0;  // Geometrically verified matches.
};

// Why a recognizer gave no valid score at all.
enum class Abstention {
  kNone,         // At least one object was scored.
  kCannotScore,  // The candidate lacks what the recognizer needs (no
                 // texture, no 3-D points, an empty mask).
  kNoEvidence,   // The recognizer looked and found nothing that points to
                 // any object (sift_match: no verified match).
};

// One recognizer's scores of one candidate against every known object.
struct Scores {
  // One value per ObjectId.
  std::vector<double> values;
  // Per object: false where the recognizer could not score it (for example no
  // model view of that object has 3-D points). Same length as `values`.
  std::vector<bool> valid;
  Polarity polarity = Polarity::kSimilarity;
  // Poses of the best objects, for recognizers that estimate them.
  std::vector<ObjectPose> poses;
  // kNone unless no object is valid; then why.
  Abstention abstention = Abstention::kNone;

  // Scores for `num_objects` objects, all valid and 0.
  static Scores Make(int num_objects, Polarity polarity);
  // The explicit "cannot score" answer: no object valid.
  static Scores CannotScore(int num_objects, Polarity polarity);
  // The explicit "no evidence" answer: no object valid.
  static Scores NoEvidence(int num_objects, Polarity polarity);

  int size() const { return static_cast<int>(values.size()); }
  bool HigherIsBetter() const { return polarity == Polarity::kSimilarity; }
  // True when at least one object was scored.
  bool AnyValid() const;
  // True when score `a` is better than `b` under this polarity.
  bool Better(double a, double b) const {
    return HigherIsBetter() ? a > b : a < b;
  }
  // Valid objects from best to worst; ties keep the lower id first.
  std::vector<ObjectId> Ranking() const;
  // The object this recognizer names: the best valid object, or -1 when
  // it abstains (no valid object) or cannot decide (the best two valid
  // scores are equal). The one decision rule for a single recognizer;
  // every report of "what the recognizer named" uses it.
  ObjectId Named() const;
  // "ok", "cannot_score" or "no_evidence" (for reports and JSON).
  std::string StatusName() const;
};

// A recognition answer for one candidate.
struct Hypothesis {
  ObjectId object = -1;     // -1 = unknown / rejected.
  double confidence = 0.0;  // In [0, 1].
  int rank = 0;             // 0 = best.
};

}  // namespace objrec
