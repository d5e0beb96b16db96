#pragma once

#include <memory>
#include <string>
#include <vector>

#include "objrec/features/bag_of_words.h"
#include "objrec/features/dense_keypoints.h"
#include "objrec/features/local_descriptors.h"
#include "objrec/recognizers/recognizer.h"
#include "objrec/recognizers/registry.h"

namespace objrec {

namespace internal {
class BowModel;  // Vocabulary + SVMs of one descriptor (bow_recognizer.cc).
}  // namespace internal

// How a candidate's descriptors are turned into object scores.
enum class BowClassifier {
  // Word histogram + one-vs-rest histogram-intersection SVMs (paper B).
  kSvm,
  // No vocabulary: local naive-Bayes nearest neighbour (McCann & Lowe 2012,
  // after Boiman et al. 2008). Every training descriptor is kept with its
  // object; for each query descriptor the `nbnn_neighbors` + 1 nearest
  // training descriptors are found (FLANN k-d trees), the last one's
  // distance d_B is the background, and each object among the first
  // `nbnn_neighbors` gets d_object - d_B (its nearest one, squared L2). The
  // score of an object is minus the mean of those terms over the query
  // descriptors (0 for objects never among the neighbours; higher =
  // better).
  kNbnn,
};

// Options of the dense bag-of-words recognizers (paper B, §3.2). The
// defaults are paper B's reference configuration; rings,
// augment_rotations, soft assignment, RootSIFT, NBNN and larger
// vocabularies are our additions.
struct BowOptions {
  // Descriptor at the keypoints (default Gray-SIFT). Ignored by "bow_fused",
  // which always uses Gray-SIFT and CyColor.
  DescriptorType descriptor = DescriptorType::kGray;
  // Keypoint orientation (default Radial, paper B).
  KeypointOrientation orientation = KeypointOrientation::kRadial;
  DenseGridOptions grid;
  // Vocabulary: 300 words (paper B), k-means on at most 20000 descriptors.
  VocabularyOptions vocabulary;
  // The vocabulary is clustered from the descriptors of at most this many
  // views per object (default 5, paper B), the first ones given.
  int vocabulary_views_per_object = 5;
  // SVM cost C (default 10).
  double svm_cost = 10.0;
  // Spatial layout relative to the Radial centre: the mask is cut into
  // `rings` rings of equal area around the mask centroid (radius relative
  // to the farthest keypoint) and the word histogram is the concatenation
  // of one histogram per ring (the whole normalised to sum 1). Rotation
  // invariant. Default 1 = a plain bag of words (paper B).
  int rings = 1;
  // Each training view is also learned from this many in-plane rotated
  // copies, at 360 / (augment_rotations + 1) degree steps (default 0).
  int augment_rotations = 0;
  // Soft assignment (kernel codebook, van Gemert et al. 2008): each
  // descriptor votes for its `soft_words` nearest words with weights
  // exp(-(d_i^2 - d_1^2) / (2 sigma^2)) that sum to 1, where sigma^2 is
  // soft_sigma times the mean squared distance of the vocabulary's training
  // descriptors to their nearest word. Default 1 = hard assignment (paper
  // B).
  int soft_words = 1;
  double soft_sigma = 1.0;
  // RootSIFT (Arandjelovic & Zisserman 2012): each 128-value SIFT block is
  // L1-normalised and square-rooted, so that L2 between descriptors
  // becomes the Hellinger distance. No effect on CyColor. Default false.
  bool root_sift = false;
  // Classifier (default kSvm, paper B) and, for kNbnn, the neighbours per
  // query descriptor (default 10) and FLANN's checks (default 64).
  BowClassifier classifier = BowClassifier::kSvm;
  int nbnn_neighbors = 10;
  int nbnn_checks = 64;
  // Where the SIFT descriptors are sampled (features/local_descriptors.h):
  // SiftScale::kFullResolution (default, what every earlier result used) or
  // kOctave (each at its keypoint's octave of SIFT's pyramid, ~5x faster).
  SiftScale sift_scale = SiftScale::kFullResolution;
  // When true, crop pixels outside the mask are set to black before the
  // descriptors are computed, so that the background (and the canvas
  // corners of a rotated crop) cannot enter a descriptor. Default false
  // (paper B describes the crop as is).
  bool mask_background = false;

