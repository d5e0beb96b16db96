#include "objrec/fusion/fusion_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "objrec/core/error.h"

namespace objrec {
namespace {

// Objects obj100, obj101, ... (`m` of them) and `recognizers`, no samples yet.
FusionSamples NoSamples(int m, const std::vector<std::string>& recognizers) {
  FusionSamples samples;
  std::vector<std::string> labels;
  for (int j = 0; j < m; ++j) labels.push_back("obj" + std::to_string(100 + j));
  samples.labels = LabelSet(labels);
  samples.recognizers = recognizers;
  return samples;
}

// Two recognizers over `m` objects: the first sees even objects clearly and
// odd ones barely, the second the other way round (and abstains on 10 % of
// the candidates); a third is pure noise with distance polarity. Knowing
// which recognizer to trust for which ranking names about 95 % right.
FusionSamples MakeSamples(int m, int per_object, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  FusionSamples samples = NoSamples(m, {"even", "odd", "noise"});
  for (int t = 0; t < m; ++t) {
    for (int k = 0; k < per_object; ++k) {
      std::vector<Scores> scores;
      for (int r = 0; r < 2; ++r) {
        Scores s = Scores::Make(m, Polarity::kSimilarity);
        for (int j = 0; j < m; ++j) s.values[j] = noise(rng);
        s.values[t] += (t % 2 == r) ? 4.0 : 0.6;
        if (r == 1 && unit(rng) < 0.1)
          s = Scores::NoEvidence(m, Polarity::kSimilarity);
        scores.push_back(s);
      }
      Scores distance = Scores::Make(m, Polarity::kDistance);
      for (int j = 0; j < m; ++j) distance.values[j] = 5 + noise(rng);
      scores.push_back(distance);
      samples.scores.push_back(scores);
      samples.truth.push_back(t);
    }
  }
  return samples;
}

double Accuracy(const FusionModel& model, const FusionSamples& test) {
  int correct = 0;
  for (size_t i = 0; i < test.scores.size(); ++i)
    correct += model.Decide(test.scores[i]).object == test.truth[i];
  return static_cast<double>(correct) / test.scores.size();
}

// Each recognizer's own top-1 on the test samples.
double SingleAccuracy(const FusionSamples& test, int r) {
  int correct = 0;
  for (size_t i = 0; i < test.scores.size(); ++i)
    correct += test.scores[i][r].Named() == test.truth[i];
  return static_cast<double>(correct) / test.scores.size();
}

struct Setting {
  ClassifierType classifier;
  FusionFeatures features;
  bool per_object;
};

class FusionModelTest : public ::testing::TestWithParam<Setting> {};

FusionOptions OptionsOf(const Setting& setting) {
  FusionOptions options;
  options.classifier.type = setting.classifier;
  options.features = setting.features;
  options.per_object = setting.per_object;
  // A smaller network keeps the test fast.
  options.classifier.mlp_hidden = 20;
  options.classifier.mlp_iterations = 100;
  return options;
}

TEST_P(FusionModelTest, BeatsEveryRecognizerAndRoundTrips) {
  const FusionSamples train = MakeSamples(8, 30, 1);
  const FusionSamples test = MakeSamples(8, 20, 2);
  ThreadPool pool(2);
  FusionModel model(OptionsOf(GetParam()));
  model.Train(train, {&pool, 5});
  const double fused = Accuracy(model, test);
  std::printf("%s: fused %.3f, recognizers %.3f %.3f %.3f\n",
              model.options().Name().c_str(), fused, SingleAccuracy(test, 0),
              SingleAccuracy(test, 1), SingleAccuracy(test, 2));
  for (int r = 0; r < 3; ++r) {
    EXPECT_LT(SingleAccuracy(test, r), 0.7);
    EXPECT_GE(fused, SingleAccuracy(test, r) + 0.15);
  }
  // Rank features have to learn each object's position in the vector from
  // 30 samples, object features share what they learn over all objects.
  EXPECT_GE(fused, GetParam().features == FusionFeatures::kRank ? 0.75 : 0.85);

  // Save -> Load: identical confidences.
  FusionModel loaded;
  loaded.Load(model.Save());
  EXPECT_EQ(loaded.Save(), model.Save());
  for (size_t i = 0; i < 20; ++i)
    EXPECT_EQ(loaded.Confidences(test.scores[i]),
              model.Confidences(test.scores[i]));
  // The same seed gives the same model on one thread as on two.
  FusionModel serial(OptionsOf(GetParam()));
  serial.Train(train, {nullptr, 5});
  EXPECT_EQ(serial.Save(), model.Save());
  // A corrupt blob is refused and the model kept.
  std::vector<uint8_t> blob = model.Save();
  blob.resize(blob.size() - 3);
  EXPECT_THROW(loaded.Load(blob), Error);
  EXPECT_EQ(loaded.Confidences(test.scores[0]),
            model.Confidences(test.scores[0]));
}

INSTANTIATE_TEST_SUITE_P(
    Settings, FusionModelTest,
    ::testing::Values(
        Setting{ClassifierType::kSvm, FusionFeatures::kObject, false},
        Setting{ClassifierType::kSvm, FusionFeatures::kObject, true},
        Setting{ClassifierType::kSvm, FusionFeatures::kRank, false},
        Setting{ClassifierType::kTree, FusionFeatures::kObject, false},
        Setting{ClassifierType::kTree, FusionFeatures::kRank, false},
        Setting{ClassifierType::kMlp, FusionFeatures::kObject, false},
        Setting{ClassifierType::kMlp, FusionFeatures::kRank, false}),
    [](const auto& info) {
      return ClassifierTypeName(info.param.classifier) + "_" +
             FusionFeaturesName(info.param.features) +
             (info.param.per_object ? "_per_object" : "");
    });

TEST(FusionModelDecisionTest, RejectsBelowTheThreshold) {
  FusionDecision d = FusionModel::DecideFrom({0.01, 0.015, 0.0}, 0.02);
  EXPECT_EQ(d.object, -1);
  EXPECT_DOUBLE_EQ(d.confidence, 0.015);
  ASSERT_EQ(d.ranking.size(), 2u);  // Objects at 0 are left out.
  EXPECT_EQ(d.ranking[0].object, 1);
  EXPECT_EQ(d.ranking[1].object, 0);
  EXPECT_EQ(d.ranking[1].rank, 1);
  d = FusionModel::DecideFrom({0.01, 0.5, 0.7}, 0.02);
  EXPECT_EQ(d.object, 2);
  EXPECT_DOUBLE_EQ(d.confidence, 0.7);
  d = FusionModel::DecideFrom({0.7, 0.7}, 0.5);  // A tie: the lower id.
  EXPECT_EQ(d.object, 0);
  EXPECT_EQ(FusionModel::DecideFrom({0, 0}, 0.0).object, -1);
}

TEST(FusionModelTest, SharedObjectModelScoresAnotherGallery) {
  ThreadPool pool(2);
  FusionModel shared,
      rank(OptionsOf({ClassifierType::kSvm, FusionFeatures::kRank, false}));
  shared.Train(MakeSamples(8, 30, 1), {&pool, 1});
  rank.Train(MakeSamples(8, 30, 1), {&pool, 1});
  EXPECT_TRUE(shared.GalleryIndependent());
  EXPECT_FALSE(rank.GalleryIndependent());
  // A gallery of 12 other objects: the shared model works unchanged.
  const FusionSamples other = MakeSamples(12, 10, 3);
  const double accuracy = Accuracy(shared, other);
  std::printf("shared model on a new gallery of 12: %.3f\n", accuracy);
  EXPECT_GE(accuracy, 0.85);
  EXPECT_THROW(rank.Confidences(other.scores[0]), Error);
  // The wrong number of recognizers is refused.
  std::vector<Scores> two(other.scores[0].begin(), other.scores[0].begin() + 2);
  EXPECT_THROW(shared.Confidences(two), Error);
  EXPECT_THROW(FusionModel().Confidences(other.scores[0]), Error);
}

TEST(FusionModelTest, OnlyTheShortlistIsClassified) {
  ThreadPool pool(2);
  const FusionSamples test = MakeSamples(12, 5, 2);
  // (depth under the average, depth under every recognizer).
  const std::vector<std::pair<int, int>> depths = {
      {0, 2}, {0, 12}, {3, 0}, {2, 1}, {0, 3}};
  std::vector<int> confident(depths.size(), 0);
  for (size_t d = 0; d < depths.size(); ++d) {
    const auto [average, each] = depths[d];
    FusionOptions options;
    options.shortlist = average;
    options.shortlist_each = each;
    FusionModel model(options);
    model.Train(MakeSamples(12, 10, 1), {&pool, 1});
    FusionModel loaded;
    loaded.Load(model.Save());
    EXPECT_EQ(loaded.options().shortlist, average);
    EXPECT_EQ(loaded.options().shortlist_each, each);
    for (const std::vector<Scores>& scores : test.scores) {
      const std::vector<ObjectId> listed = Shortlist(scores, average, each);
      if (each == 0) {
        EXPECT_EQ(listed.size(), static_cast<size_t>(average));
      }
      const std::vector<double> confidences = loaded.Confidences(scores);
      ASSERT_EQ(confidences.size(), 12u);
      for (ObjectId j = 0; j < 12; ++j) {
        if (std::find(listed.begin(), listed.end(), j) == listed.end()) {
          EXPECT_EQ(confidences[j], 0.0)
              << "object " << j << ", depths " << average << "/" << each;
        }
        confident[d] += confidences[j] > 0;
      }
    }
    EXPECT_GT(confident[d], 0) << average << "/" << each;
  }
  // Depth 2 of three recognizers lists at most 6 of the 12 objects; the
  // distance recognizer scores every object, so depth 12 lists them all.
  EXPECT_LE(confident[0], 6 * static_cast<int>(test.scores.size()));
  EXPECT_GT(confident[1], confident[0]);
}

TEST(FusionModelTest, CalibratedThresholdMeetsTheFalseAcceptRate) {
  FusionOptions options;
  options.target_false_accept = 0.1;
  FusionModel model(options);
  ThreadPool pool(2);
  const FusionSamples train = MakeSamples(8, 30, 1);
  model.Train(train, {&pool, 1});
  EXPECT_GT(model.threshold(), 0.0);
  EXPECT_LT(model.threshold(), 1.0);
  // Unknown candidates: samples of objects the gallery lacks, simulated by
  // dropping the true object from the scores of new samples.
  const FusionSamples test = MakeSamples(8, 20, 4);
  int accepted = 0, known_right = 0;
  for (size_t i = 0; i < test.scores.size(); ++i) {
    std::vector<double> c = model.Confidences(test.scores[i]);
    known_right +=
        FusionModel::DecideFrom(c, model.threshold()).object == test.truth[i];
    c[test.truth[i]] = 0;
    accepted += FusionModel::DecideFrom(c, model.threshold()).object >= 0;
  }
  const double rate = static_cast<double>(accepted) / test.scores.size();
  std::printf("threshold %.4f: %.3f of unknowns accepted, %.3f known right\n",
              model.threshold(), rate,
              static_cast<double>(known_right) / test.scores.size());
  // Estimated on 240 training samples: within a factor of 2 on new ones,
  // and most known candidates still pass.
  EXPECT_LE(rate, 0.2);
  EXPECT_GE(static_cast<double>(known_right) / test.scores.size(), 0.6);
}

// The area under the ROC of known vs unknown candidates over the best
// confidence: known ones are `test` as it is, unknown ones the same
// samples with their true object taken out of the scores.
double KnownVsUnknownAuroc(const FusionModel& model,
                           const FusionSamples& test) {
  std::vector<double> known, unknown;
  for (size_t i = 0; i < test.scores.size(); ++i) {
    known.push_back(model.Decide(test.scores[i]).confidence);
    std::vector<Scores> without = test.scores[i];
    for (Scores& s : without) {
      s.valid[test.truth[i]] = false;
      if (!s.AnyValid()) s = Scores::NoEvidence(s.size(), s.polarity);
    }
    unknown.push_back(model.Decide(without).confidence);
  }
  double ordered = 0;
  for (double k : known)
    for (double u : unknown) ordered += k > u ? 1.0 : (k == u ? 0.5 : 0.0);
  return ordered / (static_cast<double>(known.size()) * unknown.size());
}

TEST(FusionModelTest, UnknownNegativesSeparateUnknownObjects) {
  ThreadPool pool(2);
  const FusionSamples train = MakeSamples(8, 30, 1);
  const FusionSamples test = MakeSamples(8, 20, 5);
  FusionOptions options;
  options.unknown_negatives = 0;
  FusionModel without(options);
  without.Train(train, {&pool, 1});
  options.unknown_negatives = 2;
  FusionModel with(options);
  with.Train(train, {&pool, 1});
  const double auroc_without = KnownVsUnknownAuroc(without, test);
  const double auroc_with = KnownVsUnknownAuroc(with, test);
  std::printf(
      "known vs unknown AUROC: %.4f without, %.4f with; top-1 %.3f, "
      "%.3f\n",
      auroc_without, auroc_with, Accuracy(without, test), Accuracy(with, test));
  EXPECT_GT(auroc_with, auroc_without + 0.02);
  // Naming known objects does not suffer.
  EXPECT_GE(Accuracy(with, test), Accuracy(without, test) - 0.02);
  // The option is part of the stored model.
  FusionModel loaded;
  loaded.Load(with.Save());
  EXPECT_EQ(loaded.options().unknown_negatives, 2);
}

// `samples` with the objects from `first` on held out as unknowns: no
// recognizer has a score for its own object (as stacking's unknown_objects
// makes them).
FusionSamples HoldOut(FusionSamples samples, ObjectId first) {
  for (size_t i = 0; i < samples.scores.size(); ++i) {
    if (samples.truth[i] < first) continue;
    for (Scores& s : samples.scores[i]) {
      s.valid[samples.truth[i]] = false;
      if (!s.AnyValid()) s = Scores::NoEvidence(s.size(), s.polarity);
    }
  }
  return samples;
}

// Accept rates of a model on the known (truth < first) and the held-out
// samples of `test`.
std::pair<double, double> AcceptRates(const FusionModel& model,
                                      const FusionSamples& test,
                                      ObjectId first) {
  int known = 0, known_accepted = 0, unknown = 0, unknown_accepted = 0;
  for (size_t i = 0; i < test.scores.size(); ++i) {
    const bool accepted = model.Decide(test.scores[i]).object >= 0;
    if (test.truth[i] < first) {
      ++known;
      known_accepted += accepted;
    } else {
      ++unknown;
      unknown_accepted += accepted;
    }
  }
  return {static_cast<double>(known_accepted) / known,
          static_cast<double>(unknown_accepted) / unknown};
}

TEST(FusionModelTest, CalibrationUsesHeldOutObjectsWhenThereAreEnough) {
  ThreadPool pool(2);
  FusionOptions options;
  options.target_false_accept = 0.1;
  // Objects 8 and 9 held out: 40 real unknowns among 200 samples.
  FusionModel held_out(options), simulated(options);
  held_out.Train(HoldOut(MakeSamples(10, 20, 1), 8), {&pool, 1});
  // The same objects, none held out: calibrated on simulated unknowns.
  simulated.Train(MakeSamples(10, 20, 1), {&pool, 1});
  const FusionSamples test = HoldOut(MakeSamples(10, 20, 6), 8);
  const auto [known, unknown] = AcceptRates(held_out, test, 8);
  const auto [known_sim, unknown_sim] = AcceptRates(simulated, test, 8);
  std::printf(
      "held out: threshold %.4f, known accepted %.3f, unknown %.3f; "
      "simulated: %.4f, %.3f, %.3f\n",
      held_out.threshold(), known, unknown, simulated.threshold(), known_sim,
      unknown_sim);
  // Real unknowns hold the false-accept rate within a factor of 2.5 on new
  // ones, and accept more known candidates than the simulated calibration
  // at a false-accept rate no more than 0.1 worse (synthetic: 0.919 vs
  // 0.713 known, 0.200 vs 0.150 unknown).
  EXPECT_LE(unknown, 0.25);
  EXPECT_GT(known, known_sim);
  EXPECT_LE(unknown, unknown_sim + 0.1);
}

TEST(FusionModelTest, OlderModelsStillLoad) {
  ThreadPool pool(2);
  FusionOptions options;
  options.unknown_negatives = 0;
  options.failure_copies = 0;
  // As older models shortlisted: the top 5 of every recognizer.
  options.shortlist = 0;
  options.shortlist_each = 5;
  FusionModel model(options);
  const FusionSamples train = MakeSamples(4, 10, 1);
  model.Train(train, {&pool, 1});
  // Magic (4 bytes), kind "fusion" (8 + 6), version (4), then 82 bytes of
  // options before unknown_negatives (4 bytes, version 3 on), then
  // failure_copies and failure_probability (4 + 8, version 4 on), then
  // failure_rank (4, version 5 on), then the SVM's Platt folds (4, version
  // 6 on), then shortlist_each (4, version 7 on).
  const std::vector<uint8_t> blob = model.Save();
  const size_t version_at = 4 + 8 + 6, field_at = version_at + 4 + 82;
  ASSERT_EQ(blob[version_at], 7);
  // The stored depth (shortlist) is the one under every recognizer.
  const size_t shortlist_at = field_at - 28;
  std::vector<uint8_t> six = blob;
  six[version_at] = 6;
  six[shortlist_at] = 5;
  six.erase(six.begin() + field_at + 24, six.begin() + field_at + 28);
  std::vector<uint8_t> five = six;
  five[version_at] = 5;
  five.erase(five.begin() + field_at + 20, five.begin() + field_at + 24);
  std::vector<uint8_t> four = six;
  four[version_at] = 4;
  four.erase(four.begin() + field_at + 16, four.begin() + field_at + 24);
  std::vector<uint8_t> three = six;
  three[version_at] = 3;
  three.erase(three.begin() + field_at + 4, three.begin() + field_at + 24);
  std::vector<uint8_t> two = six;
  two[version_at] = 2;
  two.erase(two.begin() + field_at, two.begin() + field_at + 24);
  for (const std::vector<uint8_t>* old_blob :
       {&six, &five, &four, &three, &two}) {
    FusionModel old;
    old.Load(*old_blob);
    // Models before version 7 shortlisted under every recognizer.
    EXPECT_EQ(old.options().shortlist, 0);
    EXPECT_EQ(old.options().shortlist_each, 5);
    // Models before version 6 fitted their sigmoid on libsvm's 5 folds.
    if (old_blob != &six) {
      EXPECT_EQ(old.options().classifier.svm_platt_folds, 5);
    }
    EXPECT_EQ(old.options().unknown_negatives, 0);
    EXPECT_EQ(old.options().failure_copies, 0);
    // Version 4 and older models were trained with swapped scores.
    if (old_blob != &six && old_blob != &five) {
      EXPECT_EQ(old.options().failure_rank, 0);
    }
    for (const std::vector<Scores>& scores : train.scores)
      EXPECT_EQ(old.Confidences(scores), model.Confidences(scores));
  }
  two[version_at] = 1;
  EXPECT_THROW(FusionModel().Load(two), Error);
  // The new fields round-trip.
  options.failure_copies = 3;
  options.failure_probability = 0.35;
  options.failure_rank = 7;
  options.classifier.svm_platt_folds = 4;
  FusionModel with_copies(options);
  with_copies.Train(train, {&pool, 1});
  FusionModel loaded;
  loaded.Load(with_copies.Save());
  EXPECT_EQ(loaded.options().failure_copies, 3);
  EXPECT_EQ(loaded.options().failure_probability, 0.35);
  EXPECT_EQ(loaded.options().failure_rank, 7);
  EXPECT_EQ(loaded.options().classifier.svm_platt_folds, 4);
}

bool SameScores(const Scores& a, const Scores& b) {
  return a.values == b.values && a.valid == b.valid &&
         a.abstention == b.abstention;
}

// Per copy of AddFailureCopies' output: for every recognizer, the index of
// the sample of `samples` whose scores it carries (-1: none matches; -2: an
// abstention, which many samples share).
std::vector<int> Sources(const FusionSamples& samples,
                         const std::vector<Scores>& copy) {
  std::vector<int> sources;
  for (size_t r = 0; r < copy.size(); ++r) {
    if (!copy[r].AnyValid()) {
      sources.push_back(-2);
      continue;
    }
    int source = -1;
    for (size_t i = 0; i < samples.scores.size() && source < 0; ++i)
      if (SameScores(samples.scores[i][r], copy[r]))
        source = static_cast<int>(i);
    sources.push_back(source);
  }
  return sources;
}

// `samples` all flagged as leaked, or every second one with `alternate`.
FusionSamples Leaked(FusionSamples samples, bool alternate = false) {
  samples.leaked.clear();
  for (size_t i = 0; i < samples.scores.size(); ++i)
    samples.leaked.push_back(!alternate || i % 2 == 0);
  return samples;
}

TEST(FusionModelTest, FailureCopiesSwapScoresForAnotherObjects) {
  const FusionSamples samples = Leaked(MakeSamples(5, 6, 3));
  const int n = static_cast<int>(samples.scores.size());
  const FusionSamples out = AddFailureCopies(samples, 2, 0.3, 0, 11);
  // The originals first, unchanged, then at most 2 copies of each.
  ASSERT_GT(out.scores.size(), samples.scores.size());
  ASSERT_LE(out.scores.size(), 3 * samples.scores.size());
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < 3; ++r)
      EXPECT_TRUE(SameScores(out.scores[i][r], samples.scores[i][r]));
    EXPECT_EQ(out.truth[i], samples.truth[i]);
  }
  int swapped = 0, kept = 0;
  for (size_t c = n; c < out.scores.size(); ++c) {
    const std::vector<int> sources = Sources(samples, out.scores[c]);
    // A copy's own recognizers come from one sample of its own object, the
    // swapped ones each from a sample of another object.
    int own = -1, copy_swaps = 0, abstentions = 0;
    for (int source : sources) {
      if (source == -2) {
        ++abstentions;
        continue;
      }
      ASSERT_GE(source, 0);
      if (samples.truth[source] == out.truth[c]) {
        if (own >= 0) {
          EXPECT_EQ(source, own);
        }
        own = source;
        ++kept;
      } else {
        ++copy_swaps;
      }
    }
    EXPECT_GE(copy_swaps + abstentions, 1);
    swapped += copy_swaps;
  }
  // Each recognizer swapped with probability 0.3 in 2 * 30 draws of 3;
  // copies without a swap are left out, so among those kept it is higher.
  const double rate = static_cast<double>(swapped) / (swapped + kept);
  EXPECT_GT(rate, 0.3);
  EXPECT_LT(rate, 0.7);
  // Deterministic given the seed, and another seed draws other copies.
  const FusionSamples again = AddFailureCopies(samples, 2, 0.3, 0, 11);
  EXPECT_EQ(again.truth, out.truth);
  for (size_t c = 0; c < out.scores.size(); ++c)
    EXPECT_EQ(Sources(samples, again.scores[c]),
              Sources(samples, out.scores[c]));
  const FusionSamples other = AddFailureCopies(samples, 2, 0.3, 0, 12);
  bool differs = other.scores.size() != out.scores.size();
  for (size_t c = n; !differs && c < out.scores.size(); ++c)
    differs =
        Sources(samples, other.scores[c]) != Sources(samples, out.scores[c]);
  EXPECT_TRUE(differs);
  EXPECT_EQ(out.leaked, std::vector<bool>(out.scores.size(), true));
  EXPECT_THROW(AddFailureCopies(samples, 1, 0.0, 0, 1), Error);
  EXPECT_THROW(AddFailureCopies(samples, 9, 0.2, 0, 1), Error);
  EXPECT_THROW(AddFailureCopies(samples, 1, 0.2, 1, 1), Error);
  EXPECT_THROW(AddFailureCopies(samples, 1, 0.2, 1001, 1), Error);
  EXPECT_THROW(AddFailureCopies(samples, 1, 0.2, -1, 1), Error);
}

