// objrec demo: the main job on built-in data (eval/demo.h). Synthetic
// objects are each taught from one view the robot cuts out itself into a
// gallery, the recognizers and the fusion are trained, and new cluttered
// scenes, some with objects never taught, are recognized and scored.

#include <cstdio>

#include "objrec/cli/commands.h"
#include "objrec/cli/progress.h"
#include "objrec/core/thread_pool.h"
#include "objrec/eval/demo.h"
#include "objrec/pipeline/learning.h"

namespace objrec::cli {
namespace {

void Run(DemoOptions options, const GlobalOptions& global) {
  options.seed = global.seed;
  ThreadPool pool(global.threads);
  std::printf(
      "objrec demo: %d synthetic objects taught from ONE automatically cut-out "
      "view each,\n%d more never taught; %d new cluttered scenes, %d of them "
      "with the untaught objects (seed %llu)\n",
      options.taught_objects, options.untaught_objects,
      options.scenes + options.untaught_scenes, options.untaught_scenes,
      static_cast<unsigned long long>(options.seed));
  std::fflush(stdout);
  const DemoReport r = RunDemo(options, &pool, TerminalProgress());

  std::printf("\ntaught:   ");
  for (const std::string& name : r.taught) std::printf(" %s", name.c_str());
  std::printf("\nuntaught: ");
  for (const std::string& name : r.untaught) std::printf(" %s", name.c_str());
  std::string specs;
  for (const std::string& spec : r.training.specs)
    specs += (specs.empty() ? "" : ", ") + spec;
  std::printf("\n\n1. taught %zu objects (1 view each) in %.1f s\n",
              r.taught.size(), r.teach_s);
  std::printf("2. trained %s and the fusion in %.1f s\n", specs.c_str(),
              r.train_s);
  double total_ms = 0;
  for (double ms : r.scene_ms) total_ms += ms;
  const double per_scene =
      r.scene_ms.empty() ? 0 : total_ms / r.scene_ms.size();
  std::printf(
      "3. recognized %zu scenes: %.0f ms per scene (read, segment, "
      "every recognizer, fusion)\n\n",
      r.scene_ms.size(), per_scene);
  std::printf("   %-24s %4s %4s %4s %6s\n", "object", "TP", "FP", "FN", "F1");
  for (const DemoObjectScore& o : r.objects)
    std::printf("   %-24s %4d %4d %4d %6.3f\n", o.name.c_str(),
                o.true_positives, o.false_positives, o.false_negatives, o.F1());
  std::printf("   %-24s %21.3f\n\n", "mean F1", r.mean_f1);
  std::printf(
      "   untaught objects: %d candidates, %d rejected as unknown, %d "
      "named as a taught object\n",
      r.untaught_candidates, r.untaught_rejected, r.untaught_named);
  std::printf(
      "   taught objects rejected as unknown: %d; missed by the "
      "segmentation: %d\n",
      r.taught_rejected, r.missed);
  std::printf(
      "\nwrote %s/gallery.db, %s/annotated/*.png and "
      "%s/results.json\n",
      options.out_dir.c_str(), options.out_dir.c_str(),
      options.out_dir.c_str());
}

}  // namespace

void AddDemoCommand(CLI::App& app, const GlobalOptions& global) {
  auto options = std::make_shared<DemoOptions>();
  options->out_dir = "objrec_demo";
  auto* command = app.add_subcommand(
      "demo",
      "the main job on built-in synthetic data: teach objects from one view "
      "each, recognize them in new scenes, reject objects never taught");
  command->add_option("--out", options->out_dir, "output folder")
      ->capture_default_str();
  command->add_option("--taught", options->taught_objects, "objects taught")
      ->capture_default_str();
  command
      ->add_option("--untaught", options->untaught_objects,
                   "objects never taught (shown in the last scenes)")
      ->capture_default_str();
  command
      ->add_option("--scenes", options->scenes, "scenes of taught objects only")
      ->capture_default_str();
  command
      ->add_option("--untaught-scenes", options->untaught_scenes,
                   "scenes that also hold every untaught object")
      ->capture_default_str();
  command
      ->add_option("--objects-per-scene", options->objects_per_scene,
                   "objects in each scene")
      ->capture_default_str();
  command
      ->add_option("--target-far", options->training.fusion.target_false_accept,
                   "calibrate the rejection threshold to this false-accept "
                   "rate of unknown objects (0 = the fixed threshold)")
      ->capture_default_str();
  command
      ->add_option("--unknown-negatives",
                   options->training.fusion.unknown_negatives,
                   "negatives per training sample taken as an untaught object "
                   "(0 = none; docs/fusion.md)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  command
      ->add_option("--unknown-objects",
                   options->training.stacking.unknown_objects,
                   "hold this fraction of the taught objects out of one fold's "
                   "recognizers, as real unknowns for the fusion to learn from "
                   "and calibrate on (docs/fusion.md)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.5));
  command->callback([options, &global] {
    ApplyGlobalOptions(global);
    Run(*options, global);
  });
}

}  // namespace objrec::cli
