#include "objrec/recognizers/bow_recognizer.h"

#include <cmath>
#include <map>
#include <opencv2/flann.hpp>
#include <opencv2/imgproc.hpp>

#include "objrec/core/blob.h"
#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/thread_pool.h"
#include "objrec/features/image_rotation.h"
#include "objrec/recognizers/intersection_svm.h"
#include "objrec/recognizers/kd_tree_internal.h"

namespace objrec {
namespace internal {

// The vocabulary and SVMs (or the NBNN database) of one descriptor type.
class BowModel {
 public:
  DescriptorType type = DescriptorType::kGray;
  BowClassifier classifier = BowClassifier::kSvm;
  int rings = 1;
  // kSvm:
  int soft_words = 1;
  double sigma2 = 1.0;  // Soft-assignment kernel width (squared).
  Vocabulary vocabulary;
  IntersectionSvm svm;
  // The word histogram and object of every training sample (for Add()).
  std::vector<std::vector<float>> train_histograms;
  std::vector<int32_t> train_objects;
  double svm_cost = 10.0;
  // kNbnn: every training descriptor, its object, and a k-d tree over them.
  cv::Mat database;
  std::vector<int32_t> database_object;
  int num_objects = 0;
  int neighbors = 10;
  int checks = 64;
  uint64_t seed = 1;
  // Over `database`, built on the first search.
  static constexpr int kTrees = 4;
  internal::LazyKdTrees index;

  // The normalised word histogram (one block of words per ring).
  std::vector<float> Histogram(const cv::Mat& descriptors,
                               const std::vector<int>& ring) const {
    const int words = vocabulary.size();
    std::vector<float> histogram(static_cast<size_t>(words) * rings, 0.0f);
    if (descriptors.rows == 0) return histogram;
    if (soft_words <= 1) {
      const std::vector<int> assigned = vocabulary.Assign(descriptors);
      for (size_t i = 0; i < assigned.size(); ++i)
        if (assigned[i] >= 0)
          histogram[static_cast<size_t>(ring[i]) * words + assigned[i]] += 1.0f;
    } else {
      cv::Mat nearest, distances;
      vocabulary.Nearest(descriptors, soft_words, nearest, distances);
      std::vector<double> weight(nearest.cols);
      for (int i = 0; i < nearest.rows; ++i) {
        const float* d = distances.ptr<float>(i);
        double sum = 0;
        const int* word = nearest.ptr<int>(i);
        for (int j = 0; j < nearest.cols; ++j)
          sum += weight[j] =
              word[j] >= 0 ? std::exp(-(d[j] - d[0]) / (2.0 * sigma2)) : 0.0;
        if (!(sum > 0)) continue;
        float* block = histogram.data() + static_cast<size_t>(ring[i]) * words;
        for (int j = 0; j < nearest.cols; ++j)
          if (word[j] >= 0)
            block[word[j]] += static_cast<float>(weight[j] / sum);
      }
    }
    const float inv = 1.0f / static_cast<float>(descriptors.rows);
    for (float& h : histogram) h *= inv;
    return histogram;
  }

  // Object scores of a candidate's descriptors (similarity).
  std::vector<double> Decision(const cv::Mat& descriptors,
                               const std::vector<int>& ring) const {
    if (classifier == BowClassifier::kSvm)
      return svm.Decision(Histogram(descriptors, ring));
    std::vector<double> total(num_objects, 0.0);
    if (descriptors.rows == 0) return total;
    cv::flann::Index* trees = index.Get(database, kTrees, seed);
    if (trees == nullptr) return total;  // Fewer than 2 descriptors.
    const int k = std::min(neighbors + 1, database.rows);
    cv::Mat indices, distances;
    internal::KnnSearch(trees, database, descriptors, k, checks, indices,
                        distances);
    std::vector<char> seen(num_objects);
    for (int q = 0; q < indices.rows; ++q) {
      const int* idx = indices.ptr<int>(q);
      const float* dist = distances.ptr<float>(q);
      const double background = dist[k - 1];
      std::fill(seen.begin(), seen.end(), 0);
      for (int j = 0; j + 1 < k; ++j) {
        if (idx[j] < 0) break;
        const int object = database_object[idx[j]];
        if (seen[object]) continue;
        seen[object] = 1;
        total[object] += dist[j] - background;
      }
    }
    for (double& t : total) t = -t / indices.rows;
    return total;
  }

