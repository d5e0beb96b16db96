#include "objrec/eval/demo.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <random>
#include <set>

#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/random.h"
#include "objrec/io/annotate.h"
#include "objrec/io/frame_io.h"
#include "objrec/io/image_io.h"
#include "objrec/io/output.h"
#include "objrec/io/result_json.h"
#include "objrec/synth/object_model.h"
#include "objrec/synth/render.h"
#include "objrec/synth/scene.h"

namespace objrec {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr uint64_t kTeachSeed = 0x7eac;
constexpr uint64_t kSceneSeed = 0x5ce7e;
// A candidate shows a ground-truth object when that object covers at least
// this fraction of its mask; an object in view counts as missed when no
// candidate shows it and at least this many of its colour pixels are
// visible.
constexpr double kMinMaskFraction = 0.5;
constexpr int kMinVisiblePixels = 400;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// The index into `objects` of the object under most of the candidate's
// mask (colour grid), or -1 for the table or background.
int ShownObject(const CandidateResult& c, const cv::Mat& color_labels,
                const std::vector<ObjectGroundTruth>& objects) {
  const cv::Rect box =
      c.bbox & cv::Rect(0, 0, color_labels.cols, color_labels.rows);
  if (box != c.bbox || c.mask.size() != c.bbox.size()) return -1;
  std::map<int, int> votes;
  int area = 0;
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x)
      if (c.mask.at<uint8_t>(y, x)) {
        ++area;
        ++votes[color_labels.at<int>(box.y + y, box.x + x)];
      }
  for (size_t i = 0; i < objects.size(); ++i) {
    const auto it = votes.find(objects[i].label_value);
    if (it != votes.end() && it->second >= kMinMaskFraction * area)
      return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

void DemoOptions::Check() const {
  if (out_dir.empty()) throw Error("demo: no output folder");
  RequireInRange("demo: taught objects", taught_objects, 2, 30);
  RequireInRange("demo: untaught objects", untaught_objects, 0, 10);
  if (scenes < 0 || untaught_scenes < 0 || scenes + untaught_scenes < 1 ||
      scenes + untaught_scenes > 100)
    throw Error("demo: scenes must be in [1, 100] in all");
  if (objects_per_scene < 1 || objects_per_scene > taught_objects)
    throw Error("demo: objects per scene must be in [1, taught objects]");
  if (untaught_scenes > 0 && objects_per_scene < untaught_objects)
    throw Error("demo: objects per scene must hold every untaught object");
  if (!(color_scale == 0 || (color_scale >= 1 && color_scale <= 4)))
    throw Error("demo: color scale must be 0 (registered) or in [1, 4]");
  training.Check();
  input.Check();
}

double DemoObjectScore::F1() const {
  const int denominator =
      2 * true_positives + false_positives + false_negatives;
  return denominator == 0 ? 0.0 : 2.0 * true_positives / denominator;
}

DemoReport RunDemo(const DemoOptions& options, ThreadPool* pool,
                   const ProgressCallback& progress) {
  options.Check();
  const TrainingContext context(pool, options.seed, progress);
  const std::string out = options.out_dir;
  CreateOutputFolder(out);
  for (const char* sub : {"/teach", "/scenes", "/annotated"})
    CreateOutputFolder(out + sub);
  const std::string gallery_path = out + "/gallery.db";
  for (const char* suffix : {"", "-wal", "-shm"})
    fs::remove(gallery_path + suffix);

  DemoReport report;
  const int k = options.taught_objects;
  const std::vector<ObjectModel> catalog =
      MakeCatalog(k + options.untaught_objects, options.seed);
  for (int i = 0; i < static_cast<int>(catalog.size()); ++i)
    (i < k ? report.taught : report.untaught).push_back(catalog[i].label);
  SceneOptions scene_options;
  scene_options.separate_color_camera = options.color_scale > 0;
  if (options.color_scale > 0) scene_options.color_scale = options.color_scale;

  // Teach: one view per object, cut out by the segmenter, named by label.
  auto start = Clock::now();
  Gallery gallery = Gallery::Create(gallery_path);
  std::vector<std::string> teach_paths;
  std::map<std::string, std::string> name_of;
  for (int i = 0; i < k; ++i) {
    context.Report("rendering the teaching views", i, k);
    const SceneSpec spec = TrainingViewScene(
        catalog, i, MixSeed(options.seed, kTeachSeed, i), scene_options);
    const std::string path = out + "/teach/" + catalog[i].label;
    WriteFrameFolder(Render(spec, catalog).frame, path);
    teach_paths.push_back(path);
    name_of[path] = catalog[i].label;
  }
  context.Report("rendering the teaching views", k, k);
  LearnOptions learn;
  learn.input = options.input;
  learn.labelled_by = "demo";
  const std::vector<LearnedInput> learned = LearnFromInputs(
      gallery, PathInputs(teach_paths),
      [&](const InputCandidates& input, const cv::Mat&) {
        // The person names the robot's largest candidate.
        CandidateNames names(input.candidates.size());
        names[0] = name_of.at(input.input);
        return names;
      },
      learn);
  for (const LearnedInput& l : learned)
    if (l.named.empty())
      throw Error(l.input + ": the segmenter found nothing to teach");
  report.teach_s = SecondsSince(start);

  // Train the recognizers and the fusion on the gallery.
  start = Clock::now();
  const RecognizerRegistry registry = DefaultRecognizerRegistry();
  report.training = TrainGallery(gallery, options.training, registry, context);
  const RecognitionModel model = LoadGalleryModel(gallery, registry);
  report.train_s = SecondsSince(start);

  // New scenes: taught objects only, then with every untaught one.
  const int n_scenes = options.scenes + options.untaught_scenes;
  std::vector<std::string> scene_paths;
  std::vector<RenderedScene> rendered;
  for (int s = 0; s < n_scenes; ++s) {
    context.Report("rendering the test scenes", s, n_scenes);
    const bool with_untaught = s >= options.scenes;
    std::vector<int> pool_models;  // Catalog indices to draw from.
    std::vector<int> fixed;        // Always in the scene.
    for (int i = 0; i < k; ++i) pool_models.push_back(i);
    if (with_untaught)
      for (int i = k; i < static_cast<int>(catalog.size()); ++i)
        fixed.push_back(i);
    // RandomScene draws distinct models of its catalog: give it the fixed
    // ones and enough drawn taught ones, then map back to the catalog.
    std::mt19937_64 rng(MixSeed(options.seed, kSceneSeed, s));
    std::shuffle(pool_models.begin(), pool_models.end(), rng);
    std::vector<int> chosen = fixed;
    for (int i : pool_models) {
      if (static_cast<int>(chosen.size()) >= options.objects_per_scene) break;
      chosen.push_back(i);
    }
    std::vector<ObjectModel> sub;
    for (int i : chosen) sub.push_back(catalog[i]);
    SceneOptions this_scene = scene_options;
    this_scene.occlusion = s % 2 == 1;
    SceneSpec spec =
        RandomScene(sub, static_cast<int>(sub.size()),
                    MixSeed(options.seed, kSceneSeed + 1, s), this_scene);
    for (PlacedObject& o : spec.objects) o.model = chosen[o.model];
    char name[32];
    std::snprintf(name, sizeof name, "/scenes/scene_%03d", s);
    scene_paths.push_back(out + name);
    rendered.push_back(Render(spec, catalog));
    WriteFrameFolder(rendered.back().frame, scene_paths.back());
  }
  context.Report("rendering the test scenes", n_scenes, n_scenes);

  // Recognize them as a robot would: frame folder in, named objects out.
  RecognitionOptions recognition_options;
  recognition_options.input = options.input;
  const Recognition recognition(model, recognition_options);
  int done = 0;
  report.results = recognition.RecognizeAll(
      PathInputs(scene_paths), pool,
      [&](const InputResult& result, const cv::Mat& color) {
        context.Report("recognizing the test scenes", ++done, n_scenes);
        if (result.status != "ok") return;
        WriteImage(out + "/annotated/" +
                       fs::path(result.input).filename().string() + ".png",
                   DrawRecognition(color, result.candidates));
      });
  WriteRecognitionResults(out + "/results.json", report.results,
                          recognition.threshold());

  // Score against the ground truth.
  std::map<std::string, DemoObjectScore> scores;
  for (const std::string& name : report.taught) scores[name].name = name;
  const std::set<std::string> taught(report.taught.begin(),
                                     report.taught.end());
  for (int s = 0; s < n_scenes; ++s) {
    const InputResult& result = report.results[s];
    if (result.status != "ok") throw Error(result.input + ": " + result.error);
    report.scene_ms.push_back(result.read_ms + result.segment_ms +
                              result.recognize_ms);
    const RenderedScene& scene = rendered[s];
    std::set<int> shown, found;
    for (const CandidateResult& c : result.candidates) {
      const int object = ShownObject(c, scene.color_labels, scene.objects);
      const std::string truth =
          object >= 0 ? scene.objects[object].label : std::string();
      if (object >= 0) shown.insert(object);
      OBJREC_LOG_DEBUG("scene {} candidate {}: shows {}, named {} ({:.3f})", s,
                       c.id, truth.empty() ? "no object" : truth,
                       c.label ? *c.label : "unknown", c.confidence);
      if (taught.count(truth)) {
        // A second candidate named right (an object cut in two) is a
        // false positive.
        if (c.label == truth && found.insert(object).second) {
          scores[truth].true_positives++;
          continue;
        }
        if (c.label == truth) {
          scores[truth].false_positives++;
          continue;
        }
        scores[truth].false_negatives++;
        if (!c.label) report.taught_rejected++;
      } else if (!truth.empty()) {
        report.untaught_candidates++;
        (c.label ? report.untaught_named : report.untaught_rejected)++;
      }
      if (c.label) scores[*c.label].false_positives++;
    }
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      const ObjectGroundTruth& o = scene.objects[i];
      if (shown.count(static_cast<int>(i)) || !taught.count(o.label) ||
          o.visible_color_pixels < kMinVisiblePixels)
        continue;
      scores[o.label].false_negatives++;
      report.missed++;
    }
  }
  for (const std::string& name : report.taught) {
    report.objects.push_back(scores[name]);
    report.mean_f1 += scores[name].F1() / report.taught.size();
  }
  return report;
}

}  // namespace objrec
