#include "objrec/eval/views_eval.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/progress.h"
#include "objrec/core/random.h"
#include "objrec/features/image_rotation.h"
#include "objrec/io/dataset.h"
#include "objrec/io/image_io.h"
#include "objrec/io/output.h"

namespace objrec {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

}  // namespace

std::vector<ViewsSplit> MakeViewsSplits(const std::vector<View>& views,
                                        const LabelSet& labels,
                                        const ViewsProtocolOptions& options) {
  std::vector<std::vector<int>> by_object(labels.size());
  for (int i = 0; i < static_cast<int>(views.size()); ++i)
    by_object[labels.Id(views[i].label)].push_back(i);
  std::vector<ViewsSplit> splits;
  if (!options.fixed_views.empty()) {
    const std::set<std::string> fixed(options.fixed_views.begin(),
                                      options.fixed_views.end());
    const std::set<std::string> mixed(options.mixed_views.begin(),
                                      options.mixed_views.end());
    ViewsSplit split;
    split.train_views = static_cast<int>(fixed.size());
    split.mixed_train_views = static_cast<int>(mixed.size());
    for (int k = 0; k < labels.size(); ++k) {
      const bool is_mixed = split.Mixed(k);
      const std::set<std::string>& names = is_mixed ? mixed : fixed;
      size_t found = 0;
      for (int i : by_object[k]) {
        if (names.count(views[i].view_name)) {
          split.train.push_back(i);
          ++found;
        } else {
          split.test.push_back(i);
        }
      }
      if (found != names.size())
        throw Error("object " + labels.Label(k) + " has " +
                    std::to_string(found) + " of the " +
                    std::to_string(names.size()) +
                    (is_mixed ? " mixed views" : " fixed views"));
    }
    splits.push_back(split);
    return splits;
  }
  for (int n : options.train_views) {
    for (int run = 0; run < options.runs; ++run) {
      ViewsSplit split;
      split.train_views = n;
      split.run = run;
      for (int k = 0; k < labels.size(); ++k) {
        std::vector<int> order = by_object[k];
        if (static_cast<int>(order.size()) <= n)
          throw Error("object " + labels.Label(k) + " has " +
                      std::to_string(order.size()) +
                      " views: too few to train on " + std::to_string(n) +
                      " and test");
        std::mt19937_64 rng(MixSeed(options.seed, n, run * 100003ULL + k));
        std::shuffle(order.begin(), order.end(), rng);
        split.train.insert(split.train.end(), order.begin(), order.begin() + n);
        split.test.insert(split.test.end(), order.begin() + n, order.end());
      }
      std::sort(split.train.begin(), split.train.end());
      std::sort(split.test.begin(), split.test.end());
      splits.push_back(split);
    }
  }
  return splits;
}

namespace {

void MeanStd(const std::vector<double>& v, double& mean, double& sd) {
  mean = sd = 0;
  if (v.empty()) return;
  for (double x : v) mean += x;
  mean /= v.size();
  for (double x : v) sd += (x - mean) * (x - mean);
  sd = std::sqrt(sd / v.size());
}

}  // namespace

ClassificationMetrics ComputeClassificationMetrics(
    const std::vector<int>& truth, const std::vector<int>& predicted,
    int num_objects) {
  OBJREC_CHECK(truth.size() == predicted.size(),
               "one prediction per test image");
  ClassificationMetrics m;
  m.num_test = static_cast<int>(truth.size());
  if (truth.empty()) return m;
  std::vector<int> tp(num_objects, 0), present(num_objects, 0),
      called(num_objects, 0);
  int correct = 0, answered = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    OBJREC_CHECK(truth[i] >= 0 && truth[i] < num_objects,
                 "true id out of range");
    ++present[truth[i]];
    if (predicted[i] >= 0) {
      ++called[predicted[i]];
      ++answered;
    }
    if (predicted[i] == truth[i]) {
      ++tp[truth[i]];
      ++correct;
    }
  }
  m.top1 = static_cast<double>(correct) / truth.size();
  m.coverage = static_cast<double>(answered) / truth.size();
  int classes = 0;
  for (int k = 0; k < num_objects; ++k) {
    if (present[k] == 0) continue;
    ++classes;
    const double recall = static_cast<double>(tp[k]) / present[k];
    const double precision =
        called[k] ? static_cast<double>(tp[k]) / called[k] : 0.0;
    m.mean_recall += recall;
    m.mean_f1 += precision + recall > 0
                     ? 2 * precision * recall / (precision + recall)
                     : 0.0;
  }
  m.mean_recall /= classes;
  m.mean_f1 /= classes;
  return m;
}