  void Save(BlobWriter& writer) const {
    writer.Write<int32_t>(static_cast<int32_t>(type));
    writer.Write<int32_t>(static_cast<int32_t>(classifier));
    writer.Write<int32_t>(rings);
    if (classifier == BowClassifier::kSvm) {
      writer.Write<int32_t>(soft_words);
      writer.Write(sigma2);
      writer.Write(svm_cost);
      writer.WriteMat(vocabulary.centers());
      svm.Save(writer);
      writer.Write<uint64_t>(train_histograms.size());
      for (const auto& h : train_histograms) writer.WriteVector(h);
      writer.WriteVector(train_objects);
    } else {
      writer.Write<int32_t>(num_objects);
      writer.Write<int32_t>(neighbors);
      writer.Write<int32_t>(checks);
      writer.Write<uint64_t>(seed);
      writer.WriteMat(database);
      writer.WriteVector(database_object);
    }
  }
  void Load(BlobReader& reader) {
    type = static_cast<DescriptorType>(reader.Read<int32_t>());
    const int32_t kind = reader.Read<int32_t>();
    if (kind != static_cast<int32_t>(BowClassifier::kSvm) &&
        kind != static_cast<int32_t>(BowClassifier::kNbnn))
      throw Error("bow model: unknown classifier " + std::to_string(kind));
    classifier = static_cast<BowClassifier>(kind);
    rings = reader.Read<int32_t>();
    if (rings < 1 || rings > 16) throw Error("bow model: corrupt ring count");
    if (classifier == BowClassifier::kSvm) {
      soft_words = reader.Read<int32_t>();
      sigma2 = reader.Read<double>();
      svm_cost = reader.Read<double>();
      if (soft_words < 1 || !(sigma2 > 0) || !std::isfinite(sigma2))
        throw Error("bow model: corrupt soft assignment");
      cv::Mat centers = reader.ReadMat();
      if (centers.empty() || centers.type() != CV_32FC1 ||
          centers.cols != DescriptorLength(type) || !cv::checkRange(centers))
        throw Error("bow model: corrupt vocabulary");
      vocabulary = Vocabulary(std::move(centers));
      svm.Load(reader, static_cast<size_t>(vocabulary.size()) * rings);
      const uint64_t n = reader.Read<uint64_t>();
      train_histograms.clear();
      for (uint64_t i = 0; i < n; ++i) {
        train_histograms.push_back(reader.ReadVector<float>());
        if (train_histograms.back().size() !=
            static_cast<size_t>(vocabulary.size()) * rings)
          throw Error("bow model: corrupt training histogram");
      }
      train_objects = reader.ReadVector<int32_t>();
      if (train_objects.size() != train_histograms.size())
        throw Error("bow model: corrupt training objects");
      for (int32_t o : train_objects)
        if (o < 0 || o >= svm.num_classes())
          throw Error("bow model: corrupt training object index");
    } else {
      num_objects = reader.Read<int32_t>();
      neighbors = reader.Read<int32_t>();
      checks = reader.Read<int32_t>();
      if (num_objects < 1 || neighbors < 1 || checks < 1)
        throw Error("bow model: corrupt NBNN parameters");
      seed = reader.Read<uint64_t>();
      database = reader.ReadMat();
      // FLANN throws cv::Exception on other types; Score() compares rows
      // with descriptors of `type`.
      if (!database.empty() && (database.type() != CV_32FC1 ||
                                database.cols != DescriptorLength(type)))
        throw Error("bow model: corrupt NBNN database");
      database_object = reader.ReadVector<int32_t>();
      if (database_object.size() != static_cast<size_t>(database.rows))
        throw Error("bow model: corrupt NBNN database");
      for (int32_t o : database_object)
        if (o < 0 || o >= num_objects)
          throw Error("bow model: corrupt NBNN object index");
    }
  }

