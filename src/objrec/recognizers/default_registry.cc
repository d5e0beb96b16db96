// The built-in recognizers. Adding one: write its .h/.cc (and test), then add
// one Register line here.

#include "objrec/recognizers/registry.h"
#include "objrec/recognizers/shape_recognizer.h"

namespace objrec {

RecognizerRegistry DefaultRecognizerRegistry() {
  RecognizerRegistry registry;
  registry.Register("shape",
                    "3-D shape: PCL global descriptor (VFH, CVFH, OUR-CVFH) of "
                    "the points, nearest training view",
                    CreateShapeRecognizer);
  return registry;
}

}  // namespace objrec
