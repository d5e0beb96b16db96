// The built-in recognizers. Adding one: write its .h/.cc (and test), then add
// one Register line here.

#include "objrec/recognizers/bow_recognizer.h"
#include "objrec/recognizers/correlogram.h"
#include "objrec/recognizers/hs_histogram.h"
#include "objrec/recognizers/registry.h"
#include "objrec/recognizers/shape_recognizer.h"
#include "objrec/recognizers/sift_match.h"
#include "objrec/recognizers/silhouette.h"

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
  registry.Register(
      "correlogram",
      "colour layout: HSV colour auto-correlogram (Huang et al.), "
      "d1 distance, nearest training view",
      CorrelogramRecognizer::Create);
  registry.Register("sift_match",
                    "texture: SIFT matching + RANSAC verification, with pose "
                    "(paper A, MOPED)",
                    SiftMatchRecognizer::Create);
  registry.Register("silhouette",
                    "2-D shape: Fourier descriptor and region features of the "
                    "mask's outline, nearest training view",
                    SilhouetteRecognizer::Create);
  registry.Register("bow",
                    "paper B: dense mask-grid SIFT/CyColor bag of words + "
                    "histogram-intersection SVMs "
                    "(descriptor=gray|hsv|opponent|lab|cycolor, "
                    "orientation=fixed|local|radial)",
                    [](const RecognizerOptionMap& map) {
                      BowOptions options;
                      OptionReader reader("bow", map);
                      ReadBowOptions(reader, options, /*with_descriptor=*/true);
                      return std::make_unique<BowRecognizer>(options);
                    });
  registry.Register("bow_fused",
                    "paper B's Fused: 1/2 (Gray-SIFT + CyColor) bag-of-words "
                    "SVM scores, standardised per candidate "
                    "(orientation=radial by default)",
                    [](const RecognizerOptionMap& map) {
                      BowOptions options;
                      OptionReader reader("bow_fused", map);
                      ReadBowOptions(reader, options,
                                     /*with_descriptor=*/false);
                      return std::make_unique<FusedRecognizer>(options);
                    });
  return registry;
}

}  // namespace objrec