  int NumClasses() const {
    return classifier == BowClassifier::kSvm ? svm.num_classes() : num_objects;
  }
};

}  // namespace internal

namespace {

using internal::BowModel;

constexpr uint32_t kVersion = 4;

// Features of one (possibly rotated) view.
struct Sample {
  std::vector<int> ring;
  std::vector<cv::Mat> descriptors;  // One per descriptor type.
};

// Ring of each keypoint: equal-area rings around the mask centroid, the
// outer radius at the farthest keypoint.
std::vector<int> RingIndices(const std::vector<cv::KeyPoint>& keypoints,
                             const cv::Point2d& centre, int rings) {
  std::vector<int> ring(keypoints.size(), 0);
  if (rings <= 1) return ring;
  double max_r2 = 0;
  for (const auto& kp : keypoints) {
    const double dx = kp.pt.x - centre.x, dy = kp.pt.y - centre.y;
    max_r2 = std::max(max_r2, dx * dx + dy * dy);
  }
  if (max_r2 <= 0) return ring;
  for (size_t i = 0; i < keypoints.size(); ++i) {
    const double dx = keypoints[i].pt.x - centre.x,
                 dy = keypoints[i].pt.y - centre.y;
    ring[i] = std::min(rings - 1,
                       static_cast<int>(rings * (dx * dx + dy * dy) / max_r2));
  }
  return ring;
}

bool Scorable(const Candidate& candidate) {
  return candidate.crop.type() == CV_8UC3 && candidate.mask.type() == CV_8UC1 &&
         candidate.crop.size() == candidate.mask.size() &&
         cv::countNonZero(candidate.mask) > 0;
}

// Keypoints, rings and descriptors of `types` for one candidate.
Sample Extract(const Candidate& candidate, const BowOptions& options,
               const std::vector<DescriptorType>& types) {
  Sample sample;
  const std::vector<cv::KeyPoint> keypoints = BowKeypoints(candidate, options);
  sample.ring = RingIndices(
      keypoints, ComputeMaskGeometry(candidate.mask).centre, options.rings);
  cv::Mat crop = candidate.crop;
  if (options.mask_background) {
    crop = cv::Mat(candidate.crop.size(), candidate.crop.type(),
                   cv::Scalar::all(0));
    candidate.crop.copyTo(crop, candidate.mask);
  }
  for (DescriptorType type : types) {
    sample.descriptors.push_back(
        ComputeDescriptors(crop, keypoints, type, options.sift_scale));
    if (options.root_sift && type != DescriptorType::kCyColor)
      ApplyRootSift(sample.descriptors.back());
  }
  return sample;
}

void CheckTrainingView(const View& view) {
  if (!Scorable(view.candidate))
    throw Error("view " + view.source + " of " + view.label +
                ": needs a BGR crop and a non-empty mask");
}

// The samples of every view: for a training view (train[i]) the view itself
// and its augment_rotations rotated copies at 360 / (augment_rotations + 1)
// degree steps; for any other view only itself (none when it cannot be
// scored). Extracted in parallel on the context's pool.
std::vector<std::vector<Sample>> ExtractSamples(
    const std::vector<View>& views, const std::vector<bool>& train,
    const BowOptions& options, const std::vector<DescriptorType>& types,
    const TrainingContext& context) {
  for (size_t v = 0; v < views.size(); ++v)
    if (train[v]) CheckTrainingView(views[v]);
  const int copies = options.augment_rotations + 1;
  std::vector<std::pair<int, int>> jobs;  // (view, copy)
  for (int v = 0; v < static_cast<int>(views.size()); ++v) {
    if (!train[v] && !Scorable(views[v].candidate)) continue;
    for (int c = 0; c < (train[v] ? copies : 1); ++c) jobs.emplace_back(v, c);
  }
  std::vector<std::vector<Sample>> samples(views.size());
  for (const auto& [v, c] : jobs) samples[v].resize(c + 1);
  context.ParallelFor(static_cast<int>(jobs.size()), [&](int j) {
    const auto [v, c] = jobs[j];
    const Candidate& view = views[v].candidate;
    samples[v][c] =
        Extract(c == 0 ? view : RotateCandidate(view, 360.0 * c / copies),
                options, types);
  });
  return samples;
}

LabelSet LabelsOf(const std::vector<View>& views,
                  const std::vector<int>& indices) {
  std::vector<std::string> labels;
  for (int i : indices) labels.push_back(views[i].label);
  LabelSet set(labels);
  if (set.size() < 2)
    throw Error("bag-of-words recognizers need at least 2 objects");
  return set;
}

std::vector<int> AllIndices(size_t n) {
  std::vector<int> all(n);
  for (size_t i = 0; i < n; ++i) all[i] = static_cast<int>(i);
  return all;
}

// The word histograms of `samples` (descriptor type `which`) under `model`.
std::vector<std::vector<float>> Histograms(
    const BowModel& model, const std::vector<const Sample*>& samples, int which,
    const TrainingContext& context) {
  std::vector<std::vector<float>> histograms(samples.size());
  context.ParallelFor(static_cast<int>(samples.size()), [&](int i) {
    histograms[i] =
        model.Histogram(samples[i]->descriptors[which], samples[i]->ring);
  });
  return histograms;
}

// Trains the model of descriptor type `which` on the samples of the views
// `train` (all their copies; objects from `labels`).
std::unique_ptr<BowModel> TrainModel(
    const std::vector<View>& views,
    const std::vector<std::vector<Sample>>& samples,
    const std::vector<int>& train, const LabelSet& labels, int which,
    DescriptorType type, const BowOptions& options,
    const TrainingContext& context) {
  auto model = std::make_unique<BowModel>();
  model->type = type;
  model->rings = options.rings;
  model->classifier = options.classifier;
  model->svm_cost = options.svm_cost;
  std::vector<const Sample*> chosen;
  std::vector<int32_t> objects;
  for (int v : train) {
    for (const Sample& s : samples[v]) {
      chosen.push_back(&s);
      objects.push_back(labels.Id(views[v].label));
    }
  }
  if (options.classifier == BowClassifier::kNbnn) {
    std::vector<cv::Mat> parts;
    for (size_t i = 0; i < chosen.size(); ++i) {
      const cv::Mat& d = chosen[i]->descriptors[which];
      if (!d.rows) continue;
      parts.push_back(d);
      model->database_object.insert(model->database_object.end(), d.rows,
                                    objects[i]);
    }
    if (parts.empty()) throw Error("bow: no descriptors to learn from");
    cv::vconcat(parts, model->database);
    model->num_objects = labels.size();
    model->neighbors = options.nbnn_neighbors;
    model->checks = options.nbnn_checks;
    model->seed = context.seed;
    return model;
  }
  // The vocabulary comes from the first vocabulary_views_per_object views
  // of each object (all their copies).
  std::map<std::string, int> vocabulary_views;
  cv::Mat pool;
  for (int v : train) {
    if (vocabulary_views[views[v].label]++ >=
        options.vocabulary_views_per_object)
      continue;
    for (const Sample& s : samples[v])
      if (s.descriptors[which].rows) pool.push_back(s.descriptors[which]);
  }
  VocabularyOptions vocabulary = options.vocabulary;
  vocabulary.seed = context.seed;
  model->vocabulary = Vocabulary::Train(pool, vocabulary);
  model->soft_words = options.soft_words;
  model->sigma2 = 1.0;
  if (options.soft_words > 1) {
    cv::Mat nearest, distances;
    model->vocabulary.Nearest(pool, 1, nearest, distances);
    const double mean = cv::mean(distances)[0];
    model->sigma2 = std::max(1e-12, options.soft_sigma * mean);
  }
  model->train_histograms = Histograms(*model, chosen, which, context);
  model->train_objects = objects;
  model->svm.Train(model->train_histograms,
                   std::vector<int>(objects.begin(), objects.end()),
                   labels.size(), options.svm_cost);
  return model;
}

// One model per type, trained in parallel.
std::vector<std::unique_ptr<BowModel>> TrainModels(
    const std::vector<View>& views,
    const std::vector<std::vector<Sample>>& samples,
    const std::vector<int>& train, const LabelSet& labels,
    const std::vector<DescriptorType>& types, const BowOptions& options,
    const TrainingContext& context) {
  std::vector<std::unique_ptr<BowModel>> models(types.size());
  context.ParallelFor(static_cast<int>(types.size()), [&](int t) {
    models[t] = TrainModel(views, samples, train, labels, t, types[t], options,
                           context);
  });
  return models;
}

// The scores of one sample: the model's decision values, or with several
// models (bow_fused) the mean of their per-candidate standardised values.
Scores ScoreSample(const std::vector<std::unique_ptr<BowModel>>& models,
                   const Sample& sample, int num_objects) {
  Scores scores = Scores::Make(num_objects, Polarity::kSimilarity);
  if (models.size() == 1) {
    scores.values = models[0]->Decision(sample.descriptors[0], sample.ring);
    return scores;
  }
  for (size_t t = 0; t < models.size(); ++t) {
    const std::vector<double> z = StandardizeScores(
        models[t]->Decision(sample.descriptors[t], sample.ring));
    for (int j = 0; j < num_objects; ++j)
      scores.values[j] += z[j] / static_cast<double>(models.size());
  }
  return scores;
}

void WriteOptions(BlobWriter& w, const BowOptions& o) {
  w.Write<int32_t>(static_cast<int32_t>(o.descriptor));
  w.Write<int32_t>(static_cast<int32_t>(o.orientation));
  w.Write(o.grid.d_step);
  w.Write(o.grid.size_divisor);
  w.Write(o.grid.size_factor);
  w.Write<int32_t>(o.grid.num_sizes);
  w.Write<int32_t>(o.vocabulary.num_words);
  w.Write<int32_t>(o.vocabulary.max_descriptors);
  w.Write<int32_t>(o.vocabulary.max_iterations);
  w.Write<int32_t>(o.vocabulary.attempts);
  w.Write<int32_t>(o.vocabulary_views_per_object);
  w.Write(o.svm_cost);
  w.Write<int32_t>(o.rings);
  w.Write<int32_t>(o.augment_rotations);
  w.Write<int32_t>(static_cast<int32_t>(o.grid.size_reference));
  w.Write<uint8_t>(o.mask_background ? 1 : 0);
  w.Write<int32_t>(o.soft_words);
  w.Write(o.soft_sigma);
  w.Write<uint8_t>(o.root_sift ? 1 : 0);
  w.Write<int32_t>(static_cast<int32_t>(o.classifier));
  w.Write<int32_t>(o.nbnn_neighbors);
  w.Write<int32_t>(o.nbnn_checks);
  w.Write<int32_t>(static_cast<int32_t>(o.sift_scale));
}

BowOptions ReadOptions(BlobReader& r) {
  BowOptions o;
  o.descriptor = static_cast<DescriptorType>(r.Read<int32_t>());
  o.orientation = static_cast<KeypointOrientation>(r.Read<int32_t>());
  o.grid.d_step = r.Read<double>();
  o.grid.size_divisor = r.Read<double>();
  o.grid.size_factor = r.Read<double>();
  o.grid.num_sizes = r.Read<int32_t>();
  o.vocabulary.num_words = r.Read<int32_t>();
  o.vocabulary.max_descriptors = r.Read<int32_t>();
  o.vocabulary.max_iterations = r.Read<int32_t>();
  o.vocabulary.attempts = r.Read<int32_t>();
  o.vocabulary_views_per_object = r.Read<int32_t>();
  o.svm_cost = r.Read<double>();
  o.rings = r.Read<int32_t>();
  o.augment_rotations = r.Read<int32_t>();
  o.grid.size_reference = static_cast<SizeReference>(r.Read<int32_t>());
  o.mask_background = r.Read<uint8_t>() != 0;
  o.soft_words = r.Read<int32_t>();
  o.soft_sigma = r.Read<double>();
  o.root_sift = r.Read<uint8_t>() != 0;
  const int32_t classifier = r.Read<int32_t>();
  if (classifier != static_cast<int32_t>(BowClassifier::kSvm) &&
      classifier != static_cast<int32_t>(BowClassifier::kNbnn))
    throw Error("bow model: unknown classifier " + std::to_string(classifier));
  o.classifier = static_cast<BowClassifier>(classifier);
  o.nbnn_neighbors = r.Read<int32_t>();
  o.nbnn_checks = r.Read<int32_t>();
  const int32_t sift_scale = r.Read<int32_t>();
  if (sift_scale != static_cast<int32_t>(SiftScale::kFullResolution) &&
      sift_scale != static_cast<int32_t>(SiftScale::kOctave))
    throw Error("bow model: unknown sift_scale " + std::to_string(sift_scale));
  o.sift_scale = static_cast<SiftScale>(sift_scale);
  o.Check();
  return o;
}

}  // namespace

void BowOptions::Check() const {
  grid.Check();
  vocabulary.Check();
  if (vocabulary_views_per_object < 1)
    throw Error("bow: vocabulary_views must be >= 1");
  RequireInRange("bow: cost", svm_cost, 0.0, 1e6, Ends::kOpenLow);
  RequireInRange("bow: rings", rings, 1, 16);
  RequireInRange("bow: augment_rotations", augment_rotations, 0, 35);
  RequireInRange("bow: soft_words", soft_words, 1, 64);
  RequireInRange("bow: soft_sigma", soft_sigma, 0.0, 1e6, Ends::kOpenLow);
  RequireInRange("bow: nbnn_neighbors", nbnn_neighbors, 1, 100);
  if (nbnn_checks < 1) throw Error("bow: nbnn_checks must be >= 1");
}

void ReadBowOptions(OptionReader& reader, BowOptions& options,
                    bool with_descriptor) {
  std::string descriptor = DescriptorTypeName(options.descriptor);
  std::string orientation = KeypointOrientationName(options.orientation);
  if (with_descriptor) reader.Read("descriptor", descriptor);
  reader.Read("orientation", orientation);
  reader.Read("d_step", options.grid.d_step);
  reader.ReadChoice("size_reference", options.grid.size_reference,
                    {{"bbox", SizeReference::kBoundingBox},
                     {"moments", SizeReference::kMoments}});
  reader.Read("size_divisor", options.grid.size_divisor);
  reader.Read("size_factor", options.grid.size_factor);
  reader.Read("num_sizes", options.grid.num_sizes);
  reader.Read("words", options.vocabulary.num_words);
  reader.Read("max_descriptors", options.vocabulary.max_descriptors);
  reader.Read("kmeans_iterations", options.vocabulary.max_iterations);
  reader.Read("vocabulary_views", options.vocabulary_views_per_object);
  reader.Read("cost", options.svm_cost);
  reader.Read("rings", options.rings);
  reader.Read("augment_rotations", options.augment_rotations);
  reader.Read("soft_words", options.soft_words);
  reader.Read("soft_sigma", options.soft_sigma);
  reader.Read("root_sift", options.root_sift);
  reader.ReadChoice(
      "classifier", options.classifier,
      {{"svm", BowClassifier::kSvm}, {"nbnn", BowClassifier::kNbnn}});
  reader.Read("nbnn_neighbors", options.nbnn_neighbors);
  reader.Read("nbnn_checks", options.nbnn_checks);
  reader.Read("mask_background", options.mask_background);
  reader.ReadChoice(
      "sift_scale", options.sift_scale,
      {{"full", SiftScale::kFullResolution}, {"octave", SiftScale::kOctave}});
  reader.Finish();
  options.descriptor = ParseDescriptorType(descriptor);
  options.orientation = ParseKeypointOrientation(orientation);
  options.Check();
}

std::vector<cv::KeyPoint> BowKeypoints(const Candidate& candidate,
                                       const BowOptions& options) {
  std::vector<cv::KeyPoint> keypoints =
      DenseGridKeypoints(candidate.mask, options.grid);
  cv::Mat gray;
  if (options.orientation == KeypointOrientation::kLocal)
    cv::cvtColor(candidate.crop, gray, cv::COLOR_BGR2GRAY);
  OrientKeypoints(options.orientation, gray,
                  ComputeMaskGeometry(candidate.mask), keypoints);
  return keypoints;
}

std::vector<double> StandardizeScores(const std::vector<double>& values) {
  std::vector<double> z(values.size(), 0.0);
  if (values.empty()) return z;
  double mean = 0;
  for (double v : values) mean += v;
  mean /= values.size();
  double var = 0;
  for (double v : values) var += (v - mean) * (v - mean);
  const double sd = std::sqrt(var / values.size());
  if (sd <= 0) return z;
  for (size_t i = 0; i < values.size(); ++i) z[i] = (values[i] - mean) / sd;
  return z;
}

// ---------------------------------------------------------------- bow

BowRecognizer::BowRecognizer(const BowOptions& options)
    : BowRecognizer(options, "bow", {options.descriptor}) {}

BowRecognizer::BowRecognizer(const BowOptions& options, std::string name,
                             std::vector<DescriptorType> types)
    : name_(std::move(name)), types_(std::move(types)), options_(options) {
  options_.Check();
}

BowRecognizer::~BowRecognizer() = default;

std::unique_ptr<Recognizer> BowRecognizer::NewUntrained() const {
  return std::make_unique<BowRecognizer>(options_);
}

void BowRecognizer::DoTrain(const std::vector<View>& views,
                            const TrainingContext& context) {
  const std::vector<int> all = AllIndices(views.size());
  LabelSet labels = LabelsOf(views, all);
  const std::vector<std::vector<Sample>> samples = ExtractSamples(
      views, std::vector<bool>(views.size(), true), options_, types_, context);
  models_ = TrainModels(views, samples, all, labels, types_, options_, context);
  labels_ = std::move(labels);
}

bool BowRecognizer::DoAdd(const std::vector<View>& views,
                          const TrainingContext& context) {
  const std::vector<std::vector<Sample>> samples = ExtractSamples(
      views, std::vector<bool>(views.size(), true), options_, types_, context);
  std::vector<std::string> names = labels_.labels();
  for (const View& view : views) names.push_back(view.label);
  const LabelSet labels(names);
  std::vector<const Sample*> added;
  std::vector<int32_t> added_objects;
  for (size_t v = 0; v < views.size(); ++v) {
    for (const Sample& s : samples[v]) {
      added.push_back(&s);
      added_objects.push_back(labels.Id(views[v].label));
    }
  }
  std::vector<std::unique_ptr<BowModel>> models(models_.size());
  for (size_t t = 0; t < models_.size(); ++t) {
    const BowModel& old = *models_[t];
    auto model = std::make_unique<BowModel>();
    model->type = old.type;
    model->classifier = old.classifier;
    model->rings = old.rings;
    model->svm_cost = old.svm_cost;
    if (old.classifier == BowClassifier::kNbnn) {
      model->database = old.database.clone();
      for (int32_t o : old.database_object)
        model->database_object.push_back(labels.Id(labels_.Label(o)));
      for (size_t i = 0; i < added.size(); ++i) {
        const cv::Mat& d = added[i]->descriptors[t];
        if (!d.rows) continue;
        model->database.push_back(d);
        model->database_object.insert(model->database_object.end(), d.rows,
                                      added_objects[i]);
      }
      model->num_objects = labels.size();
      model->neighbors = old.neighbors;
      model->checks = old.checks;
      model->seed = old.seed;
    } else {
      model->soft_words = old.soft_words;
      model->sigma2 = old.sigma2;
      model->vocabulary = old.vocabulary;
      model->train_histograms = old.train_histograms;
      for (int32_t o : old.train_objects)
        model->train_objects.push_back(labels.Id(labels_.Label(o)));
      for (auto& h : Histograms(*model, added, static_cast<int>(t), context))
        model->train_histograms.push_back(std::move(h));
      model->train_objects.insert(model->train_objects.end(),
                                  added_objects.begin(), added_objects.end());
      model->svm.Train(model->train_histograms,
                       std::vector<int>(model->train_objects.begin(),
                                        model->train_objects.end()),
                       labels.size(), model->svm_cost);
    }
    models[t] = std::move(model);
  }
  models_ = std::move(models);
  labels_ = labels;
  return true;
}

std::vector<Scores> BowRecognizer::DoTrainOutOfFold(
    const std::vector<View>& views, const FoldPlan& plan,
    const TrainingContext& context) {
  const int n = static_cast<int>(views.size());
  std::vector<int> final_views;
  for (int i = 0; i < n; ++i)
    if (plan.train[i]) final_views.push_back(i);
  LabelSet labels = LabelsOf(views, final_views);
  const std::vector<std::vector<Sample>> samples =
      ExtractSamples(views, plan.train, options_, types_, context);
  std::vector<Scores> scores(n);
  std::vector<std::vector<std::unique_ptr<BowModel>>> models(plan.num_folds +
                                                             1);
  context.ParallelFor(plan.num_folds + 1, [&](int f) {
    if (f == plan.num_folds) {
      models[f] = TrainModels(views, samples, final_views, labels, types_,
                              options_, context);
      return;
    }
    std::vector<int> train, test;
    for (int i = 0; i < n; ++i) {
      if (plan.train[i] && plan.fold[i] != f) train.push_back(i);
      if (plan.fold[i] == f) test.push_back(i);
    }
    const LabelSet fold_labels = LabelsOf(views, train);
    models[f] = TrainModels(views, samples, train, fold_labels, types_,
                            options_, context.Derive(kFoldSeed, f));
    context.ParallelFor(static_cast<int>(test.size()), [&](int t) {
      const int i = test[t];
      scores[i] =
          samples[i].empty()
              ? Scores::CannotScore(labels.size(), Polarity::kSimilarity)
              : MapScores(
                    ScoreSample(models[f], samples[i][0], fold_labels.size()),
                    fold_labels, labels);
    });
    models[f].clear();
  });
  for (int i = 0; i < n; ++i)
    if (plan.fold[i] < 0)
      scores[i] = Scores::CannotScore(labels.size(), Polarity::kSimilarity);
  models_ = std::move(models.back());
  labels_ = std::move(labels);
  return scores;
}

Scores BowRecognizer::Score(const Candidate& candidate) const {
  if (models_.empty()) throw Error(name_ + " recognizer is not trained");
  if (!Scorable(candidate))
    return Scores::CannotScore(labels_.size(), Polarity::kSimilarity);
  return ScoreSample(models_, Extract(candidate, options_, types_),
                     labels_.size());
}

std::vector<uint8_t> BowRecognizer::Save() const {
  if (models_.empty())
    throw Error(name_ + " recognizer is not trained: nothing to save");
  BlobWriter writer(name_, kVersion);
  WriteOptions(writer, options_);
  writer.WriteStrings(labels_.labels());
  for (const auto& model : models_) model->Save(writer);
  return writer.Finish();
}

void BowRecognizer::Load(const std::vector<uint8_t>& blob) {
  BlobReader reader(blob, name_, kVersion);
  BowOptions options = ReadOptions(reader);
  LabelSet labels(reader.ReadStrings());
  std::vector<std::unique_ptr<BowModel>> models;
  std::vector<DescriptorType> types = types_;
  if (types.size() == 1) types = {options.descriptor};
  for (DescriptorType type : types) {
    auto model = std::make_unique<BowModel>();
    model->Load(reader);
    if (model->NumClasses() != labels.size())
      throw Error(name_ + " model: corrupt label count");
    if (model->type != type)
      throw Error(name_ + " model: corrupt descriptor type");
    if (model->rings != options.rings ||
        model->classifier != options.classifier)
      throw Error(name_ + " model: model and options disagree");
    models.push_back(std::move(model));
  }
  reader.Finish();
  types_ = std::move(types);
  options_ = options;
  labels_ = std::move(labels);
  models_ = std::move(models);
}

// ---------------------------------------------------------------- fused

namespace {

BowOptions WithGraySift(BowOptions options) {
  options.descriptor = DescriptorType::kGray;
  return options;
}

}  // namespace

FusedRecognizer::FusedRecognizer(const BowOptions& options)
    : BowRecognizer(WithGraySift(options), "bow_fused",
                    {DescriptorType::kGray, DescriptorType::kCyColor}) {}

std::unique_ptr<Recognizer> FusedRecognizer::NewUntrained() const {
  return std::make_unique<FusedRecognizer>(options());
}

}  // namespace objrec
