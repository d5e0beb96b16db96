#include "objrec/recognizers/silhouette.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "objrec/core/error.h"
#include "objrec/recognizers/recognizer_test_util.h"

namespace objrec {
namespace {

// A candidate whose mask is one of four outlines, scaled by `scale` and
// turned in-plane by `angle_deg`; the crop is one grey for all of them.
Candidate Shape(int which, double scale, double angle_deg) {
  const int size = static_cast<int>(160 * scale) + 20;
  cv::Mat mask(size, size, CV_8UC1, cv::Scalar(0));
  const cv::Point2f c(size / 2.0f, size / 2.0f);
  const float s = static_cast<float>(scale);
  std::vector<cv::Point2f> outline;
  switch (which) {
    case 0:  // Disc.
      cv::circle(mask, c, static_cast<int>(60 * s), cv::Scalar(255), -1);
      break;
    case 1:  // Square.
      outline = {{-55, -55}, {55, -55}, {55, 55}, {-55, 55}};
      break;
    case 2:  // Thin bar.
      outline = {{-70, -15}, {70, -15}, {70, 15}, {-70, 15}};
      break;
    case 3:  // L shape.
      outline = {{-50, -60}, {-10, -60}, {-10, 20},
                 {50, 20},   {50, 60},   {-50, 60}};
      break;
  }
  if (!outline.empty()) {
    const double a = angle_deg * CV_PI / 180;
    std::vector<cv::Point> points;
    for (const cv::Point2f& p : outline)
      points.emplace_back(
          cvRound(c.x + s * (p.x * std::cos(a) - p.y * std::sin(a))),
          cvRound(c.y + s * (p.x * std::sin(a) + p.y * std::cos(a))));
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{points},
                 cv::Scalar(255));
  }
  Candidate candidate;
  candidate.crop = cv::Mat(size, size, CV_8UC3, cv::Scalar(150, 150, 150));
  candidate.mask = mask;
  candidate.bbox = cv::Rect(0, 0, size, size);
  return candidate;
}

std::vector<View> TrainingViews() {
  std::vector<View> views;
  for (int which = 0; which < 4; ++which) {
    View view;
    view.candidate = Shape(which, 1.0, 0);
    view.label = "shape" + std::to_string(which);
    view.source = "synthetic";
    views.push_back(view);
  }
  return views;
}

TEST(SilhouetteTest, NamesOutlinesWhateverTheirScaleAndRotation) {
  SilhouetteRecognizer recognizer;
  recognizer.Train(TrainingViews());
  int correct = 0, total = 0;
  for (int which = 0; which < 4; ++which)
    for (double scale : {0.5, 1.3})
      for (double angle : {0.0, 37.0, 90.0}) {
        const Scores scores = recognizer.Score(Shape(which, scale, angle));
        ASSERT_TRUE(scores.AnyValid());
        EXPECT_EQ(scores.polarity, Polarity::kDistance);
        correct += scores.Named() == which;
        ++total;
      }
  EXPECT_EQ(correct, total);
}

TEST(SilhouetteTest, DescriptorIsInvariantAndBounded) {
  SilhouetteOptions options;
  const std::vector<float> a =
      SilhouetteDescriptor(Shape(3, 1, 0).mask, options);
  const std::vector<float> b =
      SilhouetteDescriptor(Shape(3, 0.7, 60).mask, options);
  const std::vector<float> other =
      SilhouetteDescriptor(Shape(1, 1, 0).mask, options);
  ASSERT_EQ(a.size(), static_cast<size_t>(options.fourier_coefficients + 4));
  // The same outline smaller and turned is far closer than another one.
  auto distance = [](const std::vector<float>& x, const std::vector<float>& y) {
    double d = 0;
    for (size_t i = 0; i < x.size(); ++i) d += (x[i] - y[i]) * (x[i] - y[i]);
    return std::sqrt(d);
  };
  EXPECT_LT(distance(a, b), 0.25 * distance(a, other));
  for (size_t i = a.size() - 4; i < a.size(); ++i) {
    EXPECT_GE(a[i], 0.0f);
    EXPECT_LE(a[i], 1.0f);
  }
  EXPECT_TRUE(SilhouetteDescriptor(cv::Mat(), options).empty());
  EXPECT_TRUE(
      SilhouetteDescriptor(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), options)
          .empty());
}

TEST(SilhouetteTest, ContractsHold) {
  SilhouetteRecognizer trained;
  trained.Train(TrainingViews());
  std::vector<Candidate> candidates;
  for (int which = 0; which < 4; ++which)
    candidates.push_back(Shape(which, 0.8, 20));
  SilhouetteRecognizer loaded;
  test::ExpectSaveLoadRoundTrip(trained, loaded, candidates);
  test::ExpectThreadSafeScores(trained, candidates);
  const std::vector<View> views = TrainingViews();
  test::ExpectExactAdd(SilhouetteRecognizer(), {views[0], views[1]},
                       {views[2], views[3]}, candidates);
  std::vector<View> doubled = views;
  for (const View& v : views) {
    View again = v;
    again.candidate = Shape(std::stoi(v.label.substr(5)), 0.9, 45);
    doubled.push_back(again);
  }
  SilhouetteRecognizer folds;
  test::ExpectOutOfFoldContract(folds, doubled,
                                test::RoundRobinPlan(doubled.size(), 2), {});
}

TEST(SilhouetteTest, BadInputIsRefusedOrNotScored) {
  SilhouetteRecognizer recognizer;
  EXPECT_THROW(recognizer.Score(Shape(0, 1, 0)), Error);
  std::vector<View> views = TrainingViews();
  views[1].candidate.mask = cv::Mat(20, 20, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(recognizer.Train(views), Error);
  recognizer.Train(TrainingViews());
  Candidate empty = Shape(0, 1, 0);
  empty.mask = cv::Mat(empty.mask.size(), CV_8UC1, cv::Scalar(0));
  EXPECT_EQ(recognizer.Score(empty).abstention, Abstention::kCannotScore);
  SilhouetteOptions options;
  options.fourier_coefficients = 100;
  EXPECT_THROW(SilhouetteRecognizer{options}, Error);
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  EXPECT_EQ(registry.Create("silhouette:fourier_coefficients=8")->Name(),
            "silhouette");
  EXPECT_THROW(registry.Create("silhouette:bins=3"), Error);
}

}  // namespace
}  // namespace objrec
