#include "objrec/eval/paired_comparison.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "objrec/core/error.h"

namespace objrec {

double McNemarExactP(int b, int c) {
  if (b < 0 || c < 0)
    throw Error("McNemar test: the counts must not be negative");
  if (b == c) return 1.0;
  const int n = b + c;
  const int k = std::min(b, c);
  // Binomial(n, 1/2) mass of 0..k, each term in logs so that large n does
  // not overflow.
  const double log_half_n = n * std::log(0.5);
  double tail = 0;
  for (int i = 0; i <= k; ++i)
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) -
                     std::lgamma(n - i + 1.0) + log_half_n);
  return std::min(1.0, 2.0 * tail);
}

std::vector<PairedComparison> CompareFusionsPaired(
    const FusionEvalResults& results) {
  const std::vector<std::string>& names = results.answer_names;
  const auto average_it = std::find(names.begin(), names.end(), "average");
  if (average_it == names.end()) return {};
  const size_t average = average_it - names.begin();

  auto right = [](const ViewAnswers& a, size_t k) {
    return a.named[k] == a.truth;
  };
  // Per (views, condition): the known answers, the runs they come from and
  // the single recognizer with the most of them right (the average's index
  // when there is no recognizer).
  struct Group {
    std::vector<const ViewAnswers*> answers;
    std::set<int> runs;
    size_t best = 0;
  };
  std::map<std::pair<int, std::string>, Group> groups;
  for (const ViewAnswers& a : results.answers) {
    if (!a.known || a.named.size() != names.size()) continue;
    Group& g = groups[{a.train_views, a.condition}];
    g.answers.push_back(&a);
    g.runs.insert(a.run);
  }
  for (auto& [key, group] : groups) {
    group.best = average;
    int best_right = -1;
    for (size_t r = 0; r < average; ++r) {
      int count = 0;
      for (const ViewAnswers* a : group.answers) count += right(*a, r);
      if (count > best_right) {
        group.best = r;
        best_right = count;
      }
    }
  }

  std::vector<PairedComparison> out;
  for (size_t f = average + 1; f < names.size(); ++f)
    for (const auto& [key, group] : groups) {
      std::vector<size_t> opponents = {average};
      if (group.best != average) opponents.push_back(group.best);
      for (size_t o : opponents) {
        PairedComparison c;
        c.first = names[f];
        c.second = names[o];
        c.train_views = key.first;
        c.condition = key.second;
        c.runs = static_cast<int>(group.runs.size());
        c.views = static_cast<int>(group.answers.size());
        for (const ViewAnswers* a : group.answers) {
          c.only_first += right(*a, f) && !right(*a, o);
          c.only_second += !right(*a, f) && right(*a, o);
        }
        c.p_value = McNemarExactP(c.only_first, c.only_second);
        out.push_back(std::move(c));
      }
    }
  return out;
}

std::string PairedComparisonsTable(
    const std::vector<PairedComparison>& comparisons) {
  std::string text =
      "\npaired comparison on the known test views (p: two-sided exact "
      "McNemar test;\nviews pooled over the runs):\n";
  // The fusion column as wide as its longest name, as in ViewsEvalTable.
  size_t width = 6;
  for (const PairedComparison& c : comparisons)
    width = std::max(width, c.first.size());
  char line[128];
  std::snprintf(line, sizeof line, " %5s %-9s %4s %6s %8s %10s %7s  ", "views",
                "condition", "runs", "tests", "only_it", "only_other", "p");
  text += std::string("fusion").append(width - 6, ' ') + line + "against\n";
  for (const PairedComparison& c : comparisons) {
    std::snprintf(line, sizeof line, " %5d %-9s %4d %6d %8d %10d %7.4f  ",
                  c.train_views, c.condition.c_str(), c.runs, c.views,
                  c.only_first, c.only_second, c.p_value);
    text += c.first + std::string(width - c.first.size(), ' ') + line +
            c.second + "\n";
  }
  return text;
}

std::string PairedComparisonsCsv(
    const std::vector<PairedComparison>& comparisons) {
  std::string csv =
      "fusion,against,train_views,condition,runs,views,only_fusion,only_other,"
      "p_value\n";
  char line[128];
  for (const PairedComparison& c : comparisons) {
    std::snprintf(line, sizeof line, ",%d,%s,%d,%d,%d,%d,%.6g\n", c.train_views,
                  c.condition.c_str(), c.runs, c.views, c.only_first,
                  c.only_second, c.p_value);
    csv += "\"" + c.first + "\",\"" + c.second + "\"" + line;
  }
  return csv;
}

}  // namespace objrec
