#include "objrec/gallery/gallery.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <random>
#include <thread>

#include "objrec/core/error.h"
#include "objrec/io/dataset.h"
#include "objrec/io/io_test_util.h"

namespace objrec {
namespace {

namespace fs = std::filesystem;
using test::ErrorOf;
using test::FreshTestDir;

// A new gallery file path in a fresh folder of its own.
std::string NewGalleryPath(const std::string& name) {
  return FreshTestDir(name) + "/gallery.db";
}

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// An image-only view: random crop, a mask with object and background, as
// ReadCrop gives.
View ImageView(const std::string& label, int seed, int width = 23,
               int height = 17) {
  cv::RNG rng(seed);
  View view;
  view.label = label;
  view.source = "/data/" + label + "__" + std::to_string(seed) + ".png";
  view.view_name = std::to_string(seed * 15);
  Candidate& c = view.candidate;
  c.bbox = cv::Rect(seed, 2 * seed, width, height);
  c.crop.create(height, width, CV_8UC3);
  rng.fill(c.crop, cv::RNG::UNIFORM, 0, 256);
  c.mask = cv::Mat::zeros(height, width, CV_8UC1);
  c.mask(cv::Rect(2, 3, width / 2, height / 2)).setTo(255);
  return view;
}

// An RGB-D view with everything a segmented candidate carries.
View RgbdView(const std::string& label, int seed) {
  View view = ImageView(label, seed, 31, 29);
  cv::RNG rng(seed + 1000);
  Candidate& c = view.candidate;
  c.id = seed % 5;
  c.crop_depth.create(c.crop.size(), CV_32FC1);
  rng.fill(c.crop_depth, cv::RNG::UNIFORM, 0.3, 2.5);
  c.crop_depth.at<float>(0, 0) = 0;  // Unknown depth.
  c.camera.width = 640;
  c.camera.height = 480;
  c.camera.fx = 525.123456789;
  c.camera.fy = 524.987654321;
  c.camera.cx = 319.5;
  c.camera.cy = 239.25;
  c.camera.distortion = {0.01, -0.002, 1e-4, 0, 1.0 / 3.0};
  for (int i = 0; i < 100 + seed; ++i) {
    c.points.emplace_back(rng.uniform(-1.f, 1.f), rng.uniform(-1.f, 1.f),
                          rng.uniform(0.3f, 2.f));
    c.point_colors.emplace_back(rng.uniform(0, 256), rng.uniform(0, 256),
                                rng.uniform(0, 256));
  }
  ComputeCentroidAndExtent(c);
  c.centroid_world = Eigen::Vector3d(0.1, 0.2, 1.0 / 7.0);
  return view;
}

bool SameMat(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty()) return a.empty() && b.empty();
  if (a.size() != b.size() || a.type() != b.type()) return false;
  // memcmp row by row: bit-exact, also for floats.
  for (int r = 0; r < a.rows; ++r)
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0)
      return false;
  return true;
}

void ExpectSameView(const View& a, const View& b) {
  EXPECT_EQ(a.label, b.label);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.view_name, b.view_name);
  const Candidate& x = a.candidate;
  const Candidate& y = b.candidate;
  EXPECT_EQ(x.id, y.id);
  EXPECT_EQ(x.bbox, y.bbox);
  EXPECT_TRUE(SameMat(x.crop, y.crop));
  EXPECT_TRUE(SameMat(x.mask, y.mask));
  EXPECT_TRUE(SameMat(x.crop_depth, y.crop_depth));
  EXPECT_EQ(x.camera, y.camera);
  EXPECT_EQ(x.points, y.points);
  EXPECT_EQ(x.point_colors, y.point_colors);
  EXPECT_EQ(x.centroid, y.centroid);
  EXPECT_EQ(x.centroid_world, y.centroid_world);
  EXPECT_EQ(x.extent, y.extent);
  EXPECT_EQ(x.extent_axes.has_value(), y.extent_axes.has_value());
  if (x.extent_axes && y.extent_axes) {
    EXPECT_EQ(*x.extent_axes, *y.extent_axes);
  }
}

void ExpectSameViews(const std::vector<View>& a, const std::vector<View>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("view " + std::to_string(i));
    ExpectSameView(a[i], b[i]);
  }
}

// Runs `sql` on the SQLite file `path` directly, as another program would.
void ExecSql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  const int status = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  const std::string message = error ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  ASSERT_EQ(status, SQLITE_OK) << message;
}

