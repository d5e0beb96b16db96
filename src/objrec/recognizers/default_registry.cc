// The built-in recognizers. Adding one: write its .h/.cc (and test), then add
// one Register line here.

#include "objrec/recognizers/hs_histogram.h"
#include "objrec/recognizers/registry.h"
#include "objrec/recognizers/shape_recognizer.h"
#include "objrec/recognizers/sift_match.h"

namespace objrec {

RecognizerRegistry DefaultRecognizerRegistry() {
  RecognizerRegistry registry;
  registry.Register("shape",
                    "3-D shape: PCL global descriptor (VFH, CVFH, OUR-CVFH) of "
                    "the points, nearest training view",
                    CreateShapeRecognizer);
  registry.Register(
      "hs_histogram",
      "colour: hue-saturation histogram, Bhattacharyya distance (paper A)",
      HsHistogramRecognizer::Create);
  registry.Register("sift_match",
                    "texture: SIFT matching + RANSAC verification, with pose "
                    "(paper A, MOPED)",
                    SiftMatchRecognizer::Create);
  return registry;
}

}  // namespace objrec
