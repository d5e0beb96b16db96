#include "objrec/eval/fusion_eval.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

#include "objrec/core/error.h"
#include "objrec/fusion/cross_validation.h"

namespace objrec {
namespace {

// Expects `run` to throw objrec::Error with `text` in its message.
void ExpectErrorContaining(const std::function<void()>& run,
                           const std::string& text) {
  try {
    run();
    ADD_FAILURE() << "no error; expected one containing \"" << text << "\"";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
}

// `objects` objects of clearly different hues, six views each (0, 60, ...,
// 300), every view with its own pixel noise.
std::vector<View> HueViews(int objects) {
  std::vector<View> views;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> noise(-12, 12);
  for (int k = 0; k < objects; ++k)
    for (int a = 0; a < 6; ++a) {
      View v;
      v.label = "obj" + std::to_string(k);
      v.view_name = std::to_string(a * 60);
      v.source = v.label + "__" + v.view_name + ".png";
      cv::Mat hsv(24, 24, CV_8UC3);
      for (int y = 0; y < hsv.rows; ++y)
        for (int x = 0; x < hsv.cols; ++x)
          hsv.at<cv::Vec3b>(y, x) =
              cv::Vec3b(cv::saturate_cast<uint8_t>(10 + 170 * k / objects +
                                                   noise(rng) / 4),
                        cv::saturate_cast<uint8_t>(200 + noise(rng)),
                        cv::saturate_cast<uint8_t>(180 + noise(rng)));
      cv::cvtColor(hsv, v.candidate.crop, cv::COLOR_HSV2BGR);
      v.candidate.mask = cv::Mat(24, 24, CV_8UC1, cv::Scalar(255));
      views.push_back(v);
    }
  return views;
}

TEST(FusionEvalTest, TellsProgressOfTrainingCrossValidationAndScoring) {
  FusionEvalOptions options;
  options.protocol.fixed_views = {"0", "180"};
  options.cv_folds = 2;
  options.cv_grid = PaperAGrid(ClassifierType::kTree);
  ThreadPool pool(2);
  std::mutex mutex;
  std::vector<std::string> order;             // Stages as they start.
  std::map<std::string, int> last, total_of;  // Per stage.
  const FusionEvalResults results = RunFusionEval(
      HueViews(5), DefaultRecognizerRegistry(), {"hs_histogram"}, options, pool,
      [&](const std::string& stage, int done, int total) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!last.count(stage)) order.push_back(stage);
        EXPECT_GE(done, last.count(stage) ? last[stage] : 0);
        last[stage] = done;
        total_of[stage] = total;
      });
  const std::vector<std::string> expected = {
      "training hs_histogram", "training recognizers", "cross-validation tree",
      "cross-validation tree:min_samples=20", "scoring test views"};
  EXPECT_EQ(order, expected);
  EXPECT_EQ(last["training recognizers"], 1);
  EXPECT_EQ(last["cross-validation tree"], 2);
  EXPECT_EQ(total_of["cross-validation tree"], 2);
  // Five objects with 4 test views each, all scored.
  EXPECT_EQ(last["scoring test views"], 20);
  EXPECT_EQ(total_of["scoring test views"], 20);

  // Table I's rows, one per grid point, as cross_validation.csv.
  ASSERT_EQ(results.cross_validation.size(), 2u);
  const std::string csv = CrossValidationCsv(results.cross_validation);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "fusion,classifier,mean_f1,top1,train_s");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);
  const CrossValidationRow& row = results.cross_validation[1];
  char numbers[64];
  std::snprintf(numbers, sizeof numbers, ",%.4f,%.4f,", row.mean_f1, row.top1);
  EXPECT_NE(
      csv.find("\"" + row.fusion + "\",\"" + row.classifier + "\"" + numbers),
      std::string::npos)
      << csv;
}