TEST(Gallery, CreatesAnEmptyGallery) {
  const std::string path = NewGalleryPath("create");
  {
    Gallery gallery = Gallery::Create(path);
    EXPECT_EQ(gallery.path(), path);
    EXPECT_EQ(gallery.Revision(), 0);
    EXPECT_TRUE(gallery.Objects().empty());
    EXPECT_TRUE(gallery.Views().empty());
    EXPECT_FALSE(gallery.Models().has_value());
  }
  Gallery reopened = Gallery::Open(path, Gallery::Mode::kReadOnly);
  EXPECT_EQ(reopened.Revision(), 0);
  // Nothing but the gallery (and SQLite's own WAL files) is left beside it.
  for (const auto& entry : fs::directory_iterator(fs::path(path).parent_path()))
    EXPECT_EQ(entry.path().string().rfind(path, 0), 0u) << entry.path();
}

TEST(Gallery, RestoresViewsExactly) {
  const std::string path = NewGalleryPath("round_trip");
  const std::vector<View> views = {ImageView("red_mug", 1),
                                   RgbdView("red_mug", 2),
                                   RgbdView("blue.box-2", 3)};
  std::vector<int64_t> ids;
  {
    Gallery gallery = Gallery::Create(path);
    ids = gallery.AddViews(views, "cli", "kitchen/mug");
    ASSERT_EQ(ids.size(), 3u);
    EXPECT_LT(ids[0], ids[1]);
    EXPECT_LT(ids[1], ids[2]);
  }
  Gallery gallery = Gallery::Open(path, Gallery::Mode::kReadOnly);
  ExpectSameViews(gallery.Views(), views);
  ExpectSameViews(gallery.Views("red_mug"), {views[0], views[1]});
  ExpectSameViews(gallery.Views("blue.box-2"), {views[2]});
  EXPECT_TRUE(gallery.Views()[0].candidate.crop_depth.empty());
  EXPECT_TRUE(gallery.Views()[0].candidate.points.empty());

  const std::vector<GalleryObject> objects = gallery.Objects();
  ASSERT_EQ(objects.size(), 2u);
  EXPECT_EQ(objects[0].name, "blue.box-2");
  EXPECT_EQ(objects[0].num_views, 1);
  EXPECT_EQ(objects[1].name, "red_mug");
  EXPECT_EQ(objects[1].num_views, 2);
  EXPECT_EQ(objects[1].category, "kitchen/mug");
  EXPECT_TRUE(gallery.HasObject("red_mug"));
  EXPECT_FALSE(gallery.HasObject("red"));

  const std::vector<GalleryViewInfo> infos = gallery.ViewInfos();
  ASSERT_EQ(infos.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(infos[i].id, ids[i]);
    EXPECT_EQ(infos[i].object, views[i].label);
    EXPECT_EQ(infos[i].labelled_by, "cli");
    EXPECT_EQ(infos[i].added_at.size(), 20u) << infos[i].added_at;
    EXPECT_EQ(infos[i].width, views[i].candidate.crop.cols);
    EXPECT_EQ(infos[i].has_depth, views[i].candidate.HasDepth());
    EXPECT_EQ(infos[i].num_points, int64_t(views[i].candidate.points.size()));
  }
  EXPECT_NE(ErrorOf([&] { gallery.Views("nothing"); }).find("red_mug"),
            std::string::npos);
}

TEST(Gallery, KeepsAViewWithoutMaskAndAnRoiCrop) {
  const std::string path = NewGalleryPath("roi");
  View view = ImageView("a", 4, 40, 30);
  // A crop that is a window into a larger image (not continuous).
  const cv::Mat whole = view.candidate.crop.clone();
  view.candidate.crop = whole(cv::Rect(5, 5, 20, 10));
  view.candidate.mask = cv::Mat();
  Gallery gallery = Gallery::Create(path);
  gallery.AddViews({view}, "cli");
  ExpectSameViews(gallery.Views(), {view});
}

