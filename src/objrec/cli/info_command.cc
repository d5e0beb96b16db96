// objrec info FRAME...: what a frame holds.

#include <cmath>
#include <cstdio>
#include <set>

#include "objrec/cli/commands.h"
#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/io/frame_io.h"

namespace objrec::cli {
namespace {

void PrintCamera(const char* name, const Camera& camera) {
  std::printf("  %-6s %dx%d  fx %.2f fy %.2f cx %.2f cy %.2f", name,
              camera.width, camera.height, camera.fx, camera.fy, camera.cx,
              camera.cy);
  if (camera.HasDistortion()) {
    std::printf("  distortion");
    for (double d : camera.distortion) std::printf(" %.4g", d);
  }
  std::printf("\n");
}

void PrintFrame(const std::string& path) {
  const Frame frame = ReadFrame(path);
  const InputKind kind = DetectInputKind(path);
  std::printf("%s: %s frame, %dx%d\n", path.c_str(),
              kind == InputKind::kPcd ? "PCD" : "folder", frame.color.cols,
              frame.color.rows);
  PrintCamera("colour", frame.color_camera);
  PrintCamera("depth", frame.depth_camera);
  if (frame.IsRegistered()) {
    std::printf("  colour and depth share one camera\n");
  } else {
    const Eigen::Vector3d t = frame.color_from_depth.translation();
    const double angle_deg =
        Eigen::AngleAxisd(frame.color_from_depth.rotation()).angle() * 180.0 /
        M_PI;
    std::printf(
        "  color_from_depth: translation %.4f %.4f %.4f m, rotation %.3f deg\n",
        t.x(), t.y(), t.z(), angle_deg);
  }
  if (frame.world_from_camera) {
    const Eigen::Vector3d t = frame.world_from_camera->translation();
    std::printf("  world_from_camera: camera at %.4f %.4f %.4f m\n", t.x(),
                t.y(), t.z());
  }
  float lo = INFINITY, hi = 0.f;
  for (int v = 0; v < frame.depth.rows; ++v) {
    for (int u = 0; u < frame.depth.cols; ++u) {
      const float z = frame.DepthAt(u, v);
      if (z <= 0.f) continue;
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  }
  std::printf("  depth scale %.6g m/unit, valid depth %.1f%%",
              frame.depth_scale_m, 100.0 * frame.ValidDepthRatio());
  if (hi > 0.f) std::printf(", range %.3f-%.3f m", lo, hi);
  std::printf("\n");
  if (!frame.labels.empty()) {
    std::set<int> labels(frame.labels.begin<int>(), frame.labels.end<int>());
    labels.erase(0);
    std::printf("  ground-truth labels: %zu distinct non-zero\n",
                labels.size());
  }
}

}  // namespace

void AddInfoCommand(CLI::App& app, const GlobalOptions& global) {
  auto* command = app.add_subcommand(
      "info",
      "print a frame's sizes, cameras, valid-depth ratio and depth range");
  auto paths = std::make_shared<std::vector<std::string>>();
  command->add_option("FRAME", *paths, "frame folders or PCD files")
      ->required();
  command->callback([paths, &global] {
    ApplyGlobalOptions(global);
    // A bad frame is reported and the others are still described.
    int failures = 0;
    for (const auto& path : *paths) {
      try {
        PrintFrame(path);
      } catch (const InternalError&) {
        throw;
      } catch (const Error& e) {
        ReportInputFailure(e.what());
        ++failures;
      }
    }
    if (failures > 0) throw FailuresReported();
  });
}

}  // namespace objrec::cli
