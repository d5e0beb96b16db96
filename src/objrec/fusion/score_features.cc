#include "objrec/fusion/score_features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "objrec/core/error.h"

namespace objrec {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The valid oriented scores, best first.
std::vector<double> SortedValid(const std::vector<double>& oriented) {
  std::vector<double> sorted;
  for (double v : oriented)
    if (!std::isnan(v)) sorted.push_back(v);
  std::sort(sorted.begin(), sorted.end(), std::greater<double>());
  return sorted;
}

void MeanStd(const std::vector<double>& values, double& mean, double& sd) {
  mean = 0;
  sd = 0;
  if (values.empty()) return;
  for (double v : values) mean += v;
  mean /= values.size();
  for (double v : values) sd += (v - mean) * (v - mean);
  sd = std::sqrt(sd / values.size());
}

}  // namespace

std::vector<double> OrientedScores(const Scores& scores) {
  std::vector<double> oriented(scores.size(), kNaN);
  for (int i = 0; i < scores.size(); ++i)
    if (scores.valid[i] && std::isfinite(scores.values[i]))
      oriented[i] =
          scores.HigherIsBetter() ? scores.values[i] : -scores.values[i];
  return oriented;
}

void ScoreFeatureOptions::Check() const {
  RequireInRange("fusion: top_k", top_k, 2, 50);
}

std::vector<double> GapAndDctFeatures(const std::vector<double>& oriented,
                                      int top_k, double scale) {
  std::vector<double> top = SortedValid(oriented);
  std::vector<double> features(2 * top_k - 1, kNaN);
  if (top.empty()) return features;
  const int valid = std::min<int>(top_k, static_cast<int>(top.size()));
  for (int i = 0; i < valid; ++i) top[i] /= scale;
  // Paper A: the gaps s_1 - s_i, i = 2..k.
  for (int i = 1; i < valid; ++i) features[i - 1] = top[0] - top[i];
  // The DCT needs all k; with fewer valid objects the missing scores are
  // taken as the lowest valid one (a flat tail), and the gaps stay NaN.
  top.resize(top_k, top[valid - 1]);
  for (int u = 0; u < top_k; ++u) {
    double sum = 0;
    for (int i = 0; i < top_k; ++i)
      sum += top[i] * std::cos(M_PI * (i + 0.5) * u / top_k);
    features[top_k - 1 + u] =
        sum * std::sqrt((u == 0 ? 1.0 : 2.0) / static_cast<double>(top_k));
  }
  return features;
}

int RankFeatureLength(int num_objects, int num_recognizers,
                      const ScoreFeatureOptions& options) {
  return (num_objects + 2 * options.top_k - 1) * num_recognizers +
         (options.missing_indicators ? num_recognizers : 0);
}

std::vector<float> RankFeatures(const std::vector<Scores>& per_recognizer,
                                const ScoreFeatureOptions& options) {
  OBJREC_CHECK(!per_recognizer.empty(), "rank features need a recognizer");
  const int m = per_recognizer[0].size();
  std::vector<float> features;
  features.reserve(
      RankFeatureLength(m, static_cast<int>(per_recognizer.size()), options));
  for (const Scores& scores : per_recognizer) {
    OBJREC_CHECK(scores.size() == m, "every recognizer scores the same "
                                         << m << " objects, got "
                                         << scores.size());
    const std::vector<double> oriented = OrientedScores(scores);
    for (double v : oriented) features.push_back(static_cast<float>(v));
    for (double v : GapAndDctFeatures(oriented, options.top_k))
      features.push_back(static_cast<float>(v));
  }
  if (options.missing_indicators)
    for (const Scores& scores : per_recognizer)
      features.push_back(scores.AnyValid() ? 0.0f : 1.0f);
  return features;
}

int ObjectFeatureLength(int num_recognizers,
                        const ScoreFeatureOptions& options) {
  return (2 * options.top_k + 5) * num_recognizers + 3;
}

std::vector<float> ObjectFeatures(const std::vector<Scores>& per_recognizer,
                                  ObjectId object,
                                  const ScoreFeatureOptions& options) {
  std::vector<float> features;
  features.reserve(
      ObjectFeatureLength(static_cast<int>(per_recognizer.size()), options));
  auto push = [&](double v) { features.push_back(static_cast<float>(v)); };
  for (const Scores& scores : per_recognizer) {
    OBJREC_CHECK(object >= 0 && object < scores.size(),
                 "object " << object << " out of range");
    const std::vector<double> oriented = OrientedScores(scores);
    const std::vector<double> sorted = SortedValid(oriented);
    double mean = 0, sd = 0;
    MeanStd(sorted, mean, sd);
    if (!(sd > 0)) sd = 1.0;
    const double s = oriented[object];
    if (sorted.empty() || std::isnan(s)) {
      for (int i = 0; i < 4; ++i) push(kNaN);
    } else {
      // Rank 0 = best; ties share the better rank.
      const int rank = static_cast<int>(std::count_if(
          sorted.begin(), sorted.end(), [&](double v) { return v > s; }));
      double best_other = -std::numeric_limits<double>::infinity();
      for (int i = 0; i < static_cast<int>(oriented.size()); ++i)
        if (i != object && !std::isnan(oriented[i]))
          best_other = std::max(best_other, oriented[i]);
      push(s);
      push((s - mean) / sd);
      push(1.0 / (1.0 + rank));
      push(std::isfinite(best_other) ? (s - best_other) / sd : kNaN);
    }
    push(sorted.empty() ? kNaN : (sorted[0] - mean) / sd);
    for (double v : GapAndDctFeatures(oriented, options.top_k, sd)) push(v);
    push(std::isnan(s) ? 1.0 : 0.0);
  }
  // Paper B's average of the standardised scores, as one more "recognizer":
  // the object's average, its rank and its gap to the best other object.
  const Scores average = AverageOfStandardizedScores(per_recognizer);
  const std::vector<double> a = OrientedScores(average);
  if (std::isnan(a[object])) {
    for (int i = 0; i < 3; ++i) push(kNaN);
    return features;
  }
  int rank = 0;
  double best_other = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(a.size()); ++i) {
    if (i == object || std::isnan(a[i])) continue;
    rank += a[i] > a[object];
    best_other = std::max(best_other, a[i]);
  }
  push(a[object]);
  push(1.0 / (1.0 + rank));
  push(std::isfinite(best_other) ? a[object] - best_other : kNaN);
  return features;
}