TEST(Gallery, EveryChangeOfObjectsOrViewsBumpsTheRevisionOnce) {
  Gallery gallery = Gallery::Create(NewGalleryPath("revisions"));
  gallery.AddViews({ImageView("a", 1), ImageView("b", 2), ImageView("a", 3)},
                   "cli");
  EXPECT_EQ(gallery.Revision(), 1);
  gallery.AddViews({ImageView("a", 4)}, "interactive");
  EXPECT_EQ(gallery.Revision(), 2);
  EXPECT_EQ(gallery.Objects()[0].num_views, 3);
  gallery.AddViews({}, "cli");
  EXPECT_EQ(gallery.Revision(), 2);
  gallery.SaveModels({{{"fusion", {1, 2, 3}}}, 2});
  EXPECT_EQ(gallery.Revision(), 2);
  gallery.Rename("a", "c");
  EXPECT_EQ(gallery.Revision(), 3);
  gallery.Remove("b");
  EXPECT_EQ(gallery.Revision(), 4);
}

TEST(Gallery, RenamesAndRemovesObjectsWithTheirViews) {
  Gallery gallery = Gallery::Create(NewGalleryPath("rename"));
  const std::vector<View> views = {ImageView("a", 1), RgbdView("b", 2),
                                   ImageView("a", 3)};
  gallery.AddViews(views, "cli", "toy");
  gallery.Rename("a", "z");
  EXPECT_FALSE(gallery.HasObject("a"));
  ASSERT_TRUE(gallery.HasObject("z"));
  std::vector<View> renamed = {views[0], views[2]};
  for (View& view : renamed) view.label = "z";
  ExpectSameViews(gallery.Views("z"), renamed);
  EXPECT_EQ(gallery.Objects().back().category, "toy");

  const int64_t revision = gallery.Revision();
  EXPECT_NE(ErrorOf([&] {
              gallery.Rename("nothing", "y");
            }).find("no object named 'nothing' (known: b, z)"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { gallery.Rename("z", "b"); }).find("'b' exists"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              gallery.Rename("z", "bad name");
            }).find("invalid object name"),
            std::string::npos);
  EXPECT_EQ(gallery.Revision(), revision);

  gallery.Remove("z");
  EXPECT_FALSE(gallery.HasObject("z"));
  ExpectSameViews(gallery.Views(), {views[1]});
  EXPECT_NE(ErrorOf([&] { gallery.Remove("z"); }).find("no object named 'z'"),
            std::string::npos);
  EXPECT_EQ(gallery.Revision(), revision + 1);
  // A new object of the removed name starts without the old views.
  gallery.AddViews({ImageView("z", 9)}, "cli");
  EXPECT_EQ(gallery.Views("z").size(), 1u);
}

TEST(Gallery, AddingToAnObjectChecksItsCategory) {
  Gallery gallery = Gallery::Create(NewGalleryPath("category"));
  gallery.AddViews({ImageView("a", 1)}, "cli");
  gallery.AddViews({ImageView("a", 2)}, "cli", "cup");
  EXPECT_EQ(gallery.Objects()[0].category, "cup");
  gallery.AddViews({ImageView("a", 3)}, "cli");
  EXPECT_EQ(gallery.Objects()[0].category, "cup");
  EXPECT_NE(ErrorOf([&] {
              gallery.AddViews({ImageView("a", 4)}, "cli", "box");
            }).find("has category 'cup', not 'box'"),
            std::string::npos);
  EXPECT_EQ(gallery.Views("a").size(), 3u);
  EXPECT_EQ(gallery.Revision(), 3);
}

TEST(Gallery, StoresModelsWithTheirRevision) {
  const std::string path = NewGalleryPath("models");
  {
    Gallery gallery = Gallery::Create(path);
    gallery.AddViews({ImageView("a", 1)}, "cli");
    StoredModels models;
    models.revision = gallery.Revision();
    models.parts["hs_histogram"] = {1, 2, 3, 255, 0};
    models.parts["sift_match:k=3"] = std::vector<uint8_t>(100000, 7);
    models.parts["empty"] = {};
    gallery.SaveModels(models);
  }
  Gallery gallery = Gallery::Open(path, Gallery::Mode::kReadWrite);
  std::optional<StoredModels> models = gallery.Models();
  ASSERT_TRUE(models.has_value());
  EXPECT_EQ(models->revision, 1);
  EXPECT_EQ(models->revision, gallery.Revision());
  ASSERT_EQ(models->parts.size(), 3u);
  EXPECT_EQ(models->parts["hs_histogram"],
            (std::vector<uint8_t>{1, 2, 3, 255, 0}));
  EXPECT_EQ(models->parts["sift_match:k=3"], std::vector<uint8_t>(100000, 7));
  EXPECT_TRUE(models->parts["empty"].empty());

  // A change of views makes them stale: their revision stays behind.
  gallery.AddViews({ImageView("b", 2)}, "cli");
  EXPECT_EQ(gallery.Models()->revision, 1);
  EXPECT_EQ(gallery.Revision(), 2);

  // Saving replaces every part.
  gallery.SaveModels({{{"fusion", {9}}}, 2});
  models = gallery.Models();
  ASSERT_EQ(models->parts.size(), 1u);
  EXPECT_EQ(models->parts.at("fusion"), std::vector<uint8_t>{9});
  EXPECT_EQ(models->revision, 2);

  EXPECT_NE(ErrorOf([&] {
              gallery.SaveModels({{{"x", {1}}}, 3});
            }).find("revision 3, but the gallery is at 2"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              gallery.SaveModels({{{"../x", {1}}}, 2});
            }).find("invalid model part name"),
            std::string::npos);
  EXPECT_EQ(gallery.Models()->parts.size(), 1u);

  gallery.SaveModels({{}, 2});
  EXPECT_FALSE(gallery.Models().has_value());
}

