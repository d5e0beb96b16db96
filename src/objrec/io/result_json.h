#pragma once

#include <string>
#include <vector>

#include "objrec/core/recognition_result.h"

namespace objrec {

// The recognition results as JSON text (docs/formats.md, "Recognition
// results"): {"threshold": T, "results": [{"input": PATH, "status": "ok" |
// "error", ["error": MESSAGE,] "scene": BOOL, "timing_ms": {...},
// "candidates": [{"id", "label" (name or null), "confidence", "ranking":
// [{"object", "confidence"}], "bbox": [x, y, w, h], "centroid_m": [x, y, z]
// or null, "centroid_world_m", "extent_m", "pose" (when known),
// "recognizers": [{"recognizer", "status", "named", "higher_is_better",
// "top": [{"object", "score"}], "time_ms"}], "time_ms"}]}]}. Text that is
// not valid UTF-8 (a file name) is written with replacement characters.
std::string RecognitionResultsJson(const std::vector<InputResult>& results,
                                   double threshold);

// Writes RecognitionResultsJson to `path` with checked writes
// (WriteOutputFile). Throws objrec::Error naming the file.
void WriteRecognitionResults(const std::string& path,
                             const std::vector<InputResult>& results,
                             double threshold);

}  // namespace objrec