// `s`'s ranking, best first, without `object`.
std::vector<ObjectId> RankingWithout(const Scores& s, ObjectId object) {
  std::vector<ObjectId> ranking = s.Ranking();
  ranking.erase(std::find(ranking.begin(), ranking.end(), object));
  return ranking;
}

int RankOf(const Scores& s, ObjectId object) {
  const std::vector<ObjectId> ranking = s.Ranking();
  return static_cast<int>(std::find(ranking.begin(), ranking.end(), object) -
                          ranking.begin());
}

TEST(FusionModelTest, FailureCopiesDemoteTheTrueObject) {
  // 8 objects, so that rank 4 leaves room below.
  const FusionSamples samples = Leaked(MakeSamples(8, 5, 3));
  const int n = static_cast<int>(samples.scores.size());
  const FusionSamples out = AddFailureCopies(samples, 3, 0.4, 4, 21);
  ASSERT_GT(out.scores.size(), samples.scores.size());
  for (int i = 0; i < n; ++i)
    for (int r = 0; r < 3; ++r)
      EXPECT_TRUE(SameScores(out.scores[i][r], samples.scores[i][r]));
  // The copies of each of the 3 rounds follow the samples in order: the
  // k-th candidate source is sample k % n.
  int demoted = 0, kept = 0;
  std::vector<int> to_rank(8, 0);
  int next = 0;
  for (size_t c = n; c < out.scores.size(); ++c) {
    // Find the sample this copy was made of: the next one whose recognizers
    // each either equal the copy's or rank the same values in the same
    // order with only the true object moved.
    const ObjectId truth = out.truth[c];
    int copy_demotions = 0;
    bool matched = false;
    for (; next < 3 * n && !matched; ++next) {
      const std::vector<Scores>& original = samples.scores[next % n];
      if (samples.truth[next % n] != truth) continue;
      bool all = true;
      copy_demotions = 0;
      for (int r = 0; r < 3 && all; ++r) {
        const Scores& a = original[r];
        const Scores& b = out.scores[c][r];
        if (SameScores(a, b)) continue;
        std::vector<double> va = a.values, vb = b.values;
        std::sort(va.begin(), va.end());
        std::sort(vb.begin(), vb.end());
        const int from = RankOf(a, truth), to = RankOf(b, truth);
        all = va == vb && a.valid == b.valid && to > from && to <= 3 &&
              RankingWithout(a, truth) == RankingWithout(b, truth);
        if (all) {
          ++copy_demotions;
          ++to_rank[to];
        }
      }
      matched = all && copy_demotions > 0;
    }
    ASSERT_TRUE(matched) << "copy " << c << " is no demotion of a sample";
    demoted += copy_demotions;
    kept += 3 - copy_demotions;
  }
  // Every drawn rank below the top occurs, none beyond rank 4 (index 3).
  EXPECT_GT(to_rank[1], 0);
  EXPECT_GT(to_rank[2], 0);
  EXPECT_GT(to_rank[3], 0);
  const double rate = static_cast<double>(demoted) / (demoted + kept);
  EXPECT_GT(rate, 0.4);
  EXPECT_LT(rate, 0.8);
  EXPECT_EQ(out.leaked, std::vector<bool>(out.scores.size(), true));
  // Deterministic given the seed.
  const FusionSamples again = AddFailureCopies(samples, 3, 0.4, 4, 21);
  ASSERT_EQ(again.scores.size(), out.scores.size());
  for (size_t c = 0; c < out.scores.size(); ++c)
    for (int r = 0; r < 3; ++r)
      EXPECT_TRUE(SameScores(again.scores[c][r], out.scores[c][r]));
  // A recognizer that ranks the true object at `rank` or below is left
  // alone: one sample of object 0, third under both recognizers, gets no
  // copy with rank 3; with rank 4 its copies rank it fourth.
  FusionSamples third = NoSamples(5, {"a", "b"});
  Scores s = Scores::Make(5, Polarity::kSimilarity);
  s.values = {0.5, 0.9, 0.7, 0.1, 0.0};
  third.scores.push_back({s, s});
  third.truth.push_back(0);
  third.leaked.push_back(true);
  EXPECT_EQ(AddFailureCopies(third, 8, 0.9, 3, 5).scores.size(), 1u);
  const FusionSamples fourth = AddFailureCopies(third, 8, 0.9, 4, 5);
  ASSERT_GT(fourth.scores.size(), 1u);
  for (size_t c = 1; c < fourth.scores.size(); ++c)
    for (const Scores& demoted : fourth.scores[c])
      if (!SameScores(demoted, s)) {
        EXPECT_EQ(demoted.Ranking(), (std::vector<ObjectId>{1, 2, 3, 0, 4}));
        EXPECT_EQ(demoted.values,
                  (std::vector<double>{0.1, 0.9, 0.7, 0.5, 0.0}));
      }
}

