#include "objrec/core/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>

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

TEST(ThreadPoolTest, SubmitReturnsFuture) {
  ThreadPool pool(2);
  int value = 0;
  pool.Submit([&] { value = 42; }).get();
  EXPECT_EQ(value, 42);
}

}  // namespace
}  // namespace objrec
