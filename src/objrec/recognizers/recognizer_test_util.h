#pragma once

// Checks shared by the recognizer tests (not installed).

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <thread>
#include <vector>

#include "objrec/core/error.h"
#include "objrec/recognizers/recognizer.h"

namespace objrec {
namespace test {

// The scores of `candidates`, in order, from this thread.
inline std::vector<Scores> ScoreAll(const Recognizer& recognizer,
                                    const std::vector<Candidate>& candidates) {
  std::vector<Scores> scores;
  for (const Candidate& c : candidates) scores.push_back(recognizer.Score(c));
  return scores;
}

// The scores of `candidates` from two threads scoring at the same time, one
// front to back, the other back to front.
inline std::array<std::vector<Scores>, 2> ScoreFromTwoThreads(
    const Recognizer& recognizer, const std::vector<Candidate>& candidates) {
  std::array<std::vector<Scores>, 2> scores;
  scores[0].resize(candidates.size());
  scores[1].resize(candidates.size());
  std::thread forward([&] {
    for (size_t i = 0; i < candidates.size(); ++i)
      scores[0][i] = recognizer.Score(candidates[i]);
  });
  std::thread backward([&] {
    for (size_t i = candidates.size(); i-- > 0;)
      scores[1][i] = recognizer.Score(candidates[i]);
  });
  forward.join();
  backward.join();
  return scores;
}

// Expects the same values and validity.
inline void ExpectSameScores(const std::vector<Scores>& a,
                             const std::vector<Scores>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].values, b[i].values) << "candidate " << i;
    EXPECT_EQ(a[i].valid, b[i].valid) << "candidate " << i;
  }
}

// Expects that two threads scoring `candidates` at once get exactly the
// scores of one thread.
inline void ExpectThreadSafeScores(const Recognizer& recognizer,
                                   const std::vector<Candidate>& candidates) {
  const std::vector<Scores> serial = ScoreAll(recognizer, candidates);
  for (const std::vector<Scores>& parallel :
       ScoreFromTwoThreads(recognizer, candidates))
    ExpectSameScores(parallel, serial);
}

// Saves `trained`, loads the blob into `fresh` and expects the same labels,
// a byte-identical Save() and identical scores of `candidates`; then expects
// Load() of the blob cut in half to throw objrec::Error. Returns the blob.
inline std::vector<uint8_t> ExpectSaveLoadRoundTrip(
    const Recognizer& trained, Recognizer& fresh,
    const std::vector<Candidate>& candidates) {
  const std::vector<uint8_t> blob = trained.Save();
  fresh.Load(blob);
  EXPECT_EQ(fresh.Labels(), trained.Labels());
  EXPECT_EQ(fresh.Save(), blob);
  ExpectSameScores(ScoreAll(fresh, candidates), ScoreAll(trained, candidates));
  std::vector<uint8_t> truncated(blob.begin(), blob.begin() + blob.size() / 2);
  EXPECT_THROW(fresh.Load(truncated), Error);
  return blob;
}

}  // namespace test
}  // namespace objrec