TEST(Gallery, ExportThenImportGivesAnIdenticalGallery) {
  const std::string dir = FreshTestDir("export");
  const std::string path = dir + "/a.db";
  Gallery gallery = Gallery::Create(path);
  gallery.AddViews({ImageView("mug", 1), RgbdView("mug", 2)}, "cli", "cup");
  View no_colors = RgbdView("box", 3);
  no_colors.candidate.point_colors.clear();
  no_colors.candidate.mask = cv::Mat();
  no_colors.view_name = "";  // labels.csv falls back to the view id.
  gallery.AddViews({no_colors, ImageView("ball", 4)}, "labels-file");
  gallery.Remove("ball");  // A gap in the view ids.
  gallery.AddViews({RgbdView("ball", 5)}, "interactive");
  gallery.SaveModels({{{"fusion", {1, 2, 3}}, {"hs_histogram", {4, 5}}},
                      gallery.Revision() - 1});

  gallery.Export(dir + "/folder");
  EXPECT_TRUE(fs::exists(dir + "/folder/gallery.json"));
  EXPECT_TRUE(fs::exists(dir + "/folder/models/fusion.bin"));
  Gallery copy = Gallery::Import(dir + "/folder", dir + "/b.db");

  EXPECT_EQ(copy.Revision(), gallery.Revision());
  ExpectSameViews(copy.Views(), gallery.Views());
  const std::vector<GalleryObject> a = gallery.Objects(), b = copy.Objects();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].category, b[i].category);
    EXPECT_EQ(a[i].num_views, b[i].num_views);
  }
  const std::vector<GalleryViewInfo> x = gallery.ViewInfos(),
                                     y = copy.ViewInfos();
  ASSERT_EQ(x.size(), y.size());
  for (size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(x[i].id, y[i].id);
    EXPECT_EQ(x[i].labelled_by, y[i].labelled_by);
    EXPECT_EQ(x[i].added_at, y[i].added_at);
  }
  ASSERT_TRUE(copy.Models().has_value());
  EXPECT_EQ(copy.Models()->revision, gallery.Models()->revision);
  EXPECT_EQ(copy.Models()->parts, gallery.Models()->parts);

  // labels.csv makes the folder a data set the other commands read.
  const Dataset dataset = ReadDataset(dir + "/folder");
  EXPECT_EQ(dataset.entries.size(), x.size());
  EXPECT_EQ(dataset.Labels().size(), 3);

  // An import never replaces a file and never leaves one behind on error.
  EXPECT_NE(ErrorOf([&] {
              Gallery::Import(dir + "/folder", path);
            }).find("already exists"),
            std::string::npos);
  fs::remove(dir + "/folder/views/mug__1.png");
  EXPECT_NE(ErrorOf([&] {
              Gallery::Import(dir + "/folder", dir + "/c.db");
            }).find("mug__1.png"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir + "/c.db"));
  EXPECT_NE(ErrorOf([&] {
              gallery.Export(dir + "/folder");
            }).find("must be new or empty"),
            std::string::npos);
}

TEST(Gallery, ExportOfAnEmptyGalleryImports) {
  const std::string dir = FreshTestDir("export_empty");
  Gallery gallery = Gallery::Create(dir + "/a.db");
  gallery.Export(dir + "/folder");
  Gallery copy = Gallery::Import(dir + "/folder", dir + "/b.db");
  EXPECT_EQ(copy.Revision(), 0);
  EXPECT_TRUE(copy.Objects().empty());
  EXPECT_FALSE(copy.Models().has_value());
}

