#include "objrec/eval/segmentation_eval.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <tuple>

#include "objrec/core/error.h"
#include "objrec/io/frame_io.h"
#include "objrec/synth/object_model.h"
#include "objrec/synth/render.h"
#include "objrec/synth/scene.h"

namespace objrec {
namespace {

cv::Mat Labels(int rows, int cols) {
  return cv::Mat::zeros(rows, cols, CV_32SC1);
}

TEST(CompareSegmentationTest, PerfectMatch) {
  cv::Mat truth = Labels(10, 20), predicted = Labels(10, 20);
  truth(cv::Rect(0, 0, 5, 5)).setTo(21);
  truth(cv::Rect(10, 0, 5, 5)).setTo(30);
  predicted(cv::Rect(0, 0, 5, 5)).setTo(2);
  predicted(cv::Rect(10, 0, 5, 5)).setTo(1);
  const cv::Mat valid(10, 20, CV_8UC1, cv::Scalar(1));
  const SegmentationCounts c = CompareSegmentation(predicted, truth, valid);
  EXPECT_EQ(c.segments, 2);
  EXPECT_EQ(c.candidates, 2);
  EXPECT_EQ(c.matched, 2);
  EXPECT_DOUBLE_EQ(c.F1(), 1.0);
  EXPECT_DOUBLE_EQ(c.MeanIou(), 1.0);
  EXPECT_EQ(c.over_segmented, 0);
  EXPECT_EQ(c.under_segmented, 0);
}

TEST(CompareSegmentationTest, OverAndUnderSegmentation) {
  cv::Mat truth = Labels(10, 32), predicted = Labels(10, 32);
  const cv::Mat valid(10, 32, CV_8UC1, cv::Scalar(1));
  // Segment 5 split 4:6 in two; segments 6 and 7 merged into one candidate.
  truth(cv::Rect(0, 0, 10, 10)).setTo(5);
  predicted(cv::Rect(0, 0, 4, 10)).setTo(1);
  predicted(cv::Rect(4, 0, 6, 10)).setTo(2);
  truth(cv::Rect(10, 0, 10, 10)).setTo(6);
  truth(cv::Rect(20, 0, 12, 10)).setTo(7);
  predicted(cv::Rect(10, 0, 22, 10)).setTo(3);
  const SegmentationCounts c = CompareSegmentation(predicted, truth, valid);
  // Candidate 2 matches segment 5 (IoU 0.6), candidate 3 segment 7 (12/22).
  EXPECT_EQ(c.matched, 2);
  EXPECT_NEAR(c.MeanIou(), (0.6 + 12.0 / 22.0) / 2, 1e-12);
  EXPECT_EQ(c.over_segmented, 1);
  EXPECT_EQ(c.under_segmented, 2);
}

TEST(CompareSegmentationTest, OutcomesNameMergedSplitAndMissedSegments) {
  cv::Mat truth = Labels(10, 42), predicted = Labels(10, 42);
  const cv::Mat valid(10, 42, CV_8UC1, cv::Scalar(1));
  truth(cv::Rect(0, 0, 10, 10)).setTo(5);  // Split 4:6.
  predicted(cv::Rect(0, 0, 4, 10)).setTo(1);
  predicted(cv::Rect(4, 0, 6, 10)).setTo(2);
  truth(cv::Rect(10, 0, 10, 10)).setTo(6);  // 6 and 7 merged.
  truth(cv::Rect(20, 0, 12, 10)).setTo(7);
  predicted(cv::Rect(10, 0, 22, 10)).setTo(3);
  truth(cv::Rect(32, 0, 5, 10)).setTo(8);  // Found.
  predicted(cv::Rect(32, 0, 5, 10)).setTo(4);
  truth(cv::Rect(37, 0, 5, 10)).setTo(9);  // Missed: no candidate.
  const SegmentationComparison r =
      CompareSegmentationInDetail(predicted, truth, valid);
  ASSERT_EQ(r.outcomes.size(), 5u);
  EXPECT_EQ(r.outcomes[0].status, SegmentStatus::kSplit);
  EXPECT_EQ(r.outcomes[0].others, (std::vector<int>{1, 2}));
  EXPECT_EQ(r.outcomes[1].status, SegmentStatus::kMerged);
  EXPECT_EQ(r.outcomes[1].others, std::vector<int>{7});
  EXPECT_EQ(r.outcomes[2].status, SegmentStatus::kMerged);
  EXPECT_EQ(r.outcomes[3].status, SegmentStatus::kFound);
  EXPECT_DOUBLE_EQ(r.outcomes[3].best_iou, 1.0);
  EXPECT_EQ(r.outcomes[4].status, SegmentStatus::kMissed);
  EXPECT_EQ(r.counts.matched, 3);
  const cv::Mat color(10, 42, CV_8UC3, cv::Scalar(0, 0, 0));
  const cv::Mat annotated =
      AnnotateSegmentation(color, predicted, truth, r.outcomes);
  EXPECT_EQ(annotated.size(), color.size());
  EXPECT_GT(cv::countNonZero(annotated.reshape(1)), 0);
}

TEST(CompareSegmentationTest, InvalidPixelsAreIgnored) {
  cv::Mat truth = Labels(4, 4), predicted = Labels(4, 4);
  truth.setTo(20);
  predicted(cv::Rect(0, 0, 4, 2)).setTo(1);
  cv::Mat valid = cv::Mat::zeros(4, 4, CV_8UC1);
  valid(cv::Rect(0, 0, 4, 2)).setTo(1);
  const SegmentationCounts c = CompareSegmentation(predicted, truth, valid);
  EXPECT_EQ(c.matched, 1);
  EXPECT_DOUBLE_EQ(c.MeanIou(), 1.0);
}

TEST(MosdCategoryTest, FollowsTheReadme) {
  EXPECT_EQ(MosdCategory("/x/test0.pcd"), "boxes");
  EXPECT_EQ(MosdCategory("test23.pcd"), "stacked");
  EXPECT_EQ(MosdCategory("test30.pcd"), "occluded");
  EXPECT_EQ(MosdCategory("test42.pcd"), "cylinders");
  EXPECT_EQ(MosdCategory("test54.pcd"), "mixed");
  EXPECT_EQ(MosdCategory("test64.pcd"), "complex");
  EXPECT_EQ(MosdCategory("scene.pcd"), "all");
  // Leading zeros and numbers too long for an int.
  EXPECT_EQ(MosdCategory("test0000000000016.pcd"), "stacked");
  EXPECT_EQ(MosdCategory("test000.pcd"), "boxes");
  EXPECT_EQ(MosdCategory("test99999999999999999999.pcd"), "complex");
}

// A data set folder of synthetic frame folders: scene_1..scene_3 good,
// scene_4 with its color.png cut short, scene_5 without labels.png.
class SegmentationDatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("segmentation_dataset_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    const std::vector<ObjectModel> catalog = {
        MakeBox("box", Eigen::Vector3d(0.12, 0.08, 0.14),
                cv::Vec3b(40, 40, 200)),
        MakeCylinder("can", 0.08, 0.15, cv::Vec3b(200, 60, 40)),
        MakeSphere("ball", 0.11, cv::Vec3b(60, 200, 60))};
    SceneOptions scene_options;
    scene_options.min_gap_m = 0.08;
    scene_options.max_camera_distance_m = 0.9;
    for (int i = 1; i <= 5; ++i) {
      Frame frame =
          Render(RandomScene(catalog, 3, i, scene_options), catalog).frame;
      if (i == 5) frame.labels = cv::Mat();
      WriteFrameFolder(frame, Scene(i));
    }
    std::filesystem::resize_file(Scene(4) + "/color.png", 2000);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Scene(int i) const {
    return (dir_ / ("scene_" + std::to_string(i))).string();
  }

