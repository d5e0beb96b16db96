#include "objrec/eval/views_eval.h"

#include <gtest/gtest.h>

#include <map>
#include <mutex>
#include <opencv2/imgproc.hpp>

#include "objrec/core/error.h"

namespace objrec {
namespace {

TEST(ViewsEvalTest, MetricsOfAKnownConfusion) {
  // Object 0: 3 images, 2 right, 1 called 1. Object 1: 1 image, right.
  // Object 2: 2 images, both called 1.
  const std::vector<int> truth = {0, 0, 0, 1, 2, 2};
  const std::vector<int> predicted = {0, 0, 1, 1, 1, -1};
  const ClassificationMetrics m =
      ComputeClassificationMetrics(truth, predicted, 3);
  EXPECT_DOUBLE_EQ(m.top1, 3.0 / 6.0);
  EXPECT_DOUBLE_EQ(m.mean_recall, (2.0 / 3.0 + 1.0 + 0.0) / 3.0);
  // F1: object 0 P = 1, R = 2/3 -> 0.8; object 1 P = 1/3, R = 1 -> 0.5; object
  // 2: 0.
  EXPECT_DOUBLE_EQ(m.mean_f1, (0.8 + 0.5 + 0.0) / 3.0);
  EXPECT_EQ(m.num_test, 6);
}

// Names a candidate by the nearest mean crop colour of its training views.
class MeanColourRecognizer : public Recognizer {
 public:
  std::string Name() const override { return "mean_colour"; }
  RecognizerInputs Inputs() const override { return {}; }
  std::unique_ptr<Recognizer> NewUntrained() const override {
    return std::make_unique<MeanColourRecognizer>();
  }
  const LabelSet& Labels() const override { return labels_; }
  Scores Score(const Candidate& c) const override {
    Scores s = Scores::Make(labels_.size(), Polarity::kDistance);
    for (int k = 0; k < labels_.size(); ++k)
      s.values[k] = cv::norm(cv::mean(c.crop, c.mask) - means_[k]);
    return s;
  }
  std::vector<uint8_t> Save() const override { return {}; }
  void Load(const std::vector<uint8_t>&) override {}

 protected:
  void DoTrain(const std::vector<View>& views,
               const TrainingContext&) override {
    std::vector<std::string> names;
    for (const View& v : views) names.push_back(v.label);
    labels_ = LabelSet(names);
    means_.assign(labels_.size(), cv::Scalar());
    for (const View& v : views)
      means_[labels_.Id(v.label)] =
          cv::mean(v.candidate.crop, v.candidate.mask);
  }

