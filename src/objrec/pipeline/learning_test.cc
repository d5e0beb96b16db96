#include "objrec/pipeline/learning.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "objrec/core/error.h"
#include "objrec/gallery/gallery.h"
#include "objrec/pipeline/recognition_model.h"

namespace objrec {
namespace {

namespace fs = std::filesystem;

std::string WriteLabels(const std::string& name, const std::string& text) {
  const fs::path path = fs::path(::testing::TempDir()) / name;
  std::ofstream(path) << text;
  return path.string();
}

InputCandidates Input(const std::string& name, const std::vector<int>& ids) {
  InputCandidates input;
  input.input = name;
  input.is_scene = true;
  for (int id : ids) {
    Candidate c;
    c.id = id;
    input.candidates.push_back(c);
  }
  return input;
}

TEST(LabelsFileNamerTest, NamesTheListedCandidatesByInputOrStem) {
  const Namer namer = LabelsFileNamer(
      WriteLabels("labels.csv",
                  "input,candidate,name\n# a comment\n\n scene_001 , 0 , mug \n"
                  "data/scene_002,1,box\n"));
  const CandidateNames first = namer(Input("data/scene_001", {0, 1}), {});
  ASSERT_EQ(first.size(), 2u);
  EXPECT_EQ(first[0], "mug");  // By the stem of the input.
  EXPECT_FALSE(first[1].has_value());
  const CandidateNames second = namer(Input("data/scene_002", {0, 1}), {});
  EXPECT_FALSE(second[0].has_value());
  EXPECT_EQ(second[1], "box");  // By the input as given.
  EXPECT_TRUE(namer(Input("other", {0}), {})[0] == std::nullopt);
}

TEST(LabelsFileNamerTest, MalformedLinesNameTheFileAndLine) {
  for (const char* bad : {"scene,x,mug", "scene,-1,mug", "scene,0",
                          "scene,1.5,mug", "scene,0,mug,extra"}) {
    const std::string path =
        WriteLabels("bad.csv", std::string("scene,0,ok\n") + bad);
    try {
      LabelsFileNamer(path);
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("bad.csv:2: expected "
                                           "input,candidate,name"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(LabelsFileNamer(WriteLabels("none.csv", "") + ".missing"),
               Error);
}

TEST(TurnedViewsTextTest, RoundTrips) {
  EXPECT_EQ(TurnedViewsText({}), "none");
  EXPECT_EQ(TurnedViewsText({0.7}), "0.7");
  EXPECT_EQ(TurnedViewsText({0.85, 0.5}), "0.85,0.5");
  EXPECT_EQ(ParseTurnedViews("none"), std::vector<double>());
  EXPECT_EQ(ParseTurnedViews("0.7"), std::vector<double>({0.7}));
  EXPECT_EQ(ParseTurnedViews("0.85,0.5"), std::vector<double>({0.85, 0.5}));
  EXPECT_EQ(ParseTurnedViews(TurnedViewsText(StackingOptions().turned_views)),
            StackingOptions().turned_views);
  for (const char* bad : {"", "0.7,", ",0.7", "x", "0.7x", "1.5", "0.1", "nan",
                          "0.5,0.5,0.5,0.5,0.5", "None"})
    EXPECT_THROW(ParseTurnedViews(bad), Error) << bad;
}

TEST(StoredTrainingOptionsTest, ReadsTheShortlistAsItWasTrained) {
  const std::string path =
      (fs::path(::testing::TempDir()) / "stored_shortlist.db").string();
  fs::remove(path);
  Gallery gallery = Gallery::Create(path);
  const auto store = [&gallery](const std::string& text) {
    StoredModels models;
    models.parts["training"] = std::vector<uint8_t>(text.begin(), text.end());
    gallery.SaveModels(models);
    return StoredTrainingOptions(gallery).fusion;
  };
  // Nothing stored: the defaults.
  EXPECT_EQ(StoredTrainingOptions(gallery).fusion.shortlist,
            FusionOptions().shortlist);
  // Stored before shortlist_each existed: the depth was every recognizer's.
  FusionOptions f = store("shortlist 7\n");
  EXPECT_EQ(f.shortlist, 0);
  EXPECT_EQ(f.shortlist_each, 7);
  f = store("shortlist 3\nshortlist_each 0\n");
  EXPECT_EQ(f.shortlist, 3);
  EXPECT_EQ(f.shortlist_each, 0);
  f = store("shortlist 0\nshortlist_each 2\n");
  EXPECT_EQ(f.shortlist, 0);
  EXPECT_EQ(f.shortlist_each, 2);
  // Edited text that would list nothing, or out of range: the defaults.
  for (const char* text : {"shortlist 0\nshortlist_each 0\n",
                           "shortlist 5000\nshortlist_each 0\n"}) {
    f = store(text);
    EXPECT_GT(f.shortlist + f.shortlist_each, 0) << text;
    EXPECT_NO_THROW(f.Check()) << text;
  }
}

View ViewOfColour(const cv::Vec3b& colour) {
  View view;
  view.candidate.crop = cv::Mat(8, 8, CV_8UC3, cv::Scalar::all(100));
  view.candidate.crop.at<cv::Vec3b>(5, 3) = colour;
  view.source = "test";
  return view;
}

TEST(DefaultRecognizerSpecsForTest, GreyViewsAlsoGetGreyNbnn) {
  const std::vector<View> grey = {ViewOfColour({7, 7, 7}),
                                  ViewOfColour({200, 200, 200})};
  EXPECT_TRUE(AllViewsGrey(grey));
  EXPECT_TRUE(AllViewsGrey({}));
  EXPECT_EQ(DefaultRecognizerSpecsFor(grey), GreyRecognizerSpecs());
  // One pixel of one view with a colour makes the set a colour one.
  for (const cv::Vec3b& colour :
       {cv::Vec3b(7, 7, 8), cv::Vec3b(7, 8, 7), cv::Vec3b(8, 7, 7)}) {
    std::vector<View> views = grey;
    views.push_back(ViewOfColour(colour));
    EXPECT_FALSE(AllViewsGrey(views));
    EXPECT_EQ(DefaultRecognizerSpecsFor(views), DefaultRecognizerSpecs());
  }
  // The grey set is the default set, grey NBNN and the banded grey-level
  // histogram.
  std::vector<std::string> grey_set = GreyRecognizerSpecs();
  ASSERT_EQ(grey_set.size(), DefaultRecognizerSpecs().size() + 2);
  EXPECT_EQ(grey_set.back(),
            "hs_histogram:h_bins=1,s_bins=1,v_bins=16,bands=3");
  grey_set.pop_back();
  EXPECT_NE(grey_set.back().find("classifier=nbnn"), std::string::npos);
  grey_set.pop_back();
  EXPECT_EQ(grey_set, DefaultRecognizerSpecs());
}

}  // namespace
}  // namespace objrec
