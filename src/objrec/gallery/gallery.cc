#include "objrec/gallery/gallery.h"

#include <SQLiteCpp/SQLiteCpp.h>
#include <fcntl.h>
#include <sqlite3.h>
#include <stdio.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <set>

#include "objrec/core/error.h"
#include "objrec/io/dataset.h"
#include "objrec/io/image_io.h"
#include "objrec/io/limits.h"
#include "objrec/io/output.h"
#include "objrec/io/pcd.h"
#include "objrec/io/text_file.h"

namespace objrec {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// PRAGMA application_id of every objrec gallery: "OBJR" in ASCII. Together
// with PRAGMA user_version (the schema) it tells a gallery from any other
// SQLite file.
constexpr int32_t kApplicationId = 0x4F424A52;
// How long a writer waits for another writer's lock before giving up.
constexpr int kBusyTimeoutMs = 5000;
// gallery.json of an exported folder names this format.
constexpr const char* kExportFormat = "objrec-gallery-export";

// Schema version 1 (docs/gallery.md). Geometry blobs are float64 arrays in
// the machine's (little-endian) byte order; NULL means absent.
constexpr const char* kSchemaSql = R"sql(
CREATE TABLE meta(
  key TEXT PRIMARY KEY,
  value INTEGER NOT NULL);
CREATE TABLE objects(
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  category TEXT NOT NULL DEFAULT '');
CREATE TABLE views(
  id INTEGER PRIMARY KEY,
  object_id INTEGER NOT NULL REFERENCES objects(id) ON DELETE CASCADE,
  view_name TEXT NOT NULL,
  source TEXT NOT NULL,
  labelled_by TEXT NOT NULL,
  added_at TEXT NOT NULL,
  candidate_id INTEGER NOT NULL,
  bbox_x INTEGER NOT NULL, bbox_y INTEGER NOT NULL,
  bbox_width INTEGER NOT NULL, bbox_height INTEGER NOT NULL,
  width INTEGER NOT NULL, height INTEGER NOT NULL,
  crop_png BLOB NOT NULL,
  mask_png BLOB,
  depth_f32 BLOB,
  camera_width INTEGER NOT NULL, camera_height INTEGER NOT NULL,
  camera_fx REAL NOT NULL, camera_fy REAL NOT NULL,
  camera_cx REAL NOT NULL, camera_cy REAL NOT NULL,
  camera_distortion BLOB,
  num_points INTEGER NOT NULL,
  points_f32 BLOB,
  point_colors_bgr BLOB,
  centroid BLOB,
  centroid_world BLOB,
  extent BLOB,
  extent_axes BLOB);
CREATE INDEX views_by_object ON views(object_id, id);
CREATE TABLE models(
  part TEXT PRIMARY KEY,
  data BLOB NOT NULL);
INSERT INTO meta(key, value) VALUES ('revision', 0);
)sql";

// The columns every view query selects, in the order RowToView reads them.
constexpr const char* kViewColumns =
    "v.id, o.name, v.view_name, v.source, v.labelled_by, v.added_at, "
    "v.candidate_id, v.bbox_x, v.bbox_y, v.bbox_width, v.bbox_height, "
    "v.width, v.height, v.crop_png, v.mask_png, v.depth_f32, v.camera_width, "
    "v.camera_height, v.camera_fx, v.camera_fy, v.camera_cx, v.camera_cy, "
    "v.camera_distortion, v.num_points, v.points_f32, v.point_colors_bgr, "
    "v.centroid, v.centroid_world, v.extent, v.extent_axes";

// A view with what the gallery stores about it besides the View.
struct StoredView {
  GalleryViewInfo info;
  View view;
  int64_t object_id = 0;
};

std::string NowUtc() {
  const std::time_t now =
      std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

bool AllOf(const std::string& text, const char* extra) {
  for (const char c : text) {
    const bool alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                       (c >= '0' && c <= '9');
    if (!alnum && std::strchr(extra, c) == nullptr) return false;
  }
  return true;
}

bool IsValidCategory(const std::string& category) {
  return category.size() <= 64 && AllOf(category, "_.-/");
}

bool IsValidPartName(const std::string& part) {
  return !part.empty() && part.size() <= 128 && part[0] != '.' &&
         AllOf(part, "_.,:=+-");
}

void CheckObjectName(const std::string& path, const std::string& name) {
  if (!IsValidObjectName(name))
    throw Error(path + ": invalid object name '" + name +
                "' (1 to 64 characters of A-Z a-z 0-9 _ . -)");
}

// Turns SQLite's exceptions into objrec::Error naming the gallery.
[[noreturn]] void ThrowSqliteError(const std::string& path,
                                   const SQLite::Exception& e) {
  switch (e.getErrorCode()) {
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      throw Error(path + ": the gallery is busy (another process held it for " +
                  std::to_string(kBusyTimeoutMs / 1000) + " s): " + e.what());
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      throw Error(path + ": corrupt gallery: " + e.what());
    case SQLITE_FULL:
      throw Error(path + ": cannot write the gallery: disk full");
    case SQLITE_READONLY:
      throw Error(path + ": cannot write the gallery (read-only): " + e.what());
    default:
      throw Error(path + ": gallery error: " + e.what());
  }
}

template <typename F>
auto Guarded(const std::string& path, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const SQLite::Exception& e) {
    ThrowSqliteError(path, e);
  }
}

// Blob helpers. An empty array is stored as NULL (sqlite3_bind_blob binds
// NULL for a null pointer anyway).
void BindBytes(SQLite::Statement& statement, int index, const void* data,
               size_t bytes) {
  if (bytes == 0) {
    statement.bind(index);
  } else {
    statement.bind(index, data, static_cast<int>(bytes));
  }
}

template <typename T>
void BindArray(SQLite::Statement& statement, int index,
               const std::vector<T>& values) {
  BindBytes(statement, index, values.data(), values.size() * sizeof(T));
}

void BindOptional(SQLite::Statement& statement, int index, const double* values,
                  int n, bool present) {
  if (present) {
    statement.bind(index, values, n * static_cast<int>(sizeof(double)));
  } else {
    statement.bind(index);
  }
}

// Reads the columns of one view row and checks every blob against the
// dimensions the row declares.
class RowReader {
 public:
  RowReader(const std::string& path, SQLite::Statement& statement)
      : path_(path), statement_(statement) {}

  void SetViewId(int64_t id) { where_ = "view " + std::to_string(id); }

  SQLite::Column Column(int index) { return statement_.getColumn(index); }

  [[noreturn]] void Corrupt(const std::string& what) const {
    throw Error(path_ + ": corrupt gallery: " + where_ + ": " + what);
  }

