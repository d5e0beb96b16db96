// A program outside objrec that uses the installed library.
#include <cstdio>

#include "objrec/core/scores.h"
#include "objrec/core/version.h"
#include "objrec/segmentation/segmenter.h"

int main() {
  const objrec::LabelSet labels({"mug", "box"});
  const objrec::Segmenter segmenter;
  std::printf("objrec %s: %d labels, method %s\n", objrec::kVersion,
              labels.size(),
              objrec::SegmentationMethodName(segmenter.options().method));
  return labels.Id("mug") == 1 ? 0 : 1;
}
