#include "objrec/core/progress.h"

#include <algorithm>
#include <utility>

namespace objrec {

ProgressCounter::ProgressCounter(ProgressCallback progress, std::string stage,
                                 int total)
    : progress_(std::move(progress)),
      stage_(std::move(stage)),
      total_(total),
      every_(std::max(1, total / 100)) {
  if (progress_ && total_ > 0) progress_(stage_, 0, total_);
}

void ProgressCounter::Step() {
  if (!progress_ || total_ <= 0) return;
  // Counting and telling under one lock keeps the told counts in order.
  std::lock_guard<std::mutex> lock(mutex_);
  if (done_ >= total_) return;
  ++done_;
  if (done_ % every_ == 0 || done_ == total_) progress_(stage_, done_, total_);
}

}  // namespace objrec