TEST(Gallery, RefusesToCreateOverAFile) {
  const std::string path = NewGalleryPath("create_twice");
  Gallery::Create(path);
  EXPECT_NE(ErrorOf([&] { Gallery::Create(path); }).find("already exists"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { Gallery::Create(path + "/x/y.db"); }).find("folder"),
            std::string::npos);
}

TEST(Gallery, OpeningAMissingFileNeverCreatesIt) {
  const std::string path = NewGalleryPath("missing");
  for (const Gallery::Mode mode :
       {Gallery::Mode::kReadOnly, Gallery::Mode::kReadWrite}) {
    const std::string error = ErrorOf([&] { Gallery::Open(path, mode); });
    EXPECT_NE(error.find(path + ": no such gallery"), std::string::npos)
        << error;
    EXPECT_FALSE(fs::exists(path));
  }
}

TEST(Gallery, LeavesAFileThatIsNotAGalleryUnchanged) {
  const std::string dir = FreshTestDir("not_a_gallery");
  std::string random(5000, '\0');
  std::mt19937 rng(3);
  for (char& c : random) c = static_cast<char>(rng());
  const std::string other_db = dir + "/other.db";
  ExecSql(other_db,
          "PRAGMA journal_mode = WAL; CREATE TABLE t(x); INSERT INTO t "
          "VALUES (1);");
  const std::vector<std::string> files = {
      test::WriteTestFile("not_a_gallery/text.db", "hello, not a gallery\n"),
      test::WriteTestFile("not_a_gallery/empty.db", ""),
      test::WriteTestFile("not_a_gallery/random.db", random),
      test::WriteTestFile("not_a_gallery/header.db",
                          std::string("SQLite format 3\0", 16) + random),
      other_db};
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const std::string before = FileBytes(file);
    for (const Gallery::Mode mode :
         {Gallery::Mode::kReadOnly, Gallery::Mode::kReadWrite}) {
      const std::string error = ErrorOf([&] { Gallery::Open(file, mode); });
      EXPECT_NE(error.find(file + ": not an objrec gallery"), std::string::npos)
          << error;
    }
    EXPECT_EQ(FileBytes(file), before);
  }
  EXPECT_NE(ErrorOf([&] {
              Gallery::Open(dir, Gallery::Mode::kReadOnly);
            }).find("not a regular file"),
            std::string::npos);
}

TEST(Gallery, RefusesAnotherSchemaVersion) {
  const std::string path = NewGalleryPath("schema");
  Gallery::Create(path).AddViews({ImageView("a", 1)}, "cli");
  ExecSql(path, "PRAGMA user_version = 2");
  const std::string before = FileBytes(path);
  for (const Gallery::Mode mode :
       {Gallery::Mode::kReadOnly, Gallery::Mode::kReadWrite}) {
    const std::string error = ErrorOf([&] { Gallery::Open(path, mode); });
    EXPECT_NE(error.find(path + ": gallery schema 2, this objrec reads 1"),
              std::string::npos)
        << error;
  }
  EXPECT_EQ(FileBytes(path), before);
  ExecSql(path, "PRAGMA user_version = 0");
  EXPECT_NE(ErrorOf([&] {
              Gallery::Open(path, Gallery::Mode::kReadOnly);
            }).find("gallery schema 0, this objrec reads 1"),
            std::string::npos);
}