  // The bytes of a blob column, checked to hold exactly `bytes` bytes.
  const uint8_t* Blob(int index, int64_t bytes, const char* what) {
    const SQLite::Column column = statement_.getColumn(index);
    const int64_t have = column.isNull() ? 0 : column.getBytes();
    if (have != bytes)
      Corrupt(std::string(what) + " holds " + std::to_string(have) +
              " bytes instead of " + std::to_string(bytes));
    return static_cast<const uint8_t*>(column.getBlob());
  }

  template <typename Fixed>
  std::optional<Fixed> Optional(int index, const char* what) {
    const SQLite::Column column = statement_.getColumn(index);
    if (column.isNull()) return std::nullopt;
    const uint8_t* data =
        Blob(index, sizeof(double) * Fixed::SizeAtCompileTime, what);
    Fixed value;
    std::memcpy(value.data(), data, sizeof(double) * Fixed::SizeAtCompileTime);
    return value;
  }

  // Decodes a PNG blob of `type` and the size `width` x `height`.
  cv::Mat Png(int index, int type, int width, int height, const char* what) {
    const SQLite::Column column = statement_.getColumn(index);
    if (column.isNull()) return cv::Mat();
    const auto* data = static_cast<const uint8_t*>(column.getBlob());
    const std::vector<uint8_t> bytes(data, data + column.getBytes());
    cv::Size size;
    try {
      size = ReadImageSize(bytes, what);
    } catch (const Error& e) {
      Corrupt(e.what());
    }
    if (size != cv::Size(width, height))
      Corrupt(std::string(what) + " is " + std::to_string(size.width) + "x" +
              std::to_string(size.height) + ", not " + std::to_string(width) +
              "x" + std::to_string(height));
    cv::Mat image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    if (image.empty() || image.type() != type || image.size() != size)
      Corrupt(std::string(what) + " cannot be decoded");
    return image;
  }

 private:
  const std::string& path_;
  SQLite::Statement& statement_;
  std::string where_ = "view";
};

StoredView RowToView(const std::string& path, SQLite::Statement& statement) {
  RowReader row(path, statement);
  StoredView stored;
  GalleryViewInfo& info = stored.info;
  info.id = row.Column(0).getInt64();
  row.SetViewId(info.id);
  info.object = row.Column(1).getString();
  info.view_name = row.Column(2).getString();
  info.source = row.Column(3).getString();
  info.labelled_by = row.Column(4).getString();
  info.added_at = row.Column(5).getString();
  const int64_t width = row.Column(11).getInt64();
  const int64_t height = row.Column(12).getInt64();
  if (width <= 0 || height <= 0 || width * height > limits::kMaxImagePixels)
    row.Corrupt("crop size " + std::to_string(width) + "x" +
                std::to_string(height));
  info.width = static_cast<int>(width);
  info.height = static_cast<int>(height);
  info.has_mask = !row.Column(14).isNull();
  info.has_depth = !row.Column(15).isNull();
  info.num_points = row.Column(23).getInt64();
  if (info.num_points < 0 || info.num_points > limits::kMaxPcdPoints)
    row.Corrupt("point count " + std::to_string(info.num_points));

  View& view = stored.view;
  view.label = info.object;
  view.view_name = info.view_name;
  view.source = info.source;
  Candidate& c = view.candidate;
  c.id = row.Column(6).getInt();
  c.bbox = cv::Rect(row.Column(7).getInt(), row.Column(8).getInt(),
                    row.Column(9).getInt(), row.Column(10).getInt());
  return stored;
}

// Fills the pixels and points of `stored` from its row (RowToView read the
// rest).
void ReadViewData(const std::string& path, SQLite::Statement& statement,
                  StoredView& stored) {
  RowReader row(path, statement);
  row.SetViewId(stored.info.id);
  const int width = stored.info.width;
  const int height = stored.info.height;
  Candidate& c = stored.view.candidate;
  c.crop = row.Png(13, CV_8UC3, width, height, "crop");
  if (c.crop.empty()) row.Corrupt("no crop");
  c.mask = row.Png(14, CV_8UC1, width, height, "mask");
  if (stored.info.has_depth) {
    const int64_t bytes = int64_t{width} * height * int64_t{sizeof(float)};
    const uint8_t* data = row.Blob(15, bytes, "depth");
    c.crop_depth.create(height, width, CV_32FC1);
    std::memcpy(c.crop_depth.data, data, bytes);
  }
  Camera& camera = c.camera;
  camera.width = row.Column(16).getInt();
  camera.height = row.Column(17).getInt();
  camera.fx = row.Column(18).getDouble();
  camera.fy = row.Column(19).getDouble();
  camera.cx = row.Column(20).getDouble();
  camera.cy = row.Column(21).getDouble();
  const SQLite::Column distortion = row.Column(22);
  const int distortion_bytes = distortion.isNull() ? 0 : distortion.getBytes();
  if (distortion_bytes % sizeof(double) != 0 ||
      distortion_bytes > int(8 * sizeof(double)))
    row.Corrupt("camera distortion of " + std::to_string(distortion_bytes) +
                " bytes");
  camera.distortion.resize(distortion_bytes / sizeof(double));
  if (distortion_bytes)
    std::memcpy(camera.distortion.data(), distortion.getBlob(),
                distortion_bytes);

  const int64_t n = stored.info.num_points;
  const uint8_t* points =
      row.Blob(24, n * 3 * int64_t{sizeof(float)}, "points");
  c.points.resize(n);
  for (int64_t i = 0; i < n; ++i)
    std::memcpy(c.points[i].data(), points + i * 3 * sizeof(float),
                3 * sizeof(float));
  const SQLite::Column colors = row.Column(25);
  if (!colors.isNull()) {
    const uint8_t* data = row.Blob(25, n * 3, "point colours");
    c.point_colors.resize(n);
    for (int64_t i = 0; i < n; ++i)
      c.point_colors[i] =
          cv::Vec3b(data[3 * i], data[3 * i + 1], data[3 * i + 2]);
  }
  c.centroid = row.Optional<Eigen::Vector3d>(26, "centroid");
  c.centroid_world = row.Optional<Eigen::Vector3d>(27, "centroid_world");
  c.extent = row.Optional<Eigen::Vector3d>(28, "extent");
  c.extent_axes = row.Optional<Eigen::Matrix3d>(29, "extent_axes");
}

bool AllFinite(const double* values, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(values[i])) return false;
  return true;
}

