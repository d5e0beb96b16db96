#include "objrec/cli/progress.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>

namespace objrec::cli {

ProgressCallback TerminalProgress(std::FILE* stream) {
  struct State {
    std::mutex mutex;
    std::FILE* stream = nullptr;
    bool terminal = false;
    std::string stage;  // Plain lines only: the stage last told.
    std::chrono::steady_clock::time_point start =
        std::chrono::steady_clock::now();
  };
  auto state = std::make_shared<State>();
  state->stream = stream;
  state->terminal = isatty(fileno(stream)) != 0;
  return [state](const std::string& stage, int done, int total) {
    std::lock_guard<std::mutex> lock(state->mutex);
    const double seconds = std::chrono::duration<double>(
                               std::chrono::steady_clock::now() - state->start)
                               .count();
    const bool finished = total > 0 && done >= total;
    if (!state->terminal) {
      // Plain lines: a stage's start and its end only.
      if (stage != state->stage || finished) {
        std::fprintf(state->stream, "[%6.1f s] %s %d/%d\n", seconds,
                     stage.c_str(), done, total);
        std::fflush(state->stream);
      }
      state->stage = finished ? std::string() : stage;
      return;
    }
    // Every call redraws the current line, so a new stage draws over an
    // unfinished one (a log line may have replaced it already,
    // InitLogging); a finished stage's line is ended and stays.
    constexpr int kWidth = 24;
    const int filled =
        total > 0 ? std::min(kWidth, kWidth * std::max(done, 0) / total) : 0;
    const std::string bar =
        std::string(filled, '#') + std::string(kWidth - filled, '.');
    std::fprintf(state->stream, "\r%-32s [%s] %d/%d  %.0f s\033[K",
                 stage.c_str(), bar.c_str(), done, total, seconds);
    if (finished) std::fputc('\n', state->stream);
    std::fflush(state->stream);
  };
}

}  // namespace objrec::cli
