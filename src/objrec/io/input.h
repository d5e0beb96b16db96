#pragma once

#include <functional>
#include <string>
#include <vector>

#include "objrec/core/frame.h"
#include "objrec/io/camera_preset.h"

namespace objrec {

// One input of recognition, learning or segmentation: a path (an image, a
// frame folder or a PCD file; see DetectInputKind), or an RGB-D frame that a
// function produces (a colour + depth pair, a message of a recorded bag, a
// frame received from a sensor driver).
struct Input {
  Input() = default;
  // A path.
  Input(std::string path);  // NOLINT(google-explicit-constructor)
  Input(const char* path);  // NOLINT(google-explicit-constructor)
  // A frame produced by `read` (called once per use; it throws objrec::Error
  // for a frame it cannot produce); `name` names it in results and errors.
  Input(std::string name, std::function<Frame()> read);

  // The path, or the frame's name.
  std::string name;
  // Empty for a path.
  std::function<Frame()> read;

  // True when this is an RGB-D frame (a produced frame, a frame folder or a
  // PCD), false for an image. Throws objrec::Error like DetectInputKind.
  bool IsFrame() const;
  // The frame: read() with frame.source = name, or ReadFrame(name). Throws
  // objrec::Error naming the input.
  Frame ReadFrame() const;
};

// Each path as an Input.
std::vector<Input> PathInputs(const std::vector<std::string>& paths);

// Colour + depth pairs with the same cameras, colors[i] with depths[i], each
// named after its colour image and read with ReadFramePair. Throws
// objrec::Error when the lists differ in length or `camera` fails Check();
// the files themselves are read when the inputs are.
std::vector<Input> PairInputs(const std::vector<std::string>& colors,
                              const std::vector<std::string>& depths,
                              const PairCamera& camera);

}  // namespace objrec