  std::filesystem::path dir_;
};

// The rows without the times, which vary from run to run.
std::vector<
    std::tuple<std::string, std::string, int, int, int, int, int, int, double>>
RowsWithoutTimes(const SegmentationEvaluation& e) {
  std::vector<std::tuple<std::string, std::string, int, int, int, int, int, int,
                         double>>
      rows;
  for (const SegmentationEvalRow& r : e.rows) {
    const SegmentationCounts& c = r.counts;
    rows.emplace_back(r.category, r.level, c.frames, c.segments, c.candidates,
                      c.matched, c.over_segmented, c.under_segmented,
                      c.sum_iou);
  }
  return rows;
}

TEST_F(SegmentationDatasetTest, BadFramesAreRecordedAndTheOthersCounted) {
  ThreadPool one(1), two(2);
  const SegmentationEvaluation e =
      EvaluateSegmentationDataset(dir_.string(), {}, {}, one);
  EXPECT_EQ(e.frames, 5);
  const std::string method =
      SegmentationMethodName(SegmentationOptions().method);
  EXPECT_EQ(e.method, method);
  ASSERT_EQ(e.scenes.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(e.scenes[i].frame, Scene(i + 1));
    EXPECT_EQ(e.scenes[i].category, "synthetic");
    EXPECT_EQ(e.scenes[i].objects.size(), 3u) << e.scenes[i].frame;
  }
  ASSERT_EQ(e.failures.size(), 2u);
  EXPECT_EQ(e.failures[0].input, Scene(4));
  EXPECT_NE(e.failures[0].error.find(Scene(4) + "/color.png"),
            std::string::npos)
      << e.failures[0].error;
  EXPECT_EQ(e.failures[1].input, Scene(5));
  EXPECT_NE(e.failures[1].error.find(Scene(5)), std::string::npos)
      << e.failures[1].error;
  EXPECT_NE(e.failures[1].error.find("no ground-truth labels"),
            std::string::npos)
      << e.failures[1].error;

  // Rows: part then object, each "synthetic" and "all" over the 3 frames.
  ASSERT_EQ(e.rows.size(), 4u);
  EXPECT_EQ(e.rows[0].category, "synthetic");
  EXPECT_EQ(e.rows[0].level, "part");
  EXPECT_EQ(e.rows[1].category, "all");
  EXPECT_EQ(e.rows[3].level, "object");
  const SegmentationCounts& objects = e.rows[3].counts;
  EXPECT_EQ(objects.frames, 3);
  EXPECT_EQ(objects.segments, 9);
  EXPECT_GE(objects.matched, 8);  // The default finds separated objects.
  EXPECT_EQ(e.rows[2].counts.matched, objects.matched);

  // The outputs name the failures; the tables hold the good frames only.
  const std::string json = SegmentationEvalJson(e);
  EXPECT_NE(json.find("\"failures\""), std::string::npos);
  EXPECT_NE(json.find(Scene(4)), std::string::npos);
  EXPECT_NE(SegmentationEvalTable(e).find("2 of 5 frames could not be"),
            std::string::npos);
  const std::string scenes_csv = SegmentationEvalScenesCsv(e);
  EXPECT_NE(scenes_csv.find(method + ",scene_3,synthetic,object,"),
            std::string::npos);
  EXPECT_EQ(scenes_csv.find("scene_4"), std::string::npos);

  const SegmentationEvaluation e2 =
      EvaluateSegmentationDataset(dir_.string(), {}, {}, two);
  EXPECT_EQ(RowsWithoutTimes(e2), RowsWithoutTimes(e));
  EXPECT_EQ(SegmentationEvalScenesCsv(e2), scenes_csv);
  ASSERT_EQ(e2.failures.size(), 2u);
  EXPECT_EQ(e2.failures[0].error, e.failures[0].error);
  EXPECT_EQ(e2.failures[1].error, e.failures[1].error);
}

TEST_F(SegmentationDatasetTest, AFolderWithoutFramesIsAnError) {
  ThreadPool pool(1);
  const std::string empty = (dir_ / "empty").string();
  std::filesystem::create_directories(empty);
  try {
    EvaluateSegmentationDataset(empty, {}, {}, pool);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(empty), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace objrec
