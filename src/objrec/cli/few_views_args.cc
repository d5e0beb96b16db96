#include "objrec/cli/few_views_args.h"

#include "objrec/cli/options.h"

namespace objrec::cli {

void AddFewViewsOptions(CLI::App* command, FewViewsArgs& args,
                        const std::string& dataset_help) {
  command->add_option("--dataset", args.dataset, dataset_help)->required();
  auto* train_views =
      command
          ->add_option("--train-views", args.train_views,
                       "numbers of random training views per object")
          ->delimiter(',')
          ->capture_default_str();
  auto* fixed_views =
      command
          ->add_option("--fixed-views", args.fixed_views,
                       "train on exactly these view names of every object "
                       "(one run)")
          ->delimiter(',');
  train_views->excludes(fixed_views);
  command
      ->add_option("--mixed-views", args.mixed_views,
                   "with --fixed-views: every second object (in label order) "
                   "trains on these view names instead")
      ->delimiter(',')
      ->needs(fixed_views);
  command->add_option("--runs", args.runs, "random draws per number of views")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  command->add_option("--seed", args.seed,
                      "seed of the draws (default: the global --seed)");
  command->add_option("--objects", args.objects,
                      "only these objects: labels and ranges first..last in "
                      "natural order, comma-separated (obj2..obj50)");
  command->add_flag("--grey", args.grey, "turn every image grey first");
  command->add_flag("--rotate", args.rotate,
                    "also test on in-plane rotated copies (random angles) of "
                    "the test images");
  command->add_flag("--allow-paths-outside",
                    args.dataset_options.allow_paths_outside,
                    "let labels.csv name images outside the dataset folder");
  AddCropOptions(command, args.crop);
}

ViewsProtocolOptions FewViewsProtocol(const FewViewsArgs& args,
                                      uint64_t global_seed) {
  ViewsProtocolOptions options;
  options.train_views = args.train_views;
  options.fixed_views = args.fixed_views;
  options.mixed_views = args.mixed_views;
  options.runs = args.runs;
  options.seed = args.seed.value_or(global_seed);
  options.rotate = args.rotate;
  options.Check();
  args.crop.Check();
  return options;
}

std::vector<View> LoadFewViews(const FewViewsArgs& args, ThreadPool& pool) {
  ViewLoadOptions load;
  load.crop = args.crop;
  return LoadProtocolViews(args.dataset, args.dataset_options, load, args.grey,
                           args.objects, pool);
}

std::string FewViewsTitle(const FewViewsArgs& args) {
  return ProtocolTitle(args.dataset, args.grey, !args.fixed_views.empty());
}

}  // namespace objrec::cli
