#include "objrec/cli/synth_writer.h"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "objrec/cli/options.h"
#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/io/dataset.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/image_io.h"
#include "objrec/io/output.h"

namespace fs = std::filesystem;

namespace objrec::cli {
namespace {

nlohmann::json Matrix(const Eigen::Isometry3d& pose) {
  nlohmann::json out = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out.push_back(pose.matrix()(r, c));
  return out;
}

void WriteJson(const std::string& path, const nlohmann::json& json) {
  WriteOutputFile(path, JsonText(json));
}

cv::Mat To16U(const cv::Mat& labels) {
  cv::Mat out;
  labels.convertTo(out, CV_16UC1);
  return out;
}

}  // namespace

SynthDatasetSummary WriteSynthDataset(const std::string& dir,
                                      const SynthDatasetOptions& options) {
  if (options.scenes < 0 || options.objects < 1 || options.views < 0)
    throw Error("synth needs --scenes >= 0, --objects >= 1 and --views >= 0");
  CreateOutputFolder(dir + "/scenes");
  SynthDatasetSummary summary;
  summary.catalog = MakeCatalog(options.objects, options.seed);

  nlohmann::json catalog = nlohmann::json::array();
  for (const ObjectModel& m : summary.catalog) {
    catalog.push_back({{"label", m.label},
                       {"shape", ShapeName(m.shape)},
                       {"size_m", {m.size_m.x(), m.size_m.y(), m.size_m.z()}},
                       {"texture", TextureStyleName(m.texture_style)}});
  }
  WriteJson(dir + "/catalog.json",
            {{"seed", options.seed}, {"objects", catalog}});

  SceneOptions scene_options;
  scene_options.occlusion = options.occlusion;
  scene_options.room.enabled = options.room;
  if (options.color_scale > 0) {
    scene_options.separate_color_camera = true;
    scene_options.color_scale = options.color_scale;
  }
  RenderOptions render_options;
  render_options.depth_noise = options.depth_noise;

  for (int s = 0; s < options.scenes; ++s) {
    const uint64_t seed = options.seed * 1000003ULL + s;
    const SceneSpec spec =
        RandomScene(summary.catalog, options.objects, seed, scene_options);
    const RenderedScene scene = Render(spec, summary.catalog, render_options);
    char name[32];
    std::snprintf(name, sizeof name, "scene_%03d", s);
    const std::string scene_dir = dir + "/scenes/" + name;
    WriteFrameFolder(scene.frame, scene_dir);
    WriteImage(scene_dir + "/labels_color.png", To16U(scene.color_labels));
    if (options.room) WriteImage(scene_dir + "/surfaces.png", scene.surfaces);
    nlohmann::json objects = nlohmann::json::array();
    for (const ObjectGroundTruth& o : scene.objects) {
      objects.push_back({{"label", o.label},
                         {"label_value", o.label_value},
                         {"world_from_object", Matrix(o.world_from_object)},
                         {"camera_from_object", Matrix(o.camera_from_object)},
                         {"visible_pixels", o.visible_pixels},
                         {"visible_color_pixels", o.visible_color_pixels}});
    }
    nlohmann::json scene_json = {
        {"seed", seed},
        {"labels", "0 = no surface, 1 = table, label_value = object"},
        {"world_from_depth_camera", Matrix(scene.world_from_depth_camera)},
        {"objects", objects}};
    if (options.room) {
      scene_json["labels"] =
          "0 = background (no surface, floor, walls, table edges and legs, "
          "background furniture and the boxes on it), 1 = table top, "
          "label_value = object";
      scene_json["surfaces"] =
          "surfaces.png: 0 none, 1 table top, 2 object, 3 table body, "
          "4 floor, 5 wall, 6 furniture, 7 box on the furniture";
    }
    WriteJson(scene_dir + "/scene.json", scene_json);
    summary.scene_dirs.push_back(scene_dir);
    summary.scene_objects.push_back(scene.objects);
    OBJREC_LOG_INFO("scene {}/{} written to {}", s + 1, options.scenes,
                    scene_dir);
  }

  if (options.views > 0) {
    CreateOutputFolder(dir + "/views");
    CreateOutputFolder(dir + "/view_frames");
  }
  Dataset view_frames;
  view_frames.root = dir + "/view_frames";
  for (size_t m = 0; m < summary.catalog.size(); ++m) {
    for (int k = 0; k < options.views; ++k) {
      const uint64_t seed = options.seed * 7919ULL + m * 101 + k;
      const RenderedScene view =
          RenderTrainingView(summary.catalog, static_cast<int>(m), seed,
                             scene_options, render_options);
      const std::string name =
          summary.catalog[m].label + "__" + std::to_string(k);
      WriteFrameFolder(view.frame, dir + "/view_frames/" + name);
      view_frames.entries.push_back({dir + "/view_frames/" + name,
                                     summary.catalog[m].label,
                                     std::to_string(k)});
      const cv::Mat mask = LabelMask(view.color_labels, kLabelFirstObject);
      const cv::Rect box = cv::boundingRect(mask);
      if (box.area() == 0) continue;
      WriteImage(dir + "/views/" + name + ".png", view.frame.color(box));
      WriteImage(dir + "/views/" + name + "_mask.png", mask(box));
      summary.view_count++;
    }
  }
  // The training views as a dataset of frames, for `objrec recognize
  // --train DIR/view_frames`.
  if (!view_frames.entries.empty())
    WriteDatasetManifest(view_frames, view_frames.root);
  summary.view_frames_dir = view_frames.root;
  return summary;
}

}  // namespace objrec::cli
