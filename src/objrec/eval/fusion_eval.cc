#include "objrec/eval/fusion_eval.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/progress.h"
#include "objrec/core/random.h"
#include "objrec/fusion/cross_validation.h"
#include "objrec/fusion/score_features.h"

namespace objrec {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

constexpr uint64_t kUnknownSeed = 0x0bad;
constexpr uint64_t kFusionSeed = 0xf05e;
constexpr uint64_t kCrossObjectSeed = 0xc05e;
// An open set leaves at least this many objects in the gallery.
constexpr int kMinKnownObjects = 2;

// The objects left out of the gallery in split `index`.
std::set<ObjectId> UnknownObjects(const LabelSet& labels, double fraction,
                                  uint64_t seed, int index) {
  std::set<ObjectId> unknown;
  if (fraction <= 0) return unknown;
  const int count =
      std::max(1, static_cast<int>(std::lround(fraction * labels.size())));
  std::vector<ObjectId> ids(labels.size());
  for (int i = 0; i < labels.size(); ++i) ids[i] = i;
  std::mt19937_64 rng(MixSeed(seed, kUnknownSeed, index));
  std::shuffle(ids.begin(), ids.end(), rng);
  unknown.insert(
      ids.begin(),
      ids.begin() + std::min(count, labels.size() - kMinKnownObjects));
  return unknown;
}

// The scores of every test candidate by every recognizer, over `gallery`,
// and the mean time per candidate of each recognizer.
struct TestScores {
  std::vector<std::vector<Scores>> scores;  // [test][recognizer]
  std::vector<double> ms;                   // [recognizer]
};

TestScores ScoreTests(const std::vector<const Candidate*>& tests,
                      const std::vector<std::unique_ptr<Recognizer>>& models,
                      const LabelSet& gallery, ThreadPool& pool,
                      const std::string& stage,
                      const ProgressCallback& progress) {
  TestScores out;
  const int n = static_cast<int>(tests.size());
  ProgressCounter counter(progress, stage, n);
  out.scores.assign(n, std::vector<Scores>(models.size()));
  std::vector<std::vector<double>> ms(n, std::vector<double>(models.size()));
  pool.ParallelFor(n, [&](int t) {
    for (size_t r = 0; r < models.size(); ++r) {
      const auto begin = Clock::now();
      const Recognizer& model = *models[r];
      out.scores[t][r] =
          model.Labels().empty()
              ? Scores::CannotScore(gallery.size(), Polarity::kSimilarity)
              : MapScores(model.Score(*tests[t]), model.Labels(), gallery);
      ms[t][r] = 1000.0 * Seconds(begin);
    }
    counter.Step();
  });
  out.ms.assign(models.size(), 0.0);
  for (const auto& row : ms)
    for (size_t r = 0; r < row.size(); ++r) out.ms[r] += row[r] / n;
  return out;
}

// The cross-object fusions (FusionEvalOptions::cross_object_views): models[h]
// learned from the named views of the objects outside half h
// (AlternateHalf).
struct CrossObjectFusions {
  std::string name;  // The row's name.
  std::array<FusionModel, 2> models;
  std::vector<FusionEvalResults::CrossObjectHalf> halves;
};

CrossObjectFusions TrainCrossObjectFusions(
    const std::vector<View>& views, const LabelSet& labels,
    const std::vector<std::string>& specs, const RecognizerRegistry& registry,
    const FusionEvalOptions& options, ThreadPool& pool,
    const ProgressCallback& progress) {
  if (labels.size() < 4)
    throw Error("fusion eval: a cross-object fusion needs at least 4 objects");
  const std::set<std::string> names(options.cross_object_views.begin(),
                                    options.cross_object_views.end());
  CrossObjectFusions out;
  std::string list;
  for (const std::string& name : options.cross_object_views)
    list += (list.empty() ? "" : ",") + name;
  out.name = options.fusions[0].Name() + " (other objects, views " + list + ")";
  for (int h = 0; h < 2; ++h) {
    std::vector<View> train;
    std::vector<int> found(labels.size(), 0);
    for (const View& v : views) {
      const ObjectId id = labels.Id(v.label);
      if (AlternateHalf(id) != h && names.count(v.view_name)) {
        train.push_back(v);
        ++found[id];
      }
    }
    FusionEvalResults::CrossObjectHalf& half = out.halves.emplace_back();
    for (ObjectId id = 0; id < labels.size(); ++id) {
      if (AlternateHalf(id) == h) {
        half.tested.push_back(labels.Label(id));
        continue;
      }
      if (found[id] != static_cast<int>(names.size()))
        throw Error("object " + labels.Label(id) + " has " +
                    std::to_string(found[id]) + " of the " +
                    std::to_string(names.size()) + " cross-object views");
      half.learned.push_back(labels.Label(id));
    }
    const auto start = Clock::now();
    const TrainingContext context{
        &pool, MixSeed(options.protocol.seed, kCrossObjectSeed, h), progress};
    const OutOfFoldTraining trained = TrainRecognizersOutOfFold(
        train, specs, registry, options.stacking, context);
    if (h == 1 && trained.specs != out.models[0].recognizers())
      throw Error(
          "fusion eval: the two halves of a cross-object fusion train "
          "different recognizers");
    out.models[h] = FusionModel(options.fusions[0]);
    out.models[h].Train(trained.samples, context.Derive(kFusionSeed));
    OBJREC_LOG_INFO(
        "{}: the fusion of half {} learned from {} views of the other {} "
        "objects in {:.1f} s (threshold {:.4f})",
        out.name, h, train.size(), half.learned.size(), Seconds(start),
        out.models[h].threshold());
  }
  return out;
}

// (threshold, accept rate of knowns) points and the AUROC of best
// confidences.
std::vector<std::pair<double, double>> RocCurve(
    const std::vector<double>& known, const std::vector<double>& unknown) {
  std::vector<double> thresholds(known);
  thresholds.insert(thresholds.end(), unknown.begin(), unknown.end());
  std::sort(thresholds.begin(), thresholds.end(), std::greater<double>());
  thresholds.erase(std::unique(thresholds.begin(), thresholds.end()),
                   thresholds.end());
  std::vector<std::pair<double, double>> roc = {{0.0, 0.0}};
  for (double t : thresholds) {
    const double fa = std::count_if(unknown.begin(), unknown.end(),
                                    [&](double v) { return v >= t; }) /
                      static_cast<double>(std::max<size_t>(1, unknown.size()));
    const double ta = std::count_if(known.begin(), known.end(),
                                    [&](double v) { return v >= t; }) /
                      static_cast<double>(std::max<size_t>(1, known.size()));
    roc.emplace_back(fa, ta);
  }
  roc.emplace_back(1.0, 1.0);
  return roc;
}

}  // namespace