void ViewsProtocolOptions::Check() const {
  if (fixed_views.empty()) {
    if (train_views.empty())
      throw Error("views protocol: no numbers of training views");
    for (int n : train_views)
      if (n < 1) throw Error("views protocol: training views must be >= 1");
    if (runs < 1) throw Error("views protocol: runs must be >= 1");
  }
  if (!mixed_views.empty() && fixed_views.empty())
    throw Error("views protocol: mixed views need fixed views");
}

std::vector<Candidate> RotatedTestCopies(const std::vector<View>& views,
                                         const ViewsProtocolOptions& options,
                                         ThreadPool& pool) {
  std::vector<Candidate> rotated(views.size());
  pool.ParallelFor(static_cast<int>(views.size()), [&](int i) {
    std::mt19937_64 rng(MixSeed(options.seed, 0xa11e, i));
    const double angle =
        std::uniform_real_distribution<double>(0.0, 360.0)(rng);
    rotated[i] = RotateCandidate(views[i].candidate, angle);
  });
  return rotated;
}

std::vector<ViewsEvalResult> RunViewsEval(const std::vector<View>& views,
                                          const RecognizerRegistry& registry,
                                          const std::vector<std::string>& specs,
                                          const ViewsProtocolOptions& options,
                                          ThreadPool& pool,
                                          const ProgressCallback& progress) {
  options.Check();
  if (views.empty()) throw Error("views protocol: no views");
  if (specs.empty()) throw Error("views protocol: no recognizer");
  std::vector<std::string> names;
  for (const View& v : views) names.push_back(v.label);
  const LabelSet labels(names);
  const std::vector<ViewsSplit> splits =
      MakeViewsSplits(views, labels, options);
  std::vector<int> truth_of(views.size());
  for (size_t i = 0; i < views.size(); ++i)
    truth_of[i] = labels.Id(views[i].label);

  const std::vector<Candidate> rotated =
      options.rotate ? RotatedTestCopies(views, options, pool)
                     : std::vector<Candidate>();

  std::vector<ViewsEvalResult> results;
  for (const std::string& spec : specs) {
    for (const ViewsSplit& split : splits) {
      std::unique_ptr<Recognizer> recognizer = registry.Create(spec);
      std::vector<View> train;
      for (int i : split.train) train.push_back(views[i]);
      const auto start = Clock::now();
      recognizer->Train(train, {&pool, options.seed});
      const double train_s = Seconds(start);
      // Recognizer ids follow its own label set; map them back to ours.
      std::vector<int> to_ours(recognizer->Labels().size());
      for (int k = 0; k < recognizer->Labels().size(); ++k)
        to_ours[k] = labels.Id(recognizer->Labels().Label(k));
      for (int condition = 0; condition < (options.rotate ? 2 : 1);
           ++condition) {
        const int n = static_cast<int>(split.test.size());
        std::vector<int> truth(n), predicted(n, -1);
        std::vector<double> ms(n);
        ProgressCounter counter(
            progress, (condition == 0 ? "scoring " : "scoring rotated ") + spec,
            n);
        pool.ParallelFor(n, [&](int t) {
          const int i = split.test[t];
          const Candidate& c = condition == 0 ? views[i].candidate : rotated[i];
          const auto begin = Clock::now();
          const Scores scores = recognizer->Score(c);
          ms[t] = 1000.0 * Seconds(begin);
          truth[t] = truth_of[i];
          const ObjectId named = scores.Named();
          if (named >= 0) predicted[t] = to_ours[named];
          counter.Step();
        });
        double sum = 0;
        for (double x : ms) sum += x;
        for (ViewsEvalResult& row :
             MakeViewsEvalRows(spec, condition, split, truth, predicted,
                               labels.size(), train_s, n ? sum / n : 0.0))
          results.push_back(std::move(row));
      }
    }
  }
  return results;
}

