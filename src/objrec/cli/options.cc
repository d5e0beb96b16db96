#include "objrec/cli/options.h"

#include <algorithm>
#include <cstdio>

#include "objrec/cli/commands.h"
#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/message.h"

namespace objrec::cli {

void AddCropOptions(CLI::App* command, CropOptions& options,
                    const std::string& group) {
  command
      ->add_option("--mask_threshold", options.mask_threshold,
                   "images without a mask file: object where max(B,G,R) > this")
      ->capture_default_str()
      ->group(group);
  command
      ->add_option("--clean_up_radius_px", options.clean_up_radius_px,
                   "images: radius of the mask's opening and closing")
      ->capture_default_str()
      ->group(group);
  command
      ->add_flag("--whole_image", options.whole_image,
                 "images: the whole image is the object")
      ->group(group);
}

void AddInputOptions(CLI::App* command, InputArgs& args,
                     const std::string& paths_help) {
  command->add_option("INPUT", args.paths, paths_help);
  const std::string group = "Input";
  std::string presets;
  for (const std::string& name : CameraPresetNames())
    presets += (presets.empty() ? "" : ", ") + name;
  command
      ->add_option("--color", args.colors,
                   "colour images of colour + depth pairs (registered; no "
                   "camera.json needed), with --depth and --camera or "
                   "--intrinsics")
      ->group(group);
  command
      ->add_option("--depth", args.depths,
                   "the 16-bit depth images of the --color images, in order")
      ->group(group);
  command
      ->add_option(
          "--camera", args.camera.camera,
          "the pairs' camera: a preset (" + presets + ") or a camera.json file")
      ->group(group);
  command
      ->add_option("--intrinsics", args.camera.intrinsics,
                   "the pairs' camera: fx,fy,cx,cy[,depth_scale_m] in pixels "
                   "(depth scale default 0.001 m per unit)")
      ->delimiter(',')
      ->group(group);
}

std::vector<Input> MakeInputs(const InputArgs& args) {
  std::vector<Input> inputs = PathInputs(args.paths);
  const bool pairs = !args.colors.empty() || !args.depths.empty();
  if (!pairs && !args.camera.empty())
    throw Error(
        "--camera and --intrinsics describe --color/--depth pairs; a frame "
        "folder has its camera.json and a PCD file its own points");
  if (pairs) {
    std::vector<Input> more = PairInputs(args.colors, args.depths, args.camera);
    inputs.insert(inputs.end(), more.begin(), more.end());
  }
  if (inputs.empty())
    throw Error("no input: give INPUT paths or --color/--depth pairs");
  return inputs;
}

void AddSegmentationOptions(CLI::App* command, SegmentationOptions& o,
                            std::string& method) {
  const std::string group = "Segmentation";
  command->add_option("--method", method, "paper, organized, split or objects")
      ->capture_default_str()
      ->group(group);
  auto add = [&](const char* name, auto& field, const char* help) {
    command->add_option(std::string("--") + name, field, help)
        ->capture_default_str()
        ->group(group);
  };
  add("min_depth_m", o.min_depth_m, "nearest depth used, metres");
  add("max_depth_m", o.max_depth_m, "farthest depth used, metres");
  add("plane_threshold_m", o.plane_threshold_m,
      "RANSAC plane inlier threshold, metres");
  add("plane_max_iterations", o.plane_max_iterations, "RANSAC iterations");
  add("plane_min_inlier_ratio", o.plane_min_inlier_ratio,
      "smallest share of the points the support plane must hold");
  add("plane_min_area_m2", o.plane_min_area_m2,
      "smallest area of the support plane's inliers, m^2 (smaller = an object "
      "face)");
  add("min_height_m", o.min_height_m,
      "object points lie higher than this above the plane");
  add("min_height_slope_per_m", o.min_height_slope_per_m,
      "growth of min_height_m with z^2 (depth noise), m per m^2");
  add("max_height_m", o.max_height_m, "and lower than this");
  add("hull_margin_m", o.hull_margin_m,
      "margin around the plane inliers' hull, metres");
  add("support_join_gap_m", o.support_join_gap_m,
      "plane inliers closer than this join one support surface; the one with "
      "the most inliers is the table, metres");
  add("support_rim_band_m", o.support_rim_band_m,
      "a candidate's points count as inside the support polygon this far "
      "from its rim, metres");
  add("support_min_inside_share", o.support_min_inside_share,
      "smallest share of a candidate's points inside the support polygon "
      "(walls rising from the rim have none; 0 = keep all)");
  add("support_max_gap_m", o.support_max_gap_m,
      "a candidate whose bottom is this high above the plane with nothing "
      "under it hangs in the air and is dropped, metres (0 = keep all)");
  add("support_floating_rim_m", o.support_floating_rim_m,
      "... when most of it is this close to the support polygon's rim, "
      "metres");
  add("voxel_size_m", o.voxel_size_m, "paper: voxel grid leaf size, metres");
  add("cluster_tolerance_m", o.cluster_tolerance_m,
      "paper: Euclidean cluster tolerance, metres");
  add("min_cluster_voxels", o.min_cluster_voxels,
      "paper: smallest cluster, voxels");
  add("min_cluster_pixels", o.min_cluster_pixels,
      "organized/split: smallest cluster, depth pixels");
  add("plane_subsample_step", o.plane_subsample_step,
      "organized/split: plane-fit pixel step");
  add("neighbor_distance_m", o.neighbor_distance_m,
      "organized/split: neighbour join distance at z = 0, metres");
  add("neighbor_distance_slope_per_m", o.neighbor_distance_slope_per_m,
      "organized/split: growth of the join distance per z^2");
  add("normal_radius_m", o.normal_radius_m,
      "split: normal estimation radius, metres");
  add("crease_angle_deg", o.crease_angle_deg,
      "split: concave crease angle that cuts, degrees");
  add("min_piece_area_m2", o.min_piece_area_m2,
      "split: smaller pieces cut off by a crease join their neighbour, m^2");
  add("objects_color_crease_angle_deg", o.objects_color_crease_angle_deg,
      "objects: a fold this sharp, not clearly convex, cuts where the colours "
      "differ, degrees");
  add("objects_color_cut_delta", o.objects_color_cut_delta,
      "objects: CIELAB chroma difference across such a fold that cuts (0 = "
      "never)");
  add("objects_footprint_overlap", o.objects_footprint_overlap,
      "objects: touching pieces whose footprints share this much of the "
      "smaller one join (a container's inside and outside)");
  add("objects_ambiguous_overlap", o.objects_ambiguous_overlap,
      "objects: ... or this much when their colours are alike");
  add("objects_attachment_ratio", o.objects_attachment_ratio,
      "objects: a touching piece this small relative to its neighbour, of "
      "alike colour, joins it (a handle)");
  add("objects_stack_tolerance_m", o.objects_stack_tolerance_m,
      "objects: a piece whose bottom is above the other's top minus this "
      "stands on it and stays apart, metres");
  add("objects_color_similarity", o.objects_color_similarity,
      "objects: colour histogram intersection above which colours are alike");
  add("objects_height_tolerance_m", o.objects_height_tolerance_m,
      "objects: separate pieces with tops this close may be one occluded "
      "object, metres");
  add("objects_max_gap_m", o.objects_max_gap_m,
      "objects: largest 3-D gap between the pieces of an occluded object, "
      "metres");
  add("objects_min_gap_cover", o.objects_min_gap_cover,
      "objects: share of the image gap a nearer candidate must cover");
  add("objects_rim_residual", o.objects_rim_residual,
      "objects: pieces whose rims fit one circle this well (RMS, times its "
      "radius) are one container's inside and outside (0 = off)");
  add("objects_flush_split", o.objects_flush_split,
      "objects: split a piece that is two objects of different colour "
      "standing flush (true/false)");
  add("objects_flush_min_share", o.objects_flush_min_share,
      "objects: ... each colour one region of at least this share of the "
      "piece");
  add("mask_growth_factor", o.mask_growth_factor,
      "colour mask growing, times the mean neighbour distance");
  add("occlusion_tolerance_m", o.occlusion_tolerance_m,
      "colour mask depth test tolerance, metres");
}

void FinishSegmentationOptions(SegmentationOptions& options,
                               const std::string& method) {
  options.method = ParseSegmentationMethod(method);
  options.Check();
}

void ReportInputFailure(const std::string& message) {
  std::fprintf(stderr, "objrec: error: %s\n",
               PrintableMessage(message).c_str());
}

void ApplyGlobalOptions(const GlobalOptions& global) {
  SetLogLevel(global.log_level);
}

}  // namespace objrec::cli