void FusionEvalOptions::Check() const {
  protocol.Check();
  stacking.Check();
  if (fusions.empty() && !pretrained)
    throw Error("fusion eval: no fusion to evaluate");
  for (const FusionOptions& f : fusions) {
    f.Check();
    CheckStackingFitsFusion(stacking, f);
  }
  RequireInRange("fusion eval: the unknown fraction", unknown_fraction, 0.0,
                 0.9);
  if (cv_folds < 0 || cv_folds == 1 || cv_folds > 50)
    throw Error("fusion eval: cross-validation folds must be 0 or in [2, 50]");
  for (const ClassifierOptions& c : cv_grid) c.Check();
  if (!cross_object_views.empty()) {
    if (fusions.empty() || !fusions[0].Shared())
      throw Error(
          "fusion eval: a cross-object fusion needs a first fusion shared by "
          "all objects (object features)");
    const std::set<std::string> unique(cross_object_views.begin(),
                                       cross_object_views.end());
    if (unique.size() != cross_object_views.size() || unique.count(""))
      throw Error("fusion eval: the cross-object views must be distinct names");
  }
}

double Auroc(const std::vector<double>& known_scores,
             const std::vector<double>& unknown_scores) {
  if (known_scores.empty() || unknown_scores.empty()) return 0.0;
  std::vector<double> unknown = unknown_scores;
  std::sort(unknown.begin(), unknown.end());
  double sum = 0;
  for (double k : known_scores) {
    const auto lower = std::lower_bound(unknown.begin(), unknown.end(), k);
    const auto upper = std::upper_bound(unknown.begin(), unknown.end(), k);
    sum += (lower - unknown.begin()) + 0.5 * (upper - lower);
  }
  return sum / (static_cast<double>(known_scores.size()) * unknown.size());
}