// Throws objrec::Error naming the gallery and the view (by its position in
// the batch) when AddViews cannot store `view` exactly.
void CheckView(const std::string& path, const View& view, size_t index) {
  const std::string where =
      path + ": view " + std::to_string(index + 1) + " of '" + view.label + "'";
  CheckObjectName(path, view.label);
  const Candidate& c = view.candidate;
  if (c.crop.empty()) throw Error(where + ": empty crop");
  if (c.crop.type() != CV_8UC3)
    throw Error(where + ": the crop is not a BGR image (CV_8UC3)");
  if (int64_t{c.crop.cols} * c.crop.rows > limits::kMaxImagePixels)
    throw Error(where + ": the crop exceeds the limit of " +
                std::to_string(limits::kMaxImagePixels) + " pixels");
  const std::string size =
      std::to_string(c.crop.cols) + "x" + std::to_string(c.crop.rows);
  if (!c.mask.empty() &&
      (c.mask.type() != CV_8UC1 || c.mask.size() != c.crop.size()))
    throw Error(where +
                ": the mask is not a CV_8UC1 image of the crop's size " + size);
  if (!c.crop_depth.empty() &&
      (c.crop_depth.type() != CV_32FC1 || c.crop_depth.size() != c.crop.size()))
    throw Error(where +
                ": the depth is not a CV_32FC1 image of the crop's size " +
                size);
  if (!c.point_colors.empty() && c.point_colors.size() != c.points.size())
    throw Error(where + ": " + std::to_string(c.point_colors.size()) +
                " point colours for " + std::to_string(c.points.size()) +
                " points");
  if (int64_t(c.points.size()) > limits::kMaxPcdPoints)
    throw Error(where + ": more than " + std::to_string(limits::kMaxPcdPoints) +
                " points");
  const Camera& k = c.camera;
  const double intrinsics[4] = {k.fx, k.fy, k.cx, k.cy};
  if (!AllFinite(intrinsics, 4) ||
      !AllFinite(k.distortion.data(), int(k.distortion.size())) ||
      k.distortion.size() > 8)
    throw Error(where +
                ": camera with non-finite values or more than 8 "
                "distortion coefficients");
  for (const auto* v : {&c.centroid, &c.centroid_world, &c.extent})
    if (*v && !AllFinite((*v)->data(), 3))
      throw Error(where + ": non-finite centroid or extent");
  if (c.extent_axes && !AllFinite(c.extent_axes->data(), 9))
    throw Error(where + ": non-finite extent axes");
}

std::vector<uint8_t> EncodePng(const std::string& path, const cv::Mat& image) {
  std::vector<uint8_t> bytes;
  if (!cv::imencode(".png", image, bytes))
    throw Error(path + ": cannot encode a view as PNG");
  return bytes;
}

// Inserts one checked view of object `object_id`; `id` 0 lets SQLite choose.
int64_t InsertView(SQLite::Database& db, const std::string& path,
                   int64_t object_id, const View& view,
                   const std::string& labelled_by, const std::string& added_at,
                   int64_t id = 0) {
  const Candidate& c = view.candidate;
  static const char* kSql =
      "INSERT INTO views(id, object_id, view_name, source, labelled_by, "
      "added_at, candidate_id, bbox_x, bbox_y, bbox_width, bbox_height, "
      "width, height, crop_png, mask_png, depth_f32, camera_width, "
      "camera_height, camera_fx, camera_fy, camera_cx, camera_cy, "
      "camera_distortion, num_points, points_f32, point_colors_bgr, centroid, "
      "centroid_world, extent, extent_axes) VALUES (?, ?, ?, ?, ?, ?, ?, ?, "
      "?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)";
  SQLite::Statement insert(db, kSql);
  if (id > 0) {
    insert.bind(1, id);
  } else {
    insert.bind(1);
  }
  insert.bind(2, object_id);
  insert.bind(3, view.view_name);
  insert.bind(4, view.source);
  insert.bind(5, labelled_by);
  insert.bind(6, added_at);
  insert.bind(7, c.id);
  insert.bind(8, c.bbox.x);
  insert.bind(9, c.bbox.y);
  insert.bind(10, c.bbox.width);
  insert.bind(11, c.bbox.height);
  insert.bind(12, c.crop.cols);
  insert.bind(13, c.crop.rows);
  const std::vector<uint8_t> crop = EncodePng(path, c.crop);
  BindArray(insert, 14, crop);
  std::vector<uint8_t> mask;
  if (!c.mask.empty()) mask = EncodePng(path, c.mask);
  BindArray(insert, 15, mask);
  if (c.crop_depth.empty()) {
    insert.bind(16);
  } else {
    const cv::Mat depth =
        c.crop_depth.isContinuous() ? c.crop_depth : c.crop_depth.clone();
    BindBytes(insert, 16, depth.data, depth.total() * sizeof(float));
  }
  insert.bind(17, c.camera.width);
  insert.bind(18, c.camera.height);
  insert.bind(19, c.camera.fx);
  insert.bind(20, c.camera.fy);
  insert.bind(21, c.camera.cx);
  insert.bind(22, c.camera.cy);
  BindArray(insert, 23, c.camera.distortion);
  insert.bind(24, static_cast<int64_t>(c.points.size()));
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));
  static_assert(sizeof(cv::Vec3b) == 3);
  BindArray(insert, 25, c.points);
  BindArray(insert, 26, c.point_colors);
  BindOptional(insert, 27, c.centroid ? c.centroid->data() : nullptr, 3,
               c.centroid.has_value());
  BindOptional(insert, 28,
               c.centroid_world ? c.centroid_world->data() : nullptr, 3,
               c.centroid_world.has_value());
  BindOptional(insert, 29, c.extent ? c.extent->data() : nullptr, 3,
               c.extent.has_value());
  BindOptional(insert, 30, c.extent_axes ? c.extent_axes->data() : nullptr, 9,
               c.extent_axes.has_value());
  insert.exec();
  return db.getLastInsertRowid();
}

int64_t MetaValue(SQLite::Database& db, const char* key, int64_t fallback) {
  SQLite::Statement query(db, "SELECT value FROM meta WHERE key = ?");
  query.bind(1, key);
  return query.executeStep() ? query.getColumn(0).getInt64() : fallback;
}

void SetMetaValue(SQLite::Database& db, const char* key, int64_t value) {
  SQLite::Statement update(
      db, "INSERT OR REPLACE INTO meta(key, value) VALUES (?, ?)");
  update.bind(1, key);
  update.bind(2, value);
  update.exec();
}

void BumpRevision(SQLite::Database& db) {
  db.exec("UPDATE meta SET value = value + 1 WHERE key = 'revision'");
}

std::vector<GalleryObject> ReadObjects(SQLite::Database& db) {
  SQLite::Statement query(
      db,
      "SELECT o.name, o.category, (SELECT COUNT(*) FROM views v WHERE "
      "v.object_id = o.id) FROM objects o ORDER BY o.name");
  std::vector<GalleryObject> objects;
  while (query.executeStep()) {
    GalleryObject object;
    object.name = query.getColumn(0).getString();
    object.category = query.getColumn(1).getString();
    object.num_views = query.getColumn(2).getInt();
    objects.push_back(std::move(object));
  }
  return objects;
}

