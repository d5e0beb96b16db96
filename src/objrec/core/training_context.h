#pragma once

#include <cstdint>
#include <functional>

#include "objrec/core/random.h"
#include "objrec/core/thread_pool.h"

namespace objrec {

// What every training call gets besides its data: where to run in parallel
// and the seed of its random choices. A trained model depends only on the
// data, the options and `seed`, never on the number of threads.
struct TrainingContext {
  // Workers for parallel steps; nullptr runs everything on the calling
  // thread. Not owned.
  ThreadPool* pool = nullptr;
  // Seed of every random choice of the training (default 1).
  uint64_t seed = 1;

  // The same pool with a seed for the sub-task `purpose` (MixSeed).
  TrainingContext Derive(uint64_t purpose, uint64_t index = 0) const {
    return {pool, MixSeed(seed, purpose, index)};
  }
  // body(i) for i in [0, n): on the pool when there is one (nesting is
  // allowed, see ThreadPool::ParallelFor), else in order on this thread.
  void ParallelFor(int n, const std::function<void(int)>& body) const {
    if (pool) {
      pool->ParallelFor(n, body);
    } else {
      for (int i = 0; i < n; ++i) body(i);
    }
  }
};

}  // namespace objrec