FusionEvalResults RunFusionEval(const std::vector<View>& views,
                                const RecognizerRegistry& registry,
                                const std::vector<std::string>& specs_in,
                                const FusionEvalOptions& options,
                                ThreadPool& pool,
                                const ProgressCallback& progress) {
  options.Check();
  if (views.empty()) throw Error("fusion eval: no views");
  const std::vector<std::string> specs =
      specs_in.empty() ? DefaultRecognizerSpecsFor(views) : specs_in;
  for (const std::string& spec : specs) registry.Create(spec);
  std::vector<std::string> names;
  for (const View& v : views) names.push_back(v.label);
  const LabelSet labels(names);
  if (options.unknown_fraction > 0 && labels.size() <= kMinKnownObjects)
    throw Error("fusion eval: an open set needs at least " +
                std::to_string(kMinKnownObjects + 1) + " objects (" +
                std::to_string(kMinKnownObjects) +
                " stay known), the views have " +
                std::to_string(labels.size()));
  const std::vector<ViewsSplit> splits =
      MakeViewsSplits(views, labels, options.protocol);
  const std::vector<Candidate> rotated =
      options.protocol.rotate ? RotatedTestCopies(views, options.protocol, pool)
                              : std::vector<Candidate>();
  std::optional<FusionModel> pretrained;
  if (options.pretrained) {
    pretrained.emplace();
    pretrained->Load(*options.pretrained);
  }
  std::optional<CrossObjectFusions> cross_object;
  if (!options.cross_object_views.empty())
    cross_object = TrainCrossObjectFusions(views, labels, specs, registry,
                                           options, pool, progress);

  FusionEvalResults results;
  if (cross_object) results.cross_object_halves = cross_object->halves;
  for (size_t s = 0; s < splits.size(); ++s) {
    const ViewsSplit& split = splits[s];
    const uint64_t seed = options.protocol.seed;
    const std::set<ObjectId> unknown = UnknownObjects(
        labels, options.unknown_fraction, seed, static_cast<int>(s));
    std::vector<View> train;
    for (int i : split.train)
      if (!unknown.count(labels.Id(views[i].label))) train.push_back(views[i]);
    std::vector<int> known_tests, unknown_tests;
    for (int i : split.test)
      if (!unknown.count(labels.Id(views[i].label))) known_tests.push_back(i);
    for (int i = 0; i < static_cast<int>(views.size()); ++i)
      if (unknown.count(labels.Id(views[i].label))) unknown_tests.push_back(i);

    // Out-of-fold training of the recognizers that can learn from the
    // views (pipeline), timed per recognizer.
    const TrainingContext context{&pool, seed, progress};
    OutOfFoldTraining trained = TrainRecognizersOutOfFold(
        train, specs, registry, options.stacking, context);
    const std::vector<std::string>& used = trained.specs;
    const std::vector<std::unique_ptr<Recognizer>>& models =
        trained.recognizers;
    const std::vector<double>& train_s = trained.train_s;
    const FusionSamples& samples = trained.samples;
    results.recognizers = used;
    if (pretrained && pretrained->recognizers() != used)
      throw Error(
          "the pretrained fusion model expects other recognizers than the "
          "ones of this evaluation");
    if (cross_object && cross_object->models[0].recognizers() != used)
      throw Error(
          "fusion eval: the cross-object fusion learned other recognizers "
          "than the gallery's (some cannot learn from its views)");
    const LabelSet& gallery = samples.labels;
    // How well each recognizer names the training samples it scored out of
    // fold, beside its test top-1 below: the fusion learns from these.
    for (size_t r = 0; r <= used.size(); ++r) {
      int right = 0;
      for (size_t i = 0; i < samples.scores.size(); ++i) {
        const Scores scores =
            r < used.size() ? samples.scores[i][r]
                            : AverageOfStandardizedScores(samples.scores[i]);
        right += scores.Named() == samples.truth[i];
      }
      OBJREC_LOG_INFO("{}: out-of-fold top-1 {:.4f} on the {} training samples",
                      r < used.size() ? used[r] : std::string("average"),
                      static_cast<double>(right) / samples.scores.size(),
                      samples.scores.size());
    }
    double all_train_s = 0;
    for (double t : train_s) all_train_s += t;

    std::vector<FusionModel> fusions;
    std::vector<double> fusion_train_s;
    for (size_t f = 0; f < options.fusions.size(); ++f) {
      const auto start = Clock::now();
      FusionModel model(options.fusions[f]);
      model.Train(samples, context.Derive(kFusionSeed, f));
      fusion_train_s.push_back(Seconds(start));
      OBJREC_LOG_INFO(
          "{}: trained on {} samples in {:.2f} s (threshold {:.4f})",
          options.fusions[f].Name(), samples.scores.size(),
          fusion_train_s.back(), model.threshold());
      fusions.push_back(std::move(model));
    }
    if (options.cv_folds > 0 && s == 0) {
      const std::vector<ClassifierOptions> grid =
          options.cv_grid.empty() ? PaperAGrid() : options.cv_grid;
      // The grid replaces the classifier: fusions that differ only in it
      // are cross-validated once.
      std::set<std::string> done;
      for (const FusionOptions& base : options.fusions) {
        FusionOptions key = base;
        key.classifier = ClassifierOptions();
        if (!done.insert(key.Name()).second) continue;
        for (const ClassifierOptions& c : grid) {
          FusionOptions cv = base;
          cv.classifier = c;
          const auto start = Clock::now();
          const CrossValidationResult r =
              CrossValidate(samples, cv, options.cv_folds, context);
          CrossValidationRow row{cv.Name(), c.ToString(), r.mean_f1, r.top1,
                                 Seconds(start)};
          OBJREC_LOG_INFO("cross-validation {} {}: mean F {:.4f}, top-1 {:.4f}",
                          row.fusion, row.classifier, row.mean_f1, row.top1);
          results.cross_validation.push_back(row);
        }
      }
    }

    for (int condition = 0; condition < (options.protocol.rotate ? 2 : 1);
         ++condition) {
      std::vector<const Candidate*> tests;
      for (const std::vector<int>* list : {&known_tests, &unknown_tests})
        for (int i : *list)
          tests.push_back(condition == 0 ? &views[i].candidate : &rotated[i]);
      const TestScores scored = ScoreTests(
          tests, models, gallery, pool,
          condition == 0 ? "scoring test views" : "scoring rotated test views",
          progress);
      const int n = static_cast<int>(tests.size());
      const int known = static_cast<int>(known_tests.size());
      std::vector<int> truth(known);
      for (int t = 0; t < known; ++t)
        truth[t] = labels.Id(views[known_tests[t]].label);
      // One answers record per test view, filled by add_row.
      const size_t first_answer = results.answers.size();
      const bool first_columns = results.answer_names.empty();
      for (int t = 0; t < n; ++t) {
        const View& v =
            views[t < known ? known_tests[t] : unknown_tests[t - known]];
        ViewAnswers a;
        a.train_views = split.train_views;
        a.run = split.run;
        a.condition = condition == 0 ? "upright" : "rotated";
        a.source = v.source.empty() ? v.label + "__" + v.view_name : v.source;
        a.truth = v.label;
        a.known = t < known;
        results.answers.push_back(std::move(a));
      }
      // `named` and `second` (the runner-up, -1 for none): per test view
      // (known ones first); `confidences`: a fusion's best and second
      // confidence per view, else null.
      auto add_row =
          [&](const std::string& name, const std::vector<ObjectId>& named,
              const std::vector<ObjectId>& second, double row_train_s,
              double score_ms,
              const std::vector<std::pair<double, double>>* confidences) {
            std::vector<int> predicted(known, -1);
            for (int t = 0; t < known; ++t)
              if (named[t] >= 0)
                predicted[t] = labels.Id(gallery.Label(named[t]));
            for (ViewsEvalResult& row :
                 MakeViewsEvalRows(name, condition, split, truth, predicted,
                                   labels.size(), row_train_s, score_ms))
              results.rows.push_back(std::move(row));
            if (first_columns) results.answer_names.push_back(name);
            auto label = [&](ObjectId o) {
              return o >= 0 ? gallery.Label(o) : std::string();
            };
            const double nan = std::numeric_limits<double>::quiet_NaN();
            for (int t = 0; t < n; ++t) {
              ViewAnswers& a = results.answers[first_answer + t];
              a.named.push_back(label(named[t]));
              a.second.push_back(label(second[t]));
              a.confidence.push_back(confidences ? (*confidences)[t].first
                                                 : nan);
              a.second_confidence.push_back(
                  confidences ? (*confidences)[t].second : nan);
            }
          };
      // The answer and runner-up of a recognizer or the average.
      auto add_scores_row = [&](const std::string& name,
                                const std::function<Scores(int)>& scores_of,
                                double row_train_s, double score_ms) {
        std::vector<ObjectId> named(n), second(n);
        for (int t = 0; t < n; ++t) {
          const Scores scores = scores_of(t);
          named[t] = scores.Named();
          const std::vector<ObjectId> ranking = scores.Ranking();
          second[t] = ranking.size() > 1 ? ranking[1] : -1;
        }
        add_row(name, named, second, row_train_s, score_ms, nullptr);
      };
      double all_ms = 0;
      for (size_t r = 0; r < models.size(); ++r) {
        add_scores_row(
            used[r], [&](int t) { return scored.scores[t][r]; }, train_s[r],
            scored.ms[r]);
        all_ms += scored.ms[r];
      }
      add_scores_row(
          "average",
          [&](int t) { return AverageOfStandardizedScores(scored.scores[t]); },
          all_train_s, all_ms);
      // Per fusion row, the model of each half of the objects (the same
      // but for the cross-object row), and each test view's half.
      std::vector<std::array<const FusionModel*, 2>> applied;
      std::vector<std::string> applied_names;
      std::vector<double> applied_train_s;
      for (size_t f = 0; f < fusions.size(); ++f) {
        applied.push_back({&fusions[f], &fusions[f]});
        applied_names.push_back(options.fusions[f].Name());
        applied_train_s.push_back(all_train_s + fusion_train_s[f]);
      }
      if (pretrained) {
        applied.push_back({&*pretrained, &*pretrained});
        applied_names.push_back(pretrained->options().Name() + " (pretrained)");
        applied_train_s.push_back(all_train_s);
      }
      if (cross_object) {
        applied.push_back({&cross_object->models[0], &cross_object->models[1]});
        applied_names.push_back(cross_object->name);
        applied_train_s.push_back(all_train_s);
      }
      std::vector<int> half(n);
      for (int t = 0; t < n; ++t)
        half[t] =
            AlternateHalf(labels.Id(results.answers[first_answer + t].truth));
      for (size_t f = 0; f < applied.size(); ++f) {
        auto model = [&](int t) -> const FusionModel& {
          return *applied[f][half[t]];
        };
        std::vector<std::vector<double>> confidences(n);
        std::vector<double> ms(n);
        pool.ParallelFor(n, [&](int t) {
          const auto begin = Clock::now();
          confidences[t] = model(t).Confidences(scored.scores[t]);
          ms[t] = 1000.0 * Seconds(begin);
        });
        double fusion_ms = 0;
        for (double m : ms) fusion_ms += m / std::max(1, n);
        std::vector<ObjectId> named(n), second(n, -1);
        std::vector<std::pair<double, double>> best_two(n, {0.0, 0.0});
        for (int t = 0; t < n; ++t) {
          const FusionDecision d =
              FusionModel::DecideFrom(confidences[t], model(t).threshold());
          named[t] = d.object;
          best_two[t].first = d.confidence;
          if (d.ranking.size() > 1) {
            second[t] = d.ranking[1].object;
            best_two[t].second = d.ranking[1].confidence;
          }
        }
        add_row(applied_names[f], named, second, applied_train_s[f],
                all_ms + fusion_ms, &best_two);
        if (unknown_tests.empty()) continue;
        OpenSetResult open;
        open.name = applied_names[f];
        open.train_views = split.train_views;
        open.run = split.run;
        open.known = known;
        open.unknown = n - known;
        // Row 1: each view's model's own threshold (the cross-object row
        // reports the mean of its two).
        for (int k = 0; k < 2; ++k) {
          OpenSetResult::AtThreshold at;
          at.threshold = k == 0 ? 0.02
                                : 0.5 * (applied[f][0]->threshold() +
                                         applied[f][1]->threshold());
          int right = 0, answered = 0, rejected = 0;
          for (int t = 0; t < n; ++t) {
            const ObjectId o =
                FusionModel::DecideFrom(confidences[t],
                                        k == 0 ? 0.02 : model(t).threshold())
                    .object;
            if (t < known) {
              answered += o >= 0;
              right += o >= 0 && labels.Id(gallery.Label(o)) == truth[t];
            } else {
              rejected += o < 0;
            }
          }
          at.known_top1 = static_cast<double>(right) / std::max(1, known);
          at.known_coverage =
              static_cast<double>(answered) / std::max(1, known);
          at.unknown_rejected =
              static_cast<double>(rejected) / std::max(1, n - known);
          at.unknown_named = 1.0 - at.unknown_rejected;
          open.thresholds.push_back(at);
        }
        std::vector<double> known_best, unknown_best;
        for (int t = 0; t < n; ++t)
          (t < known ? known_best : unknown_best).push_back(best_two[t].first);
        open.auroc = Auroc(known_best, unknown_best);
        open.roc = RocCurve(known_best, unknown_best);
        OBJREC_LOG_INFO(
            "{} {}: open set, AUROC {:.4f}; at {:.3f} {:.3f} of unknowns "
            "rejected, known top-1 {:.4f}",
            open.name, condition == 0 ? "upright" : "rotated", open.auroc,
            open.thresholds.back().threshold,
            open.thresholds.back().unknown_rejected,
            open.thresholds.back().known_top1);
        if (condition == 0) results.open_set.push_back(open);
      }
    }
    if (s + 1 == splits.size())
      for (const FusionModel& model : fusions)
        results.fusion_models.push_back(model.Save());
  }
  return results;
}