// The id of object `name`, or 0 when there is none.
int64_t FindObjectId(SQLite::Database& db, const std::string& name) {
  SQLite::Statement query(db, "SELECT id FROM objects WHERE name = ?");
  query.bind(1, name);
  return query.executeStep() ? query.getColumn(0).getInt64() : 0;
}

// Throws the "unknown object" error, listing the known ones when few.
[[noreturn]] void ThrowUnknownObject(SQLite::Database& db,
                                     const std::string& path,
                                     const std::string& name) {
  const std::vector<GalleryObject> objects = ReadObjects(db);
  std::string message = path + ": no object named '" + name + "'";
  if (objects.empty()) {
    message += " (the gallery is empty)";
  } else if (objects.size() <= 20) {
    message += " (known: ";
    for (size_t i = 0; i < objects.size(); ++i)
      message += (i ? ", " : "") + objects[i].name;
    message += ")";
  } else {
    message += " (" + std::to_string(objects.size()) +
               " objects; see `objrec gallery list`)";
  }
  throw Error(message);
}

// The views of `object` (all when empty), with pixels and points when
// `with_data`.
std::vector<StoredView> ReadViews(SQLite::Database& db, const std::string& path,
                                  const std::string& object, bool with_data) {
  if (!object.empty() && FindObjectId(db, object) == 0)
    ThrowUnknownObject(db, path, object);
  SQLite::Statement query(db, std::string("SELECT ") + kViewColumns +
                                  " FROM views v JOIN objects o ON o.id = "
                                  "v.object_id WHERE ?1 = '' OR o.name = ?1 "
                                  "ORDER BY v.id");
  query.bind(1, object);
  std::vector<StoredView> views;
  while (query.executeStep()) {
    views.push_back(RowToView(path, query));
    if (with_data) ReadViewData(path, query, views.back());
  }
  return views;
}

std::optional<StoredModels> ReadModels(SQLite::Database& db) {
  const int64_t revision = MetaValue(db, "models_revision", -1);
  if (revision < 0) return std::nullopt;
  StoredModels models;
  models.revision = revision;
  SQLite::Statement query(db, "SELECT part, data FROM models ORDER BY part");
  while (query.executeStep()) {
    const SQLite::Column data = query.getColumn(1);
    const auto* bytes = static_cast<const uint8_t*>(data.getBlob());
    models.parts[query.getColumn(0).getString()] =
        std::vector<uint8_t>(bytes, bytes + data.getBytes());
  }
  return models;
}

void WriteModels(SQLite::Database& db, const StoredModels& models) {
  db.exec("DELETE FROM models");
  db.exec("DELETE FROM meta WHERE key = 'models_revision'");
  if (models.parts.empty()) return;
  for (const auto& [part, bytes] : models.parts) {
    SQLite::Statement insert(db,
                             "INSERT INTO models(part, data) VALUES (?, ?)");
    insert.bind(1, part);
    // A zero-length blob, not NULL, for an empty model.
    insert.bind(2, bytes.empty() ? "" : static_cast<const void*>(bytes.data()),
                static_cast<int>(bytes.size()));
    insert.exec();
  }
  SetMetaValue(db, "models_revision", models.revision);
}

void CheckModels(const std::string& path, const StoredModels& models,
                 int64_t revision) {
  for (const auto& [part, bytes] : models.parts) {
    if (!IsValidPartName(part))
      throw Error(path + ": invalid model part name '" + part +
                  "' (1 to 128 characters of A-Z a-z 0-9 _ . , : = + -, not "
                  "starting with '.')");
    if (bytes.size() > size_t{INT32_MAX})
      throw Error(path + ": model part '" + part + "' exceeds 2 GiB");
  }
  if (models.revision < 0 || models.revision > revision)
    throw Error(path + ": models trained on revision " +
                std::to_string(models.revision) + ", but the gallery is at " +
                std::to_string(revision));
}

// A file name beside `path` that no other process uses.
std::string TemporaryPath(const std::string& path, const char* what) {
  static std::atomic<int> counter{0};
  return path + "." + what + "-" + std::to_string(::getpid()) + "-" +
         std::to_string(counter++) + ".tmp";
}

void RemoveDatabaseFiles(const std::string& file) {
  std::error_code ignored;
  for (const char* suffix : {"", "-wal", "-shm", "-journal"})
    fs::remove(file + suffix, ignored);
}

void CheckNewGalleryPath(const std::string& path) {
  std::error_code ec;
  if (path.empty()) throw Error("empty gallery path");
  if (fs::exists(fs::symlink_status(path, ec)))
    throw Error(path +
                ": already exists (a new gallery is never written over "
                "a file)");
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw Error(path + ": no such folder " + parent.string());
}

// Builds a new gallery with `fill` (inside one transaction) in a temporary
// file beside `path`, then links it to `path`, so that `path` appears
// complete or not at all, and never replaces an existing file.
void BuildGallery(const std::string& path,
                  const std::function<void(SQLite::Database&)>& fill) {
  CheckNewGalleryPath(path);
  const std::string temporary = TemporaryPath(path, "creating");
  try {
    Guarded(path, [&] {
      SQLite::Database db(temporary,
                          SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE);
      db.exec("PRAGMA journal_mode = WAL");
      db.exec("PRAGMA foreign_keys = ON");
      SQLite::Transaction transaction(db);
      db.exec("PRAGMA application_id = " + std::to_string(kApplicationId));
      db.exec("PRAGMA user_version = " +
              std::to_string(Gallery::kSchemaVersion));
      db.exec(kSchemaSql);
      fill(db);
      transaction.commit();
    });
    // Closing the last connection checkpointed and removed the WAL file: the
    // temporary file is the whole gallery. Moved into place without ever
    // replacing a file: renameat2(RENAME_NOREPLACE), or link() on file
    // systems without it.
    int status = ::renameat2(AT_FDCWD, temporary.c_str(), AT_FDCWD,
                             path.c_str(), RENAME_NOREPLACE);
    if (status != 0 && (errno == EINVAL || errno == ENOSYS))
      status = ::link(temporary.c_str(), path.c_str());
    if (status != 0) {
      const int error = errno;
      throw Error(path + ": cannot create the gallery: " +
                  (error == EEXIST ? std::string("already exists")
                                   : std::strerror(error)));
    }
  } catch (...) {
    RemoveDatabaseFiles(temporary);
    throw;
  }
  RemoveDatabaseFiles(temporary);
}

Json OptionalJson(const double* values, int n, bool present) {
  if (!present) return nullptr;
  Json array = Json::array();
  for (int i = 0; i < n; ++i) array.push_back(values[i]);
  return array;
}

