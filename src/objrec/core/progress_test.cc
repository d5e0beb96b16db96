#include "objrec/core/progress.h"

#include <gtest/gtest.h>

#include <mutex>
#include <utility>
#include <vector>

#include "objrec/core/thread_pool.h"

namespace objrec {
namespace {

// Records every report.
struct Recorder {
  std::mutex mutex;
  std::vector<std::pair<int, int>> calls;
  ProgressCallback Callback() {
    return [this](const std::string& stage, int done, int total) {
      std::lock_guard<std::mutex> lock(mutex);
      EXPECT_EQ(stage, "scoring");
      calls.emplace_back(done, total);
    };
  }
};

TEST(ProgressCounterTest, TellsTheStartEveryHundredthAndTheEnd) {
  Recorder recorder;
  ProgressCounter counter(recorder.Callback(), "scoring", 250);
  for (int i = 0; i < 250; ++i) counter.Step();
  // 0, then every second step (250 / 100), 250 included.
  ASSERT_EQ(recorder.calls.size(), 1u + 125u);
  EXPECT_EQ(recorder.calls.front(), std::make_pair(0, 250));
  EXPECT_EQ(recorder.calls[1], std::make_pair(2, 250));
  EXPECT_EQ(recorder.calls.back(), std::make_pair(250, 250));
}

TEST(ProgressCounterTest, FewStepsAreEachTold) {
  Recorder recorder;
  ProgressCounter counter(recorder.Callback(), "scoring", 3);
  for (int i = 0; i < 3; ++i) counter.Step();
  const std::vector<std::pair<int, int>> expected = {
      {0, 3}, {1, 3}, {2, 3}, {3, 3}};
  EXPECT_EQ(recorder.calls, expected);
}

TEST(ProgressCounterTest, CountsFromManyThreadsInOrderAndStopAtTheTotal) {
  Recorder recorder;
  ThreadPool pool(4);
  ProgressCounter counter(recorder.Callback(), "scoring", 1000);
  // More steps than the total: the extra ones are not told.
  pool.ParallelFor(1200, [&](int) { counter.Step(); });
  ASSERT_FALSE(recorder.calls.empty());
  for (size_t i = 1; i < recorder.calls.size(); ++i)
    EXPECT_LT(recorder.calls[i - 1].first, recorder.calls[i].first);
  EXPECT_EQ(recorder.calls.back(), std::make_pair(1000, 1000));
  EXPECT_EQ(recorder.calls.size(), 1u + 100u);
}

TEST(ProgressCounterTest, SilentWithoutAListenerOrSteps) {
  ProgressCounter nobody({}, "scoring", 10);
  nobody.Step();  // Must not call an empty function.
  Recorder recorder;
  ProgressCounter none(recorder.Callback(), "scoring", 0);
  none.Step();
  EXPECT_TRUE(recorder.calls.empty());
}

}  // namespace
}  // namespace objrec