cv::Mat PlotRoc(const std::vector<OpenSetResult>& results,
                const std::string& title) {
  const int width = 760, height = 600, left = 70, right = 250, top = 50,
            bottom = 60;
  const int pw = width - left - right, ph = height - top - bottom;
  cv::Mat plot(height, width, CV_8UC3, cv::Scalar::all(255));
  const cv::Scalar black(0, 0, 0), grid(220, 220, 220);
  auto px = [&](double x) { return left + static_cast<int>(x * pw); };
  auto py = [&](double y) { return top + static_cast<int>((1 - y) * ph); };
  for (int k = 0; k <= 10; ++k) {
    const double v = k / 10.0;
    cv::line(plot, {left, py(v)}, {left + pw, py(v)}, grid, 1);
    cv::line(plot, {px(v), top}, {px(v), top + ph}, grid, 1);
    char text[16];
    std::snprintf(text, sizeof text, "%.1f", v);
    cv::putText(plot, text, {left - 35, py(v) + 5}, cv::FONT_HERSHEY_SIMPLEX,
                0.45, black, 1, cv::LINE_AA);
    cv::putText(plot, text, {px(v) - 10, top + ph + 20},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  cv::rectangle(plot, {left, top}, {left + pw, top + ph}, black, 1);
  cv::line(plot, {px(0), py(0)}, {px(1), py(1)}, grid, 1);
  cv::putText(plot, "unknown views accepted (false-accept rate)",
              {left + 40, height - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
              cv::LINE_AA);
  cv::putText(plot, title + ": known vs unknown", {left, 30},
              cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  const cv::Scalar palette[] = {{180, 119, 31},
                                {14, 127, 255},
                                {44, 160, 44},
                                {40, 39, 214},
                                {189, 103, 148}};
  std::set<std::string> drawn;
  int legend_y = top + 10, colour = 0;
  for (const OpenSetResult& r : results) {
    if (!drawn.insert(r.name).second) continue;
    const cv::Scalar c = palette[colour++ % 5];
    for (size_t i = 1; i < r.roc.size(); ++i)
      cv::line(plot, {px(r.roc[i - 1].first), py(r.roc[i - 1].second)},
               {px(r.roc[i].first), py(r.roc[i].second)}, c, 2, cv::LINE_AA);
    char label[160];
    std::snprintf(label, sizeof label, "%s %.3f", r.name.c_str(), r.auroc);
    cv::line(plot, {left + pw + 10, legend_y}, {left + pw + 35, legend_y}, c,
             2);
    cv::putText(plot, label, {left + pw + 40, legend_y + 4},
                cv::FONT_HERSHEY_SIMPLEX, 0.38, black, 1, cv::LINE_AA);
    legend_y += 20;
  }
  return plot;
}

std::string FusionAnswersCsv(const FusionEvalResults& results) {
  // A CSV field in quotes, inner quotes doubled.
  auto quoted = [](const std::string& text) {
    std::string out = "\"";
    for (char c : text) {
      if (c == '"') out += '"';
      out += c;
    }
    return out + "\"";
  };
  // The recognizers and the average come first, then the fusions.
  auto is_fusion = [&](size_t k) { return k > results.recognizers.size(); };
  std::string csv = "train_views,run,condition,view,truth,known";
  for (size_t k = 0; k < results.answer_names.size(); ++k) {
    const std::string& name = results.answer_names[k];
    csv += "," + quoted(name) + "," + quoted(name + " second");
    if (is_fusion(k))
      csv += "," + quoted(name + " confidence") + "," +
             quoted(name + " second confidence");
  }
  csv += "\n";
  for (const ViewAnswers& a : results.answers) {
    csv += std::to_string(a.train_views) + "," + std::to_string(a.run) + "," +
           a.condition + "," + quoted(a.source) + "," + quoted(a.truth) + "," +
           (a.known ? "1" : "0");
    for (size_t k = 0; k < a.named.size(); ++k) {
      // Piece by piece: "," + a temporary trips GCC 12's -Wrestrict (a
      // false positive in its inlined string insert).
      csv += ',';
      csv += quoted(a.named[k]);
      csv += ',';
      csv += quoted(a.second[k]);
      if (is_fusion(k)) {
        char value[64];
        std::snprintf(value, sizeof value, ",%.4f,%.4f", a.confidence[k],
                      a.second_confidence[k]);
        csv += value;
      }
    }
    csv += "\n";
  }
  return csv;
}

std::string OpenSetCsv(const std::vector<OpenSetResult>& results) {
  std::string csv =
      "fusion,train_views,run,known,unknown,threshold,known_top1,known_"
      "coverage,unknown_rejected,unknown_named,auroc\n";
  for (const OpenSetResult& r : results)
    for (const OpenSetResult::AtThreshold& t : r.thresholds) {
      char line[256];
      std::snprintf(
          line, sizeof line, ",%d,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n",
          r.train_views, r.run, r.known, r.unknown, t.threshold, t.known_top1,
          t.known_coverage, t.unknown_rejected, t.unknown_named, r.auroc);
      csv += "\"" + r.name + "\"" + line;
    }
  return csv;
}

std::string CrossValidationCsv(const std::vector<CrossValidationRow>& rows) {
  std::string csv = "fusion,classifier,mean_f1,top1,train_s\n";
  for (const CrossValidationRow& row : rows) {
    char line[128];
    std::snprintf(line, sizeof line, ",%.4f,%.4f,%.2f\n", row.mean_f1, row.top1,
                  row.train_s);
    csv += "\"" + row.fusion + "\",\"" + row.classifier + "\"" + line;
  }
  return csv;
}

}  // namespace objrec
