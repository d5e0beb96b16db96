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
  // `num_threads` <= 0 means one per hardware thread.
  explicit ThreadPool(int num_threads = 0);
  // Waits for queued work to finish, then joins the workers.
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int NumThreads() const { return static_cast<int>(workers_.size()); }

  // Queues `task`; the future rethrows what the task threw.
  std::future<void> Submit(std::function<void()> task);

  // Calls body(i) for i in [0, n), spread over the workers, and waits for all
  // of them. Rethrows the first exception a call threw. Must not be called
  // from inside a task of the same pool.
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
