#include "objrec/recognizers/kd_tree_internal.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <thread>
#include <vector>

namespace objrec {
namespace internal {
namespace {

// Rows of uniform random numbers in [0, 1), from a fixed seed.
cv::Mat RandomRows(int rows, int cols, uint64_t seed) {
  cv::Mat out(rows, cols, CV_32FC1);
  cv::RNG rng(seed);
  if (rows > 0) rng.fill(out, cv::RNG::UNIFORM, 0.0, 1.0);
  return out;
}

// The exact k nearest rows of `data` for each query: indices, and squared
// L2 distances in `distances`.
cv::Mat ExactNearest(const cv::Mat& queries, const cv::Mat& data, int k,
                     cv::Mat& distances) {
  cv::Mat indices;
  cv::batchDistance(queries, data, distances, CV_32F, indices, cv::NORM_L2SQR,
                    k);
  return indices;
}

TEST(LazyKdTreesTest, NoTreesBelowTwoRows) {
  for (int rows : {0, 1}) {
    const cv::Mat data = RandomRows(rows, 8, 1);
    const LazyKdTrees lazy;
    EXPECT_EQ(lazy.Get(data, 4, 7), nullptr) << rows << " rows";
    EXPECT_EQ(lazy.Get(data, 4, 7), nullptr) << "asked twice";
  }
}

TEST(LazyKdTreesTest, BuildsOnceForEveryThreadThatAsks) {
  const cv::Mat data = RandomRows(2000, 16, 2);
  const LazyKdTrees lazy;
  std::vector<cv::flann::Index*> got(4, nullptr);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] { got[t] = lazy.Get(data, 4, 7); });
  for (std::thread& t : threads) t.join();
  ASSERT_NE(got[0], nullptr);
  for (cv::flann::Index* index : got) EXPECT_EQ(index, got[0]);
  EXPECT_EQ(lazy.Get(data, 4, 7), got[0]);
}

// Approximate answers (few checks over many rows) depend on the trees; the
// same seed must give the same trees, whether built here or on another
// thread, and the build must leave the thread's cv::RNG as it was.
TEST(LazyKdTreesTest, TheSameSeedGivesTheSameTreesAndTheRngIsKept) {
  const cv::Mat data = RandomRows(3000, 32, 3);
  const cv::Mat queries = RandomRows(200, 32, 4);
  const auto search = [&](cv::flann::Index* index) {
    cv::Mat indices, distances;
    KnnSearch(index, data, queries, 2, 16, indices, distances);
    return indices;
  };
  cv::theRNG().state = 12345;
  const LazyKdTrees here;
  const cv::Mat first = search(here.Get(data, 4, 99));
  EXPECT_EQ(cv::theRNG().state, 12345u);

  const LazyKdTrees there;
  std::thread([&] { there.Get(data, 4, 99); }).join();
  const cv::Mat second = search(there.Get(data, 4, 99));
  EXPECT_EQ(cv::countNonZero(first != second), 0);

  // With 16 checks over 3000 rows the search is approximate: some answers
  // differ from the exact ones (else this test could not tell trees apart).
  cv::Mat exact_distances;
  const cv::Mat exact_indices = ExactNearest(queries, data, 2, exact_distances);
  EXPECT_GT(cv::countNonZero(first.col(0) != exact_indices.col(0)), 0);
}

TEST(KnnSearchTest, SmallDatabasesAndNoIndexAreSearchedExactly) {
  const cv::Mat data = RandomRows(50, 8, 5);
  const cv::Mat queries = RandomRows(30, 8, 6);
  cv::Mat exact_distances;
  const cv::Mat exact_indices = ExactNearest(queries, data, 3, exact_distances);
  const LazyKdTrees lazy;
  for (cv::flann::Index* index :
       {lazy.Get(data, 8, 1), static_cast<cv::flann::Index*>(nullptr)}) {
    cv::Mat indices, distances;
    // 50 rows <= 64 checks: exact even with an index of 8 trees.
    KnnSearch(index, data, queries, 3, 64, indices, distances);
    EXPECT_EQ(cv::countNonZero(indices != exact_indices), 0);
    EXPECT_EQ(cv::norm(distances, exact_distances, cv::NORM_INF), 0.0);
  }
}

TEST(KnnSearchTest, EnoughChecksFindTheTrueNearestRows) {
  const cv::Mat data = RandomRows(3000, 8, 7);
  const cv::Mat queries = RandomRows(100, 8, 8);
  cv::Mat exact_distances;
  const cv::Mat exact_indices = ExactNearest(queries, data, 1, exact_distances);
  const LazyKdTrees lazy;
  cv::Mat indices, distances;
  KnnSearch(lazy.Get(data, 4, 1), data, queries, 1, 2000, indices, distances);
  // Approximate, but with 2000 leaves of 8-dimensional points nearly always
  // right; squared distances, as batchDistance's.
  EXPECT_GE(cv::countNonZero(indices == exact_indices), 95);
  for (int i = 0; i < queries.rows; ++i)
    EXPECT_NEAR(
        distances.at<float>(i),
        cv::norm(queries.row(i), data.row(indices.at<int>(i)), cv::NORM_L2SQR),
        1e-4);
}

}  // namespace
}  // namespace internal
}  // namespace objrec
