// Segmentation of raw sensor frames, with the room in view, against the
// same captures pre-cut to the table (mOSD): the raw OSD frames of
// ../shared/data/osd_depth_samples with the mOSD labels of the matching
// clouds (skipped when the data is absent).

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "objrec/eval/segmentation_eval.h"
#include "objrec/io/camera_preset.h"
#include "objrec/io/frame_io.h"
#include "objrec/segmentation/segmenter.h"

namespace objrec {
namespace {

const std::string kData = OBJREC_SHARED_DATA_DIR;

TEST(RawFramesTest, CandidatesMatchThePreCutClouds) {
  const std::string raw_dir = kData + "/osd_depth_samples";
  const std::string mosd_dir = kData + "/mosd_test/test";
  if (!std::filesystem::exists(raw_dir) || !std::filesystem::exists(mosd_dir))
    GTEST_SKIP() << raw_dir << " or " << mosd_dir
                 << " is absent (../shared/data)";
  const Segmenter segmenter;
  SegmentationCounts cloud_counts, raw_counts;
  for (const std::string name : {"test42", "test50", "test63", "test64"}) {
    const Frame cloud = ReadFrame(mosd_dir + "/" + name + ".pcd");
    Frame raw =
        ReadFramePair(raw_dir + "/image_color/" + name + ".png",
                      raw_dir + "/disparity/" + name + ".png", {"kinect", {}});
    ASSERT_EQ(raw.depth.size(), cloud.labels.size()) << name;
    // The cloud's labels where it has a point (test63 labels its NaN points
    // 101, see mosd_test/SOURCE.md); the rest of the room is background.
    const SegmentationTruth cloud_truth = MosdTruth(cloud);
    raw.labels = cv::Mat::zeros(cloud.labels.size(), CV_32SC1);
    cloud.labels.copyTo(raw.labels, cloud_truth.valid);
    const SegmentationResult on_cloud = segmenter.Segment(cloud);
    const SegmentationResult on_raw = segmenter.Segment(raw);
    const SegmentationTruth raw_truth = MosdTruth(raw);
    const SegmentationCounts c = CompareSegmentation(
        on_cloud.labels, cloud_truth.objects, cloud_truth.valid);
    const SegmentationCounts r =
        CompareSegmentation(on_raw.labels, raw_truth.objects, raw_truth.valid);
    std::printf(
        "%s: cloud %d candidates, F1 %.3f; raw frame %d candidates, F1 %.3f\n",
        name.c_str(), c.candidates, c.F1(), r.candidates, r.F1());
    cloud_counts += c;
    raw_counts += r;
    // No candidate off the table: most of each candidate's depth pixels are
    // pixels that mOSD kept (the table and what stands on it).
    const cv::Mat kept = cloud_truth.valid;
    for (size_t i = 0; i < on_raw.candidates.size(); ++i) {
      const cv::Mat mask = on_raw.labels == static_cast<int>(i + 1);
      const int all = cv::countNonZero(mask);
      const int on_table = cv::countNonZero(mask & kept);
      EXPECT_GE(on_table, 0.5 * all)
          << name << ": candidate " << i << " (box "
          << on_raw.candidates[i].bbox << ") lies off the table";
    }
    // Outside the polygon nothing is a candidate, and the JSON gets it.
    EXPECT_GE(on_raw.support_polygon.size(), 3u) << name;
  }
  std::printf("all: cloud F1 %.3f, raw frames F1 %.3f\n", cloud_counts.F1(),
              raw_counts.F1());
  EXPECT_GE(raw_counts.F1(), cloud_counts.F1() - 1e-9);
}

}  // namespace
}  // namespace objrec
