#include "objrec/core/logging.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <unistd.h>

#include "objrec/core/error.h"

namespace objrec {

void SetLogLevel(const std::string& level) {
  static const char* kNames[] = {"trace", "debug", "info",
                                 "warn",  "error", "off"};
  static const spdlog::level::level_enum kLevels[] = {
      spdlog::level::trace, spdlog::level::debug, spdlog::level::info,
      spdlog::level::warn,  spdlog::level::err,   spdlog::level::off};
  for (int i = 0; i < 6; ++i) {
    if (level == kNames[i]) {
      spdlog::set_level(kLevels[i]);
      return;
    }
  }
  throw Error("unknown log level '" + level +
              "' (valid: trace, debug, info, warn, error, off)");
}

void InitLogging() {
  auto logger = spdlog::stderr_color_mt("objrec");
  // On a terminal a line first clears the one it is written on, so that a
  // log line replaces a progress bar (cli::TerminalProgress) being drawn
  // there instead of running on after it; the bar is drawn again below.
  logger->set_pattern(isatty(STDERR_FILENO) ? "\r\033[K[%l] %v" : "[%l] %v");
  spdlog::set_default_logger(logger);
}

}  // namespace objrec