TEST(Gallery, RefusesInvalidViewsWritingNothing) {
  Gallery gallery = Gallery::Create(NewGalleryPath("invalid"));
  gallery.AddViews({ImageView("a", 1)}, "cli");
  const View good = ImageView("b", 2);
  View empty_crop = good;
  empty_crop.candidate.crop = cv::Mat();
  View small_mask = good;
  small_mask.candidate.mask = cv::Mat::zeros(3, 3, CV_8UC1);
  View grey_crop = good;
  grey_crop.candidate.crop = cv::Mat::zeros(17, 23, CV_8UC1);
  View small_depth = good;
  small_depth.candidate.crop_depth = cv::Mat::zeros(3, 3, CV_32FC1);
  View colours = RgbdView("b", 3);
  colours.candidate.point_colors.pop_back();
  const std::vector<std::pair<View, std::string>> cases = {
      {empty_crop, "empty crop"},
      {small_mask, "mask is not a CV_8UC1 image of the crop's size 23x17"},
      {grey_crop, "not a BGR image"},
      {small_depth, "depth is not a CV_32FC1 image"},
      {colours, "point colours for"}};
  for (const auto& test_case : cases) {
    const View& bad = test_case.first;
    const std::string& message = test_case.second;
    const std::string error = ErrorOf([&] {
      gallery.AddViews({good, bad}, "cli");
    });
    EXPECT_NE(error.find(gallery.path() + ": view 2 of 'b'"), std::string::npos)
        << error;
    EXPECT_NE(error.find(message), std::string::npos) << error;
  }
  for (const std::string& name : std::vector<std::string>{
           "", "a b", "a/b", "über", std::string(65, 'x')}) {
    View bad = good;
    bad.label = name;
    EXPECT_NE(ErrorOf([&] {
                gallery.AddViews({good, bad}, "cli");
              }).find("invalid object name"),
              std::string::npos)
        << name;
  }
  EXPECT_NE(ErrorOf([&] { gallery.AddViews({good}, ""); }).find("labelled_by"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              gallery.AddViews({good}, "cli", "a b");
            }).find("invalid category"),
            std::string::npos);
  gallery.AddViews({ImageView(std::string(64, 'x'), 5)}, "cli");
  EXPECT_EQ(gallery.Revision(), 2);
  EXPECT_FALSE(gallery.HasObject("b"));
  EXPECT_EQ(gallery.Views().size(), 2u);
}

TEST(Gallery, ReadOnlyGalleryRefusesChanges) {
  const std::string path = NewGalleryPath("read_only");
  Gallery::Create(path).AddViews({ImageView("a", 1)}, "cli");
  const std::string before = FileBytes(path);
  Gallery gallery = Gallery::Open(path, Gallery::Mode::kReadOnly);
  EXPECT_NE(ErrorOf([&] {
              gallery.AddViews({ImageView("a", 2)}, "cli");
            }).find("read-only"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { gallery.Rename("a", "b"); }).find("read-only"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { gallery.Remove("a"); }).find("read-only"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              gallery.SaveModels({{{"x", {1}}}, 1});
            }).find("read-only"),
            std::string::npos);
  EXPECT_EQ(gallery.Views().size(), 1u);
  EXPECT_EQ(FileBytes(path), before);
}

// Whether this process can create a file in `dir` (root can, whatever the
// folder's mode says).
bool CanCreateFileIn(const std::string& dir) {
  const std::string probe = dir + "/.write_probe";
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) return false;
  ::close(fd);
  ::unlink(probe.c_str());
  return true;
}

std::vector<std::string> FolderListing(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir))
    names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Opens the gallery `path` (2 views of "a" and "b", models at revision 1)
