#pragma once

#include <condition_variable>
#include <functional>
#include <future>
#include <mutex>
#include <queue>
#include <thread>
#include <vector>

namespace objrec {

// A fixed set of worker threads. Create one and pass it to the code that
// should run in parallel; there is no global pool. Thread-safe.
class ThreadPool {
 public:
  // The most worker threads a pool may have: 4 per hardware thread, at most
  // 256 (docs/limits.md). More would only add contention, and a typo such as
  // 100000 would start thousands of threads.
  static int MaxThreads();

  // `num_threads` 0 means one per hardware thread. Throws objrec::Error when
  // it is negative or above MaxThreads().
  explicit ThreadPool(int num_threads = 0);
  // Waits for queued work to finish, then joins the workers.
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int NumThreads() const { return static_cast<int>(workers_.size()); }

  // Queues `task`; the future rethrows what the task threw.
  std::future<void> Submit(std::function<void()> task);

  // Calls body(i) for i in [0, n), spread over the calling thread and the
  // workers, and waits for all of them. Rethrows the first exception a call
  // threw (indices not yet started are then skipped). May be nested: a body
  // may call ParallelFor on the same pool (the caller works through its own
  // indices instead of blocking, so nesting cannot deadlock). From outside
  // the pool at most NumThreads() threads run bodies at once (the caller and
  // NumThreads() - 1 workers).
  void ParallelFor(int n, const std::function<void(int)>& body);

 private:
  void WorkerLoop();

  std::vector<std::thread> workers_;
  std::queue<std::packaged_task<void()>> tasks_;
  std::mutex mutex_;
  std::condition_variable condition_;
  bool stopping_ = false;
};

}  // namespace objrec
