// objrec segment FRAME...: object candidates of each frame.

#include <cstdio>
#include <nlohmann/json.hpp>

#include "objrec/cli/commands.h"
#include "objrec/cli/options.h"
#include "objrec/core/error.h"
#include "objrec/io/annotate.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/image_io.h"
#include "objrec/io/output.h"
#include "objrec/segmentation/segmenter.h"

namespace objrec::cli {
namespace {

struct SegmentArgs {
  InputArgs inputs;
  std::string method;  // Set from the options' default.
  SegmentationOptions options;
  std::string json_path;
  std::string annotate_dir;
  std::string labels_dir;
};

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Prints the candidates of the frame at `path` and returns its JSON entry.
nlohmann::json PrintResult(const std::string& path,
                           const SegmentationResult& result,
                           SegmentationMethod method) {
  std::printf("%s: %zu candidates (%s, %.1f ms)%s\n", path.c_str(),
              result.candidates.size(), SegmentationMethodName(method),
              result.time_ms, result.plane ? "" : "; no support plane found");
  nlohmann::json candidates = nlohmann::json::array();
  for (const Candidate& c : result.candidates) {
    const Eigen::Vector3d centroid =
        c.centroid.value_or(Eigen::Vector3d::Zero());
    const Eigen::Vector3d extent = c.extent.value_or(Eigen::Vector3d::Zero());
    std::printf(
        "  %2d  box %4d %4d %4d %4d  centroid %7.3f %7.3f %7.3f m  %6zu "
        "points\n",
        c.id, c.bbox.x, c.bbox.y, c.bbox.width, c.bbox.height, centroid.x(),
        centroid.y(), centroid.z(), c.points.size());
    nlohmann::json cj = {
        {"id", c.id},
        {"bbox", {c.bbox.x, c.bbox.y, c.bbox.width, c.bbox.height}},
        {"centroid_m", Vec(centroid)},
        {"extent_m", Vec(extent)},
        {"points", c.points.size()},
        {"mask_area", c.MaskArea()}};
    if (c.centroid_world) cj["centroid_world_m"] = Vec(*c.centroid_world);
    candidates.push_back(cj);
  }
  nlohmann::json fj = {{"input", path},
                       {"status", "ok"},
                       {"candidates", candidates},
                       {"time_ms", result.time_ms}};
  if (result.plane) {
    const Eigen::Vector4d& p = *result.plane;
    fj["plane"] = {p[0], p[1], p[2], p[3]};
    nlohmann::json polygon = nlohmann::json::array();
    for (const Eigen::Vector3d& corner : result.support_polygon)
      polygon.push_back(Vec(corner));
    fj["support_polygon_m"] = polygon;
  } else {
    fj["plane"] = nullptr;
  }
  return fj;
}

void WriteImages(const std::string& path, const Frame& frame,
                 const SegmentationResult& result, const SegmentArgs& args) {
  const std::string stem = FrameStem(path);
  if (!args.annotate_dir.empty())
    WriteImage(
        args.annotate_dir + "/" + stem + ".png",
        DrawSupportPolygon(DrawCandidates(frame.color, result.candidates),
                           frame.color_camera, result.support_polygon));
  if (!args.labels_dir.empty()) {
    cv::Mat labels16;
    result.labels.convertTo(labels16, CV_16UC1);
    WriteImage(args.labels_dir + "/" + stem + ".png", labels16);
  }
}

void Run(SegmentArgs& args) {
  FinishSegmentationOptions(args.options, args.method);
  const Segmenter segmenter(args.options);
  // Refuse an output folder that cannot be made before any work is done.
  if (!args.annotate_dir.empty()) CreateOutputFolder(args.annotate_dir);
  if (!args.labels_dir.empty()) CreateOutputFolder(args.labels_dir);
  const std::vector<Input> inputs = MakeInputs(args.inputs);
  nlohmann::json frames_json = nlohmann::json::array();
  int failures = 0;
  for (const Input& input : inputs) {
    const std::string& path = input.name;
    Frame frame;
    SegmentationResult result;
    try {
      frame = input.ReadFrame();
      result = segmenter.Segment(frame);
    } catch (const InternalError&) {
      throw;  // A bug stops the batch.
    } catch (const Error& e) {
      // A bad input is reported and recorded; the others carry on. Output
      // errors (below) stop the batch: they would hit every input.
      ReportInputFailure(e.what());
      frames_json.push_back(
          {{"input", path}, {"status", "error"}, {"error", e.what()}});
      ++failures;
      continue;
    }
    frames_json.push_back(PrintResult(path, result, args.options.method));
    WriteImages(path, frame, result, args);
  }
  if (!args.json_path.empty())
    WriteOutputFile(args.json_path,
                    JsonText(nlohmann::json{{"frames", frames_json}}));
  if (failures > 0) throw FailuresReported();
}

}  // namespace

void AddSegmentCommand(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<SegmentArgs>();
  args->method = SegmentationMethodName(args->options.method);
  auto* command = app.add_subcommand(
      "segment",
      "cut object candidates out of RGB-D frames (support plane + clusters)");
  AddInputOptions(command, args->inputs, "frame folders or PCD files");
  command->add_option("--json", args->json_path,
                      "write the candidates as JSON to this file");
  command->add_option(
      "--annotate", args->annotate_dir,
      "write each colour image with masks, boxes and ids to this folder");
  command->add_option(
      "--labels-out", args->labels_dir,
      "write a 16-bit label PNG per frame (depth grid, id + 1) to this folder");
  AddSegmentationOptions(command, args->options, args->method);
  command->callback([args, &global] {
    ApplyGlobalOptions(global);
    Run(*args);
  });
}

}  // namespace objrec::cli