// read-only in its folder that cannot be written, reads everything, checks
// that no file appeared, then calls `change` (another process with write
// access changes the gallery) and expects the open gallery to refuse to
// read on. Returns "" when all is well, else what went wrong (plain text:
// it may run in a child process, where gtest's checks would be lost).
std::string CheckGalleryInAReadOnlyFolder(const std::string& path,
                                          const std::vector<View>& views,
                                          const std::function<void()>& change) {
  const std::string dir = fs::path(path).parent_path().string();
  try {
    Gallery gallery = Gallery::Open(path, Gallery::Mode::kReadOnly);
    if (gallery.Revision() != 1)
      return "revision " + std::to_string(gallery.Revision());
    if (gallery.Objects().size() != 2) return "objects differ";
    const std::vector<View> read = gallery.Views();
    if (read.size() != views.size()) return "number of views differs";
    for (size_t i = 0; i < read.size(); ++i)
      if (read[i].label != views[i].label ||
          !SameMat(read[i].candidate.crop, views[i].candidate.crop))
        return "view " + std::to_string(i) + " differs";
    const std::optional<StoredModels> models = gallery.Models();
    if (!models || models->revision != 1 ||
        models->parts.at("fusion") != std::vector<uint8_t>{1, 2, 3})
      return "models differ";
    if (FolderListing(dir) != std::vector<std::string>{"gallery.db"})
      return "files appeared beside the gallery";
    if (!gallery.HasObject("a")) return "object a missing";
    change();
    const std::string error = ErrorOf([&] { gallery.Objects(); });
    if (error.find("changed while open read-only") == std::string::npos)
      return "after a change: " + error;
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Gallery, ReadsAGalleryInAFolderNobodyMayWrite) {
  const std::string path = NewGalleryPath("read_only_folder");
  const std::string dir = fs::path(path).parent_path().string();
  const std::vector<View> views = {ImageView("a", 1), ImageView("b", 2)};
  {
    Gallery gallery = Gallery::Create(path);
    gallery.AddViews(views, "cli");
    gallery.SaveModels({{{"fusion", {1, 2, 3}}}, 1});
  }  // Closing checkpoints: gallery.db alone is left.
  ASSERT_EQ(FolderListing(dir), std::vector<std::string>{"gallery.db"});
  const std::string before = FileBytes(path);
  // Another process with write access adds a view.
  const auto add_view = [&] {
    Gallery::Open(path, Gallery::Mode::kReadWrite)
        .AddViews({ImageView("a", 3)}, "cli");
  };
  ASSERT_EQ(::chmod(path.c_str(), 0444), 0);
  ASSERT_EQ(::chmod(dir.c_str(), 0555), 0);
  std::string result;
  if (!CanCreateFileIn(dir)) {
    result = CheckGalleryInAReadOnlyFolder(path, views, [&] {
      EXPECT_EQ(FileBytes(path), before);
      ::chmod(dir.c_str(), 0755);
      ::chmod(path.c_str(), 0644);
      add_view();
      ::chmod(path.c_str(), 0444);
      ::chmod(dir.c_str(), 0555);
    });
  } else {
    // Root: chmod does not stop it. Read as user nobody in a child process;
    // this process (root) is the writer.
    int to_parent[2], to_child[2];
    ASSERT_EQ(::pipe(to_parent), 0);
    ASSERT_EQ(::pipe(to_child), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(to_parent[0]);
      ::close(to_child[1]);
      if (::setgid(65534) != 0 || ::setuid(65534) != 0 ||
          ::access(path.c_str(), R_OK) != 0)
        ::_exit(77);
      std::string outcome = "the folder is writable for user nobody";
      if (!CanCreateFileIn(dir))
        outcome = CheckGalleryInAReadOnlyFolder(path, views, [&] {
          // Ask the parent to change the gallery; its EOF says it did.
          char c = 'c';
          ssize_t ignored = ::write(to_parent[1], &c, 1);
          ignored = ::read(to_child[0], &c, 1);
          (void)ignored;
        });
      outcome = "=" + outcome;
      const ssize_t written =
          ::write(to_parent[1], outcome.data(), outcome.size());
      ::_exit(written == static_cast<ssize_t>(outcome.size()) ? 0 : 1);
    }
    ::close(to_parent[1]);
    ::close(to_child[0]);
    std::string received;
    char buffer[512];
    ssize_t n;
    while ((n = ::read(to_parent[0], buffer, sizeof buffer)) > 0) {
      received.append(buffer, n);
      if (received == "c") {
        EXPECT_EQ(FileBytes(path), before);
        add_view();
        received.clear();
        ::close(to_child[1]);  // EOF: the change is done.
      }
    }
    ::close(to_parent[0]);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ::chmod(dir.c_str(), 0755);
    ::chmod(path.c_str(), 0644);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 77)
      GTEST_SKIP() << "running as root, and user nobody cannot be switched "
                      "to or cannot read "
                   << path << ": chmod cannot make the folder read-only";
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
        << "child status " << status;
    ASSERT_FALSE(received.empty());
    result = received.substr(1);
  }
  ::chmod(dir.c_str(), 0755);
  ::chmod(path.c_str(), 0644);
  EXPECT_EQ(result, "");
  // The writer's view is there for the next reader.
  EXPECT_EQ(Gallery::Open(path, Gallery::Mode::kReadOnly).Views().size(), 3u);
}

TEST(Gallery, ReportsACorruptViewInsteadOfCrashing) {
  const std::string path = NewGalleryPath("corrupt");
  Gallery::Create(path).AddViews({RgbdView("a", 1)}, "cli");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"UPDATE views SET depth_f32 = substr(depth_f32, 1, 10)", "depth"},
      {"UPDATE views SET points_f32 = zeroblob(7)", "points"},
      {"UPDATE views SET width = width + 1", "crop is"},
      {"UPDATE views SET crop_png = zeroblob(100)", "crop"},
      {"UPDATE views SET height = -3", "crop size"},
      {"UPDATE views SET num_points = 1 << 40", "point count"},
      {"UPDATE views SET extent_axes = zeroblob(8)", "extent_axes"}};
  for (const auto& [sql, what] : cases) {
    SCOPED_TRACE(sql);
    const std::string copy = NewGalleryPath("corrupt_copy");
    fs::copy_file(path, copy);
    ExecSql(copy, sql);
    Gallery gallery = Gallery::Open(copy, Gallery::Mode::kReadOnly);
    const std::string error = ErrorOf([&] { gallery.Views(); });
    EXPECT_NE(error.find(copy + ": corrupt gallery: view 1"), std::string::npos)
        << error;
    EXPECT_NE(error.find(what), std::string::npos) << error;
  }
}

