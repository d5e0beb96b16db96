// A recognizer's model blob (OBJREC_FUZZ_RECOGNIZER names it): Load(). A
// hostile model file must not crash the program either. With the
// environment variable OBJREC_FUZZ_SCORE=1, an accepted blob is also used:
// Score() of a small candidate with colour, depth and points: Load() must
// refuse a model whose parts disagree (matrix types and widths, vocabulary and
// histogram lengths, non-finite values) rather than let Score() fail on it
// (bench/results.md, "Hardening / fuzzing").

#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "fuzz/fuzz_views.h"
#include "objrec/recognizers/registry.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const objrec::RecognizerRegistry registry =
      objrec::DefaultRecognizerRegistry();
  static const objrec::Candidate candidate = objrec::fuzz::MakeCandidate(0, 0);
  static const bool score = [] {
    const char* value = std::getenv("OBJREC_FUZZ_SCORE");
    return value != nullptr && std::string(value) == "1";
  }();
  const std::vector<uint8_t> blob(data, data + size);
  std::unique_ptr<objrec::Recognizer> recognizer =
      registry.Create(OBJREC_FUZZ_RECOGNIZER);
  objrec::fuzz::ExpectCleanOutcome([&] {
    recognizer->Load(blob);
    if (score) recognizer->Score(candidate);
  });
  return 0;
}
