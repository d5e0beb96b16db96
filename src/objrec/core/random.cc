#include "objrec/core/random.h"

#include <cstdlib>

namespace objrec {
namespace {

std::mutex& GlobalRandMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

uint64_t MixSeed(uint64_t seed, uint64_t a, uint64_t b) {
  uint64_t z =
      seed + 0x9e3779b97f4a7c15ULL * (a + 1) + 0xbf58476d1ce4e5b9ULL * (b + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

SeededGlobalRand::SeededGlobalRand(uint64_t seed) : lock_(GlobalRandMutex()) {
  std::srand(static_cast<unsigned>(seed ^ (seed >> 32)));
}

}  // namespace objrec
