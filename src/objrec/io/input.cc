#include "objrec/io/input.h"

#include <utility>

#include "objrec/core/error.h"
#include "objrec/io/frame_io.h"

namespace objrec {

Input::Input(std::string path) : name(std::move(path)) {}

Input::Input(const char* path) : name(path) {}

Input::Input(std::string name, std::function<Frame()> read)
    : name(std::move(name)), read(std::move(read)) {}

bool Input::IsFrame() const {
  return read || DetectInputKind(name) != InputKind::kImage;
}

Frame Input::ReadFrame() const {
  if (!read) return objrec::ReadFrame(name);
  Frame frame = read();
  frame.source = name;
  return frame;
}

std::vector<Input> PathInputs(const std::vector<std::string>& paths) {
  return std::vector<Input>(paths.begin(), paths.end());
}

std::vector<Input> PairInputs(const std::vector<std::string>& colors,
                              const std::vector<std::string>& depths,
                              const PairCamera& camera) {
  if (colors.size() != depths.size())
    throw Error("--color gives " + std::to_string(colors.size()) +
                " images but --depth " + std::to_string(depths.size()) +
                ": give one depth image per colour image");
  camera.Check();
  std::vector<Input> inputs;
  for (size_t i = 0; i < colors.size(); ++i) {
    inputs.emplace_back(colors[i],
                        [color = colors[i], depth = depths[i], camera] {
                          return ReadFramePair(color, depth, camera);
                        });
  }
  return inputs;
}

}  // namespace objrec
