#include "objrec/recognizers/correlogram.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "objrec/core/blob.h"
#include "objrec/core/error.h"
#include "objrec/recognizers/hs_histogram.h"
#include "objrec/recognizers/recognizer_test_util.h"
#include "objrec/recognizers/registry.h"

namespace objrec {
namespace {

const cv::Scalar kRed(40, 40, 200), kBlue(200, 60, 40);

// A size x size crop, fully masked, half red and half blue: as stripes
// `stripe` pixels wide, or (stripe 0) as two plain halves.
Candidate TwoColours(int size, int stripe) {
  Candidate c;
  c.crop = cv::Mat(size, size, CV_8UC3, kRed);
  for (int x = 0; x < size; ++x) {
    const bool blue = stripe > 0 ? (x / stripe) % 2 == 1 : x >= size / 2;
    if (blue) c.crop.col(x).setTo(kBlue);
  }
  c.mask = cv::Mat(size, size, CV_8UC1, cv::Scalar(255));
  c.bbox = cv::Rect(0, 0, size, size);
  return c;
}

using test::MakeView;

std::vector<View> LayoutViews() {
  return {MakeView(TwoColours(64, 0), "halves"),
          MakeView(TwoColours(64, 4), "fine_stripes"),
          MakeView(TwoColours(64, 16), "wide_stripes")};
}

TEST(ColorAutoCorrelogramTest, ValuesFollowTheLayout) {
  const CorrelogramOptions options;
  // A plain colour: every neighbour has the pixel's colour.
  Candidate plain = TwoColours(64, 0);
  plain.crop.setTo(kRed);
  const std::vector<float> one =
      ColorAutoCorrelogram(plain.crop, plain.mask, options);
  ASSERT_EQ(one.size(), 128u * 4);
  float sum = 0;
  for (float v : one) {
    EXPECT_TRUE(v == 0.0f || v == 1.0f) << v;
    sum += v;
  }
  EXPECT_EQ(sum, 4.0f);  // One colour, four distances.

  // Stripes 3 pixels wide (4.3 after scaling to a 128 px diagonal): at
  // distance 3 most horizontal and diagonal neighbours of a red pixel lie in
  // a blue stripe. Two plain halves: nearly all of them are red.
  const Candidate halves = TwoColours(90, 0);
  const std::vector<float> h =
      ColorAutoCorrelogram(halves.crop, halves.mask, options);
  const Candidate stripes = TwoColours(90, 3);
  const std::vector<float> s =
      ColorAutoCorrelogram(stripes.crop, stripes.mask, options);
  ASSERT_EQ(h.size(), one.size());
  ASSERT_EQ(s.size(), one.size());
  for (size_t i = 0; i < h.size(); ++i) {
    EXPECT_TRUE(h[i] >= 0.0f && h[i] <= 1.0f) << h[i];
    EXPECT_TRUE(s[i] >= 0.0f && s[i] <= 1.0f) << s[i];
  }
  // Red's entries are where the plain red crop has 1, distances 1, 3, 5, 7.
  std::vector<size_t> red_at;
  for (size_t i = 0; i < one.size(); ++i)
    if (one[i] == 1.0f) red_at.push_back(i);
  ASSERT_EQ(red_at.size(), 4u);
  for (size_t k = 0; k < 4; ++k) EXPECT_GT(h[red_at[k]], 0.9f) << k;
  EXPECT_GT(s[red_at[0]], 0.6f);  // Distance 1: mostly inside the stripe.
  EXPECT_LT(s[red_at[1]], 0.6f);

  // The mask decides: a mask over the red half sees one colour only.
  cv::Mat left = cv::Mat::zeros(halves.mask.size(), CV_8UC1);
  left(cv::Rect(0, 0, 45, 90)) = 255;
  const std::vector<float> red =
      ColorAutoCorrelogram(halves.crop, left, options);
  EXPECT_EQ(red, one);
  EXPECT_TRUE(ColorAutoCorrelogram(halves.crop, cv::Mat::zeros(90, 90, CV_8UC1),
                                   options)
                  .empty());
}

TEST(ColorAutoCorrelogramTest, NearAndFarGiveTheSameCorrelogram) {
  const CorrelogramOptions options;
  const Candidate near = TwoColours(256, 32);
  const Candidate far = TwoColours(64, 8);
  const std::vector<float> a =
      ColorAutoCorrelogram(near.crop, near.mask, options);
  const std::vector<float> b =
      ColorAutoCorrelogram(far.crop, far.mask, options);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 0.03) << i;
}

// The three layouts have one colour histogram: hs_histogram cannot tell them
// apart, the correlogram can.
TEST(CorrelogramRecognizerTest, TellsLayoutsOfTheSameColoursApart) {
  const std::vector<View> views = LayoutViews();
  HsHistogramRecognizer histogram;
  histogram.Train(views);
  const Candidate query = TwoColours(100, 6);  // Fine stripes, nearer.
  const Scores by_histogram = histogram.Score(query);
  EXPECT_NEAR(by_histogram.values[0], by_histogram.values[1], 0.02);
  EXPECT_NEAR(by_histogram.values[1], by_histogram.values[2], 0.02);

  CorrelogramRecognizer recognizer;
  recognizer.Train(views);
  const LabelSet& labels = recognizer.Labels();
  for (const auto& [candidate, label] :
       std::vector<std::pair<Candidate, std::string>>{
           {TwoColours(100, 6), "fine_stripes"},
           {TwoColours(40, 0), "halves"},
           {TwoColours(128, 32), "wide_stripes"}}) {
    const Scores scores = recognizer.Score(candidate);
    EXPECT_EQ(scores.polarity, Polarity::kDistance);
    ASSERT_EQ(scores.Named(), labels.Id(label)) << label;
  }
}

// Red above blue stripes and blue stripes above red: the same correlogram
// of the whole mask, but not band by band.
TEST(CorrelogramRecognizerTest, BandsTellApartLayoutsAtOtherHeights) {
  auto stacked = [](bool stripes_on_top) {
    Candidate c = TwoColours(64, 0);
    c.crop.setTo(kRed);
    const cv::Mat striped = TwoColours(64, 4).crop;
    const cv::Range half =
        stripes_on_top ? cv::Range(0, 32) : cv::Range(32, 64);
    striped.rowRange(half).copyTo(c.crop.rowRange(half));
    return c;
  };
  const Candidate top = stacked(true), bottom = stacked(false);
  CorrelogramOptions options;
  options.bands = 2;
  const std::vector<float> a =
      ColorAutoCorrelogram(top.crop, top.mask, options);
  const std::vector<float> b =
      ColorAutoCorrelogram(bottom.crop, bottom.mask, options);
  ASSERT_EQ(a.size(), 2u * 128 * 4);
  // Band by band, the top band of one is near the bottom band of the other
  // (up to the pixels that scaling blends at the boundary), and far from
  // its own top band.
  const size_t half = a.size() / 2;
  const auto d1 = [&](const std::vector<float>& x, size_t x0,
                      const std::vector<float>& y, size_t y0) {
    double sum = 0;
    for (size_t i = 0; i < half; ++i)
      sum += std::abs(x[x0 + i] - y[y0 + i]) / (1.0 + x[x0 + i] + y[y0 + i]);
    return sum;
  };
  EXPECT_LT(d1(a, 0, b, half), 0.25 * d1(a, 0, b, 0));
  EXPECT_LT(d1(a, half, b, 0), 0.25 * d1(a, half, b, half));

  const std::vector<View> views = {MakeView(top, "stripes_on_top"),
                                   MakeView(bottom, "stripes_below")};
  CorrelogramRecognizer whole;
  whole.Train(views);
  const Scores same = whole.Score(top);
  CorrelogramRecognizer banded(options);
  banded.Train(views);
  const Scores scores = banded.Score(top);
  const ObjectId right = banded.Labels().Id("stripes_on_top");
  const ObjectId wrong = banded.Labels().Id("stripes_below");
  EXPECT_EQ(scores.values[right], 0.0);
  // The whole correlograms of the two are alike; their bands are not.
  EXPECT_LT(std::abs(same.values[wrong] - same.values[right]), 1.0);
  EXPECT_GT(scores.values[wrong], 5.0);
  CorrelogramRecognizer loaded;
  loaded.Load(banded.Save());
  EXPECT_EQ(loaded.options().bands, 2);
  EXPECT_EQ(loaded.Score(top).values, scores.values);
}

TEST(CorrelogramRecognizerTest, CannotScoreAnEmptyMaskAndNeedsTraining) {
  CorrelogramRecognizer untrained;
  Candidate c = TwoColours(32, 0);
  EXPECT_THROW(untrained.Score(c), Error);
  CorrelogramRecognizer recognizer;
  recognizer.Train(LayoutViews());
  c.mask.setTo(0);
  const Scores scores = recognizer.Score(c);
  EXPECT_FALSE(scores.AnyValid());
  EXPECT_EQ(scores.size(), 3);
  std::vector<View> bad = LayoutViews();
  bad[1].candidate.mask.setTo(0);
  EXPECT_THROW(recognizer.Train(bad), Error);

  // Three mask pixels spanning a 2000 px crop, none at the box's top left
  // corner: scaled down to a 128 px diagonal (91 x 91, every 22nd pixel),
  // nearest-neighbour sampling keeps none. Training refuses the view;
  // scoring such a candidate cannot score.
  Candidate sparse = TwoColours(2000, 0);
  sparse.mask.setTo(0);
  sparse.mask.at<uint8_t>(500, 0) = 255;
  sparse.mask.at<uint8_t>(0, 1000) = 255;
  sparse.mask.at<uint8_t>(1999, 1999) = 255;
  ASSERT_TRUE(ColorAutoCorrelogram(sparse.crop, sparse.mask, {}).empty());
  bad = LayoutViews();
  bad[0].candidate = sparse;
  EXPECT_THROW(recognizer.Train(bad), Error);
  EXPECT_FALSE(recognizer.Score(sparse).AnyValid());
}

TEST(CorrelogramRecognizerTest, RegistryOptionsAndErrors) {
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  auto recognizer = registry.Create(
      "correlogram:h_bins=16,s_bins=2,v_bins=3,distances=2,size_px=64");
  const auto& options =
      dynamic_cast<CorrelogramRecognizer&>(*recognizer).options();
  EXPECT_EQ(options.h_bins, 16);
  EXPECT_EQ(options.s_bins, 2);
  EXPECT_EQ(options.v_bins, 3);
  EXPECT_EQ(options.distances, 2);
  EXPECT_EQ(options.size_px, 64);
  for (const char* bad :
       {"correlogram:h_bins=0", "correlogram:v_bins=65",
        "correlogram:distances=0", "correlogram:distances=17",
        "correlogram:size_px=15", "correlogram:size_px=1025",
        "correlogram:h_bins=64,s_bins=64,v_bins=2", "correlogram:bins=3",
        "correlogram:blend_neighbours=-1", "correlogram:blend_neighbours=17",
        "correlogram:bands=0", "correlogram:bands=17"}) {
    try {
      registry.Create(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("correlogram"), std::string::npos)
          << e.what();
    }
  }
}

TEST(CorrelogramRecognizerTest, SaveLoadAndThreadsGiveIdenticalScores) {
  CorrelogramOptions options;
  options.h_bins = 6;
  options.distances = 3;
  CorrelogramRecognizer recognizer(options);
  recognizer.Train(LayoutViews());
  std::vector<Candidate> queries;
  for (int i = 0; i < 12; ++i) queries.push_back(TwoColours(30 + 7 * i, i % 5));
  CorrelogramRecognizer loaded;  // Default options: Load() restores them.
  test::ExpectSaveLoadRoundTrip(recognizer, loaded, queries);
  EXPECT_EQ(loaded.options().h_bins, 6);
  EXPECT_EQ(loaded.options().distances, 3);
  test::ExpectThreadSafeScores(recognizer, queries);

  // A version-1 blob (before blend_neighbours) loads without blends.
  {
    BlobWriter writer("correlogram", 1);
    for (int v : {6, 4, 4, 3, 128}) writer.Write<int32_t>(v);
    writer.WriteStrings({"a"});
    writer.WriteVector(std::vector<ObjectId>{0, 0});
    writer.WriteVector(std::vector<float>(6 * 4 * 4 * 3, 0.25f));
    writer.WriteVector(std::vector<float>(6 * 4 * 4 * 3, 0.75f));
    CorrelogramRecognizer old_model;
    old_model.Load(writer.Finish());
    EXPECT_EQ(old_model.options().blend_neighbours, 0);
    EXPECT_EQ(old_model.options().size_px, 128);
    EXPECT_EQ(old_model.options().bands, 1);
  }
  // A version-2 blob (before bands) loads with one band.
  {
    BlobWriter writer("correlogram", 2);
    for (int v : {6, 4, 4, 3, 128, 7}) writer.Write<int32_t>(v);
    writer.WriteStrings({"a"});
    writer.WriteVector(std::vector<ObjectId>{0});
    writer.WriteVector(std::vector<float>(6 * 4 * 4 * 3, 0.5f));
    CorrelogramOptions banded;
    banded.bands = 3;
    CorrelogramRecognizer old_model(banded);
    old_model.Load(writer.Finish());
    EXPECT_EQ(old_model.options().bands, 1);
    EXPECT_EQ(old_model.options().blend_neighbours, 7);
  }

  // A value outside [0, 1] or a descriptor of the wrong length is refused,
  // and the loaded model is kept.
  for (const std::vector<float>& descriptor :
       {std::vector<float>(6 * 4 * 4 * 3, 1.5f), std::vector<float>(5, 0.5f)}) {
    BlobWriter writer("correlogram", 1);
    for (int v : {6, 4, 4, 3, 128}) writer.Write<int32_t>(v);
    writer.WriteStrings({"a"});
    writer.WriteVector(std::vector<ObjectId>{0});
    writer.WriteVector(descriptor);
    EXPECT_THROW(loaded.Load(writer.Finish()), Error);
  }
  test::ExpectSameScores(test::ScoreAll(loaded, queries),
                         test::ScoreAll(recognizer, queries));
}

TEST(CorrelogramRecognizerTest, AddIsExactAndOutOfFoldFollowsTheContract) {
  std::vector<View> views = LayoutViews();
  for (const View& v : LayoutViews()) {
    View nearer = v;
    nearer.candidate = TwoColours(96, v.label == "halves"         ? 0
                                      : v.label == "fine_stripes" ? 6
                                                                  : 24);
    views.push_back(nearer);
  }
  test::ExpectExactAddAndOutOfFoldContract(CorrelogramRecognizer(), views, 2);
}

}  // namespace
}  // namespace objrec
