#include "objrec/recognizers/hs_histogram.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <set>

#include "objrec/core/blob.h"
#include "objrec/core/error.h"
#include "objrec/io/dataset.h"
#include "objrec/io/image_io.h"
#include "objrec/recognizers/recognizer_test_util.h"
#include "objrec/recognizers/registry.h"

namespace objrec {
namespace {

// A 40 x 40 crop of one BGR colour with a little texture, fully masked.
Candidate SolidCandidate(const cv::Scalar& bgr, double brightness = 1.0) {
  Candidate c;
  c.crop = cv::Mat(40, 40, CV_8UC3, bgr * brightness);
  // Darker squares of the same hue and saturation (a pure scaling of BGR).
  c.crop(cv::Rect(5, 5, 10, 10)) = bgr * (0.6 * brightness);
  c.mask = cv::Mat(40, 40, CV_8UC1, cv::Scalar(255));
  c.bbox = cv::Rect(0, 0, 40, 40);
  return c;
}

using test::MakeView;

std::vector<View> ColourViews() {
  return {MakeView(SolidCandidate({40, 40, 200}), "red"),
          MakeView(SolidCandidate({40, 200, 40}), "green"),
          MakeView(SolidCandidate({200, 60, 40}), "blue"),
          MakeView(SolidCandidate({40, 200, 200}), "yellow")};
}

TEST(HueSaturationHistogramTest, IgnoresValueAndFollowsMask) {
  const Candidate red = SolidCandidate({40, 40, 200});
  const Candidate dark_red = SolidCandidate({40, 40, 200}, 0.5);
  const cv::Mat h1 = HueSaturationHistogram(red.crop, red.mask, 16, 16);
  const cv::Mat h2 =
      HueSaturationHistogram(dark_red.crop, dark_red.mask, 16, 16);
  ASSERT_EQ(h1.rows, 16);
  ASSERT_EQ(h1.cols, 16);
  EXPECT_NEAR(cv::sum(h1)[0], 1.0, 1e-5);
  EXPECT_LT(cv::compareHist(h1, h2, cv::HISTCMP_BHATTACHARYYA), 0.05);

  // Left half red, right half green: a mask over the left half sees red only.
  cv::Mat image(20, 20, CV_8UC3, cv::Scalar(40, 200, 40));
  image(cv::Rect(0, 0, 10, 20)) = cv::Scalar(40, 40, 200);
  cv::Mat left = cv::Mat::zeros(20, 20, CV_8UC1);
  left(cv::Rect(0, 0, 10, 20)) = 255;
  const cv::Mat h3 = HueSaturationHistogram(image, left, 16, 16);
  EXPECT_LT(cv::compareHist(h1, h3, cv::HISTCMP_BHATTACHARYYA), 0.05);
  const cv::Mat h4 = HueSaturationHistogram(image, cv::Mat(), 16, 16);
  EXPECT_GT(cv::compareHist(h1, h4, cv::HISTCMP_BHATTACHARYYA), 0.5);
}

TEST(HsHistogramRecognizerTest, RanksTheObjectOfTheSameColourFirst) {
  HsHistogramRecognizer recognizer;
  recognizer.Train(ColourViews());
  ASSERT_EQ(recognizer.Labels().size(), 4);
  // Half as bright: value changes, hue and saturation do not.
  const Scores scores = recognizer.Score(SolidCandidate({40, 40, 200}, 0.5));
  EXPECT_EQ(scores.polarity, Polarity::kDistance);
  ASSERT_EQ(scores.size(), 4);
  const std::vector<ObjectId> ranking = scores.Ranking();
  ASSERT_EQ(ranking.size(), 4u);
  EXPECT_EQ(recognizer.Labels().Label(ranking[0]), "red");
  EXPECT_LT(scores.values[ranking[0]], 0.05);
  EXPECT_GT(scores.values[ranking[1]], 0.9);
}

TEST(HsHistogramRecognizerTest, TakesTheNearestViewOfAnObject) {
  std::vector<View> views = ColourViews();
  // A second "red" view that is actually green: the object's score is its
  // best view's distance.
  views.push_back(MakeView(SolidCandidate({40, 200, 40}), "red"));
  HsHistogramRecognizer recognizer;
  recognizer.Train(views);
  const Scores scores = recognizer.Score(SolidCandidate({40, 200, 40}));
  const LabelSet& labels = recognizer.Labels();
  EXPECT_NEAR(scores.values[labels.Id("red")],
              scores.values[labels.Id("green")], 1e-12);
  EXPECT_LT(scores.values[labels.Id("red")], 0.05);
}

// The root-histogram distance is OpenCV's Bhattacharyya distance.
TEST(HsHistogramRecognizerTest, ScoresAreOpenCvsBhattacharyyaDistance) {
  HsHistogramOptions options;
  options.v_bins = 4;
  options.blend_neighbours = 0;
  HsHistogramRecognizer recognizer(options);
  const std::vector<View> views = ColourViews();
  recognizer.Train(views);
  for (int i = 0; i < 12; ++i) {
    Candidate query =
        SolidCandidate({30.0 + 15 * i, 220.0 - 12 * i, 60.0 + 9 * i}, 0.9);
    // Some texture of another colour, for partly overlapping histograms.
    query.crop(cv::Rect(20, 20, 2 + i, 10)) = cv::Scalar(200, 30, 30 + i);
    const cv::Mat q = HueSaturationHistogram(query.crop, query.mask, 45, 16, 4);
    const Scores scores = recognizer.Score(query);
    for (const View& v : views) {
      const cv::Mat h =
          HueSaturationHistogram(v.candidate.crop, v.candidate.mask, 45, 16, 4);
      EXPECT_NEAR(scores.values[recognizer.Labels().Id(v.label)],
                  cv::compareHist(q, h, cv::HISTCMP_BHATTACHARYYA), 1e-6)
          << i << " " << v.label;
    }
  }
}

// A view between two learned ones shows parts of both: its histogram is
// their blend.
TEST(HsHistogramRecognizerTest, BlendsMatchAViewThatShowsTwoLearnedOnes) {
  Candidate front = SolidCandidate({40, 40, 200});  // red
  Candidate side = SolidCandidate({40, 200, 40});   // green
  Candidate turned = front;                         // half of each
  turned.crop = front.crop.clone();
  side.crop(cv::Rect(20, 0, 20, 40))
      .copyTo(turned.crop(cv::Rect(20, 0, 20, 40)));
  std::vector<View> views = {
      MakeView(front, "box"), MakeView(side, "box"),
      MakeView(SolidCandidate({200, 60, 40}), "blue"),
      MakeView(SolidCandidate({40, 200, 200}), "yellow")};
  HsHistogramOptions options;
  options.blend_neighbours = 0;
  HsHistogramRecognizer plain(options);
  plain.Train(views);
  HsHistogramRecognizer blended;  // The default blends.
  ASSERT_GT(blended.options().blend_neighbours, 0);
  blended.Train(views);
  const ObjectId box = blended.Labels().Id("box");
  const double without = plain.Score(turned).values[box];
  const double with = blended.Score(turned).values[box];
  EXPECT_GT(without, 0.3);
  EXPECT_LT(with, 0.05);
  // Views of the blended pair score as before; the other objects too.
  for (const View& v : views)
    EXPECT_EQ(blended.Score(v.candidate).Named(), blended.Labels().Id(v.label));
  EXPECT_EQ(blended.Score(turned).values[blended.Labels().Id("blue")],
            plain.Score(turned).values[plain.Labels().Id("blue")]);
  // The blends are made again on Load(), not saved.
  HsHistogramRecognizer loaded(options);
  loaded.Load(blended.Save());
  EXPECT_EQ(loaded.options().blend_neighbours,
            blended.options().blend_neighbours);
  EXPECT_EQ(loaded.Score(turned).values, blended.Score(turned).values);
  EXPECT_LT(blended.Save().size(), plain.Save().size() + 64);
}

TEST(HsHistogramRecognizerTest, CannotScoreAnEmptyMaskAndNeedsTraining) {
  HsHistogramRecognizer untrained;
  Candidate c = SolidCandidate({40, 40, 200});
  EXPECT_THROW(untrained.Score(c), Error);
  HsHistogramRecognizer recognizer;
  recognizer.Train(ColourViews());
  c.mask.setTo(0);
  const Scores scores = recognizer.Score(c);
  EXPECT_FALSE(scores.AnyValid());
  EXPECT_EQ(scores.size(), 4);
  EXPECT_THROW(recognizer.Train({}), Error);
}

TEST(HsHistogramRecognizerTest, RegistryOptionsAndErrors) {
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  auto recognizer = registry.Create("hs_histogram:h_bins=8,s_bins=4");
  ASSERT_EQ(recognizer->Name(), "hs_histogram");
  const auto& options =
      dynamic_cast<HsHistogramRecognizer&>(*recognizer).options();
  EXPECT_EQ(options.h_bins, 8);
  EXPECT_EQ(options.s_bins, 4);
  try {
    registry.Create("hs_histogram:bins=3");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "unknown option 'bins' (valid: h_bins, s_bins, v_bins, "
                  "blend_neighbours, bands)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(registry.Create("hs_histogram:h_bins=0"), Error);
  EXPECT_THROW(registry.Create("hs_histogram:v_bins=0"), Error);
  EXPECT_THROW(registry.Create("hs_histogram:v_bins=257"), Error);
  EXPECT_THROW(registry.Create("hs_histogram:blend_neighbours=-1"), Error);
  EXPECT_THROW(registry.Create("hs_histogram:blend_neighbours=17"), Error);
  EXPECT_THROW(registry.Create("hs_histogram:bands=0"), Error);
  EXPECT_THROW(registry.Create("hs_histogram:bands=17"), Error);
  // Bands count towards the bins: 64 x 64 x 16 x 16 is 2^20 bins, x 2 not.
  EXPECT_NO_THROW(
      registry.Create("hs_histogram:h_bins=64,s_bins=64,v_bins=16,bands=16"));
  EXPECT_THROW(
      registry.Create("hs_histogram:h_bins=128,s_bins=64,v_bins=16,bands=16"),
      Error);
  // 256 x 256 x 32 bins would be 8 MB per view: refused.
  EXPECT_THROW(registry.Create("hs_histogram:h_bins=256,s_bins=256,v_bins=32"),
               Error);
  EXPECT_EQ(dynamic_cast<HsHistogramRecognizer&>(
                *registry.Create("hs_histogram:v_bins=4"))
                .options()
                .v_bins,
            4);
}

// A crop of `rows` stripes of equal height, one colour each, top first.
Candidate StripedCandidate(const std::vector<cv::Scalar>& rows) {
  const int height = 12 * static_cast<int>(rows.size());
  Candidate c;
  c.crop = cv::Mat(height, 30, CV_8UC3);
  for (size_t i = 0; i < rows.size(); ++i)
    c.crop.rowRange(12 * i, 12 * (i + 1)) = rows[i];
  c.mask = cv::Mat(height, 30, CV_8UC1, cv::Scalar(255));
  c.bbox = cv::Rect(0, 0, 30, height);
  return c;
}

const cv::Scalar kRed(40, 40, 200), kGreen(40, 200, 40), kBlue(200, 60, 40);

TEST(BandedHistogramTest, StacksOneHistogramPerBandOfEqualPixelCount) {
  const Candidate c = StripedCandidate({kRed, kGreen, kBlue});
  const cv::Mat banded = BandedHistogram(c.crop, c.mask, 8, 4, 1, 3);
  ASSERT_EQ(banded.type(), CV_32FC1);
  ASSERT_EQ(banded.rows, 3 * 8);
  ASSERT_EQ(banded.cols, 4);
  EXPECT_NEAR(cv::sum(banded)[0], 1.0, 1e-5);
  // Each band holds one stripe: its histogram, weighted a third.
  for (int b = 0; b < 3; ++b) {
    cv::Mat stripe = cv::Mat::zeros(c.mask.size(), CV_8UC1);
    stripe.rowRange(12 * b, 12 * (b + 1)) = 255;
    const cv::Mat expected = HueSaturationHistogram(c.crop, stripe, 8, 4) / 3;
    EXPECT_LT(
        cv::norm(banded.rowRange(8 * b, 8 * (b + 1)), expected, cv::NORM_INF),
        1e-6)
        << "band " << b;
  }
  // The bands split the mask's pixels, not the crop: a mask of the lower
  // two stripes gives green above, blue below.
  cv::Mat lower = cv::Mat::zeros(c.mask.size(), CV_8UC1);
  lower.rowRange(12, 36) = 255;
  const cv::Mat two = BandedHistogram(c.crop, lower, 8, 4, 1, 2);
  cv::Mat green = cv::Mat::zeros(c.mask.size(), CV_8UC1);
  green.rowRange(12, 24) = 255;
  EXPECT_LT(
      cv::norm(two.rowRange(0, 8),
               HueSaturationHistogram(c.crop, green, 8, 4) / 2, cv::NORM_INF),
      1e-6);
  // One band is the plain histogram.
  EXPECT_EQ(
      cv::norm(BandedHistogram(c.crop, c.mask, 8, 4, 2, 1),
               HueSaturationHistogram(c.crop, c.mask, 8, 4, 2), cv::NORM_INF),
      0.0);
  // A mask of 2 rows has no pixels for 2 of 4 bands; an empty one for any.
  cv::Mat thin = cv::Mat::zeros(c.mask.size(), CV_8UC1);
  thin.rowRange(3, 5) = 255;
  EXPECT_NEAR(cv::sum(BandedHistogram(c.crop, thin, 8, 4, 1, 4))[0], 0.5, 1e-5);
  EXPECT_EQ(cv::countNonZero(BandedHistogram(
                c.crop, cv::Mat::zeros(c.mask.size(), CV_8UC1), 8, 4, 1, 3)),
            0);
}

// Red above green and green above red have one histogram; bands tell them
// apart, and a taller crop of the same layout still matches.
TEST(HsHistogramRecognizerTest, BandsTellApartColoursAtOtherHeights) {
  const std::vector<View> views = {
      MakeView(StripedCandidate({kRed, kGreen}), "red_on_green"),
      MakeView(StripedCandidate({kGreen, kRed}), "green_on_red"),
      MakeView(StripedCandidate({kBlue, kBlue}), "blue")};
  const Candidate query = StripedCandidate({kRed, kRed, kGreen, kGreen});
  HsHistogramRecognizer plain;
  plain.Train(views);
  const Scores same = plain.Score(query);
  EXPECT_NEAR(same.values[plain.Labels().Id("red_on_green")],
              same.values[plain.Labels().Id("green_on_red")], 1e-6);

  HsHistogramOptions options;
  options.bands = 2;
  HsHistogramRecognizer banded(options);
  banded.Train(views);
  const Scores scores = banded.Score(query);
  const LabelSet& labels = banded.Labels();
  EXPECT_LT(scores.values[labels.Id("red_on_green")], 0.05);
  EXPECT_GT(scores.values[labels.Id("green_on_red")], 0.6);
  EXPECT_EQ(labels.Label(scores.Named()), "red_on_green");

  // Load() restores the bands with the views.
  HsHistogramRecognizer loaded;
  loaded.Load(banded.Save());
  EXPECT_EQ(loaded.options().bands, 2);
  EXPECT_EQ(loaded.Score(query).values, scores.values);
}

// A blob of format version 3 (before bands) loads with one band.
TEST(HsHistogramRecognizerTest, LoadsTheFormatWithoutBands) {
  HsHistogramRecognizer recognizer;
  const std::vector<View> views = ColourViews();
  recognizer.Train(views);
  const HsHistogramOptions& o = recognizer.options();
  BlobWriter writer("hs_histogram", 3);
  writer.Write<int32_t>(o.h_bins);
  writer.Write<int32_t>(o.s_bins);
  writer.Write<int32_t>(o.v_bins);
  writer.Write<int32_t>(o.blend_neighbours);
  writer.WriteStrings(recognizer.Labels().labels());
  std::vector<ObjectId> objects;
  for (const View& v : views)
    objects.push_back(recognizer.Labels().Id(v.label));
  writer.WriteVector(objects);
  for (const View& v : views) {
    cv::Mat root;
    cv::sqrt(HueSaturationHistogram(v.candidate.crop, v.candidate.mask,
                                    o.h_bins, o.s_bins, o.v_bins),
             root);
    writer.WriteMat(root);
  }
  HsHistogramOptions banded;
  banded.bands = 3;
  HsHistogramRecognizer loaded(banded);
  loaded.Load(writer.Finish());
  EXPECT_EQ(loaded.options().bands, 1);
  const Candidate query = SolidCandidate({40, 200, 200}, 0.8);
  EXPECT_EQ(loaded.Score(query).values, recognizer.Score(query).values);
}

// White and light grey have the same hue and saturation (none): only value
// bins tell them apart.
TEST(HsHistogramRecognizerTest, ValueBinsTellBrightnessApart) {
  const std::vector<View> views = {
      MakeView(SolidCandidate({235, 235, 235}), "white"),
      MakeView(SolidCandidate({110, 110, 110}), "grey")};
  const Candidate grey = SolidCandidate({115, 115, 115});
  HsHistogramRecognizer hue_saturation;
  hue_saturation.Train(views);
  const Scores ignored = hue_saturation.Score(grey);
  EXPECT_NEAR(ignored.values[0], ignored.values[1], 1e-9);

  HsHistogramOptions options;
  options.v_bins = 8;
  HsHistogramRecognizer with_value(options);
  with_value.Train(views);
  const Scores scores = with_value.Score(grey);
  const LabelSet& labels = with_value.Labels();
  EXPECT_LT(scores.values[labels.Id("grey")], 0.05);
  EXPECT_GT(scores.values[labels.Id("white")], 0.9);

  const cv::Mat h = HueSaturationHistogram(grey.crop, grey.mask, 6, 5, 8);
  EXPECT_EQ(h.dims, 2);
  EXPECT_EQ(h.rows, 6);
  EXPECT_EQ(h.cols, 40);
  EXPECT_NEAR(cv::sum(h)[0], 1.0, 1e-5);
}

// A blob of format version 1 (before v_bins) still loads, with v_bins 1.
TEST(HsHistogramRecognizerTest, LoadsTheFormatWithoutValueBins) {
  HsHistogramOptions options;
  options.h_bins = 10;
  options.s_bins = 6;
  HsHistogramRecognizer recognizer(options);
  const std::vector<View> views = ColourViews();
  recognizer.Train(views);
  BlobWriter writer("hs_histogram", 1);
  writer.Write<int32_t>(10);
  writer.Write<int32_t>(6);
  writer.WriteStrings(recognizer.Labels().labels());
  std::vector<ObjectId> objects;
  for (const View& v : views)
    objects.push_back(recognizer.Labels().Id(v.label));
  writer.WriteVector(objects);
  for (const View& v : views)
    writer.WriteMat(
        HueSaturationHistogram(v.candidate.crop, v.candidate.mask, 10, 6));
  HsHistogramRecognizer loaded;
  loaded.Load(writer.Finish());
  EXPECT_EQ(loaded.options().v_bins, 1);
  EXPECT_EQ(loaded.options().h_bins, 10);
  EXPECT_EQ(loaded.options().blend_neighbours, 0);  // As it was trained.
  const Candidate query = SolidCandidate({40, 200, 200}, 0.8);
  EXPECT_EQ(loaded.Score(query).values, recognizer.Score(query).values);
}

TEST(HsHistogramRecognizerTest, SaveLoadAndThreadsGiveIdenticalScores) {
  HsHistogramOptions options;
  options.h_bins = 12;
  options.v_bins = 3;
  HsHistogramRecognizer recognizer(options);
  recognizer.Train(ColourViews());
  std::vector<Candidate> queries;
  for (int i = 0; i < 16; ++i)
    queries.push_back(
        SolidCandidate({40.0 + 10 * i, 200.0 - 9 * i, 30.0 + 5 * i}));
  // Default options: Load() restores 12 hue and 3 value bins.
  HsHistogramRecognizer loaded;
  test::ExpectSaveLoadRoundTrip(recognizer, loaded, queries);
  loaded.Load(recognizer.Save());
  EXPECT_EQ(loaded.options().h_bins, 12);
  EXPECT_EQ(loaded.options().v_bins, 3);
  test::ExpectThreadSafeScores(recognizer, queries);
}

// COIL-100 4-view protocol: train on 0/90/180/270 degrees, test the others.
TEST(HsHistogramRecognizerTest, AddIsExactAndOutOfFoldFollowsTheContract) {
  std::vector<View> views = ColourViews();
  for (const View& v : ColourViews()) {
    View darker = v;
    darker.candidate = SolidCandidate(cv::mean(v.candidate.crop), 0.7);
    views.push_back(darker);
  }
  test::ExpectExactAddAndOutOfFoldContract(HsHistogramRecognizer(), views, 3);
}

TEST(HsHistogramRecognizerTest, Coil100FourViewProtocol) {
  const std::string dir =
      std::string(OBJREC_SHARED_DATA_DIR) + "/coil100_15deg/images";
  if (!std::filesystem::is_directory(dir)) GTEST_SKIP() << dir << " is absent";
  const Dataset dataset = ReadDataset(dir);
  ASSERT_EQ(dataset.Labels().size(), 99);
  const std::set<std::string> train_views = {"0", "90", "180", "270"};
  std::vector<View> train;
  std::vector<std::pair<Candidate, std::string>> test;
  for (const DatasetEntry& e : dataset.entries) {
    Candidate c = ReadCrop(e.path);
    if (train_views.count(e.view_name)) {
      View v;
      v.candidate = std::move(c);
      v.label = e.label;
      v.source = e.path;
      train.push_back(std::move(v));
    } else {
      test.emplace_back(std::move(c), e.label);
    }
  }
  ASSERT_EQ(train.size(), 396u);
  ASSERT_EQ(test.size(), 1970u);  // 10 of the 2376 COIL views are missing.
  HsHistogramRecognizer recognizer;
  recognizer.Train(train);
  int correct = 0;
  for (const auto& [candidate, label] : test) {
    const std::vector<ObjectId> ranking = recognizer.Score(candidate).Ranking();
    if (!ranking.empty() && recognizer.Labels().Label(ranking[0]) == label)
      ++correct;
  }
  const double accuracy = double(correct) / test.size();
  std::printf("hs_histogram COIL-100 4-view top-1: %.4f (%d/%zu)\n", accuracy,
              correct, test.size());
  EXPECT_GE(accuracy, 0.90);
}

}  // namespace
}  // namespace objrec