std::vector<ViewsEvalResult> MakeViewsEvalRows(
    const std::string& name, int condition, const ViewsSplit& split,
    const std::vector<int>& truth, const std::vector<int>& predicted,
    int num_objects, double train_s, double score_ms) {
  OBJREC_CHECK(truth.size() == predicted.size(),
               "one prediction per test image");
  const std::string base = condition == 0 ? "upright" : "rotated";
  std::vector<ViewsEvalResult> rows;
  auto add = [&](const std::string& kind, int train_views,
                 const std::vector<int>& t, const std::vector<int>& p) {
    ViewsEvalResult r;
    r.recognizer = name;
    r.condition = kind.empty() ? base : base + ":" + kind;
    r.train_views = train_views;
    r.run = split.run;
    r.metrics = ComputeClassificationMetrics(t, p, num_objects);
    r.train_s = train_s;
    r.score_ms = score_ms;
    OBJREC_LOG_INFO(
        "{} {} views {} run {}: top-1 {:.4f} F1 {:.4f} recall {:.4f} "
        "coverage {:.4f} (train {:.1f} s, {:.1f} ms/image, {} test images)",
        name, r.condition, r.train_views, r.run, r.metrics.top1,
        r.metrics.mean_f1, r.metrics.mean_recall, r.metrics.coverage, train_s,
        score_ms, t.size());
    rows.push_back(std::move(r));
  };
  add("", split.train_views, truth, predicted);
  if (split.mixed_train_views == 0) return rows;
  for (const bool mixed : {false, true}) {
    std::vector<int> t, p;
    for (size_t i = 0; i < truth.size(); ++i)
      if (split.Mixed(truth[i]) == mixed) {
        t.push_back(truth[i]);
        p.push_back(predicted[i]);
      }
    add(mixed ? "mixed" : "fixed",
        mixed ? split.mixed_train_views : split.train_views, t, p);
  }
  return rows;
}

std::vector<ViewsEvalSummary> SummarizeViewsEval(
    const std::vector<ViewsEvalResult>& results) {
  std::vector<ViewsEvalSummary> out;
  std::vector<std::vector<const ViewsEvalResult*>> groups;
  for (const ViewsEvalResult& r : results) {
    size_t g = 0;
    for (; g < out.size(); ++g)
      if (out[g].recognizer == r.recognizer &&
          out[g].condition == r.condition &&
          out[g].train_views == r.train_views)
        break;
    if (g == out.size()) {
      ViewsEvalSummary s;
      s.recognizer = r.recognizer;
      s.condition = r.condition;
      s.train_views = r.train_views;
      out.push_back(s);
      groups.emplace_back();
    }
    groups[g].push_back(&r);
  }
  for (size_t g = 0; g < out.size(); ++g) {
    std::vector<double> top1, f1, recall, coverage, train, score;
    for (const ViewsEvalResult* r : groups[g]) {
      top1.push_back(r->metrics.top1);
      f1.push_back(r->metrics.mean_f1);
      recall.push_back(r->metrics.mean_recall);
      coverage.push_back(r->metrics.coverage);
      train.push_back(r->train_s);
      score.push_back(r->score_ms);
    }
    ViewsEvalSummary& s = out[g];
    s.runs = static_cast<int>(groups[g].size());
    double unused;
    MeanStd(top1, s.top1_mean, s.top1_std);
    MeanStd(f1, s.f1_mean, s.f1_std);
    MeanStd(recall, s.recall_mean, s.recall_std);
    MeanStd(coverage, s.coverage_mean, unused);
    MeanStd(train, s.train_s, unused);
    MeanStd(score, s.score_ms, unused);
  }
  return out;
}

