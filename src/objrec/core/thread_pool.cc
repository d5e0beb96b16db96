#include "objrec/core/thread_pool.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <memory>
#include <string>

#include "objrec/core/error.h"

namespace objrec {

int ThreadPool::MaxThreads() {
  const int cores = static_cast<int>(
      std::clamp(std::thread::hardware_concurrency(), 1u, 64u));
  return std::min(256, 4 * cores);
}

ThreadPool::ThreadPool(int num_threads) {
  if (num_threads < 0 || num_threads > MaxThreads())
    throw Error("thread pool: " + std::to_string(num_threads) +
                " threads requested; the range is 0 (one per core) to " +
                std::to_string(MaxThreads()) + " (4 per core, at most 256)");
  if (num_threads == 0) {
    num_threads = std::max(1u, std::thread::hardware_concurrency());
  }
  for (int i = 0; i < num_threads; ++i) {
    workers_.emplace_back([this] { WorkerLoop(); });
  }
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  condition_.notify_all();
  for (auto& worker : workers_) worker.join();
}

std::future<void> ThreadPool::Submit(std::function<void()> task) {
  std::packaged_task<void()> packaged(std::move(task));
  std::future<void> future = packaged.get_future();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    tasks_.push(std::move(packaged));
  }
  condition_.notify_one();
  return future;
}

void ThreadPool::ParallelFor(int n, const std::function<void(int)>& body) {
  if (n <= 0) return;
  if (n == 1 || NumThreads() == 1) {
    for (int i = 0; i < n; ++i) body(i);
    return;
  }
  // Helpers may start after the caller has returned (when every worker was
  // busy); they then find no index left and touch neither `body` nor the
  // caller's stack, only this shared state. A thread registers as active
  // before it claims an index, so once every index is claimed the caller
  // only waits for bodies that are already running.
  struct State {
    std::atomic<int> next{0};
    std::mutex mutex;
    std::condition_variable done;
    int active = 0;
    std::exception_ptr error;
  };
  auto state = std::make_shared<State>();
  const std::function<void(int)>* body_ptr = &body;
  auto work = [state, body_ptr, n] {
    {
      std::lock_guard<std::mutex> lock(state->mutex);
      ++state->active;
    }
    for (int i = state->next++; i < n; i = state->next++) {
      try {
        (*body_ptr)(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(state->mutex);
        if (!state->error) state->error = std::current_exception();
        state->next = n;
      }
    }
    std::lock_guard<std::mutex> lock(state->mutex);
    if (--state->active == 0) state->done.notify_all();
  };
  const int helpers = std::min(n, NumThreads()) - 1;
  for (int t = 0; t < helpers; ++t) Submit(work);
  work();
  std::unique_lock<std::mutex> lock(state->mutex);
  state->done.wait(lock, [&] { return state->active == 0; });
  if (state->error) std::rethrow_exception(state->error);
}

void ThreadPool::WorkerLoop() {
  while (true) {
    std::packaged_task<void()> task;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      condition_.wait(lock, [this] { return stopping_ || !tasks_.empty(); });
      if (tasks_.empty()) return;
      task = std::move(tasks_.front());
      tasks_.pop();
    }
    task();
  }
}

}  // namespace objrec