template <typename Fixed>
std::optional<Fixed> OptionalFromJson(const Json& value) {
  if (value.is_null()) return std::nullopt;
  const std::vector<double> values = value.get<std::vector<double>>();
  if (values.size() != size_t(Fixed::SizeAtCompileTime))
    throw Error("expected " + std::to_string(Fixed::SizeAtCompileTime) +
                " numbers");
  Fixed fixed;
  std::memcpy(fixed.data(), values.data(), values.size() * sizeof(double));
  return fixed;
}

std::string ViewStem(const GalleryViewInfo& info) {
  return info.object + "__" + std::to_string(info.id);
}

Json ViewJson(const StoredView& stored) {
  const GalleryViewInfo& info = stored.info;
  const Candidate& c = stored.view.candidate;
  const std::string stem = "views/" + ViewStem(info);
  Json json;
  json["id"] = info.id;
  json["object"] = info.object;
  json["view_name"] = info.view_name;
  json["source"] = info.source;
  json["labelled_by"] = info.labelled_by;
  json["added_at"] = info.added_at;
  json["candidate_id"] = c.id;
  json["bbox"] = {c.bbox.x, c.bbox.y, c.bbox.width, c.bbox.height};
  json["width"] = info.width;
  json["height"] = info.height;
  json["crop"] = stem + ".png";
  json["mask"] = info.has_mask ? Json(stem + "_mask.png") : Json(nullptr);
  json["depth"] = info.has_depth ? Json(stem + "_depth.f32") : Json(nullptr);
  json["points"] = info.num_points ? Json(stem + "_points.pcd") : Json(nullptr);
  json["num_points"] = info.num_points;
  json["point_colors"] = !c.point_colors.empty();
  json["camera"] = {{"width", c.camera.width},
                    {"height", c.camera.height},
                    {"fx", c.camera.fx},
                    {"fy", c.camera.fy},
                    {"cx", c.camera.cx},
                    {"cy", c.camera.cy},
                    {"distortion", c.camera.distortion}};
  json["centroid"] = OptionalJson(c.centroid ? c.centroid->data() : nullptr, 3,
                                  c.centroid.has_value());
  json["centroid_world"] =
      OptionalJson(c.centroid_world ? c.centroid_world->data() : nullptr, 3,
                   c.centroid_world.has_value());
  json["extent"] = OptionalJson(c.extent ? c.extent->data() : nullptr, 3,
                                c.extent.has_value());
  json["extent_axes"] =
      OptionalJson(c.extent_axes ? c.extent_axes->data() : nullptr, 9,
                   c.extent_axes.has_value());
  return json;
}

void WriteBytes(const std::string& file, const void* data, size_t bytes) {
  WriteOutputFile(file,
                  std::string_view(static_cast<const char*>(data), bytes));
}

void ExportView(const std::string& folder, const StoredView& stored) {
  const Candidate& c = stored.view.candidate;
  const std::string stem = folder + "/views/" + ViewStem(stored.info);
  const std::vector<uint8_t> crop = EncodePng(stem + ".png", c.crop);
  WriteBytes(stem + ".png", crop.data(), crop.size());
  if (!c.mask.empty()) {
    const std::vector<uint8_t> mask = EncodePng(stem + "_mask.png", c.mask);
    WriteBytes(stem + "_mask.png", mask.data(), mask.size());
  }
  if (!c.crop_depth.empty())
    WriteBytes(stem + "_depth.f32", c.crop_depth.data,
               c.crop_depth.total() * sizeof(float));
  if (!c.points.empty()) {
    PointCloudData cloud;
    cloud.width = static_cast<int>(c.points.size());
    cloud.height = 1;
    for (const Eigen::Vector3f& p : c.points) {
      cloud.x.push_back(p.x());
      cloud.y.push_back(p.y());
      cloud.z.push_back(p.z());
    }
    for (const cv::Vec3b& bgr : c.point_colors) {
      cloud.b.push_back(bgr[0]);
      cloud.g.push_back(bgr[1]);
      cloud.r.push_back(bgr[2]);
    }
    WritePcd(cloud, stem + "_points.pcd");
  }
}

cv::Mat ReadPngFile(const std::string& file, int type, int width, int height) {
  const std::vector<uint8_t> bytes =
      ReadBinaryFile(file, limits::kMaxImageFileBytes);
  const cv::Size size = ReadImageSize(bytes, file);
  if (size != cv::Size(width, height))
    throw Error(file + ": " + std::to_string(size.width) + "x" +
                std::to_string(size.height) + " instead of " +
                std::to_string(width) + "x" + std::to_string(height) +
                " as gallery.json says");
  cv::Mat image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  if (image.empty() || image.type() != type)
    throw Error(file + ": cannot be decoded as a " +
                (type == CV_8UC3 ? std::string("colour") : "grey") + " image");
  return image;
}

// The view that `json` describes, read from Export's files in `folder`.
View ImportView(const std::string& folder, const Json& json,
                GalleryViewInfo& info) {
  info.id = json.at("id").get<int64_t>();
  info.object = json.at("object").get<std::string>();
  if (info.id <= 0) throw Error("invalid view id " + std::to_string(info.id));
  if (!IsValidObjectName(info.object))
    throw Error("invalid object name '" + info.object + "'");
  info.view_name = json.at("view_name").get<std::string>();
  info.source = json.at("source").get<std::string>();
  info.labelled_by = json.at("labelled_by").get<std::string>();
  info.added_at = json.at("added_at").get<std::string>();
  info.width = json.at("width").get<int>();
  info.height = json.at("height").get<int>();
  info.num_points = json.at("num_points").get<int64_t>();
  if (info.width <= 0 || info.height <= 0 ||
      int64_t{info.width} * info.height > limits::kMaxImagePixels)
    throw Error("invalid crop size");
  if (info.num_points < 0 || info.num_points > limits::kMaxPcdPoints)
    throw Error("invalid point count");
  // The files have fixed names (never paths taken from gallery.json), so an
  // import reads nothing outside `folder`.
  const std::string stem = folder + "/views/" + ViewStem(info);
  View view;
  view.label = info.object;
  view.view_name = info.view_name;
  view.source = info.source;
  Candidate& c = view.candidate;
  c.id = json.at("candidate_id").get<int>();
  const std::vector<int> bbox = json.at("bbox").get<std::vector<int>>();
  if (bbox.size() != 4) throw Error("bbox needs 4 numbers");
  c.bbox = cv::Rect(bbox[0], bbox[1], bbox[2], bbox[3]);
  c.crop = ReadPngFile(stem + ".png", CV_8UC3, info.width, info.height);
  if (!json.at("mask").is_null())
    c.mask = ReadPngFile(stem + "_mask.png", CV_8UC1, info.width, info.height);
  if (!json.at("depth").is_null()) {
    const std::string file = stem + "_depth.f32";
    const int64_t bytes = int64_t{info.width} * info.height * 4;
    const std::vector<uint8_t> data = ReadBinaryFile(file, bytes);
    if (int64_t(data.size()) != bytes)
      throw Error(file + ": " + std::to_string(data.size()) +
                  " bytes instead of " + std::to_string(bytes));
    c.crop_depth.create(info.height, info.width, CV_32FC1);
    std::memcpy(c.crop_depth.data, data.data(), bytes);
  }
  if (info.num_points > 0) {
    const std::string file = stem + "_points.pcd";
    const PointCloudData cloud = ReadPcd(file);
    if (int64_t(cloud.size()) != info.num_points)
      throw Error(file + ": " + std::to_string(cloud.size()) +
                  " points instead of " + std::to_string(info.num_points));
    const bool colors = json.at("point_colors").get<bool>();
    if (colors != cloud.HasColor())
      throw Error(file + ": point colours " +
                  (colors ? "missing" : "not expected"));
    for (size_t i = 0; i < cloud.size(); ++i) {
      c.points.emplace_back(cloud.x[i], cloud.y[i], cloud.z[i]);
      if (colors)
        c.point_colors.emplace_back(cloud.b[i], cloud.g[i], cloud.r[i]);
    }
  }
  const Json& camera = json.at("camera");
  c.camera.width = camera.at("width").get<int>();
  c.camera.height = camera.at("height").get<int>();
  c.camera.fx = camera.at("fx").get<double>();
  c.camera.fy = camera.at("fy").get<double>();
  c.camera.cx = camera.at("cx").get<double>();
  c.camera.cy = camera.at("cy").get<double>();
  c.camera.distortion = camera.at("distortion").get<std::vector<double>>();
  c.centroid = OptionalFromJson<Eigen::Vector3d>(json.at("centroid"));
  c.centroid_world =
      OptionalFromJson<Eigen::Vector3d>(json.at("centroid_world"));
  c.extent = OptionalFromJson<Eigen::Vector3d>(json.at("extent"));
  c.extent_axes = OptionalFromJson<Eigen::Matrix3d>(json.at("extent_axes"));
  return view;
}

