// The objrec program: one executable, one subcommand per task.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <new>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "objrec/cli/commands.h"
#include "objrec/cli/config_file.h"
#include "objrec/cli/option_checks.h"
#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/message.h"
#include "objrec/core/thread_pool.h"
#include "objrec/core/version.h"

namespace {

// Prints `message` as the one line "objrec: <kind>: <message>" on stderr
// (escaped and shortened, see PrintableMessage) and returns `status`.
int Report(const char* kind, const std::string& message, int status) {
  std::fprintf(stderr, "objrec: %s: %s\n", kind,
               objrec::PrintableMessage(message).c_str());
  return status;
}

// Status 1 for everything a user's input or the system can cause; status 2
// only for a bug in objrec (a failed OBJREC_CHECK, an exception nobody
// expected).
int RunApp(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version.
    return app.exit(e);
  } catch (const CLI::ParseError& e) {  // The command line.
    return Report("error", e.what(), 1);
  } catch (const objrec::cli::FailuresReported&) {
    return 1;
  } catch (const objrec::InternalError& e) {
    return Report("internal error (a bug in objrec, please report it)",
                  e.what(), 2);
  } catch (const objrec::Error& e) {
    return Report("error", e.what(), 1);
  } catch (const std::bad_alloc&) {
    return Report("error", "out of memory", 1);
  } catch (const std::length_error& e) {
    return Report("error", std::string("input too large (") + e.what() + ")",
                  1);
  } catch (const std::filesystem::filesystem_error& e) {
    return Report("error", e.what(), 1);
  } catch (const nlohmann::json::exception& e) {
    return Report("error", e.what(), 1);
  } catch (const cv::Exception& e) {
    // e.what() and e.msg span lines; e.err is OpenCV's description alone.
    return Report("error", "OpenCV error in " + e.func + ": " + e.err, 1);
  } catch (const std::exception& e) {
    return Report("unexpected error (a bug in objrec, please report it)",
                  e.what(), 2);
  } catch (...) {
    return Report("unexpected error (a bug in objrec, please report it)",
                  "unknown exception", 2);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "objrec: learn household objects from a few RGB-D views and recognize "
      "them in cluttered scenes."};
  app.set_version_flag("--version", std::string("objrec ") + objrec::kVersion);
  app.require_subcommand(1);
  objrec::cli::AddConfigOption(app);

  objrec::cli::GlobalOptions global;
  const int max_threads = objrec::ThreadPool::MaxThreads();
  app.add_option("--threads", global.threads,
                 "worker threads, 0 (one per core) to " +
                     std::to_string(max_threads) + " (4 per core, at most 256)")
      ->check(objrec::cli::IntegerInRange(0, max_threads, "0 = one per core"));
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
  objrec::cli::AddGalleryCommand(app, global);
  objrec::cli::AddLearnCommand(app, global);
  objrec::cli::AddTrainCommand(app, global);

  objrec::InitLogging();
  return RunApp(app, argc, argv);
}
