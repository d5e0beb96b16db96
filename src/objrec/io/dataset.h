#pragma once

#include <string>
#include <vector>

#include "objrec/core/scores.h"

namespace objrec {

// One labelled image of a dataset folder.
struct DatasetEntry {
  // The image file: the dataset folder joined with the manifest's relative
  // path, so it opens from the current directory (absolute when the folder
  // was given as an absolute path).
  std::string path;
  // The object's label, e.g. "obj5".
  std::string label;
  // The view's name within its object, e.g. "90".
  std::string view_name;
};

// A folder of labelled object images.
struct Dataset {
  // The folder as given to ReadDataset.
  std::string root;
  // Sorted by label, then by view name in numeric-aware order ("5" < "10"),
  // then by path.
  std::vector<DatasetEntry> entries;

  // The distinct labels of the entries.
  LabelSet Labels() const;
};

// Numeric-aware "a < b": runs of digits compare by their value, so "5" sorts
// before "10" and "test9" before "test10"; a strict weak order.
bool NaturalLess(const std::string& a, const std::string& b);

// How ReadDataset treats the paths of labels.csv.
struct DatasetOptions {
  // When false (the default), every labels.csv path must be relative and
  // stay inside the dataset folder: "../x.png" and "/etc/passwd" are
  // refused, so that a downloaded dataset cannot make objrec read files
  // elsewhere. Symbolic links inside the folder are followed either way.
  bool allow_paths_outside = false;
};

// Reads the dataset folder `dir`.
//
// With a `labels.csv` in `dir`: a header line `path,label` or
// `path,label,view`, then one line per entry with its path relative to `dir`
// (or absolute when options.allow_paths_outside), its label and optionally
// its view name (default: the file's stem). labels.csv is text of at most
// limits::kMaxTextFileBytes bytes without NUL bytes. An entry is an image, a
// PCD file or a frame folder (see DetectInputKind); ReadDataset only checks
// that it exists. Fields are separated by commas without quoting and trimmed of
// spaces; empty lines are skipped. Without labels.csv: every image file
// directly in `dir` (.png .jpg .jpeg .bmp .tif .tiff) named
// `<label>__<view>.<ext>` (split at the last
// "__"), COIL-100's naming; `*_mask.png` files and files not matching are
// skipped.
//
// Throws objrec::Error naming the file (and line) when `dir` is not a folder,
// labels.csv is malformed, lists a file that does not exist or cannot be
// examined (a link loop), or a path outside `dir` that options do not
// allow, or there is no labels.csv and no file matches the naming.
Dataset ReadDataset(const std::string& dir, const DatasetOptions& options = {});

// Writes `dataset` as `dir`/labels.csv (header `path,label,view`, paths
// relative to `dir`), creating `dir` when missing, so that ReadDataset(dir)
// gives the same entries (with allow_paths_outside when some lie outside
// `dir`). Throws objrec::Error when a field contains a comma
// or line break, or the file cannot be written.
void WriteDatasetManifest(const Dataset& dataset, const std::string& dir);

}  // namespace objrec