void CheckEmptyOutputFolder(const std::string& folder) {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(folder, ec))) {
    if (!fs::is_directory(folder, ec))
      throw Error(folder + ": exists and is not a folder");
    if (!fs::is_empty(folder, ec))
      throw Error(folder + ": the export folder must be new or empty");
  }
  CreateOutputFolder(folder + "/views");
  CreateOutputFolder(folder + "/models");
}

// True when the file at `path` starts with the 16 bytes every SQLite 3
// database starts with.
bool StartsWithSqliteHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char header[16] = {};
  in.read(header, sizeof header);
  return in && std::memcmp(header, "SQLite format 3", 16) == 0;
}

// The file: URI of `path` (made absolute) for sqlite3_open_v2 with
// SQLITE_OPEN_URI: every byte but unreserved ones and '/' percent-encoded.
std::string FileUri(const std::string& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  const std::string text = ec ? path : absolute.string();
  std::string uri = "file://";
  for (const unsigned char c : text) {
    if (std::isalnum(c) || std::strchr("/-._~", c)) {
      uri += static_cast<char>(c);
    } else {
      char escaped[4];
      std::snprintf(escaped, sizeof escaped, "%%%02X", c);
      uri += escaped;
    }
  }
  return uri;
}

bool FolderIsWritable(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return ::access(parent.empty() ? "." : parent.c_str(), W_OK) == 0;
}

bool HasWalContent(const std::string& path) {
  std::error_code ec;
  const uintmax_t size = fs::file_size(path + "-wal", ec);
  return !ec && size > 0;
}

// What identifies one state of the gallery file for an immutable reader.
struct FileStamp {
  uintmax_t size = 0;
  fs::file_time_type modified;
  bool operator==(const FileStamp&) const = default;
};

std::optional<FileStamp> Stamp(const std::string& path) {
  std::error_code ec;
  FileStamp stamp;
  stamp.size = fs::file_size(path, ec);
  if (ec) return std::nullopt;
  stamp.modified = fs::last_write_time(path, ec);
  if (ec) return std::nullopt;
  return stamp;
}

// A connection that only reads `path`. A WAL database needs its -shm and
// -wal files, or a folder to create them in; when the read-only open fails
// for want of them (the folder is not writable: read-only media, a system
// folder) and there is no WAL content to miss, the file is opened with
// SQLite's immutable=1 instead, which takes no locks and creates no file
// (docs/gallery.md, "Read-only galleries"). `immutable` says which.
SQLite::Database OpenForReading(const std::string& path, bool& immutable) {
  immutable = false;
  try {
    SQLite::Database db(path, SQLite::OPEN_READONLY, kBusyTimeoutMs);
    // The first read opens the WAL index; the open itself is lazy.
    db.execAndGet("PRAGMA schema_version");
    return db;
  } catch (const SQLite::Exception& e) {
    const int code = e.getErrorCode();
    if ((code != SQLITE_READONLY && code != SQLITE_CANTOPEN) ||
        FolderIsWritable(path))
      throw;
    if (HasWalContent(path))
      throw Error(path +
                  ": cannot read the gallery: its folder is not writable and "
                  "changes not yet checkpointed wait in " +
                  path +
                  "-wal (open it once read-write where it can be written, "
                  "or copy the gallery, -wal and -shm to a writable folder)");
  }
  immutable = true;
  return SQLite::Database(FileUri(path) + "?immutable=1",
                          SQLite::OPEN_READONLY | SQLite::OPEN_URI,
                          kBusyTimeoutMs);
}

}  // namespace

bool IsValidObjectName(const std::string& name) {
  return !name.empty() && name.size() <= 64 && AllOf(name, "_.-");
}

struct Gallery::Impl {
  Impl(const std::string& path, Mode mode, SQLite::Database db,
       bool immutable = false)
      : path(path), mode(mode), immutable(immutable), db(std::move(db)) {
    if (immutable) opened_as = Stamp(path);
  }

  void CheckWritable() const {
    if (mode != Mode::kReadWrite)
      throw Error(path + ": the gallery is open read-only");
  }

  // The connection. An immutable one first checks that nobody changed the
  // file since it was opened: SQLite would not notice.
  SQLite::Database& Db() {
    if (immutable && (HasWalContent(path) || Stamp(path) != opened_as))
      throw Error(path +
                  ": the gallery changed while open read-only without locks "
                  "(its folder is not writable); open it again");
    return db;
  }

  std::string path;
  Mode mode;
  bool immutable;
  std::optional<FileStamp> opened_as;
  SQLite::Database db;
};

