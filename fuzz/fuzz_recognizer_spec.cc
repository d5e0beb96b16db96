// Recognizer specs: the text of --recognizer, parsed and created.

#include <cstdint>
#include <string>

#include "fuzz/fuzz_util.h"
#include "objrec/recognizers/registry.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const objrec::RecognizerRegistry registry =
      objrec::DefaultRecognizerRegistry();
  const std::string text(objrec::fuzz::AsText(data, size));
  objrec::fuzz::ExpectCleanOutcome([&] {
    const objrec::RecognizerSpec spec = objrec::ParseRecognizerSpec(text);
    registry.Create(spec);
  });
  return 0;
}