TEST(FusionModelTest, FailureCopiesAreOfLeakedSamplesOnly) {
  // Unflagged samples (real held-out views) get none.
  const FusionSamples honest = MakeSamples(5, 6, 3);
  for (const int rank : {0, 4})
    EXPECT_EQ(AddFailureCopies(honest, 8, 0.9, rank, 1).scores.size(),
              honest.scores.size());
  const FusionSamples half = Leaked(MakeSamples(5, 6, 3), true);
  const FusionSamples out = AddFailureCopies(half, 1, 0.9, 0, 1);
  ASSERT_GT(out.scores.size(), half.scores.size());
  // A copy's kept recognizers come from a leaked (even) sample.
  int from_leaked = 0, from_honest = 0;
  for (size_t c = half.scores.size(); c < out.scores.size(); ++c)
    for (int source : Sources(half, out.scores[c]))
      if (source >= 0 && half.truth[source] == out.truth[c])
        (source % 2 == 0 ? from_leaked : from_honest)++;
  EXPECT_GT(from_leaked, 0);
  EXPECT_EQ(from_honest, 0);
}

// Five recognizers over `m` objects. Recognizer 0 names one object by 8
// standard deviations of the noise, the others by 2 (each alone is often
// wrong, together they are seldom). In training samples every recognizer
// names the truth (as with copies of views the recognizers learned); in
// test samples recognizer 0 names a random other object with probability
// `wrong`, as on a side of the object it never saw.
FusionSamples MakeLeakySamples(int m, int per_object, double wrong,
                               uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  FusionSamples samples = NoSamples(m, {"sure", "a", "b", "c", "d"});
  for (int t = 0; t < m; ++t) {
    for (int k = 0; k < per_object; ++k) {
      std::vector<Scores> scores;
      for (int r = 0; r < 5; ++r) {
        Scores s = Scores::Make(m, Polarity::kSimilarity);
        for (int j = 0; j < m; ++j) s.values[j] = noise(rng);
        int named = t;
        if (r == 0 && unit(rng) < wrong)
          named = (t + 1 + static_cast<int>(unit(rng) * (m - 1))) % m;
        s.values[named] += r == 0 ? 8.0 : 2.0;
        scores.push_back(s);
      }
      samples.scores.push_back(scores);
      samples.truth.push_back(t);
    }
  }
  return samples;
}