 private:
  LabelSet labels_;
  std::vector<cv::Scalar> means_;
};

std::vector<View> ColourViews() {
  std::vector<View> views;
  for (int k = 0; k < 3; ++k)
    for (int a = 0; a < 6; ++a) {
      View v;
      v.label = "obj" + std::to_string(k);
      v.view_name = std::to_string(a * 60);
      v.candidate.crop =
          cv::Mat(20, 20, CV_8UC3, cv::Scalar(80 * k, 200 - 50 * k, 3 * a));
      v.candidate.mask = cv::Mat(20, 20, CV_8UC1, cv::Scalar(255));
      views.push_back(v);
    }
  return views;
}

// A registry with only "mean_colour" (MeanColourRecognizer).
RecognizerRegistry MeanColourRegistry() {
  RecognizerRegistry registry;
  registry.Register("mean_colour", "", [](const RecognizerOptionMap&) {
    return std::make_unique<MeanColourRecognizer>();
  });
  return registry;
}

TEST(ViewsEvalTest, TellsProgressOfEveryRunsScoring) {
  const RecognizerRegistry registry = MeanColourRegistry();
  ThreadPool pool(2);
  ViewsProtocolOptions options;
  options.train_views = {1, 2};
  options.runs = 2;
  options.rotate = true;
  std::mutex mutex;
  std::map<std::string, std::vector<int>> finished;  // Stage -> totals.
  RunViewsEval(ColourViews(), registry, {"mean_colour"}, options, pool,
               [&](const std::string& stage, int done, int total) {
                 std::lock_guard<std::mutex> lock(mutex);
                 EXPECT_LE(done, total);
                 if (done == total) finished[stage].push_back(total);
               });
  // Each run's test views (3 objects x (6 - n)), upright and rotated.
  const std::vector<int> totals = {15, 15, 12, 12};
  ASSERT_EQ(finished.size(), 2u);
  EXPECT_EQ(finished["scoring mean_colour"], totals);
  EXPECT_EQ(finished["scoring rotated mean_colour"], totals);
}

TEST(ViewsEvalTest, ProtocolDrawsTrainsAndTestsTheRest) {
  const RecognizerRegistry registry = MeanColourRegistry();
  ThreadPool pool(2);
  ViewsProtocolOptions options;
  options.train_views = {1, 2};
  options.runs = 3;
  options.rotate = true;
  const auto results =
      RunViewsEval(ColourViews(), registry, {"mean_colour"}, options, pool);
  ASSERT_EQ(results.size(), 2u * 3u * 2u);
  for (const auto& r : results) {
    EXPECT_EQ(r.metrics.num_test, 3 * (6 - r.train_views));
    EXPECT_DOUBLE_EQ(r.metrics.top1, 1.0) << r.condition;
  }
  const auto summary = SummarizeViewsEval(results);
  ASSERT_EQ(summary.size(), 4u);
  EXPECT_EQ(summary[0].runs, 3);
  EXPECT_DOUBLE_EQ(summary[0].f1_mean, 1.0);
  EXPECT_NE(ViewsEvalCsv(summary).find("\"mean_colour\",upright,1,3,1.0000"),
            std::string::npos);
  const cv::Mat plot = PlotViewsEval(summary, "top1", "test");
  EXPECT_EQ(plot.type(), CV_8UC3);

  options.fixed_views = {"0", "180"};
  const auto fixed =
      RunViewsEval(ColourViews(), registry, {"mean_colour"}, options, pool);
  ASSERT_EQ(fixed.size(), 2u);
  EXPECT_EQ(fixed[0].train_views, 2);
  EXPECT_EQ(fixed[0].metrics.num_test, 12);
  options.fixed_views = {"0", "45"};
  EXPECT_THROW(
      RunViewsEval(ColourViews(), registry, {"mean_colour"}, options, pool),
      Error);
  options.fixed_views.clear();
  options.train_views = {6};
  EXPECT_THROW(
      RunViewsEval(ColourViews(), registry, {"mean_colour"}, options, pool),
      Error);
}

TEST(ViewsEvalTest, MixedViewsTrainEverySecondObjectOnItsOwnViews) {
  const std::vector<View> views = ColourViews();
  std::vector<std::string> names;
  for (const View& v : views) names.push_back(v.label);
  const LabelSet labels(names);
  ViewsProtocolOptions options;
  options.fixed_views = {"0", "120", "240"};
  options.mixed_views = {"60"};
  const std::vector<ViewsSplit> splits =
      MakeViewsSplits(views, labels, options);
  ASSERT_EQ(splits.size(), 1u);
  const ViewsSplit& split = splits[0];
  EXPECT_EQ(split.train_views, 3);
  EXPECT_EQ(split.mixed_train_views, 1);
  std::map<std::string, std::vector<std::string>> trained;
  for (int i : split.train)
    trained[views[i].label].push_back(views[i].view_name);
  EXPECT_EQ(trained["obj0"], (std::vector<std::string>{"0", "120", "240"}));
  EXPECT_EQ(trained["obj1"], (std::vector<std::string>{"60"}));
  EXPECT_EQ(trained["obj2"], (std::vector<std::string>{"0", "120", "240"}));
  EXPECT_EQ(split.test.size(), 3u + 5u + 3u);
  EXPECT_FALSE(split.Mixed(labels.Id("obj0")));
  EXPECT_TRUE(split.Mixed(labels.Id("obj1")));

  // One row of all test views, then one per kind of object: objects 0 and
  // 2 are right 3 of 4 times, object 1 once in 2.
  const std::vector<int> truth = {0, 0, 1, 1, 2, 2};
  const std::vector<int> predicted = {0, 1, 1, -1, 2, 2};
  const std::vector<ViewsEvalResult> rows =
      MakeViewsEvalRows("r", 0, split, truth, predicted, 3, 1.0, 2.0);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].condition, "upright");
  EXPECT_EQ(rows[0].train_views, 3);
  EXPECT_DOUBLE_EQ(rows[0].metrics.top1, 4.0 / 6.0);
  EXPECT_EQ(rows[1].condition, "upright:fixed");
  EXPECT_EQ(rows[1].train_views, 3);
  EXPECT_EQ(rows[1].metrics.num_test, 4);
  EXPECT_DOUBLE_EQ(rows[1].metrics.top1, 3.0 / 4.0);
  EXPECT_EQ(rows[2].condition, "upright:mixed");
  EXPECT_EQ(rows[2].train_views, 1);
  EXPECT_EQ(rows[2].metrics.num_test, 2);
  EXPECT_DOUBLE_EQ(rows[2].metrics.top1, 0.5);
  EXPECT_DOUBLE_EQ(rows[2].metrics.coverage, 0.5);
  // Without mixed views, one row.
  EXPECT_EQ(
      MakeViewsEvalRows("r", 1, ViewsSplit(), truth, predicted, 3, 0, 0).size(),
      1u);

  // Through RunViewsEval: three rows per condition.
  const RecognizerRegistry registry = MeanColourRegistry();
  ThreadPool pool(2);
  options.rotate = true;
  const auto results =
      RunViewsEval(views, registry, {"mean_colour"}, options, pool);
  ASSERT_EQ(results.size(), 6u);
  EXPECT_EQ(results[5].condition, "rotated:mixed");
  EXPECT_EQ(results[5].metrics.num_test, 5);
  const std::string table = ViewsEvalTable(SummarizeViewsEval(results));
  EXPECT_NE(table.find("rotated:mixed     1    1"), std::string::npos) << table;

  // Refused: a missing mixed view, mixed views without fixed ones.
  options.mixed_views = {"45"};
  try {
    MakeViewsSplits(views, labels, options);
    ADD_FAILURE() << "a missing mixed view was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("has 0 of the 1 mixed views"),
              std::string::npos)
        << e.what();
  }
  options.fixed_views.clear();
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace objrec
