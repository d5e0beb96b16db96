#include "objrec/core/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "objrec/core/error.h"

namespace objrec {
namespace {

TEST(ThreadPoolTest, ParallelForVisitsEveryIndexOnce) {
  ThreadPool pool(3);
  std::vector<std::atomic<int>> visits(1000);
  pool.ParallelFor(1000, [&](int i) { visits[i]++; });
  for (const auto& v : visits) EXPECT_EQ(v.load(), 1);
}

TEST(ThreadPoolTest, ParallelForRethrows) {
  ThreadPool pool(2);
  EXPECT_THROW(pool.ParallelFor(10,
                                [](int i) {
                                  if (i == 7) throw std::runtime_error("seven");
                                }),
               std::runtime_error);
  // The pool still works afterwards.
  std::atomic<int> sum{0};
  pool.ParallelFor(5, [&](int i) { sum += i; });
  EXPECT_EQ(sum.load(), 10);
}

TEST(ThreadPoolTest, NestedParallelForCompletes) {
  // Every worker is inside an outer body when the inner loops start: the
  // callers must work through their own indices instead of waiting.
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    std::vector<std::atomic<int>> visits(8 * 50);
    pool.ParallelFor(8, [&](int i) {
      pool.ParallelFor(50, [&](int j) { visits[i * 50 + j]++; });
    });
    for (const auto& v : visits) EXPECT_EQ(v.load(), 1) << threads;
  }
}

TEST(ThreadPoolTest, AtMostNumThreadsRunAtOnce) {
  ThreadPool pool(2);
  std::atomic<int> running{0}, most{0};
  pool.ParallelFor(64, [&](int) {
    const int now = ++running;
    int seen = most.load();
    while (now > seen && !most.compare_exchange_weak(seen, now)) {
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    --running;
  });
  EXPECT_LE(most.load(), 2);
  EXPECT_GE(most.load(), 1);
}

TEST(ThreadPoolTest, SubmitReturnsFuture) {
  ThreadPool pool(2);
  int value = 0;
  pool.Submit([&] { value = 42; }).get();
  EXPECT_EQ(value, 42);
}

TEST(ThreadPoolTest, RefusesThreadCountsOutsideItsRange) {
  const int max = ThreadPool::MaxThreads();
  EXPECT_GE(max, 4);
  EXPECT_LE(max, 256);
  EXPECT_EQ(ThreadPool(max).NumThreads(), max);
  EXPECT_THROW(ThreadPool(max + 1), Error);
  EXPECT_THROW(ThreadPool(100000), Error);
  EXPECT_THROW(ThreadPool(-1), Error);
}

}  // namespace
}  // namespace objrec
