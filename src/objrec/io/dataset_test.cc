#include "objrec/io/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "objrec/core/error.h"
#include "objrec/io/image_io.h"
#include "objrec/io/io_test_util.h"

namespace objrec {
namespace {

using test::ErrorOf;
using test::FreshTestDir;

namespace fs = std::filesystem;

// A fresh folder under the test's scratch directory.
void Touch(const std::string& path) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path) << "x";
}

TEST(DatasetTest, CoilNamingSortsNumerically) {
  const std::string dir = FreshTestDir("coil");
  for (const char* name :
       {"obj10__5.png", "obj10__100.png", "obj10__20.png", "obj2__0.jpg",
        "mug__front_2.PNG", "mug__front_10.png", "obj2__0_mask.png",
        "notes.txt", "readme.png", "__3.png"}) {
    Touch(dir + "/" + name);
  }
  const Dataset dataset = ReadDataset(dir);
  EXPECT_EQ(dataset.root, dir);
  std::vector<std::string> got;
  for (const DatasetEntry& entry : dataset.entries)
    got.push_back(entry.label + "@" + entry.view_name);
  EXPECT_EQ(got,
            (std::vector<std::string>{"mug@front_2", "mug@front_10", "obj10@5",
                                      "obj10@20", "obj10@100", "obj2@0"}));
  EXPECT_EQ(dataset.entries[0].path,
            (fs::path(dir) / "mug__front_2.PNG").string());
  EXPECT_TRUE(fs::exists(dataset.entries[3].path));
  EXPECT_EQ(dataset.Labels().labels(),
            (std::vector<std::string>{"mug", "obj10", "obj2"}));
}

TEST(DatasetTest, ManifestWithAndWithoutViews) {
  const std::string dir = FreshTestDir("manifest");
  Touch(dir + "/a/one.png");
  Touch(dir + "/b/two.jpg");
  Touch(dir + "/b/three.jpg");
  std::ofstream(dir + "/labels.csv")
      << "path,label\r\n a/one.png , cup\r\n\nb/two.jpg,box\nb/three.jpg,box\n";
  Dataset dataset = ReadDataset(dir);
  ASSERT_EQ(dataset.entries.size(), 3u);
  EXPECT_EQ(dataset.entries[0].label, "box");
  EXPECT_EQ(dataset.entries[0].view_name, "three");
  EXPECT_EQ(dataset.entries[1].view_name, "two");
  EXPECT_EQ(dataset.entries[2].label, "cup");
  EXPECT_EQ(dataset.entries[2].path, (fs::path(dir) / "a/one.png").string());

  // A frame folder is an entry like a file.
  fs::create_directories(dir + "/frame7");
  std::ofstream(dir + "/labels.csv") << "path,label\nframe7,mug\n";
  dataset = ReadDataset(dir);
  ASSERT_EQ(dataset.entries.size(), 1u);
  EXPECT_EQ(dataset.entries[0].path, (fs::path(dir) / "frame7").string());
  EXPECT_EQ(dataset.entries[0].view_name, "frame7");

  std::ofstream(dir + "/labels.csv")
      << "path,label,view\na/one.png,cup,90\nb/two.jpg,cup,180\n";
  dataset = ReadDataset(dir);
  ASSERT_EQ(dataset.entries.size(), 2u);
  EXPECT_EQ(dataset.entries[0].view_name, "90");
  EXPECT_EQ(dataset.entries[1].view_name, "180");
  EXPECT_EQ(dataset.Labels().size(), 1);
}

TEST(DatasetTest, ManifestRoundTrip) {
  const std::string images = FreshTestDir("round_trip_images");
  Dataset dataset;
  dataset.root = images;
  for (const char* name : {"cat/x.png", "dog/y.png", "dog/z.png"}) {
    Touch(images + "/" + name);
  }
  dataset.entries = {{images + "/cat/x.png", "cat", "1"},
                     {images + "/dog/y.png", "dog", "2"},
                     {images + "/dog/z.png", "dog", "10"}};
  // The manifest may live in another folder than the images.
  const std::string manifest_dir = FreshTestDir("round_trip_manifest");
  WriteDatasetManifest(dataset, manifest_dir);
  // The images lie beside the manifest's folder, not in it.
  EXPECT_THROW(ReadDataset(manifest_dir), Error);
  const Dataset read = ReadDataset(manifest_dir, {.allow_paths_outside = true});
  ASSERT_EQ(read.entries.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(fs::equivalent(read.entries[i].path, dataset.entries[i].path));
    EXPECT_EQ(read.entries[i].label, dataset.entries[i].label);
    EXPECT_EQ(read.entries[i].view_name, dataset.entries[i].view_name);
  }
  dataset.entries[0].label = "a,b";
  EXPECT_NE(ErrorOf([&] {
              WriteDatasetManifest(dataset, manifest_dir);
            }).find("must not contain commas"),
            std::string::npos);
}

