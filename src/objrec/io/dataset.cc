#include "objrec/io/dataset.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <sstream>

#include "objrec/core/error.h"
#include "objrec/io/file_internal.h"
#include "objrec/io/limits.h"
#include "objrec/io/output.h"
#include "objrec/io/text_file.h"

namespace objrec {
namespace {

namespace fs = std::filesystem;

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

std::string ToLower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return text;
}

// True when the relative path `entry`, normalized, stays inside its folder.
bool StaysInside(const fs::path& entry) {
  if (entry.is_absolute() || entry.has_root_name() ||
      entry.has_root_directory())
    return false;
  const fs::path normal = entry.lexically_normal();
  return normal.empty() || *normal.begin() != "..";
}

std::vector<DatasetEntry> ReadManifest(const fs::path& folder,
                                       const fs::path& manifest,
                                       const DatasetOptions& options) {
  const std::string name = manifest.string();
  const std::vector<uint8_t> bytes =
      io_internal::ReadFileBytes(name, limits::kMaxTextFileBytes);
  const auto nul = std::find(bytes.begin(), bytes.end(), uint8_t{0});
  if (nul != bytes.end())
    throw Error(name + ":" +
                std::to_string(1 + std::count(bytes.begin(), nul, '\n')) +
                ": contains a NUL byte (labels.csv must be text)");
  std::istringstream stream(std::string(bytes.begin(), bytes.end()));
  std::vector<DatasetEntry> entries;
  std::string line;
  int line_number = 0;
  size_t columns = 0;
  while (std::getline(stream, line)) {
    ++line_number;
    if (TrimWhitespace(line).empty()) continue;
    const std::vector<std::string> fields = SplitCsvLine(line);
    const std::string where = name + ":" + std::to_string(line_number);
    if (columns == 0) {
      const bool header_ok =
          (fields.size() == 2 || fields.size() == 3) &&
          ToLower(fields[0]) == "path" && ToLower(fields[1]) == "label" &&
          (fields.size() == 2 || ToLower(fields[2]) == "view");
      if (!header_ok)
        throw Error(where +
                    ": the first line must be the header path,label or "
                    "path,label,view");
      columns = fields.size();
      continue;
    }
    if (fields.size() != columns)
      throw Error(where + ": expected " + std::to_string(columns) +
                  " comma-separated fields, found " +
                  std::to_string(fields.size()));
    if (fields[0].empty() || fields[1].empty() ||
        (columns == 3 && fields[2].empty()))
      throw Error(where + ": empty path, label or view");
    if (!options.allow_paths_outside && !StaysInside(fields[0]))
      throw Error(where + ": path '" + fields[0] +
                  "' leads outside the dataset folder (paths are relative to "
                  "the folder of labels.csv; allow others with "
                  "--allow-paths-outside)");
    const fs::path file = (folder / fields[0]).lexically_normal();
    // A frame folder is a valid entry as well as an image or PCD file.
    const io_internal::PathState state = io_internal::StatPath(file.string());
    if (state.kind == io_internal::PathKind::kError)
      throw Error(where + ": cannot access '" + fields[0] + "' (" +
                  state.error + ")");
    if (state.kind != io_internal::PathKind::kFile &&
        state.kind != io_internal::PathKind::kFolder)
      throw Error(where + ": file '" + fields[0] +
                  (state.kind == io_internal::PathKind::kOther
                       ? "' is not a regular file or folder"
                       : "' does not exist (paths are relative to the folder "
                         "of labels.csv)"));
    DatasetEntry entry;
    entry.path = file.string();
    entry.label = fields[1];
    entry.view_name = columns == 3 ? fields[2] : file.stem().string();
    entries.push_back(std::move(entry));
  }
  if (columns == 0) throw Error(name + ": empty file (needs a header line)");
  return entries;
}

std::vector<DatasetEntry> ReadCoilNaming(const fs::path& folder) {
  std::vector<DatasetEntry> entries;
  std::error_code error;
  fs::directory_iterator it(folder, error);
  for (; !error && it != fs::directory_iterator(); it.increment(error)) {
    const fs::directory_entry& item = *it;
    // A link loop or a dangling link is not an image: skip it like any
    // other file that does not match the naming.
    std::error_code type_error;
    if (!item.is_regular_file(type_error) || type_error) continue;
    const fs::path& file = item.path();
    const std::string file_name = file.filename().string();
    if (!io_internal::IsImageExtension(file_name)) continue;
    if (ToLower(file_name).ends_with("_mask.png")) continue;
    const std::string stem = file.stem().string();
    const size_t split = stem.rfind("__");
    if (split == std::string::npos || split == 0 || split + 2 >= stem.size())
      continue;
    DatasetEntry entry;
    entry.path = file.lexically_normal().string();
    entry.label = stem.substr(0, split);
    entry.view_name = stem.substr(split + 2);
    entries.push_back(std::move(entry));
  }
  if (error)
    throw Error(folder.string() + ": cannot list the folder (" +
                error.message() + ")");
  return entries;
}

}  // namespace

bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (IsDigit(a[i]) && IsDigit(b[j])) {
      size_t i_end = i, j_end = j;
      while (i_end < a.size() && IsDigit(a[i_end])) ++i_end;
      while (j_end < b.size() && IsDigit(b[j_end])) ++j_end;
      size_t i_start = i, j_start = j;
      while (i_start + 1 < i_end && a[i_start] == '0') ++i_start;
      while (j_start + 1 < j_end && b[j_start] == '0') ++j_start;
      const std::string_view x(a.data() + i_start, i_end - i_start);
      const std::string_view y(b.data() + j_start, j_end - j_start);
      if (x.size() != y.size()) return x.size() < y.size();
      if (x != y) return x < y;
      // Equal values: fewer leading zeros first, for a strict order.
      if (i_end - i != j_end - j) return i_end - i < j_end - j;
      i = i_end;
      j = j_end;
      continue;
    }
    if (a[i] != b[j]) return a[i] < b[j];
    ++i;
    ++j;
  }
  return a.size() - i < b.size() - j;
}

LabelSet Dataset::Labels() const {
  std::vector<std::string> labels;
  labels.reserve(entries.size());
  for (const DatasetEntry& entry : entries) labels.push_back(entry.label);
  return LabelSet(std::move(labels));
}

Dataset ReadDataset(const std::string& dir, const DatasetOptions& options) {
  const fs::path folder(dir);
  const io_internal::PathState state = io_internal::StatPath(dir);
  if (state.kind == io_internal::PathKind::kError)
    throw Error(dir + ": cannot access the folder (" + state.error + ")");
  if (state.kind != io_internal::PathKind::kFolder)
    throw Error(dir +
                ": not a folder (expected a dataset folder with "
                "labels.csv or images named <label>__<view>.<ext>)");
  Dataset dataset;
  dataset.root = dir;
  const fs::path manifest = folder / "labels.csv";
  if (io_internal::PathExists(manifest.string())) {
    dataset.entries = ReadManifest(folder, manifest, options);
    if (dataset.entries.empty())
      throw Error(manifest.string() + ": lists no images");
  } else {
    dataset.entries = ReadCoilNaming(folder);
    if (dataset.entries.empty())
      throw Error(dir +
                  ": no labels.csv and no files named "
                  "<label>__<view>.<ext> (e.g. obj5__90.png)");
  }
  std::sort(dataset.entries.begin(), dataset.entries.end(),
            [](const DatasetEntry& a, const DatasetEntry& b) {
              if (a.label != b.label) return a.label < b.label;
              if (a.view_name != b.view_name)
                return NaturalLess(a.view_name, b.view_name);
              return a.path < b.path;
            });
  return dataset;
}

void WriteDatasetManifest(const Dataset& dataset, const std::string& dir) {
  CreateOutputFolder(dir);
  const fs::path folder = fs::absolute(dir);
  const std::string manifest = (fs::path(dir) / "labels.csv").string();
  std::string text = "path,label,view\n";
  for (const DatasetEntry& entry : dataset.entries) {
    const std::string path =
        fs::proximate(fs::absolute(entry.path), folder).generic_string();
    for (const std::string* field : {&path, &entry.label, &entry.view_name}) {
      if (field->find_first_of(",\r\n") != std::string::npos)
        throw Error(manifest + ": cannot write '" + *field +
                    "': labels.csv fields must not contain commas or line "
                    "breaks");
      if (field->empty() || TrimWhitespace(*field) != *field)
        throw Error(manifest + ": cannot write the entry of '" + entry.path +
                    "': empty field or field with surrounding spaces");
    }
    text += path + "," + entry.label + "," + entry.view_name + "\n";
  }
  WriteOutputFile(manifest, text);
}

}  // namespace objrec