TEST(FusionModelTest, FailureCopiesTeachThatOneRecognizerCanBeWrong) {
  ThreadPool pool(2);
  // Both kinds of failure: demotion (the default rank) and swapped scores.
  for (const int rank : {FusionOptions().failure_rank, 0}) {
    double gain = 0;
    for (const uint64_t seed : {1, 3, 5, 7}) {
      const FusionSamples train = Leaked(MakeLeakySamples(12, 8, 0.0, seed));
      const FusionSamples test = MakeLeakySamples(12, 50, 0.5, seed + 1);
      FusionOptions options;
      options.failure_copies = 0;
      FusionModel without(options);
      without.Train(train, {&pool, 1});
      options.failure_copies = 1;
      options.failure_rank = rank;
      FusionModel with(options);
      with.Train(train, {&pool, 1});
      const double a = Accuracy(without, test), b = Accuracy(with, test);
      std::printf("rank %d, seed %d: without failure copies %.3f, with %.3f\n",
                  rank, static_cast<int>(seed), a, b);
      gain += (b - a) / 4;
    }
    // Measured with the default shortlist (the average's top 5 and every
    // recognizer's first): top-1 0.932-0.945 without copies, demotion to
    // rank 4 +1.0 to +2.2 points (+1.7 on average), swapped scores 0 to
    // +0.2 (+0.1). With the top 5 of every recognizer (the shortlist of
    // version 6 models) the fusion without copies had 0.858-0.875, and
    // copies gave +2.9 to +7.4 and +1.5 to +2.3: they mend less where less
    // is broken.
    EXPECT_GE(gain, rank == 0 ? 0.0 : 0.01) << "rank " << rank;
  }
}

