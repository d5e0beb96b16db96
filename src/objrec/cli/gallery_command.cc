// objrec gallery init|list|show|add|rename|remove|export|import --gallery
// FILE: the object model database (docs/gallery.md).

#include <cstdio>
#include <filesystem>
#include <memory>

#include "objrec/cli/commands.h"
#include "objrec/cli/options.h"
#include "objrec/core/error.h"
#include "objrec/gallery/gallery.h"
#include "objrec/io/image_io.h"

namespace objrec::cli {
namespace {

struct GalleryArgs {
  std::string gallery;
  std::string name;
  std::string to;
  std::string category;
  std::string folder;
  std::vector<std::string> images;
  CropOptions crop;
};

void PrintModels(const Gallery& gallery) {
  const std::optional<StoredModels> models = gallery.Models();
  if (!models) {
    std::printf("models: none (train them with `objrec train --gallery %s`)\n",
                gallery.path().c_str());
    return;
  }
  const int64_t revision = gallery.Revision();
  std::printf("models: %zu parts trained on revision %lld",
              models->parts.size(), static_cast<long long>(models->revision));
  if (models->revision == revision) {
    std::printf(" (up to date)\n");
  } else {
    std::printf(
        " (stale: the gallery is at revision %lld; retrain with `objrec "
        "train --gallery %s`)\n",
        static_cast<long long>(revision), gallery.path().c_str());
  }
}

void List(const GalleryArgs& args) {
  const Gallery gallery = Gallery::Open(args.gallery, Gallery::Mode::kReadOnly);
  const std::vector<GalleryObject> objects = gallery.Objects();
  int views = 0;
  for (const GalleryObject& object : objects) views += object.num_views;
  std::printf(
      "%s: revision %lld, %zu objects, %d views\n", gallery.path().c_str(),
      static_cast<long long>(gallery.Revision()), objects.size(), views);
  for (const GalleryObject& object : objects)
    std::printf("  %-24s %4d views%s%s\n", object.name.c_str(),
                object.num_views, object.category.empty() ? "" : "  category ",
                object.category.c_str());
  PrintModels(gallery);
}

void Show(const GalleryArgs& args) {
  const Gallery gallery = Gallery::Open(args.gallery, Gallery::Mode::kReadOnly);
  const std::vector<GalleryViewInfo> infos = gallery.ViewInfos(args.name);
  std::string category;
  for (const GalleryObject& object : gallery.Objects())
    if (object.name == args.name) category = object.category;
  std::printf("%s: %zu views%s%s\n", args.name.c_str(), infos.size(),
              category.empty() ? "" : ", category ", category.c_str());
  for (const GalleryViewInfo& info : infos) {
    std::printf("  view %lld  %-8s %dx%d", static_cast<long long>(info.id),
                info.view_name.c_str(), info.width, info.height);
    if (info.has_mask) std::printf("  mask");
    if (info.has_depth) std::printf("  depth");
    if (info.num_points)
      std::printf("  %lld points", static_cast<long long>(info.num_points));
    std::printf("  labelled by %s at %s  from %s\n", info.labelled_by.c_str(),
                info.added_at.c_str(), info.source.c_str());
  }
}

// The view's name within its object: what follows the last "__" of the file
// stem (COIL-100's obj5__90.png is view "90"), else the whole stem.
std::string ViewName(const std::string& path) {
  const std::string stem = std::filesystem::path(path).stem().string();
  const size_t split = stem.rfind("__");
  return split == std::string::npos || split + 2 == stem.size()
             ? stem
             : stem.substr(split + 2);
}

void Add(const GalleryArgs& args) {
  args.crop.Check();
  if (!IsValidObjectName(args.name))
    throw Error("--name '" + args.name +
                "': invalid object name (1 to 64 characters of A-Z a-z 0-9 _ "
                ". -)");
  Gallery gallery = Gallery::Open(args.gallery, Gallery::Mode::kReadWrite);
  const bool existed = gallery.HasObject(args.name);
  // Every image is read before the gallery changes: one unreadable image
  // leaves it as it was.
  std::vector<View> views;
  for (const std::string& image : args.images) {
    View view;
    view.candidate = ReadCrop(image, args.crop);
    view.label = args.name;
    view.source = image;
    view.view_name = ViewName(image);
    views.push_back(std::move(view));
  }
  gallery.AddViews(views, "cli", args.category);
  std::printf("added %zu views to %s object %s (revision %lld)\n", views.size(),
              existed ? "the" : "the new", args.name.c_str(),
              static_cast<long long>(gallery.Revision()));
}

void Rename(const GalleryArgs& args) {
  Gallery gallery = Gallery::Open(args.gallery, Gallery::Mode::kReadWrite);
  gallery.Rename(args.name, args.to);
  std::printf("renamed %s to %s (revision %lld)\n", args.name.c_str(),
              args.to.c_str(), static_cast<long long>(gallery.Revision()));
}

void Remove(const GalleryArgs& args) {
  Gallery gallery = Gallery::Open(args.gallery, Gallery::Mode::kReadWrite);
  gallery.Remove(args.name);
  std::printf("removed %s and its views (revision %lld)\n", args.name.c_str(),
              static_cast<long long>(gallery.Revision()));
}

void PrintSummary(const char* what, const Gallery& gallery,
                  const std::string& folder) {
  size_t views = 0;
  const std::vector<GalleryObject> objects = gallery.Objects();
  for (const GalleryObject& object : objects) views += object.num_views;
  std::printf("%s %s %s %s: %zu objects, %zu views, revision %lld\n", what,
              gallery.path().c_str(), what[0] == 'e' ? "to" : "from",
              folder.c_str(), objects.size(), views,
              static_cast<long long>(gallery.Revision()));
}

// Registers one subcommand with its --gallery option; `run` gets the args.
CLI::App* AddSubcommand(CLI::App* parent, const char* name,
                        const std::string& description,
                        std::shared_ptr<GalleryArgs> args,
                        const GlobalOptions& global,
                        void (*run)(const GalleryArgs&)) {
  CLI::App* command = parent->add_subcommand(name, description);
  command->add_option("--gallery", args->gallery, "the gallery file")
      ->required();
  command->callback([args, run, &global] {
    ApplyGlobalOptions(global);
    run(*args);
  });
  return command;
}

}  // namespace

void AddGalleryCommand(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<GalleryArgs>();
  CLI::App* gallery = app.add_subcommand(
      "gallery",
      "the object model database: objects, their views and trained models");
  gallery->require_subcommand(1);

  AddSubcommand(gallery, "init", "create an empty gallery file", args, global,
                [](const GalleryArgs& a) {
                  const Gallery created = Gallery::Create(a.gallery);
                  std::printf("created %s (schema %d, revision 0)\n",
                              created.path().c_str(), Gallery::kSchemaVersion);
                });
  AddSubcommand(gallery, "list",
                "the objects, their view counts, the revision and the models",
                args, global, List);
  AddSubcommand(gallery, "show", "the views of one object", args, global, Show)
      ->add_option("NAME", args->name, "the object")
      ->required();

  CLI::App* add = AddSubcommand(
      gallery, "add",
      "add image-only views (a crop with <stem>_mask.png, or an object on a "
      "dark background) to an object, creating it when new",
      args, global, Add);
  add->add_option("--name", args->name, "the object")->required();
  add->add_option("--category", args->category,
                  "the object's category (optional)");
  add->add_option("IMAGE", args->images, "image files")->required();
  AddCropOptions(add, args->crop);

  CLI::App* rename = AddSubcommand(gallery, "rename", "rename an object", args,
                                   global, Rename);
  rename->add_option("FROM", args->name, "the object")->required();
  rename->add_option("TO", args->to, "its new name")->required();
  AddSubcommand(gallery, "remove", "remove an object and its views", args,
                global, Remove)
      ->add_option("NAME", args->name, "the object")
      ->required();

  AddSubcommand(gallery, "export",
                "write the gallery as a plain folder (crops, masks, depth, "
                "points, labels.csv, gallery.json, models)",
                args, global,
                [](const GalleryArgs& a) {
                  const Gallery source =
                      Gallery::Open(a.gallery, Gallery::Mode::kReadOnly);
                  source.Export(a.folder);
                  PrintSummary("exported", source, a.folder);
                })
      ->add_option("--out", args->folder, "the folder (new or empty)")
      ->required();
  AddSubcommand(gallery, "import",
                "create --gallery from a folder written by `gallery export`",
                args, global,
                [](const GalleryArgs& a) {
                  const Gallery imported = Gallery::Import(a.folder, a.gallery);
                  PrintSummary("imported", imported, a.folder);
                })
      ->add_option("DIR", args->folder, "the exported folder")
      ->required();
}

}  // namespace objrec::cli
