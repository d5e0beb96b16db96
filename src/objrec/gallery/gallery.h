#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "objrec/core/candidate.h"

namespace objrec {

// One object of a gallery.
struct GalleryObject {
  // Unique name, 1 to 64 characters of [A-Za-z0-9_.-].
  std::string name;
  // Optional category for later hierarchies ("" when none), at most 64
  // characters of [A-Za-z0-9_.-/].
  std::string category;
  // Number of stored views of the object.
  int num_views = 0;
};

// What the gallery knows about a stored view besides its pixels and points:
// enough to list views without decoding them.
struct GalleryViewInfo {
  int64_t id = 0;           // The view's id, unique in the gallery.
  std::string object;       // The object's name.
  std::string view_name;    // View::view_name.
  std::string source;       // View::source, the file or frame it came from.
  std::string labelled_by;  // How it was named: "cli", "interactive", ...
  std::string added_at;     // When it was added, UTC, "2026-12-17T16:37:01Z".
  int width = 0;            // Crop size in pixels.
  int height = 0;
  bool has_mask = false;
  bool has_depth = false;
  int64_t num_points = 0;  // 3-D points (0 for image-only views).
};

// Trained recognizer and fusion models, as opaque blobs by part name.
struct StoredModels {
  // Part name (e.g. a recognizer spec or "fusion") -> the model's bytes.
  // Part names are 1 to 128 characters of [A-Za-z0-9_.,:=+-] and do not
  // start with '.', so that each is also a file name in Export's folder.
  std::map<std::string, std::vector<uint8_t>> parts;
  // The gallery revision (Gallery::Revision) the models were trained on.
  // Models whose revision differs from the gallery's are stale: the objects
  // or views changed since, and they must be retrained, not used.
  int64_t revision = 0;
};

// The object model database: objects, their views, trained models and a
// schema version, in one file.
//
// Storage: one SQLite file (docs/gallery.md). SQLite stays behind this class
// (pimpl): nothing of it appears in this header, so that another backend
// (a shared server database for a fleet of robots) can replace it.
//
// Every change is one transaction: a crash, a kill or a bad input leaves the
// gallery as it was before the change or as it is after it, never in
// between. Several readers (Gallery objects, in this or other processes) may
// use a gallery while one writer changes it (WAL journal); a writer waits up
// to 5 s for another writer before throwing objrec::Error.
//
// Thread safety: one Gallery object must not be used by several threads at
// once; give each thread its own Gallery (Open the same path again).
//
// Errors are objrec::Error with a message naming the gallery's path; a file
// whose content is inconsistent (blob sizes that disagree with the declared
// dimensions, undecodable images) is reported as a corrupt gallery.
class Gallery {
 public:
  enum class Mode { kReadOnly, kReadWrite };
  // The schema this objrec reads and writes (PRAGMA user_version).
  static constexpr int kSchemaVersion = 1;

  // Creates an empty gallery (revision 0) at `path` and opens it read-write.
  // The file appears complete or not at all (it is built beside `path` and
  // linked into place). Throws when `path` exists or cannot be written.
  static Gallery Create(const std::string& path);

  // Opens the gallery at `path`. Throws when the file is missing (it is
  // never created), is not an objrec gallery (the file is only read, never
  // written, so it stays byte-for-byte unchanged), or has another schema
  // version ("gallery schema N, this objrec reads 1"). kReadOnly never
  // writes to the file; with kReadWrite the change methods below work.
  // kReadOnly also reads a gallery in a folder this process cannot write
  // (read-only media, a system folder), where SQLite cannot create its -shm
  // and -wal files: it then opens the file immutable (no locks, no files
  // created) and each later read throws objrec::Error ("changed while open
  // read-only") when the file has changed since; it throws when
  // uncheckpointed changes wait in a -wal file it cannot use
  // (docs/gallery.md, "Read-only galleries").
  static Gallery Open(const std::string& path, Mode mode);

  Gallery(Gallery&&) noexcept;
  Gallery& operator=(Gallery&&) noexcept;
  ~Gallery();

  const std::string& path() const;

  // The gallery's revision: 0 when created, bumped by one by every change of
  // objects or views (AddViews, Rename, Remove); not by SaveModels.
  int64_t Revision() const;

  // Every object, sorted by name (byte order).
  std::vector<GalleryObject> Objects() const;
  bool HasObject(const std::string& name) const;

  // Adds `views` in one transaction and one revision bump, and returns their
  // new ids, in order. View::label names the object; an object that does not
  // exist yet is created with `category`. For an existing object an empty
  // `category` keeps its category, a non-empty one must equal it (or sets it
  // when the object has none). `labelled_by` says how the views were named
  // ("cli", "interactive", "labels-file", "import", ...; 1 to 64
  // characters). Throws, writing nothing, for an invalid object name or
  // category, an empty crop or one that is not CV_8UC3, a mask that is not
  // empty or CV_8UC1 of the crop's size, a depth that is not empty or
  // CV_32FC1 of the crop's size, point colours of another count than the
  // points, or a crop beyond limits::kMaxImagePixels. Adding no views does
  // nothing (no revision bump). Needs kReadWrite.
  std::vector<int64_t> AddViews(const std::vector<View>& views,
                                const std::string& labelled_by,
                                const std::string& category = "");

  // All views (object empty) or the views of one object, in id order, each
  // restored exactly as added: the Candidate's id, bbox, crop, mask,
  // crop_depth (bit-exact floats), camera, points, point_colors, centroid,
  // centroid_world, extent and extent_axes, and the View's label,
  // view_name and source. Throws for an unknown object.
  std::vector<View> Views(const std::string& object = "") const;
  // What Views returns, without the pixels and points, plus the view ids.
  std::vector<GalleryViewInfo> ViewInfos(const std::string& object = "") const;

  // Renames object `from` to `to` (one revision bump). Throws for an
  // unknown `from` (listing the known names when there are few), an
  // invalid `to`, or a `to` that exists. Needs kReadWrite.
  void Rename(const std::string& from, const std::string& to);
  // Removes an object and its views (one revision bump). Throws for an
  // unknown name. Needs kReadWrite.
  void Remove(const std::string& name);

  // Replaces every stored model by `models` in one transaction; an empty
  // `parts` removes them all. Throws for an invalid part name or a
  // revision that is negative or newer than Revision(). Needs kReadWrite.
  void SaveModels(const StoredModels& models);
  // The stored models, or nullopt when none are stored. Compare their
  // `revision` with Revision() to detect stale models.
  std::optional<StoredModels> Models() const;

  // Writes the gallery as a plain folder `folder` (created; it must not
  // exist or be empty): labels.csv (path,label,view: a dataset that
  // ReadDataset reads), views/<object>__<id>.png with <object>__<id>_mask.png,
  // <object>__<id>_depth.f32 (raw little-endian float32, row-major) and
  // <object>__<id>_points.pcd when present, gallery.json (schema, revision,
  // objects, every view's metadata) and models/<part>.bin. Throws naming the
  // file that cannot be written.
  void Export(const std::string& folder) const;

  // Reads Export's folder into a new gallery at `gallery_path` that is
  // identical to the exported one: same objects, categories, view ids,
  // views, view metadata, models and revision. Like Create, the gallery
  // appears complete or not at all. Throws naming the file of the folder
  // that is missing or inconsistent, or when `gallery_path` exists.
  static Gallery Import(const std::string& folder,
                        const std::string& gallery_path);

 private:
  struct Impl;
  explicit Gallery(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// True when `name` is a valid object name: 1 to 64 characters of
// [A-Za-z0-9_.-].
bool IsValidObjectName(const std::string& name);

}  // namespace objrec
