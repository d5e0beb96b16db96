#pragma once

#include <string>
#include <vector>

#include "objrec/core/thread_pool.h"
#include "objrec/core/training_context.h"
#include "objrec/pipeline/learning.h"
#include "objrec/pipeline/recognition.h"

namespace objrec {

// The main job on built-in data, as a robot would run it: synthetic objects
// are each taught from ONE view the robot cuts out itself and a person only
// names, into a gallery; the recognizers and the fusion are trained; then
// new cluttered scenes (random poses, lighting, occlusion) are recognized,
// some holding objects that were never taught, which must be rejected.
struct DemoOptions {
  // Where everything goes (created): gallery.db, teach/<object>/ (the
  // teaching frames), scenes/scene_NNN/ (frame folders), annotated/ (the
  // recognized scenes) and results.json. A gallery.db left by an earlier
  // demo in this folder is replaced.
  std::string out_dir;
  // Objects taught (default 6) and objects never taught (default 2).
  int taught_objects = 6;
  int untaught_objects = 2;
  // Scenes of taught objects only (default 6) and scenes that also hold
  // every untaught object (default 2), with objects_per_scene objects each
  // (default 4); every second scene puts one object partly behind another.
  int scenes = 6;
  int untaught_scenes = 2;
  int objects_per_scene = 4;
  // Colour camera resolution over the depth camera's (default 2: 1280 x 960
  // colour with 640 x 480 depth, as in paper B).
  double color_scale = 2.0;
  uint64_t seed = 1;
  // How the gallery is trained (default: every default recognizer).
  RecognitionTrainingOptions training;
  // How frames become candidates.
  ViewLoadOptions input;

  // Throws objrec::Error when a value is out of range.
  void Check() const;
};

// One taught object's score over all scenes: a candidate named correctly
// is a true positive; a candidate named as it but showing something else
// (another object, an untaught one, the background) a false positive; a
// visible instance that is named otherwise, rejected, or not found by the
// segmentation a false negative.
struct DemoObjectScore {
  std::string name;
  int true_positives = 0, false_positives = 0, false_negatives = 0;
  double F1() const;
};

struct DemoReport {
  std::vector<std::string> taught, untaught;  // Object names.
  std::vector<DemoObjectScore> objects;       // Taught objects, in order.
  double mean_f1 = 0;
  // Candidates showing an untaught object: how many, how many were
  // rejected ("unknown"), how many were named as a taught object.
  int untaught_candidates = 0, untaught_rejected = 0, untaught_named = 0;
  // Candidates of taught objects rejected as unknown.
  int taught_rejected = 0;
  // Taught objects in view that no candidate covered (segmentation).
  int missed = 0;
  // Wall times: teaching (render, segment and store one view per object),
  // training, and per scene read + segment + recognize, seconds / ms.
  double teach_s = 0, train_s = 0;
  std::vector<double> scene_ms;
  GalleryTrainingReport training;
  std::vector<InputResult> results;
};

// Runs the demo on `pool`, telling `progress` about each stage. Throws
// objrec::Error when the output folder cannot be written.
DemoReport RunDemo(const DemoOptions& options, ThreadPool* pool,
                   const ProgressCallback& progress = {});

}  // namespace objrec