TEST(FusionModelTest, FailureCopiesLeaveHeldOutObjectsAlone) {
  // Objects 3 and 4 are held out (no score of their own): no copies of
  // their samples. With a single object among the samples there is no
  // other to swap in.
  const FusionSamples samples = Leaked(HoldOut(MakeSamples(5, 4, 2), 3));
  for (const int rank : {0, 4}) {
    const FusionSamples out = AddFailureCopies(samples, 8, 0.9, rank, 5);
    for (size_t c = samples.scores.size(); c < out.scores.size(); ++c)
      EXPECT_LT(out.truth[c], 3);
    EXPECT_GT(out.scores.size(), samples.scores.size());
  }
  FusionSamples one = Leaked(MakeSamples(2, 3, 1));
  for (ObjectId& t : one.truth) t = 0;
  EXPECT_EQ(AddFailureCopies(one, 4, 0.5, 0, 1).scores.size(),
            one.scores.size());
}

TEST(FusionModelTest, BadInputIsRefused) {
  FusionOptions options;
  options.threshold = 1.5;
  EXPECT_THROW(FusionModel{options}, Error);
  options = FusionOptions();
  options.shortlist = 0;
  options.shortlist_each = 0;
  EXPECT_THROW(FusionModel{options}, Error);
  options.shortlist_each = 1001;
  EXPECT_THROW(FusionModel{options}, Error);
  options.shortlist = -1;
  options.shortlist_each = 5;
  EXPECT_THROW(FusionModel{options}, Error);
  options = FusionOptions();
  options.unknown_negatives = -1;
  EXPECT_THROW(FusionModel{options}, Error);
  options = FusionOptions();
  options.failure_copies = 9;
  EXPECT_THROW(FusionModel{options}, Error);
  options = FusionOptions();
  options.failure_probability = 1.0;
  EXPECT_THROW(FusionModel{options}, Error);
  FusionSamples samples = MakeSamples(3, 2, 1);
  samples.truth[0] = 7;
  EXPECT_THROW(FusionModel().Train(samples, {}), Error);
  samples = MakeSamples(3, 2, 1);
  samples.scores[1].pop_back();
  EXPECT_THROW(FusionModel().Train(samples, {}), Error);
  EXPECT_EQ(FusionOptions().Name(), "fusion:svm/object");
  // A classifier's own non-default parameters are part of the name, so that
  // two configurations in one table (or gallery) do not share it.
  options = FusionOptions();
  options.classifier = ParseClassifierOptions("tree:max_depth=8");
  options.per_object = true;
  EXPECT_EQ(options.Name(), "fusion:tree:max_depth=8/object-per-object");
}

}  // namespace
}  // namespace objrec
