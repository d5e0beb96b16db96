#include "objrec/recognizers/registry.h"

#include <gtest/gtest.h>

#include "objrec/core/error.h"

namespace objrec {
namespace {

// A recognizer that scores every object with a constant, for the registry.
class ConstantRecognizer : public Recognizer {
 public:
  explicit ConstantRecognizer(double value) : value_(value) {}
  std::string Name() const override { return "constant"; }
  RecognizerInputs Inputs() const override { return {}; }
  std::unique_ptr<Recognizer> NewUntrained() const override {
    return std::make_unique<ConstantRecognizer>(value_);
  }
  const LabelSet& Labels() const override { return labels_; }
  Scores Score(const Candidate&) const override {
    Scores s = Scores::Make(labels_.size(), Polarity::kSimilarity);
    std::fill(s.values.begin(), s.values.end(), value_);
    return s;
  }
  std::vector<uint8_t> Save() const override { return {}; }
  void Load(const std::vector<uint8_t>&) override {}
  double value() const { return value_; }

 protected:
  void DoTrain(const std::vector<View>& views,
               const TrainingContext&) override {
    std::vector<std::string> labels;
    for (const View& v : views) labels.push_back(v.label);
    labels_ = LabelSet(labels);
  }

 private:
  double value_;
  LabelSet labels_;
};

RecognizerRegistry TestRegistry() {
  RecognizerRegistry registry;
  registry.Register("constant", "scores a constant",
                    [](const RecognizerOptionMap& map) {
                      double value = 1.0;
                      OptionReader reader("constant", map);
                      reader.Read("value", value);
                      reader.Finish();
                      return std::make_unique<ConstantRecognizer>(value);
                    });
  return registry;
}

TEST(RecognizerSpecTest, ParsesNameAndOptions) {
  const RecognizerSpec spec =
      ParseRecognizerSpec("hs_histogram:h_bins=30,s_bins=32");
  EXPECT_EQ(spec.name, "hs_histogram");
  ASSERT_EQ(spec.options.size(), 2u);
  EXPECT_EQ(spec.options.at("h_bins"), "30");
  EXPECT_EQ(spec.options.at("s_bins"), "32");
  EXPECT_EQ(spec.ToString(), "hs_histogram:h_bins=30,s_bins=32");
  EXPECT_TRUE(ParseRecognizerSpec("shape").options.empty());
  EXPECT_THROW(ParseRecognizerSpec("bow:descriptor"), Error);
  EXPECT_THROW(ParseRecognizerSpec(":a=1"), Error);
}

TEST(RecognizerSpecTest, RefusesAKeyGivenTwice) {
  try {
    ParseRecognizerSpec("hs_histogram:h_bins=5,h_bins=6");
    FAIL() << "a repeated key was accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "recognizer spec 'hs_histogram:h_bins=5,h_bins=6': key "
                 "'h_bins' is given twice");
  }
}

TEST(RecognizerRegistryTest, CreatesWithOptions) {
  const RecognizerRegistry registry = TestRegistry();
  auto recognizer = registry.Create("constant:value=2.5");
  ASSERT_NE(recognizer, nullptr);
  EXPECT_EQ(recognizer->Name(), "constant");
  EXPECT_DOUBLE_EQ(dynamic_cast<ConstantRecognizer&>(*recognizer).value(), 2.5);
}

TEST(RecognizerRegistryTest, UnknownNameOrKeyListsValidOnes) {
  const RecognizerRegistry registry = TestRegistry();
  try {
    registry.Create("sift");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("valid: constant"), std::string::npos)
        << e.what();
  }
  try {
    registry.Create("constant:colour=3");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'colour'"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("valid: value"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(registry.Create("constant:value=abc"), Error);
}

TEST(OptionReaderTest, ReadChoiceNamesTheChoices) {
  enum class Size { kSmall, kMedium, kLarge };
  const std::vector<std::pair<std::string, Size>> choices = {
      {"small", Size::kSmall},
      {"medium", Size::kMedium},
      {"large", Size::kLarge}};
  Size size = Size::kMedium;
  OptionReader absent("box", {});
  absent.ReadChoice("size", size, choices);
  EXPECT_EQ(size, Size::kMedium);
  OptionReader given("box", {{"size", "large"}});
  given.ReadChoice("size", size, choices);
  EXPECT_EQ(size, Size::kLarge);
  given.Finish();
  OptionReader wrong("box", {{"size", "huge"}});
  try {
    wrong.ReadChoice("size", size, choices);
    FAIL();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "box: option size must be small, medium or large, got 'huge'");
  }
  EXPECT_EQ(size, Size::kLarge);
}

TEST(RecognizerRegistryTest, DuplicateNamesAreRejected) {
  RecognizerRegistry registry = TestRegistry();
  EXPECT_THROW(registry.Register("constant", "", nullptr), Error);
}

}  // namespace
}  // namespace objrec
