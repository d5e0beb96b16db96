// The built-in recognizers. Adding one: write its .h/.cc (and test), then add
// one Register line here.

#include "objrec/recognizers/registry.h"

namespace objrec {

RecognizerRegistry DefaultRecognizerRegistry() {
  RecognizerRegistry registry;
  return registry;
}

}  // namespace objrec
