// objrec synth: write synthetic tabletop scenes with exact ground truth.

#include <cstdio>

#include "objrec/cli/commands.h"
#include "objrec/cli/synth_writer.h"

namespace objrec::cli {

void AddSynthCommand(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<SynthDatasetOptions>();
  auto out = std::make_shared<std::string>();
  auto seed = std::make_shared<int64_t>(-1);
  auto* command = app.add_subcommand("synth",
                                     "render synthetic tabletop scenes and "
                                     "training views with exact ground truth");
  command->add_option("--out", *out, "output folder")->required();
  command->add_option("--scenes", options->scenes, "cluttered scenes")
      ->capture_default_str();
  command
      ->add_option("--objects", options->objects,
                   "objects in the catalog (all in each scene)")
      ->capture_default_str();
  command
      ->add_option("--views", options->views,
                   "single-object training views per object")
      ->capture_default_str();
  command->add_option("--seed", *seed, "seed (default: the global --seed)");
  command
      ->add_option(
          "--color-scale", options->color_scale,
          "render colour with a separate camera at this scale (0 = registered)")
      ->capture_default_str();
  command->add_flag("--occlusion", options->occlusion,
                    "put one object partly behind another");
  command->add_flag("--room", options->room,
                    "put the table in a room (walls, floor, table legs, "
                    "background furniture), seen by a robot's head camera");
  command->add_flag("!--no-noise", options->depth_noise,
                    "exact depth without sensor noise");
  command->callback([options, out, seed, &global] {
    ApplyGlobalOptions(global);
    options->seed = *seed >= 0 ? static_cast<uint64_t>(*seed) : global.seed;
    const SynthDatasetSummary summary = WriteSynthDataset(*out, *options);
    std::printf(
        "wrote %zu scenes with %zu objects each and %d training views to %s\n",
        summary.scene_dirs.size(), summary.catalog.size(), summary.view_count,
        out->c_str());
    for (const ObjectModel& m : summary.catalog) {
      std::printf("  %-24s %-8s %.3f x %.3f x %.3f m  %s\n", m.label.c_str(),
                  ShapeName(m.shape).c_str(), m.size_m.x(), m.size_m.y(),
                  m.size_m.z(), TextureStyleName(m.texture_style).c_str());
    }
  });
}

}  // namespace objrec::cli
