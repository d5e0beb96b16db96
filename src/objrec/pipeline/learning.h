#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "objrec/gallery/gallery.h"
#include "objrec/pipeline/recognition_model.h"
#include "objrec/pipeline/views.h"

namespace objrec {

// Self-supervised on-line learning (paper B's T1-T4): the robot cuts the
// objects out of a scene itself, a person only names them, the views go
// into the gallery and the models are retrained, incrementally where the
// algorithms allow.

// What TrainGallery did.
struct GalleryTrainingReport {
  // True when the stored models were updated with the new views only
  // (RecognitionModel::Add); false for a full training.
  bool incremental = false;
  // Why a full training was needed (empty when incremental).
  std::string full_reason;
  int num_objects = 0;
  int num_views = 0;
  // Views learned by this call (all of them for a full training).
  int num_new_views = 0;
  // The gallery revision the stored models now belong to.
  int64_t revision = 0;
  // Wall time of loading the views, training, and storing the models, s.
  double load_s = 0, train_s = 0, store_s = 0;
  std::vector<std::string> specs;
};

// Trains recognizers and fusion on every view of `gallery` and stores them
// (one transaction) with the gallery's revision. When the stored models are
// of the same recognizers and fusion configuration, were trained on views
// that are all still in the gallery under the same names, and their fusion
// is gallery-independent, only the views added since are learned
// (incremental); otherwise, or with `full`, everything is retrained. A
// gallery whose models are current and of these options is left alone
// (report.num_new_views 0).
// Empty options.recognizers are DefaultRecognizerSpecsFor(the gallery's
// views), stored by name like named ones. With options.fusion_model the
// given fusion is stored as the gallery's; the same options then mean the
// same fusion blob too.
// Throws objrec::Error when the gallery has fewer than 2 objects, like
// RecognitionModel::Train, or when storing fails (the stored models are
// then unchanged).
GalleryTrainingReport TrainGallery(Gallery& gallery,
                                   const RecognitionTrainingOptions& options,
                                   const RecognizerRegistry& registry,
                                   const TrainingContext& context,
                                   bool full = false);

// The training options the stored models were trained with (recognizers,
// classifier, features, a given fusion model: the stored fusion; the rest
// as default), or the defaults when none are stored: what `learn` retrains
// with.
RecognitionTrainingOptions StoredTrainingOptions(const Gallery& gallery);

// The stored fusion of `gallery` (a FusionModel::Save blob, the form
// RecognitionTrainingOptions::fusion_model takes): a gallery whose objects
// have several views can so lend its fusion to one whose objects have one.
// Throws objrec::Error like LoadGalleryModel when there are no current
// models.
std::vector<uint8_t> StoredFusion(const Gallery& gallery);

// The stored models of `gallery`. Throws objrec::Error saying what to run
// when there are none, or when they are stale (trained on another revision
// of the gallery: objects or views changed since), or when they cannot be
// loaded.
RecognitionModel LoadGalleryModel(const Gallery& gallery,
                                  const RecognizerRegistry& registry);

// The names a person gives the candidates of one input: one entry per
// candidate, in order; nullopt skips the candidate.
using CandidateNames = std::vector<std::optional<std::string>>;

// Asked for the names of one input's candidates; `color` is the image the
// candidates' boxes refer to. Throws objrec::Error to stop the learning.
using Namer = std::function<CandidateNames(const InputCandidates& input,
                                           const cv::Mat& color)>;

// Names from a labels file of "input,candidate,name" lines: `input` is an
// input's name as given or its stem (FrameStem), `candidate` a candidate id
// (0 = the largest candidate of a frame). A first line
// "input,candidate,name" is a header; blank lines and lines starting with
// '#' are skipped; fields are trimmed. The namer names the candidates the
// file lists and skips the others. Reads the file at once: throws
// objrec::Error like ReadTextFile, or naming the file and line of a line
// that is not three fields with a non-negative integer candidate.
Namer LabelsFileNamer(const std::string& path);

// Options of learning from scenes.
struct LearnOptions {
  // How inputs become candidates (frames: segmentation; images: the mask).
  ViewLoadOptions input;
  // Stored with each view: how it was named ("cli", "interactive",
  // "labels-file", ...).
  std::string labelled_by = "cli";

  // Throws objrec::Error when a value is invalid.
  void Check() const;
};

// What was learned from one input.
struct LearnedInput {
  std::string input;
  int num_candidates = 0;
  // The stored views: candidate id and object name, and their gallery ids.
  std::vector<std::pair<int, std::string>> named;
  std::vector<int64_t> view_ids;
};

// Reads each input, asks `namer` for its candidates' names and stores the
// named candidates as views in `gallery`, one transaction per input (a
// failure leaves the inputs before it stored and nothing of it). Invalid
// names (see IsValidObjectName) and a names list of the wrong length are
// errors. Does not train: call TrainGallery afterwards. Throws
// objrec::Error naming the input that cannot be read.
std::vector<LearnedInput> LearnFromInputs(Gallery& gallery,
                                          const std::vector<Input>& inputs,
                                          const Namer& namer,
                                          const LearnOptions& options);

}  // namespace objrec