// A damaged file (truncated, or overwritten in the middle) gives an error
// naming the gallery, not a crash or wrong views.
TEST(Gallery, ReportsADamagedFile) {
  const std::string path = NewGalleryPath("damaged");
  std::vector<View> views;
  for (int i = 0; i < 20; ++i) views.push_back(RgbdView("a", i));
  Gallery::Create(path).AddViews(views, "cli");
  const std::string bytes = FileBytes(path);
  ASSERT_GT(bytes.size(), 100000u);
  const std::string truncated = NewGalleryPath("damaged_truncated");
  std::ofstream(truncated, std::ios::binary)
      << bytes.substr(0, bytes.size() / 2);
  std::string garbage = bytes;
  for (size_t i = bytes.size() / 3; i < bytes.size() / 3 + 30000; ++i)
    garbage[i] = static_cast<char>(i * 7919);
  const std::string overwritten = NewGalleryPath("damaged_overwritten");
  std::ofstream(overwritten, std::ios::binary) << garbage;
  for (const std::string& file : {truncated, overwritten}) {
    SCOPED_TRACE(file);
    const std::string error = ErrorOf([&] {
      Gallery gallery = Gallery::Open(file, Gallery::Mode::kReadOnly);
      const std::vector<View> read = gallery.Views();
      // Should SQLite not notice, the views must still be the right ones.
      ASSERT_EQ(read.size(), views.size());
      for (size_t i = 0; i < views.size(); ++i)
        ExpectSameView(read[i], views[i]);
      throw Error("(read intact)");
    });
    EXPECT_EQ(error.rfind(file + ": ", 0), 0u) << error;
    EXPECT_TRUE(error.find("corrupt") != std::string::npos ||
                error.find("damaged") != std::string::npos)
        << error;
  }
}

// A reader on its own Gallery object reads while a writer adds views one
// batch at a time: every read sees whole batches, in order, restored
// exactly, and revisions never go back.
TEST(Gallery, ReaderSeesWholeBatchesWhileAWriterAdds) {
  const std::string path = NewGalleryPath("concurrent");
  constexpr int kBatches = 30;
  constexpr int kBatchSize = 3;
  std::vector<View> expected;
  for (int i = 0; i < kBatches * kBatchSize; ++i) {
    std::string label = "o";
    label += std::to_string(i / kBatchSize);
    expected.push_back(ImageView(label, i));
  }
  Gallery writer = Gallery::Create(path);

  std::atomic<bool> done{false};
  std::string reader_error;
  int reads = 0;
  std::thread reader([&] {
    try {
      Gallery gallery = Gallery::Open(path, Gallery::Mode::kReadOnly);
      int64_t last_revision = 0;
      while (!done.load()) {
        const int64_t revision = gallery.Revision();
        if (revision < last_revision) throw Error("revision went back");
        last_revision = revision;
        const std::vector<View> views = gallery.Views();
        if (views.size() % kBatchSize != 0) throw Error("half a batch");
        if (int64_t(views.size()) < revision * kBatchSize)
          throw Error("fewer views than the revision says");
        for (size_t i = 0; i < views.size(); ++i)
          if (!SameMat(views[i].candidate.crop, expected[i].candidate.crop) ||
              views[i].label != expected[i].label)
            throw Error("view " + std::to_string(i) + " differs");
        ++reads;
      }
    } catch (const std::exception& e) {
      reader_error = e.what();
    }
  });
  for (int b = 0; b < kBatches; ++b)
    writer.AddViews(std::vector<View>(expected.begin() + b * kBatchSize,
                                      expected.begin() + (b + 1) * kBatchSize),
                    "cli");
  done = true;
  reader.join();
  EXPECT_EQ(reader_error, "");
  EXPECT_EQ(writer.Revision(), kBatches);
  ExpectSameViews(Gallery::Open(path, Gallery::Mode::kReadOnly).Views(),
                  expected);
  std::printf("the reader read the gallery %d times\n", reads);
}

}  // namespace
}  // namespace objrec
