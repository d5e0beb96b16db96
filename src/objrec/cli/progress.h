#pragma once

#include <cstdio>

#include "objrec/core/training_context.h"

namespace objrec::cli {

// A ProgressCallback for long work: on a terminal, one bar redrawn in place
// on `stream` ("training bow_fused  [#######.......] 2/5  12 s"); otherwise
// (a pipe, a log file) one plain line each time a stage starts or ends.
// Thread-safe. The bar's line is finished when a stage completes; a stage
// that starts before the last one completed draws over its bar.
ProgressCallback TerminalProgress(std::FILE* stream = stderr);

}  // namespace objrec::cli
