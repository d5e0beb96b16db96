#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "objrec/core/frame.h"

namespace objrec {

// camera.json describes the cameras of an RGB-D frame (docs/formats.md):
//
//   { "version": 1,                       // optional; only 1 is known
//     "depth_scale_m": 0.001,             // optional, metres per depth unit,
//                                         // default 0.001
//     "color": {"width": 640, "height": 480, "fx": 525, "fy": 525,
//               "cx": 319.5, "cy": 239.5,
//               "distortion": [k1, k2, p1, p2, k3]},  // distortion optional
//     "depth": {...same fields...},       // optional: absent = same camera
//                                         // as "color"
//     "color_from_depth": [16 numbers],   // optional, row-major 4x4 rigid
//                                         // transform (metres), default I
//     "world_from_camera": [16 numbers]   // optional pose of the colour
//   }                                     // camera in a world frame
//
// width/height are pixels, fx/fy/cx/cy pixels with (0, 0) the centre of the
// top-left pixel, distortion OpenCV's coefficients (4, 5, 8, 12 or 14).
// Unknown keys are ignored. Bounds (docs/limits.md): width and height in
// [1, 10^6] with width x height at most limits::kMaxImagePixels; fx, fy in
// (0, 10^6]; |cx|, |cy| and each distortion coefficient at most 10^6;
// depth_scale_m in (0, 1]; each translation component at most 10^4 m.

// Reads camera.json at `path` into frame.color_camera, frame.depth_camera,
// frame.depth_scale_m, frame.color_from_depth and frame.world_from_camera
// (reset when absent); other members are untouched. Throws objrec::Error
// naming the file and the field for invalid JSON, missing required fields
// (width/height/fx/fy/cx/cy of "color" and of "depth" when given), wrong
// types, numbers out of the bounds above (1e400 included), a "version"
// other than 1, or a 4x4 matrix that is not a rigid transform. The file may
// hold at most limits::kMaxTextFileBytes bytes.
void ReadCameraJson(const std::string& path, Frame& frame);

// ReadCameraJson of the content `bytes` of a camera.json; `path` names it in
// errors.
void ParseCameraJson(const std::vector<uint8_t>& bytes, const std::string& path,
                     Frame& frame);

// Writes the cameras, depth scale and extrinsics of `frame` to `path` in the
// format above; "depth" is written only when it differs from the colour
// camera and "world_from_camera" only when set. Numbers are written so that
// ReadCameraJson gives back exactly the same doubles. Throws objrec::Error
// naming the file when it cannot be written.
void WriteCameraJson(const Frame& frame, const std::string& path);

}  // namespace objrec
