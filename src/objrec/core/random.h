#pragma once

#include <cstdint>
#include <mutex>

namespace objrec {

// A seed for one purpose, derived from `seed` and the purpose's numbers `a`
// and `b` by splitmix64: distinct (a, b) give statistically independent
// seeds, the same ones always the same seed. Every random choice in objrec
// derives its seed from the user's --seed this way.
uint64_t MixSeed(uint64_t seed, uint64_t a, uint64_t b = 0);

// std::rand() is one generator for the whole process. Libraries that draw
// from it (FLANN's randomised k-d trees) are
// reproducible only when it is seeded right before the call AND no other
// thread draws from it meanwhile. A SeededGlobalRand holds the process-wide
// lock of that generator for its lifetime and seeds it on construction;
// objrec calls such library code only while holding one. The lock is the
// one piece of process-wide state in objrec, because the generator it
// guards is process-wide itself. It serialises every call made under it,
// so long work does not belong there (libsvm's probability estimates were
// moved out of it: fusion/classifier.cc fits Platt's sigmoid itself). Not
// reentrant: do not nest two in one thread.
class SeededGlobalRand {
 public:
  explicit SeededGlobalRand(uint64_t seed);
  SeededGlobalRand(const SeededGlobalRand&) = delete;
  SeededGlobalRand& operator=(const SeededGlobalRand&) = delete;

 private:
  std::unique_lock<std::mutex> lock_;
};

}  // namespace objrec
