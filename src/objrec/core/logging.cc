#include "objrec/core/logging.h"

#include <spdlog/sinks/stdout_color_sinks.h>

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
  logger->set_pattern("[%l] %v");
  spdlog::set_default_logger(logger);
}

}  // namespace objrec
