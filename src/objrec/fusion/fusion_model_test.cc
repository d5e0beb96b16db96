#include "objrec/fusion/fusion_model.h"

#include <gtest/gtest.h>

#include <random>

#include "objrec/core/error.h"

namespace objrec {
namespace {

// Two recognizers over `m` objects: the first sees even objects clearly and
// odd ones barely, the second the other way round (and abstains on 10 % of
// the candidates); a third is pure noise with distance polarity. Knowing
// which recognizer to trust for which ranking names about 95 % right.
FusionSamples MakeSamples(int m, int per_object, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  FusionSamples samples;
  std::vector<std::string> labels;
  for (int j = 0; j < m; ++j) labels.push_back("obj" + std::to_string(100 + j));
  samples.labels = LabelSet(labels);
  samples.recognizers = {"even", "odd", "noise"};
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
  options.shortlist = 4;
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

TEST(FusionModelTest, VersionTwoModelsStillLoad) {
  ThreadPool pool(2);
  FusionOptions options;
  options.unknown_negatives = 0;
  FusionModel model(options);
  const FusionSamples train = MakeSamples(4, 10, 1);
  model.Train(train, {&pool, 1});
  // A version 2 blob is a version 3 one without unknown_negatives: magic
  // (4 bytes), kind "fusion" (8 + 6), version (4), then 82 bytes of options
  // before the new field.
  std::vector<uint8_t> blob = model.Save();
  const size_t version_at = 4 + 8 + 6, field_at = version_at + 4 + 82;
  ASSERT_EQ(blob[version_at], 3);
  blob[version_at] = 2;
  blob.erase(blob.begin() + field_at, blob.begin() + field_at + 4);
  FusionModel old;
  old.Load(blob);
  EXPECT_EQ(old.options().unknown_negatives, 0);
  for (const std::vector<Scores>& scores : train.scores)
    EXPECT_EQ(old.Confidences(scores), model.Confidences(scores));
  blob[version_at] = 1;
  EXPECT_THROW(old.Load(blob), Error);
}

TEST(FusionModelTest, BadInputIsRefused) {
  FusionOptions options;
  options.threshold = 1.5;
  EXPECT_THROW(FusionModel{options}, Error);
  options = FusionOptions();
  options.shortlist = 0;
  EXPECT_THROW(FusionModel{options}, Error);
  options = FusionOptions();
  options.unknown_negatives = -1;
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
