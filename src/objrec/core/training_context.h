#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>

#include "objrec/core/random.h"
#include "objrec/core/thread_pool.h"

namespace objrec {

// Told how far long work has come: a stage's name, the steps done and the
// steps in all. May be called from any thread (it must be thread-safe) and
// must not throw.
using ProgressCallback =
    std::function<void(const std::string& stage, int done, int total)>;

// What every training call gets besides its data: where to run in parallel,
// the seed of its random choices and whom to tell about progress. A trained
// model depends only on the data, the options and `seed`, never on the
// number of threads.
struct TrainingContext {
  TrainingContext() = default;
  TrainingContext(ThreadPool* pool, uint64_t seed = 1,
                  ProgressCallback progress = {})
      : pool(pool), seed(seed), progress(std::move(progress)) {}

  // Workers for parallel steps; nullptr runs everything on the calling
  // thread. Not owned.
  ThreadPool* pool = nullptr;
  // Seed of every random choice of the training (default 1).
  uint64_t seed = 1;
  // Progress of the long stages (empty: nobody listens).
  ProgressCallback progress;

  // The same pool and listener with a seed for the sub-task `purpose`
  // (MixSeed).
  TrainingContext Derive(uint64_t purpose, uint64_t index = 0) const {
    return {pool, MixSeed(seed, purpose, index), progress};
  }
  // Reports progress when somebody listens.
  void Report(const std::string& stage, int done, int total) const {
    if (progress) progress(stage, done, total);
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