std::string ViewsEvalCsv(const std::vector<ViewsEvalSummary>& summary) {
  std::string csv =
      "recognizer,condition,train_views,runs,top1_mean,top1_std,f1_mean,f1_std,"
      "recall_mean,"
      "recall_std,coverage,train_s,score_ms\n";
  for (const ViewsEvalSummary& s : summary) {
    char line[256];
    std::snprintf(line, sizeof line,
                  ",%s,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.2f,%.2f\n",
                  s.condition.c_str(), s.train_views, s.runs, s.top1_mean,
                  s.top1_std, s.f1_mean, s.f1_std, s.recall_mean, s.recall_std,
                  s.coverage_mean, s.train_s, s.score_ms);
    // Specs contain commas: quote them.
    csv += "\"" + s.recognizer + "\"" + line;
  }
  return csv;
}

std::string ViewsEvalRunsCsv(const std::vector<ViewsEvalResult>& results) {
  std::string runs =
      "recognizer,condition,train_views,run,top1,f1,recall,coverage,test_"
      "images,train_s,score_ms\n";
  for (const ViewsEvalResult& r : results) {
    char line[256];
    std::snprintf(line, sizeof line,
                  ",%s,%d,%d,%.4f,%.4f,%.4f,%.4f,%d,%.2f,%.2f\n",
                  r.condition.c_str(), r.train_views, r.run, r.metrics.top1,
                  r.metrics.mean_f1, r.metrics.mean_recall, r.metrics.coverage,
                  r.metrics.num_test, r.train_s, r.score_ms);
    runs += "\"" + r.recognizer + "\"" + line;
  }
  return runs;
}

std::string ViewsEvalTable(const std::vector<ViewsEvalSummary>& summary) {
  size_t width = 10, condition_width = 8;
  for (const ViewsEvalSummary& s : summary) {
    width = std::max(width, s.recognizer.size());
    condition_width = std::max(condition_width, s.condition.size());
  }
  char line[512];
  std::snprintf(line, sizeof line,
                "%-*s %-*s %5s %4s %15s %15s %15s %8s %8s %8s\n",
                static_cast<int>(width), "recognizer",
                static_cast<int>(condition_width), "cond", "views", "runs",
                "top1", "F1", "recall", "coverage", "train_s", "ms/img");
  std::string table = line;
  for (const ViewsEvalSummary& s : summary) {
    std::snprintf(line, sizeof line,
                  "%-*s %-*s %5d %4d %7.4f+-%.4f %7.4f+-%.4f %7.4f+-%.4f "
                  "%8.4f %8.1f %8.1f\n",
                  static_cast<int>(width), s.recognizer.c_str(),
                  static_cast<int>(condition_width), s.condition.c_str(),
                  s.train_views, s.runs, s.top1_mean, s.top1_std, s.f1_mean,
                  s.f1_std, s.recall_mean, s.recall_std, s.coverage_mean,
                  s.train_s, s.score_ms);
    table += line;
  }
  return table;
}

std::string ProtocolTitle(const std::string& dataset_dir, bool grey,
                          bool fixed_views) {
  std::filesystem::path path =
      std::filesystem::path(dataset_dir).lexically_normal();
  if (path.filename().empty()) path = path.parent_path();
  std::string name = path.filename().string();
  if (name == "images" && path.has_parent_path())
    name = path.parent_path().filename().string() + "/" + name;
  return name + (grey ? " grey" : "") + (fixed_views ? " fixed views" : "");
}

void WriteViewsEvalOutputs(const std::string& out_dir,
                           const std::string& prefix,
                           const std::vector<ViewsEvalResult>& results,
                           const std::string& title) {
  CreateOutputFolder(out_dir);
  const std::vector<ViewsEvalSummary> summary = SummarizeViewsEval(results);
  WriteOutputFile(out_dir + "/" + prefix + ".csv", ViewsEvalCsv(summary));
  WriteOutputFile(out_dir + "/" + prefix + "_runs.csv",
                  ViewsEvalRunsCsv(results));
  for (const std::string metric : {"top1", "f1"})
    WriteImage(out_dir + "/" + prefix + "_" + metric + ".png",
               PlotViewsEval(summary, metric, title));
}

