#include "objrec/eval/segmentation_eval.h"

#include <gtest/gtest.h>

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
}

}  // namespace
}  // namespace objrec