std::vector<ObjectId> Shortlist(const std::vector<Scores>& per_recognizer,
                                int average_depth, int each_depth) {
  std::vector<bool> chosen;
  const auto choose = [&chosen](const Scores& scores, int depth) {
    chosen.resize(std::max<size_t>(chosen.size(), scores.size()), false);
    const std::vector<ObjectId> ranking = scores.Ranking();
    for (int i = 0; i < depth && i < static_cast<int>(ranking.size()); ++i)
      chosen[ranking[i]] = true;
  };
  if (average_depth > 0 && !per_recognizer.empty())
    choose(AverageOfStandardizedScores(per_recognizer), average_depth);
  if (each_depth > 0)
    for (const Scores& scores : per_recognizer) choose(scores, each_depth);
  std::vector<ObjectId> list;
  for (size_t i = 0; i < chosen.size(); ++i)
    if (chosen[i]) list.push_back(static_cast<ObjectId>(i));
  return list;
}

Scores AverageOfStandardizedScores(const std::vector<Scores>& per_recognizer) {
  OBJREC_CHECK(!per_recognizer.empty(), "averaging needs a recognizer");
  const int m = per_recognizer[0].size();
  std::vector<double> sum(m, 0.0);
  std::vector<int> count(m, 0);
  for (const Scores& scores : per_recognizer) {
    OBJREC_CHECK(scores.size() == m,
                 "every recognizer scores the same " << m << " objects");
    const std::vector<double> oriented = OrientedScores(scores);
    double mean = 0, sd = 0;
    MeanStd(SortedValid(oriented), mean, sd);
    for (int j = 0; j < m; ++j) {
      if (std::isnan(oriented[j])) continue;
      sum[j] += sd > 0 ? (oriented[j] - mean) / sd : 0.0;
      ++count[j];
    }
  }
  Scores average = Scores::Make(m, Polarity::kSimilarity);
  bool any = false;
  for (int j = 0; j < m; ++j) {
    average.valid[j] = count[j] > 0;
    average.values[j] = count[j] ? sum[j] / count[j] : 0.0;
    any = any || count[j] > 0;
  }
  return any ? average : Scores::NoEvidence(m, Polarity::kSimilarity);
}

void FeatureScaler::Fit(const std::vector<std::vector<float>>& rows) {
  OBJREC_CHECK(!rows.empty(), "the scaler needs training rows");
  const size_t d = rows[0].size();
  std::vector<double> sum(d, 0), sum2(d, 0);
  std::vector<int> count(d, 0);
  for (const auto& row : rows) {
    OBJREC_CHECK(row.size() == d, "rows of one length");
    for (size_t j = 0; j < d; ++j) {
      if (std::isnan(row[j])) continue;
      sum[j] += row[j];
      sum2[j] += static_cast<double>(row[j]) * row[j];
      ++count[j];
    }
  }
  mean_.assign(d, 0.0f);
  inverse_std_.assign(d, 0.0f);
  for (size_t j = 0; j < d; ++j) {
    if (count[j] == 0) continue;
    const double mean = sum[j] / count[j];
    const double var = std::max(0.0, sum2[j] / count[j] - mean * mean);
    mean_[j] = static_cast<float>(mean);
    if (var > 1e-18) inverse_std_[j] = static_cast<float>(1.0 / std::sqrt(var));
  }
  row_scale_ = static_cast<float>(1.0 / std::sqrt(std::max<size_t>(1, d)));
}

void FeatureScaler::Apply(std::vector<float>& row) const {
  OBJREC_CHECK(
      row.size() == mean_.size(),
      "feature length " << row.size() << ", the scaler has " << mean_.size());
  for (size_t j = 0; j < row.size(); ++j) {
    if (std::isnan(row[j])) {
      row[j] = 0.0f;
      continue;
    }
    const float z =
        std::clamp((row[j] - mean_[j]) * inverse_std_[j], -10.0f, 10.0f);
    row[j] = z * row_scale_;
  }
}

void FeatureScaler::Save(BlobWriter& writer) const {
  writer.WriteVector(mean_);
  writer.WriteVector(inverse_std_);
  writer.Write(row_scale_);
}

void FeatureScaler::Load(BlobReader& reader) {
  std::vector<float> mean = reader.ReadVector<float>();
  std::vector<float> inverse_std = reader.ReadVector<float>();
  const float row_scale = reader.Read<float>();
  if (mean.size() != inverse_std.size() || !(row_scale > 0))
    throw Error("fusion model: corrupt feature scaler");
  mean_ = std::move(mean);
  inverse_std_ = std::move(inverse_std);
  row_scale_ = row_scale;
}

}  // namespace objrec
