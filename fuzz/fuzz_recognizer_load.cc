// A recognizer's model blob (OBJREC_FUZZ_RECOGNIZER names it): Load(), and
// when the blob is accepted, Score() of a small candidate with colour, depth
// and points. A hostile model file must not crash the program either.

#include <cstdint>
#include <memory>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "fuzz/fuzz_views.h"
#include "objrec/recognizers/registry.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const objrec::RecognizerRegistry registry =
      objrec::DefaultRecognizerRegistry();
  static const objrec::Candidate candidate = objrec::fuzz::MakeCandidate(0, 0);
  const std::vector<uint8_t> blob(data, data + size);
  std::unique_ptr<objrec::Recognizer> recognizer =
      registry.Create(OBJREC_FUZZ_RECOGNIZER);
  objrec::fuzz::ExpectCleanOutcome([&] {
    recognizer->Load(blob);
    recognizer->Score(candidate);
  });
  return 0;
}
