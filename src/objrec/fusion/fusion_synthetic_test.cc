// Fusion on rendered objects that no single recognizer can tell apart: three
// colours times two shapes, so the colour recognizer confuses the two
// objects of one colour and the shape recognizer the three of one shape.

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "objrec/fusion/fusion_model.h"
#include "objrec/fusion/stacking.h"
#include "objrec/recognizers/hs_histogram.h"
#include "objrec/recognizers/silhouette.h"
#include "objrec/synth/object_model.h"
#include "objrec/synth/render.h"

namespace objrec {
namespace {

std::vector<ObjectModel> ColoursTimesShapes() {
  const std::vector<std::pair<std::string, cv::Vec3b>> colours = {
      {"red", {40, 40, 200}},
      {"green", {50, 170, 60}},
      {"blue", {190, 90, 30}}};
  std::vector<ObjectModel> catalog;
  for (const auto& [name, bgr] : colours) {
    catalog.push_back(
        MakeBox(name + "_box", Eigen::Vector3d(0.12, 0.09, 0.10), bgr));
    catalog.push_back(MakeCylinder(name + "_can", 0.07, 0.15, bgr));
  }
  return catalog;
}

// The object alone, from a random pose: its crop and exact mask.
View RenderedView(const std::vector<ObjectModel>& catalog, int model,
                  uint64_t seed) {
  RenderOptions render;
  render.depth_noise = false;
  const RenderedScene scene =
      RenderTrainingView(catalog, model, seed, {}, render);
  const cv::Mat mask = LabelMask(scene.color_labels, kLabelFirstObject);
  View view;
  view.candidate.bbox = cv::boundingRect(mask);
  view.candidate.crop = scene.frame.color(view.candidate.bbox).clone();
  view.candidate.mask = mask(view.candidate.bbox).clone();
  view.label = catalog[model].label;
  view.source = "seed " + std::to_string(seed);
  return view;
}

TEST(FusionSyntheticTest, FusesColourAndShapeWhereEachAloneFails) {
  const std::vector<ObjectModel> catalog = ColoursTimesShapes();
  const int m = static_cast<int>(catalog.size());
  std::vector<View> train, test;
  for (int k = 0; k < m; ++k) {
    for (uint64_t s = 1; s <= 4; ++s)
      train.push_back(RenderedView(catalog, k, 100 * k + s));
    for (uint64_t s = 11; s <= 20; ++s)
      test.push_back(RenderedView(catalog, k, 100 * k + s));
  }
  ThreadPool pool(2);
  const TrainingContext context{&pool, 1};
  HsHistogramRecognizer colour;
  SilhouetteRecognizer shape;
  StackingOptions stacking;
  stacking.augmentations = 2;
  const StackingSet set = MakeStackingSet(train, stacking, 1, &pool);
  const FusionSamples samples = TrainOutOfFold(
      {&colour, &shape}, {"hs_histogram", "silhouette"}, set, context);
  FusionModel fusion;
  fusion.Train(samples, context);

  int colour_right = 0, shape_right = 0, fused_right = 0;
  for (const View& view : test) {
    const ObjectId truth = samples.labels.Id(view.label);
    const std::vector<Scores> scores = {
        MapScores(colour.Score(view.candidate), colour.Labels(),
                  samples.labels),
        MapScores(shape.Score(view.candidate), shape.Labels(), samples.labels)};
    colour_right += scores[0].Named() == truth;
    shape_right += scores[1].Named() == truth;
    fused_right += fusion.Decide(scores).object == truth;
  }
  const double n = static_cast<double>(test.size());
  std::printf("%zu test views: colour %.3f, silhouette %.3f, fusion %.3f\n",
              test.size(), colour_right / n, shape_right / n, fused_right / n);
  EXPECT_LT(colour_right / n, 0.8);
  EXPECT_LT(shape_right / n, 0.8);
  EXPECT_GE(fused_right / n, 0.95);
}

}  // namespace
}  // namespace objrec
