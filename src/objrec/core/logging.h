#pragma once

#include <spdlog/spdlog.h>

#include <string>

namespace objrec {

// objrec logs through spdlog's default logger (to stderr). The program sets
// the level once at start-up; library code only logs.

// Sets the log level from one of trace, debug, info, warn, error, off.
// Throws objrec::Error listing the valid names for anything else.
void SetLogLevel(const std::string& level);

// Sends log output to stderr with objrec's compact pattern ("[info] ...");
// on a terminal each line first clears the line it is written on, which may
// hold a progress bar.
void InitLogging();

}  // namespace objrec

#define OBJREC_LOG_DEBUG(...) ::spdlog::debug(__VA_ARGS__)
#define OBJREC_LOG_INFO(...) ::spdlog::info(__VA_ARGS__)
#define OBJREC_LOG_WARN(...) ::spdlog::warn(__VA_ARGS__)
