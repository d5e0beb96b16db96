#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "objrec/core/candidate.h"
#include "objrec/core/scores.h"

namespace objrec {

// What a recognizer needs from a candidate.
struct RecognizerInputs {
  bool color = true;    // The colour crop and mask.
  bool depth = false;   // Depth registered to the crop (crop_depth).
  bool points = false;  // The candidate's 3-D points.
};

// One object recognizer (paper A: any algorithm that ranks the known objects
// with a score or a distance). Train() learns the objects of a set of views;
// Score() rates a candidate against every one of them.
//
// Thread safety: Train() and Load() must not run concurrently with anything
// else; after them, Score() is const, thread-safe and deterministic.
class Recognizer {
 public:
  virtual ~Recognizer() = default;

  // The registry name, e.g. "hs_histogram".
  virtual std::string Name() const = 0;
  virtual RecognizerInputs Inputs() const = 0;

  // Learns the objects of `views` from scratch (labels from View::label).
  // Throws objrec::Error when there are no views or a view lacks an input
  // the recognizer needs for training.
  virtual void Train(const std::vector<View>& views) = 0;

  // The objects known after Train() or Load(); ObjectIds index into it.
  virtual const LabelSet& Labels() const = 0;

  // Scores of `candidate` against every known object. When the candidate
  // lacks what the recognizer needs (no texture, no 3-D points), returns
  // Scores::CannotScore(): never an invented number. Throws objrec::Error
  // when not trained.
  virtual Scores Score(const Candidate& candidate) const = 0;

  // The trained model as a byte blob that starts with the recognizer's name
  // and format version; Load() restores it exactly (Score() after Load()
  // equals Score() before Save()). Load() throws objrec::Error for a blob of
  // another recognizer or version, or a truncated one.
  virtual std::vector<uint8_t> Save() const = 0;
  virtual void Load(const std::vector<uint8_t>& blob) = 0;
};

}  // namespace objrec
