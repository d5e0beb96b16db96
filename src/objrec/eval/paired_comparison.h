#pragma once

#include <string>
#include <vector>

#include "objrec/eval/fusion_eval.h"

namespace objrec {

// Whether one answer is better than another on the same test views, or the
// difference is what chance gives (ours; paper A and B report top-1 only).
// McNemar's test looks only at the views that exactly one of the two named
// right: under "neither is better" each such view is a fair coin.
struct PairedComparison {
  std::string first, second;  // Answer names (FusionEvalResults).
  int train_views = 0;
  std::string condition;  // "upright" or "rotated".
  int runs = 0;           // Splits pooled (random draws).
  int views = 0;          // Known test views over those splits.
  int only_first = 0;     // Views `first` named right and `second` did not.
  int only_second = 0;    // And the other way round.
  double p_value = 1.0;   // McNemarExactP(only_first, only_second).
};

// The two-sided exact McNemar p-value: the probability, under a fair coin
// over the b + c views only one answer named right, of a split at least as
// uneven as (b, c). 1 for b == c (and for b + c == 0); at most 1. Throws
// objrec::Error for a negative count.
double McNemarExactP(int b, int c);

// Per fusion row of `results` (the answers after "average"), per number of
// training views and condition, pooled over the runs: the fusion against
// paper B's average, and against the single recognizer that named the most
// of those known test views right (the first in answer order on a tie).
// Unknown views (open set) are left out: there "right" is a rejection. A
// pooled view is a (view, draw) pair; views recur across draws, so the
// p-value of pooled draws is a guide, not an exact test. Ordered by fusion,
// then number of views, condition, opponent (average first). Empty when
// there is no "average" answer or no known view.
std::vector<PairedComparison> CompareFusionsPaired(
    const FusionEvalResults& results);

// A fixed-width text table of `comparisons` for the terminal.
std::string PairedComparisonsTable(
    const std::vector<PairedComparison>& comparisons);

// comparisons.csv: fusion, against, train_views, condition, runs, views,
// only_fusion, only_other, p_value (text fields quoted).
std::string PairedComparisonsCsv(
    const std::vector<PairedComparison>& comparisons);

}  // namespace objrec