Gallery::Gallery(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Gallery::Gallery(Gallery&&) noexcept = default;
Gallery& Gallery::operator=(Gallery&&) noexcept = default;
Gallery::~Gallery() = default;

Gallery Gallery::Create(const std::string& path) {
  BuildGallery(path, [](SQLite::Database&) {});
  return Open(path, Mode::kReadWrite);
}

Gallery Gallery::Open(const std::string& path, Mode mode) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status))
    throw Error(path +
                ": no such gallery (create one with `objrec gallery init`)");
  if (!fs::is_regular_file(status))
    throw Error(path + ": not an objrec gallery (not a regular file)");
  const std::string not_a_gallery = path + ": not an objrec gallery";
  bool immutable = false;
  try {
    // Checked read-only first, so that a file of another kind is never
    // written to (opening it read-write could roll back a journal or change
    // its journal mode).
    SQLite::Database check = OpenForReading(path, immutable);
    const int application_id =
        check.execAndGet("PRAGMA application_id").getInt();
    if (application_id != kApplicationId)
      throw Error(not_a_gallery + " (another kind of SQLite file)");
    const int schema = check.execAndGet("PRAGMA user_version").getInt();
    if (schema != kSchemaVersion)
      throw Error(path + ": gallery schema " + std::to_string(schema) +
                  ", this objrec reads " + std::to_string(kSchemaVersion) +
                  (schema > kSchemaVersion ? " (written by a newer objrec)"
                                           : " (written by an older objrec)"));
  } catch (const SQLite::Exception& e) {
    if (e.getErrorCode() == SQLITE_NOTADB ||
        e.getErrorCode() == SQLITE_CORRUPT) {
      if (!StartsWithSqliteHeader(path))
        throw Error(not_a_gallery + " (not an SQLite database)");
      throw Error(not_a_gallery + " or a damaged one (SQLite: " + e.what() +
                  ")");
    }
    ThrowSqliteError(path, e);
  }
  return Guarded(path, [&] {
    if (mode == Mode::kReadOnly) {
      SQLite::Database db = OpenForReading(path, immutable);
      db.exec("PRAGMA query_only = ON");
      return Gallery(
          std::make_unique<Impl>(path, mode, std::move(db), immutable));
    }
    SQLite::Database db(path, SQLite::OPEN_READWRITE, kBusyTimeoutMs);
    db.exec("PRAGMA journal_mode = WAL");
    // In WAL mode NORMAL keeps every commit atomic across crashes; only the
    // last commits may be lost on a power failure.
    db.exec("PRAGMA synchronous = NORMAL");
    db.exec("PRAGMA foreign_keys = ON");
    return Gallery(std::make_unique<Impl>(path, mode, std::move(db)));
  });
}

const std::string& Gallery::path() const { return impl_->path; }

int64_t Gallery::Revision() const {
  return Guarded(impl_->path,
                 [&] { return MetaValue(impl_->Db(), "revision", 0); });
}

std::vector<GalleryObject> Gallery::Objects() const {
  return Guarded(impl_->path, [&] { return ReadObjects(impl_->Db()); });
}

bool Gallery::HasObject(const std::string& name) const {
  return Guarded(impl_->path,
                 [&] { return FindObjectId(impl_->Db(), name) != 0; });
}

std::vector<int64_t> Gallery::AddViews(const std::vector<View>& views,
                                       const std::string& labelled_by,
                                       const std::string& category) {
  const std::string& path = impl_->path;
  impl_->CheckWritable();
  if (labelled_by.empty() || labelled_by.size() > 64)
    throw Error(path + ": labelled_by must have 1 to 64 characters");
  if (!IsValidCategory(category))
    throw Error(path + ": invalid category '" + category +
                "' (at most 64 characters of A-Z a-z 0-9 _ . - /)");
  for (size_t i = 0; i < views.size(); ++i) CheckView(path, views[i], i);
  if (views.empty()) return {};
  return Guarded(path, [&] {
    SQLite::Database& db = impl_->Db();
    SQLite::Transaction transaction(db, SQLite::TransactionBehavior::IMMEDIATE);
    const std::string added_at = NowUtc();
    std::map<std::string, int64_t> object_ids;
    std::vector<int64_t> ids;
    for (const View& view : views) {
      int64_t& object_id = object_ids[view.label];
      if (object_id == 0) {
        SQLite::Statement query(
            db, "SELECT id, category FROM objects WHERE name = ?");
        query.bind(1, view.label);
        if (query.executeStep()) {
          object_id = query.getColumn(0).getInt64();
          const std::string existing = query.getColumn(1).getString();
          if (!category.empty() && existing.empty()) {
            SQLite::Statement update(
                db, "UPDATE objects SET category = ? WHERE id = ?");
            update.bind(1, category);
            update.bind(2, object_id);
            update.exec();
          } else if (!category.empty() && existing != category) {
            throw Error(path + ": object '" + view.label + "' has category '" +
                        existing + "', not '" + category + "'");
          }
        } else {
          SQLite::Statement insert(
              db, "INSERT INTO objects(name, category) VALUES (?, ?)");
          insert.bind(1, view.label);
          insert.bind(2, category);
          insert.exec();
          object_id = db.getLastInsertRowid();
        }
      }
      ids.push_back(
          InsertView(db, path, object_id, view, labelled_by, added_at));
    }
    BumpRevision(db);
    transaction.commit();
    return ids;
  });
}

std::vector<View> Gallery::Views(const std::string& object) const {
  return Guarded(impl_->path, [&] {
    SQLite::Transaction snapshot(impl_->Db());
    std::vector<View> views;
    for (StoredView& stored : ReadViews(impl_->Db(), impl_->path, object, true))
      views.push_back(std::move(stored.view));
    return views;
  });
}

std::vector<GalleryViewInfo> Gallery::ViewInfos(
    const std::string& object) const {
  return Guarded(impl_->path, [&] {
    SQLite::Transaction snapshot(impl_->Db());
    std::vector<GalleryViewInfo> infos;
    for (StoredView& stored :
         ReadViews(impl_->Db(), impl_->path, object, false))
      infos.push_back(std::move(stored.info));
    return infos;
  });
}

void Gallery::Rename(const std::string& from, const std::string& to) {
  const std::string& path = impl_->path;
  impl_->CheckWritable();
  CheckObjectName(path, to);
  Guarded(path, [&] {
    SQLite::Database& db = impl_->Db();
    SQLite::Transaction transaction(db, SQLite::TransactionBehavior::IMMEDIATE);
    const int64_t id = FindObjectId(db, from);
    if (id == 0) ThrowUnknownObject(db, path, from);
    if (FindObjectId(db, to) != 0)
      throw Error(path + ": an object named '" + to + "' exists already");
    SQLite::Statement update(db, "UPDATE objects SET name = ? WHERE id = ?");
    update.bind(1, to);
    update.bind(2, id);
    update.exec();
    BumpRevision(db);
    transaction.commit();
  });
}