TEST(FusionEvalTest, AnswersRecordWhatEveryRowNamedForEveryTestView) {
  const std::vector<View> views = HueViews(6);
  FusionEvalOptions options;
  options.protocol.fixed_views = {"0", "180"};
  options.unknown_fraction = 0.2;  // One of the six objects.
  ThreadPool pool(2);
  const FusionEvalResults results = RunFusionEval(
      views, DefaultRecognizerRegistry(), {"hs_histogram"}, options, pool);

  const std::string fusion = FusionOptions().Name();
  ASSERT_EQ(results.answer_names,
            (std::vector<std::string>{"hs_histogram", "average", fusion}));
  // Five known objects with 4 test views each, one unknown with all 6.
  ASSERT_EQ(results.answers.size(), 5u * 4u + 6u);
  std::map<std::string, int> right;
  int known = 0;
  std::string unknown_label;
  for (const ViewAnswers& a : results.answers) {
    EXPECT_EQ(a.train_views, 2);
    EXPECT_EQ(a.condition, "upright");
    ASSERT_EQ(a.named.size(), 3u);
    ASSERT_EQ(a.second.size(), 3u);
    ASSERT_EQ(a.confidence.size(), 3u);
    ASSERT_EQ(a.second_confidence.size(), 3u);
    EXPECT_TRUE(std::isnan(a.confidence[0]));
    EXPECT_TRUE(std::isnan(a.confidence[1]));
    EXPECT_TRUE(std::isnan(a.second_confidence[0]));
    EXPECT_GE(a.confidence[2], a.second_confidence[2]);
    EXPECT_GE(a.second_confidence[2], 0.0);
    EXPECT_LE(a.confidence[2], 1.0);
    // The histogram ranks all five gallery objects: a runner-up other than
    // its answer.
    EXPECT_FALSE(a.second[0].empty());
    EXPECT_NE(a.second[0], a.named[0]);
    if (!a.second[2].empty()) {
      EXPECT_NE(a.second[2], a.named[2]);
    }
    if (!a.known) {
      if (unknown_label.empty()) unknown_label = a.truth;
      EXPECT_EQ(a.truth, unknown_label);
      // No answer may name an object that is not in the gallery.
      for (const std::string& named : a.named) EXPECT_NE(named, a.truth);
      continue;
    }
    EXPECT_NE(a.truth, unknown_label);
    // A known object's training views are never tested.
    EXPECT_EQ(a.source.find("__0.png"), std::string::npos) << a.source;
    EXPECT_EQ(a.source.find("__180.png"), std::string::npos) << a.source;
    ++known;
    for (size_t k = 0; k < a.named.size(); ++k)
      right[results.answer_names[k]] += a.named[k] == a.truth;
  }
  EXPECT_EQ(known, 20);
  // The rows' top-1 is the answers' fraction of right names.
  ASSERT_EQ(results.rows.size(), 3u);
  for (const ViewsEvalResult& row : results.rows) {
    EXPECT_EQ(row.metrics.num_test, 20);
    EXPECT_DOUBLE_EQ(row.metrics.top1, right[row.recognizer] / 20.0)
        << row.recognizer;
  }
  // Well separated hues: the histogram names every known view.
  EXPECT_EQ(right["hs_histogram"], 20);

  // open_set.csv: the default threshold and the model's own, 20 known and
  // 6 unknown test views.
  ASSERT_EQ(results.open_set.size(), 1u);
  const std::string open_set = OpenSetCsv(results.open_set);
  EXPECT_EQ(open_set.substr(0, open_set.find('\n')),
            "fusion,train_views,run,known,unknown,threshold,known_top1,known_"
            "coverage,unknown_rejected,unknown_named,auroc");
  EXPECT_EQ(std::count(open_set.begin(), open_set.end(), '\n'), 3);
  EXPECT_NE(open_set.find("\"" + fusion + "\",2,0,20,6,0.0200,"),
            std::string::npos)
      << open_set;

  const std::string csv = FusionAnswersCsv(results);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "train_views,run,condition,view,truth,known,\"hs_histogram\","
            "\"hs_histogram second\",\"average\",\"average second\",\"" +
                fusion + "\",\"" + fusion + " second\",\"" + fusion +
                " confidence\",\"" + fusion + " second confidence\"");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'),
            1 + static_cast<long>(results.answers.size()));
  const ViewAnswers& first = results.answers.front();
  EXPECT_NE(
      csv.find("2,0,upright,\"" + first.source + "\",\"" + first.truth +
               "\",1,\"" + first.named[0] + "\",\"" + first.second[0] + "\""),
      std::string::npos);
}

