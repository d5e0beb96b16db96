// camera.json: the file's bytes, then the frame's pixel-to-point geometry.

#include <cstdint>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "objrec/io/camera_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);
  objrec::fuzz::ExpectCleanOutcome([&] {
    objrec::Frame frame;
    objrec::ParseCameraJson(bytes, "camera.json", frame);
    // Every accepted camera must give finite geometry at its corners.
    const objrec::Camera& camera = frame.depth_camera;
    const Eigen::Vector3d point =
        frame.color_from_depth *
        camera.Unproject(camera.width - 1, camera.height - 1, 10.0);
    if (!point.allFinite()) std::abort();
  });
  return 0;
}
