#pragma once

#include <CLI/CLI.hpp>
#include <exception>
#include <string>

namespace objrec::cli {

// Options every command shares, bound to the top-level program.
struct GlobalOptions {
  int threads = 0;                 // --threads: 0 = one per hardware thread.
  std::string log_level = "info";  // --log-level.
  uint64_t seed = 1;  // --seed: every random choice derives from it.
};

// Thrown by a command that went through a batch of inputs, reported each
// one that failed as an "objrec: error:" line on stderr and carried on with
// the others: main() exits with status 1 without printing more.
class FailuresReported : public std::exception {
 public:
  const char* what() const noexcept override {
    return "some inputs failed (reported above)";
  }
};

// Prints the one error line of a failed input of a batch, as main() would.
void ReportInputFailure(const std::string& message);

// Applies the global options (log level) at the start of a command.
void ApplyGlobalOptions(const GlobalOptions& global);

// Each Add*Command registers one subcommand on `app`. The callbacks run after
// parsing; they throw objrec::Error on bad input, which main() turns into a
// one-line message and a non-zero exit.
void AddInfoCommand(CLI::App& app, const GlobalOptions& global);
void AddSynthCommand(CLI::App& app, const GlobalOptions& global);
void AddDemoCommand(CLI::App& app, const GlobalOptions& global);
void AddSegmentCommand(CLI::App& app, const GlobalOptions& global);
void AddEvalCommand(CLI::App& app, const GlobalOptions& global);
void AddRecognizeCommand(CLI::App& app, const GlobalOptions& global);
// `objrec gallery init|list|show|add|rename|remove|export|import`.
void AddGalleryCommand(CLI::App& app, const GlobalOptions& global);
void AddLearnCommand(CLI::App& app, const GlobalOptions& global);
void AddTrainCommand(CLI::App& app, const GlobalOptions& global);
// `objrec eval fusion`, a subcommand of `eval`.
void AddEvalFusionCommand(CLI::App* eval, const GlobalOptions& global);

}  // namespace objrec::cli
