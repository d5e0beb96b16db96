#pragma once

#include <mutex>
#include <string>

#include "objrec/core/training_context.h"

namespace objrec {

// Counts the steps of one stage as threads finish them and tells a
// ProgressCallback: about a hundred times over the stage at most, never a
// count smaller than one it already told, and always the last step
// (done == total). Nothing is told when the callback is empty or total is
// not positive. Step() is thread-safe.
class ProgressCounter {
 public:
  ProgressCounter(ProgressCallback progress, std::string stage, int total);

  // One more step done.
  void Step();

 private:
  ProgressCallback progress_;
  std::string stage_;
  int total_ = 0;
  int every_ = 1;
  std::mutex mutex_;
  int done_ = 0;
};

}  // namespace objrec
