#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "objrec/features/global_descriptor.h"
#include "objrec/recognizers/nearest_views.h"
#include "objrec/recognizers/recognizer.h"
#include "objrec/recognizers/registry.h"

namespace objrec {

// Options of the `shape` recognizer. As registry options (all optional):
//   descriptor=vfh|cvfh|ourcvfh   metric=chi2|l1
//   voxel_size_m, normal_radius_m, normal_k, min_points,
//   cluster_tolerance_m, eps_angle_deg, curvature_threshold,
//   min_region_points   (the fields of GlobalDescriptorOptions)
struct ShapeRecognizerOptions {
  // How descriptors are computed (default VFH on 5 mm voxels with 15 mm
  // normals). descriptor.min_points (default 30) is the smallest number of
  // points, after downsampling, that a candidate must have to be scored.
  GlobalDescriptorOptions descriptor;
  // How a candidate's descriptors are compared with the training views'
  // (default L1 on the L1-normalised histograms). Chi-squared weighs the
  // nearly empty bins up, where noise lives: with VFH and 4 training views
  // per object it picked the right one of a same-coloured box, cylinder and
  // sphere in 74 of 90 held-out synthetic views, L1 in 87 of 90.
  DescriptorMetric metric = DescriptorMetric::kL1;

  // Throws objrec::Error naming the first option that is out of range.
  void Check() const;

  // The options of `map` over the defaults. Throws objrec::Error, naming
  // "shape" and the key, for unknown keys, malformed values and values out
  // of range.
  static ShapeRecognizerOptions FromMap(const RecognizerOptionMap& map);
};

// Paper A's point-cloud recognizer: matches the 3-D shape of a candidate
// with a PCL global descriptor (VFH, CVFH or OUR-CVFH) of its points against
// the descriptors of every training view. The score of an object is the
// smallest distance between any descriptor of the candidate and any
// descriptor of any of the object's training views (Polarity::kDistance;
// 0 = identical shape). Colour plays no part.
//
// Thread safety as for Recognizer: Score() is const, thread-safe and
// deterministic after Train() or Load().
class ShapeRecognizer : public Recognizer {
 public:
  // The registry name, "shape".
  static constexpr const char* kName = "shape";
  // Version of the Save() format; Load() rejects any other.
  static constexpr uint32_t kFormatVersion = 1;

  // Throws objrec::Error when the options are invalid.
  explicit ShapeRecognizer(const ShapeRecognizerOptions& options = {});

  std::string Name() const override { return kName; }
  // Needs only the candidate's 3-D points.
  RecognizerInputs Inputs() const override;
  std::unique_ptr<Recognizer> NewUntrained() const override {
    return std::make_unique<ShapeRecognizer>(options_);
  }

  const LabelSet& Labels() const override { return views_.labels(); }

  // Distances of `candidate` to every known object, all valid, or
  // Scores::CannotScore when the candidate has no points (image-only) or
  // too few for a descriptor (see ShapeRecognizerOptions). Throws
  // objrec::Error when not trained.
  Scores Score(const Candidate& candidate) const override;

  // The model with its options: Load() also restores the options it was
  // trained with, so that scores after Load() equal those before Save().
  // Load() throws objrec::Error for a blob of another recognizer or
  // version, a truncated or inconsistent one, and keeps the current model
  // then.
  std::vector<uint8_t> Save() const override;
  void Load(const std::vector<uint8_t>& blob) override;

  // The options in use (after Load(), those of the loaded model).
  const ShapeRecognizerOptions& options() const { return options_; }
  // Number of training descriptors (one per view for VFH, one or more for
  // CVFH and OUR-CVFH).
  int NumDescriptors() const {
    return static_cast<int>(views_.descriptors().size());
  }

 protected:
  // Computes the descriptors of every view's points. Throws objrec::Error
  // naming the view (label, source, view name) when it has no points or too
  // few for a descriptor. Replaces the previous model only when it
  // succeeds.
  void DoTrain(const std::vector<View>& views,
               const TrainingContext& context) override;
  // Exact: the same model as Train() on the old and the new views.
  bool DoAdd(const std::vector<View>& views,
             const TrainingContext& context) override;

 private:
  void Learn(const std::vector<View>& views, const TrainingContext& context,
             bool from_scratch);

  ShapeRecognizerOptions options_;
  // Training descriptors (one or more per view) and the object of each.
  NearestViews<GlobalDescriptor> views_;
};

// The registry factory of "shape": a ShapeRecognizer with
// ShapeRecognizerOptions::FromMap(options).
std::unique_ptr<Recognizer> CreateShapeRecognizer(
    const RecognizerOptionMap& options);

}  // namespace objrec