TEST(FusionEvalTest, ACrossObjectFusionLearnsFromTheOtherHalfOfTheObjects) {
  const std::vector<View> views = HueViews(7);
  FusionEvalOptions options;
  options.protocol.fixed_views = {"0"};
  options.cross_object_views = {"0", "120", "240"};
  ThreadPool pool(2);
  const FusionEvalResults results = RunFusionEval(
      views, DefaultRecognizerRegistry(), {"hs_histogram"}, options, pool);

  const std::string fusion = FusionOptions().Name();
  const std::string cross = fusion + " (other objects, views 0,120,240)";
  ASSERT_EQ(
      results.answer_names,
      (std::vector<std::string>{"hs_histogram", "average", fusion, cross}));
  // Objects dealt alternately in label order: obj0, obj2, obj4, obj6 form
  // half 0 and learn nothing of their own.
  ASSERT_EQ(results.cross_object_halves.size(), 2u);
  using Names = std::vector<std::string>;
  EXPECT_EQ(results.cross_object_halves[0].tested,
            (Names{"obj0", "obj2", "obj4", "obj6"}));
  EXPECT_EQ(results.cross_object_halves[0].learned,
            (Names{"obj1", "obj3", "obj5"}));
  EXPECT_EQ(results.cross_object_halves[1].tested,
            (Names{"obj1", "obj3", "obj5"}));
  EXPECT_EQ(results.cross_object_halves[1].learned,
            (Names{"obj0", "obj2", "obj4", "obj6"}));
  // Every test view of the gallery of all seven objects is named, and the
  // hues are far apart: the fusion learned on the other half names them
  // all, with confidences in [0, 1].
  ASSERT_EQ(results.answers.size(), 7u * 5u);
  int right = 0;
  for (const ViewAnswers& a : results.answers) {
    ASSERT_EQ(a.named.size(), 4u);
    right += a.named[3] == a.truth;
    EXPECT_GE(a.confidence[3], a.second_confidence[3]);
    EXPECT_LE(a.confidence[3], 1.0);
    EXPECT_GE(a.second_confidence[3], 0.0);
  }
  EXPECT_EQ(right, 35);
  ASSERT_EQ(results.rows.size(), 4u);
  EXPECT_EQ(results.rows[3].recognizer, cross);
  EXPECT_DOUBLE_EQ(results.rows[3].metrics.top1, 1.0);
}

TEST(FusionEvalTest, ACrossObjectFusionIsRefusedWhereItCannotBeTrained) {
  ThreadPool pool(1);
  FusionEvalOptions options;
  options.protocol.fixed_views = {"0"};
  options.cross_object_views = {"0", "120"};
  // Rank features grow with the gallery: no model for other objects.
  options.fusions[0].features = FusionFeatures::kRank;
  EXPECT_THROW(options.Check(), Error);
  options.fusions[0] = FusionOptions();
  options.cross_object_views = {"0", "0"};
  EXPECT_THROW(options.Check(), Error);
  options.cross_object_views = {"0", "120"};
  EXPECT_NO_THROW(options.Check());
  // Fewer than 4 objects, and a view name some object lacks.
  EXPECT_THROW(RunFusionEval(HueViews(3), DefaultRecognizerRegistry(),
                             {"hs_histogram"}, options, pool),
               Error);
  options.cross_object_views = {"0", "90"};
  ExpectErrorContaining(
      [&] {
        RunFusionEval(HueViews(4), DefaultRecognizerRegistry(),
                      {"hs_histogram"}, options, pool);
      },
      "has 1 of the 2 cross-object views");
}

TEST(FusionEvalTest, AnOpenSetNeedsThreeObjects) {
  ThreadPool pool(1);
  FusionEvalOptions options;
  options.protocol.fixed_views = {"0", "180"};
  options.unknown_fraction = 0.9;
  // Two objects: none can be left out with 2 known, so no open set at all.
  ExpectErrorContaining(
      [&] {
        RunFusionEval(HueViews(2), DefaultRecognizerRegistry(),
                      {"hs_histogram"}, options, pool);
      },
      "at least 3 objects");
  // Three: one unknown object, all of its 6 views tested as unknown.
  const FusionEvalResults results =
      RunFusionEval(HueViews(3), DefaultRecognizerRegistry(), {"hs_histogram"},
                    options, pool);
  ASSERT_EQ(results.open_set.size(), 1u);
  EXPECT_EQ(results.open_set[0].known, 2 * 4);
  EXPECT_EQ(results.open_set[0].unknown, 6);
}

TEST(FusionEvalTest, AurocCountsOrderedPairsAndHalvesTies) {
  EXPECT_DOUBLE_EQ(Auroc({0.9, 0.8}, {0.1, 0.2}), 1.0);
  EXPECT_DOUBLE_EQ(Auroc({0.1}, {0.9}), 0.0);
  EXPECT_DOUBLE_EQ(Auroc({0.5}, {0.5}), 0.5);
  // Known 0.6 beats 0.2 and 0.4; known 0.3 beats 0.2: 3 of 4 pairs.
  EXPECT_DOUBLE_EQ(Auroc({0.6, 0.3}, {0.2, 0.4}), 0.75);
  EXPECT_DOUBLE_EQ(Auroc({}, {0.5}), 0.0);
}

}  // namespace
}  // namespace objrec