  // Throws objrec::Error when a value is out of range.
  void Check() const;
};

// Binds the keys descriptor (unless !with_descriptor), orientation, d_step,
// size_reference (bbox | moments), size_divisor, size_factor, num_sizes
// (the grid's keypoint sizes, DenseGridOptions), words, max_descriptors,
// kmeans_iterations, vocabulary_views, cost, rings, augment_rotations,
// soft_words, soft_sigma, root_sift, classifier (svm | nbnn),
// nbnn_neighbors, nbnn_checks, sift_scale (full | octave) and
// mask_background of `reader` to `options`.
// (The seed of k-means and of the NBNN trees is the training context's.)
void ReadBowOptions(OptionReader& reader, BowOptions& options,
                    bool with_descriptor);

// The dense keypoints of a candidate, oriented by options.orientation.
std::vector<cv::KeyPoint> BowKeypoints(const Candidate& candidate,
                                       const BowOptions& options);

// "bow": dense SIFT (or CyColor) at the mask grid, a k-means vocabulary,
// normalised word histograms, one-vs-rest histogram-intersection SVMs
// (libsvm). Scores are the SVM decision values (similarity, higher =
// better; > 0 means "this object"). A candidate with an empty mask gets
// Scores::CannotScore(). Thread safety as Recognizer. Training extracts the
// views' features in parallel on context.pool; k-means and the NBNN trees
// are seeded with context.seed.
class BowRecognizer : public Recognizer {
 public:
  // Throws objrec::Error for invalid options.
  explicit BowRecognizer(const BowOptions& options = {});
  ~BowRecognizer() override;

  std::string Name() const override { return name_; }
  RecognizerInputs Inputs() const override { return {}; }
  std::unique_ptr<Recognizer> NewUntrained() const override;
  const LabelSet& Labels() const override { return labels_; }
  Scores Score(const Candidate& candidate) const override;
  std::vector<uint8_t> Save() const override;
  // Throws objrec::Error for a blob of another kind ("bow" / "bow_fused")
  // or version, or a corrupt one; the recognizer is then unchanged.
  void Load(const std::vector<uint8_t>& blob) override;

  const BowOptions& options() const { return options_; }

 protected:
  // A recognizer of several descriptor types on the same keypoints (see
  // FusedRecognizer); `name` is its registry name and blob kind.
  BowRecognizer(const BowOptions& options, std::string name,
                std::vector<DescriptorType> types);

  // Throws objrec::Error with fewer than 2 objects or a view with an empty
  // mask.
  void DoTrain(const std::vector<View>& views,
               const TrainingContext& context) override;
  // Keeps the vocabulary (the words of the views first trained on; a full
  // Train() re-clusters them with the new views' descriptors), adds the new
  // views' word histograms and retrains the SVMs on all histograms; NBNN
  // adds the new descriptors to its database. Otherwise the same model as
  // Train() on all views.
  bool DoAdd(const std::vector<View>& views,
             const TrainingContext& context) override;
  // Extracts every view's features once and trains the fold models and the
  // final model from them: the same models as training each from scratch.
  std::vector<Scores> DoTrainOutOfFold(const std::vector<View>& views,
                                       const FoldPlan& plan,
                                       const TrainingContext& context) override;

 private:
  std::string name_;
  std::vector<DescriptorType> types_;
  BowOptions options_;
  LabelSet labels_;
  // One model per descriptor type of types_.
  std::vector<std::unique_ptr<internal::BowModel>> models_;
};

// "bow_fused" (paper B, §3.2.3, called "Fused" there): Gray-SIFT and CyColor
// bags of words on the same keypoints, each with its own vocabulary and
// SVMs; the score of object j is 1/2 (z_CyColor(j) + z_SIFT(j)). The two
// SVMs' decision values are on different scales, so each is first
// standardised over the objects of the candidate: z(j) = (f(j) - mean_k
// f(k)) / std_k f(k) (std 0 gives z = 0). This needs no fitting on training
// data (which the SVMs separate perfectly, so any calibration fitted there
// would be degenerate) and keeps each recognizer's ranking. Similarity
// polarity. Not to be confused with objrec's learned fusion of several
// recognizers (fusion module).
class FusedRecognizer : public BowRecognizer {
 public:
  // options.descriptor is ignored. Throws objrec::Error for invalid options.
  explicit FusedRecognizer(const BowOptions& options = {});
  std::unique_ptr<Recognizer> NewUntrained() const override;
};

// Standardises `values` to zero mean and unit standard deviation (all 0
// when the deviation is 0).
std::vector<double> StandardizeScores(const std::vector<double>& values);

}  // namespace objrec
