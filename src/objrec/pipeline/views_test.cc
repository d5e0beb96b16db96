#include "objrec/pipeline/views.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "objrec/core/error.h"
#include "objrec/io/frame_io.h"
#include "objrec/recognizers/hs_histogram.h"
#include "objrec/synth/object_model.h"
#include "objrec/synth/render.h"
#include "objrec/synth/scene.h"

namespace objrec {
namespace {

namespace fs = std::filesystem;

std::string FreshDir(const std::string& name) {
  const std::string dir = std::string(OBJREC_TEST_TMP_DIR) + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A dark image with one filled rectangle of `bgr` at `box`.
void WriteObjectImage(const std::string& path, const cv::Scalar& bgr,
                      const cv::Rect& box) {
  cv::Mat image(64, 64, CV_8UC3, cv::Scalar(5, 5, 5));
  cv::rectangle(image, box, bgr, cv::FILLED);
  WriteImage(path, image);
}

std::vector<ObjectModel> Catalog() {
  return {
      MakeBox("box", Eigen::Vector3d(0.12, 0.08, 0.14), cv::Vec3b(40, 40, 200)),
      MakeCylinder("can", 0.08, 0.15, cv::Vec3b(200, 60, 40))};
}

TEST(LoadViewsTest, ImagesBecomeMaskedCrops) {
  const std::string dir = FreshDir("images");
  WriteObjectImage(dir + "/cup__0.png", {40, 40, 200}, {10, 20, 30, 16});
  WriteObjectImage(dir + "/cup__90.png", {40, 40, 200}, {5, 5, 20, 20});
  WriteObjectImage(dir + "/mug__0.png", {200, 40, 40}, {0, 0, 64, 64});
  const std::vector<View> views = LoadViews(ReadDataset(dir));
  ASSERT_EQ(views.size(), 3u);
  EXPECT_EQ(views[0].label, "cup");
  EXPECT_EQ(views[0].view_name, "0");
  EXPECT_EQ(views[0].source, (fs::path(dir) / "cup__0.png").string());
  EXPECT_EQ(views[0].candidate.bbox, cv::Rect(10, 20, 30, 16));
  EXPECT_EQ(views[0].candidate.MaskArea(), 30 * 16);
  EXPECT_FALSE(views[0].candidate.HasDepth());
  EXPECT_EQ(views[1].view_name, "90");
  EXPECT_EQ(views[2].label, "mug");
}

TEST(LoadViewsTest, FramesGiveTheirLargestCandidate) {
  const std::string dir = FreshDir("frames");
  const auto catalog = Catalog();
  const RenderedScene scene = RenderTrainingView(catalog, 1, 5);
  WriteFrameFolder(scene.frame, dir + "/can_view");
  WriteObjectImage(dir + "/cup.png", {40, 40, 200}, {10, 20, 30, 16});
  std::ofstream(dir + "/labels.csv")
      << "path,label,view\ncan_view,can,a\ncup.png,cup,b\n";
  const std::vector<View> views = LoadViews(ReadDataset(dir));
  ASSERT_EQ(views.size(), 2u);
  const View& can = views[0];
  EXPECT_EQ(can.label, "can");
  EXPECT_TRUE(can.candidate.HasDepth());
  EXPECT_TRUE(can.candidate.HasPoints());
  EXPECT_TRUE(can.candidate.camera.IsValid());
  // The view is the can: its mask overlaps the rendered can's pixels.
  const cv::Mat truth = LabelMask(scene.color_labels, kLabelFirstObject);
  cv::Mat mask = cv::Mat::zeros(truth.size(), CV_8UC1);
  can.candidate.mask.copyTo(mask(can.candidate.bbox));
  const double iou =
      double(cv::countNonZero(mask & truth)) / cv::countNonZero(mask | truth);
  EXPECT_GT(iou, 0.85);
  EXPECT_EQ(views[1].label, "cup");
  EXPECT_FALSE(views[1].candidate.HasDepth());
}

TEST(LoadViewsTest, AFrameWithoutObjectsIsAnError) {
  const std::string dir = FreshDir("empty");
  const auto catalog = Catalog();
  SceneSpec spec = TrainingViewScene(catalog, 0, 3);
  spec.objects.clear();
  WriteFrameFolder(Render(spec, catalog).frame, dir + "/table");
  std::ofstream(dir + "/labels.csv") << "path,label\ntable,box\n";
  try {
    LoadViews(ReadDataset(dir));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("table: the segmentation found no"),
              std::string::npos)
        << e.what();
  }
}

TEST(CandidatesOfTest, ImagesAndScenes) {
  const std::string dir = FreshDir("inputs");
  WriteObjectImage(dir + "/cup.png", {40, 40, 200}, {10, 20, 30, 16});
  const InputCandidates image = CandidatesOf(dir + "/cup.png");
  EXPECT_FALSE(image.is_scene);
  ASSERT_EQ(image.candidates.size(), 1u);
  EXPECT_EQ(image.candidates[0].bbox, cv::Rect(10, 20, 30, 16));

  const auto catalog = Catalog();
  SceneOptions scene_options;
  scene_options.min_gap_m = 0.08;
  const RenderedScene scene =
      Render(RandomScene(catalog, 2, 7, scene_options), catalog);
  WriteFrameFolder(scene.frame, dir + "/scene");
  const InputCandidates frame = CandidatesOf(dir + "/scene");
  EXPECT_TRUE(frame.is_scene);
  EXPECT_EQ(frame.input, dir + "/scene");
  ASSERT_EQ(frame.candidates.size(), 2u);
  EXPECT_EQ(frame.candidates[0].id, 0);
  EXPECT_EQ(frame.candidates[1].id, 1);
  EXPECT_TRUE(frame.candidates[0].HasDepth());

  EXPECT_THROW(CandidatesOf(dir + "/missing.png"), Error);
}

TEST(ScoreCandidatesTest, ParallelEqualsSerial) {
  const std::string dir = FreshDir("score");
  const cv::Scalar colours[] = {{40, 40, 200}, {200, 40, 40}, {40, 200, 40}};
  for (int i = 0; i < 3; ++i)
    WriteObjectImage(dir + "/o" + std::to_string(i) + "__0.png", colours[i],
                     {8, 8, 40, 40});
  HsHistogramRecognizer recognizer;
  recognizer.Train(LoadViews(ReadDataset(dir)));
  std::vector<Candidate> candidates;
  for (int i = 0; i < 12; ++i) {
    const std::string path = dir + "/q" + std::to_string(i) + ".png";
    WriteObjectImage(path, {20.0 * i, 200.0 - 15 * i, 100.0}, {4, 4, 50, 30});
    candidates.push_back(ReadCrop(path));
  }
  ThreadPool pool(2);
  const std::vector<Scores> serial = ScoreCandidates(recognizer, candidates);
  const std::vector<Scores> parallel =
      ScoreCandidates(recognizer, candidates, &pool);
  ASSERT_EQ(parallel.size(), candidates.size());
  for (size_t i = 0; i < candidates.size(); ++i) {
    EXPECT_EQ(parallel[i].values, serial[i].values);
    EXPECT_EQ(parallel[i].valid, serial[i].valid);
  }
  EXPECT_THROW(ScoreCandidates(HsHistogramRecognizer(), candidates, &pool),
               Error);
}

}  // namespace
}  // namespace objrec
