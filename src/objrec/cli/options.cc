#include "objrec/cli/options.h"

#include <cstdio>
#include <filesystem>

#include "objrec/cli/commands.h"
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

void AddSegmentationOptions(CLI::App* command, SegmentationOptions& o,
                            std::string& method) {
  const std::string group = "Segmentation";
  command->add_option("--method", method, "paper, organized or split")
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

std::string FrameStem(const std::string& path) {
  std::filesystem::path p(path);
  while (!p.empty() && p.filename().empty())
    p = p.parent_path();  // Trailing '/'.
  std::error_code error;
  if (std::filesystem::is_directory(p, error)) return p.filename().string();
  return p.stem().string();
}

void ApplyGlobalOptions(const GlobalOptions& global) {
  SetLogLevel(global.log_level);
}

}  // namespace objrec::cli