TEST(DatasetTest, ManifestErrorsGiveLineNumbers) {
  const std::string dir = FreshTestDir("bad_manifest");
  Touch(dir + "/one.png");
  std::ofstream(dir + "/labels.csv")
      << "path,label\none.png,cup\n\nmissing.png,cup\n";
  std::string message = ErrorOf([&] { ReadDataset(dir); });
  EXPECT_NE(message.find("labels.csv:4: file 'missing.png' does not exist"),
            std::string::npos)
      << message;

  std::ofstream(dir + "/labels.csv") << "file,name\none.png,cup\n";
  message = ErrorOf([&] { ReadDataset(dir); });
  EXPECT_NE(message.find("labels.csv:1: the first line must be the header"),
            std::string::npos)
      << message;

  std::ofstream(dir + "/labels.csv") << "path,label\none.png,cup,extra\n";
  message = ErrorOf([&] { ReadDataset(dir); });
  EXPECT_NE(message.find("labels.csv:2: expected 2 comma-separated fields"),
            std::string::npos)
      << message;
}

TEST(DatasetTest, FolderWithoutLabelsOrNaming) {
  const std::string dir = FreshTestDir("unnamed");
  Touch(dir + "/photo.png");
  const std::string message = ErrorOf([&] { ReadDataset(dir); });
  EXPECT_NE(message.find("no labels.csv and no files named "
                         "<label>__<view>.<ext>"),
            std::string::npos)
      << message;
  EXPECT_NE(
      ErrorOf([&] { ReadDataset(dir + "/photo.png"); }).find("not a folder"),
      std::string::npos);
}

TEST(DatasetTest, Coil100) {
  const fs::path dir =
      fs::path(OBJREC_SHARED_DATA_DIR) / "coil100_15deg" / "images";
  if (!fs::exists(dir)) GTEST_SKIP() << "shared data not found: " << dir;
  const Dataset dataset = ReadDataset(dir.string());
  EXPECT_EQ(dataset.Labels().size(), 99);
  EXPECT_EQ(dataset.entries.size(), 2366u);
  // obj10 sorts before obj2 (labels compare as strings); views numerically.
  EXPECT_EQ(dataset.entries.front().label, "obj10");
  EXPECT_EQ(dataset.entries[0].view_name, "0");
  EXPECT_EQ(dataset.entries[1].view_name, "15");
  EXPECT_EQ(dataset.entries[23].view_name, "345");
  const cv::Mat image = ReadColorImage(dataset.entries[0].path);
  EXPECT_EQ(image.size(), cv::Size(128, 128));
}

TEST(DatasetTest, PathsOutsideTheFolderNeedTheOptIn) {
  const std::string root = FreshTestDir("outside");
  const std::string dir = root + "/set";
  fs::create_directories(dir + "/sub");
  Touch(root + "/x.png");
  Touch(dir + "/sub/y.png");
  const auto write = [&](const std::string& rows) {
    std::ofstream(dir + "/labels.csv") << "path,label\n" << rows;
  };
  for (const std::string path :
       {std::string("../x.png"), std::string("sub/../../x.png"),
        root + "/x.png"}) {
    write(path + ",a\n");
    EXPECT_NE(ErrorOf([&] { ReadDataset(dir); })
                  .find("labels.csv:2: path '" + path +
                        "' leads outside the dataset folder"),
              std::string::npos)
        << path;
    EXPECT_EQ(ReadDataset(dir, {.allow_paths_outside = true}).entries.size(),
              1u)
        << path;
  }
  write("sub/../sub/y.png,a\n");
  EXPECT_EQ(ReadDataset(dir).entries.size(), 1u);
}

TEST(DatasetTest, NulBytesAndLinkLoopsAreErrors) {
  const std::string dir = FreshTestDir("nul");
  Touch(dir + "/a.png");
  std::ofstream(dir + "/labels.csv")
      << std::string("path,label\na.png,x\nb\0.png,y\n", 27);
  EXPECT_EQ(ErrorOf([&] { ReadDataset(dir); }),
            dir +
                "/labels.csv:3: contains a NUL byte (labels.csv must be "
                "text)");
  std::ofstream(dir + "/labels.csv") << "path,label\na.png,x\nloop.png,y\n";
  fs::create_symlink("loop.png", dir + "/loop.png");
  EXPECT_EQ(ErrorOf([&] { ReadDataset(dir); }),
            dir +
                "/labels.csv:3: cannot access 'loop.png' (Too many levels "
                "of symbolic links)");
  // Without labels.csv a loop is skipped like any file not named
  // <label>__<view>.
  fs::remove(dir + "/labels.csv");
  fs::create_symlink("obj1__0.png", dir + "/obj1__0.png");
  Touch(dir + "/obj2__0.png");
  EXPECT_EQ(ReadDataset(dir).entries.size(), 1u);
}

}  // namespace
}  // namespace objrec
