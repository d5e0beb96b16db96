// The objrec program: one executable, one subcommand per task.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "objrec/cli/commands.h"
#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/version.h"

int main(int argc, char** argv) {
  CLI::App app{
      "objrec: learn household objects from a few RGB-D views and recognize "
      "them in cluttered scenes."};
  app.set_version_flag("--version", std::string("objrec ") + objrec::kVersion);
  app.require_subcommand(1);
  app.set_config(
      "--config", "",
      "read options from a TOML/INI file (same keys as the options)");

  objrec::cli::GlobalOptions global;
  app.add_option("--threads", global.threads,
                 "worker threads (0 = one per core)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--log-level", global.log_level,
                 "trace, debug, info, warn, error or off")
      ->capture_default_str();
  app.add_option("--seed", global.seed, "seed of every random choice")
      ->capture_default_str();

  objrec::cli::AddInfoCommand(app, global);
  objrec::cli::AddSynthCommand(app, global);
  objrec::cli::AddDemoCommand(app, global);
  objrec::cli::AddSegmentCommand(app, global);
  objrec::cli::AddEvalCommand(app, global);
  objrec::cli::AddRecognizeCommand(app, global);

  objrec::InitLogging();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const objrec::Error& e) {
    std::fprintf(stderr, "objrec: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "objrec: unexpected error: %s\n", e.what());
    return 2;
  }
  return 0;
}
