#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "objrec/synth/object_model.h"
#include "objrec/synth/render.h"
#include "objrec/synth/scene.h"

namespace objrec::cli {

// What `objrec synth` writes.
struct SynthDatasetOptions {
  int scenes = 5;           // Cluttered scenes.
  int objects = 6;          // Objects in the catalog; every scene shows all.
  int views = 4;            // Single-object training views per object.
  uint64_t seed = 1;        // Everything derives from it.
  double color_scale = 0;   // > 0: a separate colour camera at this scale.
  bool occlusion = false;   // Put one object partly behind another.
  bool room = false;        // Scenes in a room (SceneOptions::room).
  bool depth_noise = true;  // Kinect-like depth noise.
};

// Summary of a written data set.
struct SynthDatasetSummary {
  std::vector<ObjectModel> catalog;
  std::vector<std::string> scene_dirs;
  std::vector<std::vector<ObjectGroundTruth>> scene_objects;
  int view_count = 0;
  // The folder of the training views as frames, with their labels.csv.
  std::string view_frames_dir;
};

// Writes, under `dir`: catalog.json; scenes/scene_NNN/ frame folders
// (color.png, depth.png, camera.json, labels.png, labels_color.png,
// scene.json with the objects' poses; with `room` also surfaces.png, the
// RenderedScene::surfaces image); views/<label>__<k>.png with
// <label>__<k>_mask.png (a crop data set in COIL naming); view_frames/
// <label>__<k>/ (the training views as RGB-D frames, listed in
// view_frames/labels.csv). Deterministic per seed.
SynthDatasetSummary WriteSynthDataset(const std::string& dir,
                                      const SynthDatasetOptions& options);

}  // namespace objrec::cli