cv::Mat PlotViewsEval(const std::vector<ViewsEvalSummary>& summary,
                      const std::string& metric, const std::string& title) {
  auto value = [&](const ViewsEvalSummary& s, double& mean, double& sd) {
    if (metric == "top1") {
      mean = s.top1_mean, sd = s.top1_std;
    } else if (metric == "f1") {
      mean = s.f1_mean, sd = s.f1_std;
    } else if (metric == "recall") {
      mean = s.recall_mean, sd = s.recall_std;
    } else {
      throw Error("unknown metric '" + metric + "' (valid: top1, f1, recall)");
    }
  };
  const int width = 960, height = 600, left = 70, right = 330, top = 50,
            bottom = 60;
  cv::Mat plot(height, width, CV_8UC3, cv::Scalar::all(255));
  std::set<int> xs_set;
  double lowest = 1.0;
  for (const auto& s : summary) {
    xs_set.insert(s.train_views);
    double m, sd;
    value(s, m, sd);
    lowest = std::min(lowest, m - sd);
  }
  const std::vector<int> xs(xs_set.begin(), xs_set.end());
  const double y0 = std::max(0.0, std::floor(lowest * 10.0) / 10.0);
  const int pw = width - left - right, ph = height - top - bottom;
  auto px = [&](int views) {
    const int i =
        static_cast<int>(std::find(xs.begin(), xs.end(), views) - xs.begin());
    return xs.size() <= 1 ? left + pw / 2
                          : left + i * pw / static_cast<int>(xs.size() - 1);
  };
  auto py = [&](double v) {
    return top + static_cast<int>((1.0 - (v - y0) / (1.0 - y0)) * ph);
  };
  const cv::Scalar black(0, 0, 0), grid(220, 220, 220);
  for (int k = 0; k <= 10; ++k) {
    const double v = y0 + (1.0 - y0) * k / 10.0;
    cv::line(plot, {left, py(v)}, {left + pw, py(v)}, grid, 1);
    char text[16];
    std::snprintf(text, sizeof text, "%.2f", v);
    cv::putText(plot, text, {left - 50, py(v) + 5}, cv::FONT_HERSHEY_SIMPLEX,
                0.45, black, 1, cv::LINE_AA);
  }
  for (int x : xs) {
    cv::line(plot, {px(x), top}, {px(x), top + ph}, grid, 1);
    cv::putText(plot, std::to_string(x), {px(x) - 6, top + ph + 22},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
  }
  cv::rectangle(plot, {left, top}, {left + pw, top + ph}, black, 1);
  cv::putText(plot, "training views per object",
              {left + pw / 2 - 110, height - 15}, cv::FONT_HERSHEY_SIMPLEX,
              0.55, black, 1, cv::LINE_AA);
  cv::putText(plot, title + " (" + metric + ")", {left, 30},
              cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1, cv::LINE_AA);
  const cv::Scalar palette[] = {
      {180, 119, 31},  {14, 127, 255}, {44, 160, 44},   {40, 39, 214},
      {189, 103, 148}, {75, 86, 140},  {194, 119, 227}, {127, 127, 127},
      {34, 189, 188},  {207, 190, 23}};
  std::vector<std::string> recognizers;
  for (const auto& s : summary)
    if (std::find(recognizers.begin(), recognizers.end(), s.recognizer) ==
        recognizers.end())
      recognizers.push_back(s.recognizer);
  int legend_y = top + 10;
  for (size_t r = 0; r < recognizers.size(); ++r) {
    const cv::Scalar colour = palette[r % 10];
    for (const std::string condition : {"upright", "rotated"}) {
      std::vector<cv::Point> points;
      for (const auto& s : summary) {
        if (s.recognizer != recognizers[r] || s.condition != condition)
          continue;
        double m, sd;
        value(s, m, sd);
        const cv::Point p(px(s.train_views), py(m));
        points.push_back(p);
        cv::line(plot, {p.x, py(m - sd)}, {p.x, py(std::min(1.0, m + sd))},
                 colour, 1);
        cv::circle(plot, p, 4, colour, cv::FILLED, cv::LINE_AA);
      }
      if (points.empty()) continue;
      std::sort(
          points.begin(), points.end(),
          [](const cv::Point& a, const cv::Point& b) { return a.x < b.x; });
      const bool dashed = condition == "rotated";
      for (size_t i = 1; i < points.size(); ++i) {
        if (!dashed) {
          cv::line(plot, points[i - 1], points[i], colour, 2, cv::LINE_AA);
          continue;
        }
        const cv::Point2d a = points[i - 1], b = points[i];
        const double length = cv::norm(b - a);
        for (double t = 0; t < length; t += 14) {
          const double t1 = std::min(length, t + 8);
          cv::line(plot, a + (b - a) * (t / length),
                   a + (b - a) * (t1 / length), colour, 2, cv::LINE_AA);
        }
      }
      const int lx = left + pw + 15;
      if (dashed) {
        for (int d = 0; d < 30; d += 12)
          cv::line(plot, {lx + d, legend_y}, {lx + d + 7, legend_y}, colour, 2);
      } else {
        cv::line(plot, {lx, legend_y}, {lx + 30, legend_y}, colour, 2);
      }
      // The spec without its key names ("bow:gray,radial"), cut in the
      // middle of the spec when long, so "(rotated)" always shows.
      std::string name = recognizers[r];
      for (const std::string key : {"descriptor=", "orientation="})
        for (size_t at; (at = name.find(key)) != std::string::npos;)
          name.erase(at, key.size());
      if (name.size() > 30) name = name.substr(0, 28) + "..";
      const std::string label = name + (dashed ? " (rotated)" : "");
      cv::putText(plot, label, {lx + 38, legend_y + 4},
                  cv::FONT_HERSHEY_SIMPLEX, 0.38, black, 1, cv::LINE_AA);
      legend_y += 20;
    }
  }
  return plot;
}

std::vector<View> LoadProtocolViews(const std::string& dataset_dir,
                                    const DatasetOptions& dataset,
                                    const ViewLoadOptions& load, bool grey,
                                    const std::string& objects,
                                    ThreadPool& pool) {
  ViewLoadOptions options = load;
  options.log_every_views = 0;
  std::vector<View> views =
      LoadViews(ReadDataset(dataset_dir, dataset), options, &pool);
  if (!objects.empty()) views = SelectObjects(views, objects);
  if (grey)
    for (View& view : views) MakeGrey(view.candidate);
  std::set<std::string> labels;
  for (const View& v : views) labels.insert(v.label);
  OBJREC_LOG_INFO("{} views of {} objects from {}{}", views.size(),
                  labels.size(), dataset_dir, grey ? " (grey)" : "");
  return views;
}

std::vector<View> SelectObjects(const std::vector<View>& views,
                                const std::string& spec) {
  std::vector<std::string> labels;
  for (const View& v : views) labels.push_back(v.label);
  std::sort(labels.begin(), labels.end(), NaturalLess);
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  auto index_of = [&](const std::string& label) {
    const auto it = std::find(labels.begin(), labels.end(), label);
    if (it == labels.end())
      throw Error("--objects: no view of '" + label + "'");
    return static_cast<int>(it - labels.begin());
  };
  std::set<std::string> chosen;
  size_t start = 0;
  while (start <= spec.size()) {
    const size_t comma = spec.find(',', start);
    const std::string item = spec.substr(
        start, comma == std::string::npos ? std::string::npos : comma - start);
    const size_t dots = item.find("..");
    if (dots == std::string::npos) {
      chosen.insert(labels[index_of(item)]);
    } else {
      const int first = index_of(item.substr(0, dots));
      const int last = index_of(item.substr(dots + 2));
      if (first > last) throw Error("--objects: empty range '" + item + "'");
      for (int i = first; i <= last; ++i) chosen.insert(labels[i]);
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  std::vector<View> out;
  for (const View& v : views)
    if (chosen.count(v.label)) out.push_back(v);
  if (out.empty()) throw Error("--objects '" + spec + "' selects no view");
  return out;
}

void MakeGrey(Candidate& candidate) {
  cv::Mat grey;
  cv::cvtColor(candidate.crop, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, candidate.crop, cv::COLOR_GRAY2BGR);
}

}  // namespace objrec
