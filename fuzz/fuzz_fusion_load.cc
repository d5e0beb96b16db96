// A fusion model blob (pipeline stores it as the gallery part "fusion"):
// FusionModel::Load(). A hostile model file must not crash the program. An
// accepted blob is also used: Confidences() of one candidate's scores, with
// as many objects as the model knows (or 3 for a gallery-independent one).

#include <cstdint>
#include <vector>

#include "fuzz/fuzz_util.h"
#include "objrec/fusion/fusion_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> blob(data, data + size);
  objrec::FusionModel model;
  objrec::fuzz::ExpectCleanOutcome([&] {
    model.Load(blob);
    const int m = model.GalleryIndependent()
                      ? 3
                      : static_cast<int>(model.labels().size());
    if (m <= 0 || m > 1000) return;
    std::vector<objrec::Scores> scores;
    for (size_t r = 0; r < model.recognizers().size() && r < 16; ++r) {
      objrec::Scores s = objrec::Scores::Make(m, objrec::Polarity::kSimilarity);
      for (int j = 0; j < m; ++j) s.values[j] = 0.1 * ((j + r) % 7);
      scores.push_back(s);
    }
    if (scores.size() == model.recognizers().size()) model.Decide(scores);
  });
  return 0;
}