void Gallery::Remove(const std::string& name) {
  const std::string& path = impl_->path;
  impl_->CheckWritable();
  Guarded(path, [&] {
    SQLite::Database& db = impl_->Db();
    SQLite::Transaction transaction(db, SQLite::TransactionBehavior::IMMEDIATE);
    const int64_t id = FindObjectId(db, name);
    if (id == 0) ThrowUnknownObject(db, path, name);
    SQLite::Statement remove_views(db, "DELETE FROM views WHERE object_id = ?");
    remove_views.bind(1, id);
    remove_views.exec();
    SQLite::Statement remove(db, "DELETE FROM objects WHERE id = ?");
    remove.bind(1, id);
    remove.exec();
    BumpRevision(db);
    transaction.commit();
  });
}

void Gallery::SaveModels(const StoredModels& models) {
  const std::string& path = impl_->path;
  impl_->CheckWritable();
  Guarded(path, [&] {
    SQLite::Database& db = impl_->Db();
    SQLite::Transaction transaction(db, SQLite::TransactionBehavior::IMMEDIATE);
    CheckModels(path, models, MetaValue(db, "revision", 0));
    WriteModels(db, models);
    transaction.commit();
  });
}

std::optional<StoredModels> Gallery::Models() const {
  return Guarded(impl_->path, [&] {
    SQLite::Transaction snapshot(impl_->Db());
    return ReadModels(impl_->Db());
  });
}

void Gallery::Export(const std::string& folder) const {
  const std::string& path = impl_->path;
  CheckEmptyOutputFolder(folder);
  Guarded(path, [&] {
    SQLite::Database& db = impl_->Db();
    // One read transaction: the folder shows one revision even while a
    // writer changes the gallery.
    SQLite::Transaction snapshot(db);
    Json root;
    root["format"] = kExportFormat;
    root["schema"] = kSchemaVersion;
    root["revision"] = MetaValue(db, "revision", 0);
    Json objects = Json::array();
    for (const GalleryObject& object : ReadObjects(db))
      objects.push_back({{"name", object.name},
                         {"category", object.category},
                         {"num_views", object.num_views}});
    root["objects"] = objects;
    Dataset dataset;
    dataset.root = folder;
    Json views = Json::array();
    for (const StoredView& stored : ReadViews(db, path, "", true)) {
      ExportView(folder, stored);
      views.push_back(ViewJson(stored));
      const std::string& name = stored.info.view_name;
      const bool plain_name =
          !name.empty() && name.find_first_of(",\r\n") == std::string::npos &&
          name.front() != ' ' && name.back() != ' ';
      dataset.entries.push_back(
          {folder + "/views/" + ViewStem(stored.info) + ".png",
           stored.info.object,
           plain_name ? name : std::to_string(stored.info.id)});
    }
    root["views"] = views;
    const std::optional<StoredModels> models = ReadModels(db);
    if (models) {
      Json parts = Json::array();
      for (const auto& [part, bytes] : models->parts) {
        WriteBytes(folder + "/models/" + part + ".bin", bytes.data(),
                   bytes.size());
        parts.push_back({{"name", part},
                         {"file", "models/" + part + ".bin"},
                         {"bytes", bytes.size()}});
      }
      root["models"] = {{"revision", models->revision}, {"parts", parts}};
    } else {
      root["models"] = nullptr;
    }
    WriteDatasetManifest(dataset, folder);
    WriteOutputFile(
        folder + "/gallery.json",
        root.dump(2, ' ', false, Json::error_handler_t::replace) + "\n");
  });
}

Gallery Gallery::Import(const std::string& folder,
                        const std::string& gallery_path) {
  CheckNewGalleryPath(gallery_path);
  const std::string json_path = folder + "/gallery.json";
  Json root;
  try {
    root = Json::parse(ReadTextFile(json_path, int64_t{1} << 30));
  } catch (const Json::exception& e) {
    throw Error(json_path + ": not JSON: " + e.what());
  }
  BuildGallery(gallery_path, [&](SQLite::Database& db) {
    std::string where = json_path;
    try {
      if (root.value("format", "") != kExportFormat)
        throw Error("not a gallery export (no \"format\": \"" +
                    std::string(kExportFormat) + "\")");
      const int schema = root.at("schema").get<int>();
      if (schema != kSchemaVersion)
        throw Error("gallery schema " + std::to_string(schema) +
                    ", this objrec reads " + std::to_string(kSchemaVersion));
      std::map<std::string, int64_t> object_ids;
      for (const Json& object : root.at("objects")) {
        const std::string name = object.at("name").get<std::string>();
        const std::string category = object.at("category").get<std::string>();
        if (!IsValidObjectName(name) || !IsValidCategory(category) ||
            object_ids.count(name))
          throw Error("invalid or repeated object '" + name + "'");
        SQLite::Statement insert(
            db, "INSERT INTO objects(name, category) VALUES (?, ?)");
        insert.bind(1, name);
        insert.bind(2, category);
        insert.exec();
        object_ids[name] = db.getLastInsertRowid();
      }
      std::set<int64_t> ids;
      for (const Json& json : root.at("views")) {
        where = json_path + ": view " + json.value("object", std::string()) +
                "__" + std::to_string(json.value("id", int64_t{0}));
        GalleryViewInfo info;
        const View view = ImportView(folder, json, info);
        if (!object_ids.count(info.object))
          throw Error("object '" + info.object + "' is not in \"objects\"");
        if (!ids.insert(info.id).second) throw Error("repeated view id");
        CheckView(gallery_path, view, ids.size() - 1);
        InsertView(db, gallery_path, object_ids[info.object], view,
                   info.labelled_by, info.added_at, info.id);
      }
      where = json_path;
      const int64_t revision = root.at("revision").get<int64_t>();
      if (revision < 0) throw Error("negative revision");
      SetMetaValue(db, "revision", revision);
      const Json& models_json = root.at("models");
      if (!models_json.is_null()) {
        StoredModels models;
        models.revision = models_json.at("revision").get<int64_t>();
        for (const Json& part : models_json.at("parts")) {
          const std::string name = part.at("name").get<std::string>();
          if (!IsValidPartName(name))
            throw Error("invalid model part name '" + name + "'");
          models.parts[name] =
              ReadBinaryFile(folder + "/models/" + name + ".bin");
        }
        CheckModels(json_path, models, revision);
        WriteModels(db, models);
      }
    } catch (const Json::exception& e) {
      throw Error(where + ": " + e.what());
    } catch (const SQLite::Exception&) {
      throw;
    } catch (const Error& e) {
      const std::string message = e.what();
      // Errors of the readers name their file already.
      if (message.rfind(folder, 0) == 0 || message.rfind(gallery_path, 0) == 0)
        throw;
      throw Error(where + ": " + message);
    }
  });
  return Open(gallery_path, Mode::kReadWrite);
}

}  // namespace objrec
