// --config files: the input is the text of a config file, read by objrec's
// checked TOML reader for a program with the kinds of options objrec has
// (integers with a range, floats, strings, lists, flags, nested commands).

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "objrec/cli/config_file.h"
#include "objrec/cli/option_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static objrec::fuzz::ScratchFolder scratch("config");
  const std::filesystem::path file = scratch.Fresh() / "objrec.toml";
  objrec::fuzz::WriteFile(file, objrec::fuzz::AsText(data, size));

  CLI::App app{"fuzz"};
  objrec::cli::AddConfigOption(app);
  int threads = 0;
  uint64_t seed = 1;
  std::string log_level = "info";
  app.add_option("--threads", threads)
      ->check(objrec::cli::IntegerInRange(0, 8));
  app.add_option("--seed", seed);
  app.add_option("--log-level", log_level);
  auto* segment = app.add_subcommand("segment");
  double voxel_size_m = 0.01;
  int iterations = 100;
  std::string method = "split";
  std::vector<std::string> frames;
  segment->add_option("--voxel_size_m", voxel_size_m);
  segment->add_option("--plane_max_iterations", iterations);
  segment->add_option("--method", method);
  segment->add_option("FRAME", frames);
  auto* eval = app.add_subcommand("eval");
  auto* views = eval->add_subcommand("views");
  std::vector<int> train_views;
  bool rotate = false;
  views->add_option("--train-views", train_views)->delimiter(',');
  views->add_flag("--rotate", rotate);

  const std::string path = file.string();
  const char* argv[] = {"fuzz", "--config", path.c_str(), "segment", "x"};
  try {
    objrec::fuzz::ExpectCleanOutcome([&] { app.parse(5, argv); });
  } catch (const CLI::ParseError&) {
    // The parser's own errors (a missing required value, ...) become one
    // "objrec: error:" line in main(), like objrec::Error.
  }
  return 0;
}
