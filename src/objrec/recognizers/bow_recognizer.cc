#include "objrec/recognizers/bow_recognizer.h"

#include <cmath>
#include <map>
#include <opencv2/flann.hpp>
#include <opencv2/imgproc.hpp>

#include "objrec/core/error.h"
#include "objrec/core/logging.h"
#include "objrec/core/thread_pool.h"
#include "objrec/features/image_rotation.h"
#include "objrec/recognizers/blob.h"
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
  // kNbnn: every training descriptor, its object, and a k-d tree over them.
  cv::Mat database;
  std::vector<int32_t> database_object;
  int num_objects = 0;
  int neighbors = 10;
  int checks = 64;
  uint64_t seed = 1;
  std::unique_ptr<cv::flann::Index> index;

  // The normalised word histogram (one block of words per ring).
  std::vector<float> Histogram(const cv::Mat& descriptors,
                               const std::vector<int>& ring) const {
    const int words = vocabulary.size();
    std::vector<float> histogram(static_cast<size_t>(words) * rings, 0.0f);
    if (descriptors.rows == 0) return histogram;
    if (soft_words <= 1) {
      const std::vector<int> assigned = vocabulary.Assign(descriptors);
      for (size_t i = 0; i < assigned.size(); ++i)
        histogram[static_cast<size_t>(ring[i]) * words + assigned[i]] += 1.0f;
    } else {
      cv::Mat nearest, distances;
      vocabulary.Nearest(descriptors, soft_words, nearest, distances);
      std::vector<double> weight(nearest.cols);
      for (int i = 0; i < nearest.rows; ++i) {
        const float* d = distances.ptr<float>(i);
        double sum = 0;
        for (int j = 0; j < nearest.cols; ++j)
          sum += weight[j] = std::exp(-(d[j] - d[0]) / (2.0 * sigma2));
        float* block = histogram.data() + static_cast<size_t>(ring[i]) * words;
        for (int j = 0; j < nearest.cols; ++j)
          block[nearest.at<int>(i, j)] += static_cast<float>(weight[j] / sum);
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
    if (descriptors.rows == 0 || !index) return total;
    const int k = std::min(neighbors + 1, database.rows);
    cv::Mat indices, distances;
    index->knnSearch(descriptors, indices, distances, k,
                     cv::flann::SearchParams(checks));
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

  void BuildIndex() {
    index.reset();
    if (database.rows < 2) return;
    index = BuildKdTrees(database, 4, seed);
  }

  void Save(BlobWriter& writer) const {
    writer.Write<int32_t>(static_cast<int32_t>(type));
    writer.Write<int32_t>(static_cast<int32_t>(classifier));
    writer.Write<int32_t>(rings);
    if (classifier == BowClassifier::kSvm) {
      writer.Write<int32_t>(soft_words);
      writer.Write(sigma2);
      writer.WriteMat(vocabulary.centers());
      svm.Save(writer);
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
    if (classifier == BowClassifier::kSvm) {
      soft_words = reader.Read<int32_t>();
      sigma2 = reader.Read<double>();
      vocabulary = Vocabulary(reader.ReadMat());
      svm.Load(reader);
    } else {
      num_objects = reader.Read<int32_t>();
      neighbors = reader.Read<int32_t>();
      checks = reader.Read<int32_t>();
      if (num_objects < 1 || neighbors < 1 || checks < 1)
        throw Error("bow model: corrupt NBNN parameters");
      seed = reader.Read<uint64_t>();
      database = reader.ReadMat();
      database_object = reader.ReadVector<int32_t>();
      if (database_object.size() != static_cast<size_t>(database.rows))
        throw Error("bow model: corrupt NBNN database");
      for (int32_t o : database_object)
        if (o < 0 || o >= num_objects)
          throw Error("bow model: corrupt NBNN object index");
      BuildIndex();
    }
  }

  int NumClasses() const {
    return classifier == BowClassifier::kSvm ? svm.num_classes() : num_objects;
  }
};

}  // namespace internal

namespace {

using internal::BowModel;

constexpr uint32_t kVersion = 3;

// Features of one (possibly rotated) training view.
struct Sample {
  int object = 0;
  bool for_vocabulary = false;
  std::vector<int> ring;
  std::vector<cv::Mat> descriptors;  // One per requested type.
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
    sample.descriptors.push_back(ComputeDescriptors(crop, keypoints, type));
    if (options.root_sift && type != DescriptorType::kCyColor)
      ApplyRootSift(sample.descriptors.back());
  }
  return sample;
}

std::vector<Sample> ExtractTrainingSamples(
    const std::vector<View>& views, const LabelSet& labels,
    const BowOptions& options, const std::vector<DescriptorType>& types) {
  for (const View& view : views) {
    if (view.candidate.crop.type() != CV_8UC3 ||
        view.candidate.mask.type() != CV_8UC1 ||
        cv::countNonZero(view.candidate.mask) == 0)
      throw Error("view " + view.source + " of " + view.label +
                  ": needs a BGR crop and a non-empty mask");
  }
  const int copies = options.augment_rotations + 1;
  std::vector<Sample> samples(views.size() * copies);
  std::map<std::string, int> vocabulary_views;
  std::vector<bool> for_vocabulary(views.size());
  for (size_t v = 0; v < views.size(); ++v)
    for_vocabulary[v] = vocabulary_views[views[v].label]++ <
                        options.vocabulary_views_per_object;
  ThreadPool pool(options.threads);
  pool.ParallelFor(static_cast<int>(samples.size()), [&](int i) {
    const View& view = views[i / copies];
    const int copy = i % copies;
    const Candidate rotated =
        copy == 0 ? view.candidate
                  : RotateCandidate(view.candidate, 360.0 * copy / copies);
    samples[i] = Extract(rotated, options, types);
    samples[i].object = labels.Id(view.label);
    samples[i].for_vocabulary = for_vocabulary[i / copies];
  });
  return samples;
}

void TrainModel(BowModel& model, const std::vector<Sample>& samples, int which,
                const BowOptions& options, int num_objects) {
  model.rings = options.rings;
  model.classifier = options.classifier;
  if (options.classifier == BowClassifier::kNbnn) {
    std::vector<cv::Mat> parts;
    model.database_object.clear();
    for (const Sample& s : samples) {
      if (!s.descriptors[which].rows) continue;
      parts.push_back(s.descriptors[which]);
      model.database_object.insert(model.database_object.end(),
                                   s.descriptors[which].rows, s.object);
    }
    if (parts.empty()) throw Error("bow: no descriptors to learn from");
    cv::vconcat(parts, model.database);
    model.num_objects = num_objects;
    model.neighbors = options.nbnn_neighbors;
    model.checks = options.nbnn_checks;
    model.seed = options.vocabulary.seed;
    model.BuildIndex();
    return;
  }
  cv::Mat pool;
  for (const Sample& s : samples)
    if (s.for_vocabulary && s.descriptors[which].rows)
      pool.push_back(s.descriptors[which]);
  model.vocabulary = Vocabulary::Train(pool, options.vocabulary);
  model.soft_words = options.soft_words;
  model.sigma2 = 1.0;
  if (options.soft_words > 1) {
    cv::Mat nearest, distances;
    model.vocabulary.Nearest(pool, 1, nearest, distances);
    const double mean = cv::mean(distances)[0];
    model.sigma2 = std::max(1e-12, options.soft_sigma * mean);
  }
  std::vector<std::vector<float>> histograms;
  std::vector<int> classes;
  for (const Sample& s : samples) {
    histograms.push_back(model.Histogram(s.descriptors[which], s.ring));
    classes.push_back(s.object);
  }
  model.svm.Train(histograms, classes, num_objects, options.svm_cost);
}

LabelSet LabelsOf(const std::vector<View>& views) {
  if (views.empty()) throw Error("no views to train on");
  std::vector<std::string> labels;
  for (const View& v : views) labels.push_back(v.label);
  LabelSet set(labels);
  if (set.size() < 2)
    throw Error("bag-of-words recognizers need at least 2 objects");
  return set;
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
  w.Write<uint64_t>(o.vocabulary.seed);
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
}

BowOptions ReadOptions(BlobReader& r, int threads) {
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
  o.vocabulary.seed = r.Read<uint64_t>();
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
  o.threads = threads;
  o.Check();
  return o;
}

bool Scorable(const Candidate& candidate) {
  return candidate.crop.type() == CV_8UC3 && candidate.mask.type() == CV_8UC1 &&
         candidate.crop.size() == candidate.mask.size() &&
         cv::countNonZero(candidate.mask) > 0;
}

}  // namespace

void BowOptions::Check() const {
  grid.Check();
  vocabulary.Check();
  if (vocabulary_views_per_object < 1)
    throw Error("bow: vocabulary_views must be >= 1");
  if (!(svm_cost > 0)) throw Error("bow: cost must be > 0");
  if (rings < 1 || rings > 16) throw Error("bow: rings must be in [1, 16]");
  if (augment_rotations < 0 || augment_rotations > 35)
    throw Error("bow: augment_rotations must be in [0, 35]");
  if (soft_words < 1 || soft_words > 64)
    throw Error("bow: soft_words must be in [1, 64]");
  if (!(soft_sigma > 0)) throw Error("bow: soft_sigma must be > 0");
  if (nbnn_neighbors < 1 || nbnn_neighbors > 100)
    throw Error("bow: nbnn_neighbors must be in [1, 100]");
  if (nbnn_checks < 1) throw Error("bow: nbnn_checks must be >= 1");
  if (threads < 0) throw Error("bow: threads must be >= 0");
}

void ReadBowOptions(OptionReader& reader, BowOptions& options,
                    bool with_descriptor) {
  std::string descriptor = DescriptorTypeName(options.descriptor);
  std::string orientation = KeypointOrientationName(options.orientation);
  if (with_descriptor) reader.Read("descriptor", descriptor);
  reader.Read("orientation", orientation);
  reader.Read("d_step", options.grid.d_step);
  std::string size_reference =
      options.grid.size_reference == SizeReference::kMoments ? "moments"
                                                             : "bbox";
  reader.Read("size_reference", size_reference);
  if (size_reference != "bbox" && size_reference != "moments")
    throw Error("bow: size_reference must be bbox or moments, not '" +
                size_reference + "'");
  options.grid.size_reference = size_reference == "moments"
                                    ? SizeReference::kMoments
                                    : SizeReference::kBoundingBox;
  reader.Read("words", options.vocabulary.num_words);
  reader.Read("max_descriptors", options.vocabulary.max_descriptors);
  reader.Read("kmeans_iterations", options.vocabulary.max_iterations);
  reader.Read("seed", options.vocabulary.seed);
  reader.Read("vocabulary_views", options.vocabulary_views_per_object);
  reader.Read("cost", options.svm_cost);
  reader.Read("rings", options.rings);
  reader.Read("augment_rotations", options.augment_rotations);
  reader.Read("soft_words", options.soft_words);
  reader.Read("soft_sigma", options.soft_sigma);
  reader.Read("root_sift", options.root_sift);
  std::string classifier =
      options.classifier == BowClassifier::kNbnn ? "nbnn" : "svm";
  reader.Read("classifier", classifier);
  if (classifier != "svm" && classifier != "nbnn")
    throw Error("bow: classifier must be svm or nbnn, not '" + classifier +
                "'");
  options.classifier =
      classifier == "nbnn" ? BowClassifier::kNbnn : BowClassifier::kSvm;
  reader.Read("nbnn_neighbors", options.nbnn_neighbors);
  reader.Read("nbnn_checks", options.nbnn_checks);
  reader.Read("mask_background", options.mask_background);
  reader.Read("threads", options.threads);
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

BowRecognizer::BowRecognizer(const BowOptions& options) : options_(options) {
  options_.Check();
}
BowRecognizer::~BowRecognizer() = default;

void BowRecognizer::Train(const std::vector<View>& views) {
  LabelSet labels = LabelsOf(views);
  const std::vector<Sample> samples =
      ExtractTrainingSamples(views, labels, options_, {options_.descriptor});
  auto model = std::make_unique<BowModel>();
  model->type = options_.descriptor;
  TrainModel(*model, samples, 0, options_, labels.size());
  labels_ = std::move(labels);
  model_ = std::move(model);
}

Scores BowRecognizer::Score(const Candidate& candidate) const {
  if (!model_) throw Error("bow recognizer is not trained");
  if (!Scorable(candidate))
    return Scores::CannotScore(labels_.size(), Polarity::kSimilarity);
  const Sample sample = Extract(candidate, options_, {model_->type});
  Scores scores = Scores::Make(labels_.size(), Polarity::kSimilarity);
  scores.values = model_->Decision(sample.descriptors[0], sample.ring);
  return scores;
}

std::vector<uint8_t> BowRecognizer::Save() const {
  if (!model_) throw Error("bow recognizer is not trained: nothing to save");
  BlobWriter writer("bow", kVersion);
  WriteOptions(writer, options_);
  writer.WriteStrings(labels_.labels());
  model_->Save(writer);
  return writer.Finish();
}

void BowRecognizer::Load(const std::vector<uint8_t>& blob) {
  BlobReader reader(blob, "bow", kVersion);
  BowOptions options = ReadOptions(reader, options_.threads);
  LabelSet labels(reader.ReadStrings());
  auto model = std::make_unique<BowModel>();
  model->Load(reader);
  reader.Finish();
  if (model->NumClasses() != labels.size())
    throw Error("bow model: corrupt label count");
  options_ = options;
  labels_ = std::move(labels);
  model_ = std::move(model);
}

// ---------------------------------------------------------------- fused

FusedRecognizer::FusedRecognizer(const BowOptions& options)
    : options_(options) {
  options_.descriptor = DescriptorType::kGray;
  options_.Check();
}
FusedRecognizer::~FusedRecognizer() = default;

void FusedRecognizer::Train(const std::vector<View>& views) {
  LabelSet labels = LabelsOf(views);
  const std::vector<Sample> samples =
      ExtractTrainingSamples(views, labels, options_,
                             {DescriptorType::kGray, DescriptorType::kCyColor});
  auto sift = std::make_unique<BowModel>();
  auto color = std::make_unique<BowModel>();
  sift->type = DescriptorType::kGray;
  color->type = DescriptorType::kCyColor;
  TrainModel(*sift, samples, 0, options_, labels.size());
  TrainModel(*color, samples, 1, options_, labels.size());
  labels_ = std::move(labels);
  sift_ = std::move(sift);
  color_ = std::move(color);
}

Scores FusedRecognizer::Score(const Candidate& candidate) const {
  if (!sift_) throw Error("fused recognizer is not trained");
  if (!Scorable(candidate))
    return Scores::CannotScore(labels_.size(), Polarity::kSimilarity);
  const Sample sample = Extract(
      candidate, options_, {DescriptorType::kGray, DescriptorType::kCyColor});
  const std::vector<double> a =
      StandardizeScores(sift_->Decision(sample.descriptors[0], sample.ring));
  const std::vector<double> b =
      StandardizeScores(color_->Decision(sample.descriptors[1], sample.ring));
  Scores scores = Scores::Make(labels_.size(), Polarity::kSimilarity);
  for (int j = 0; j < labels_.size(); ++j)
    scores.values[j] = 0.5 * (a[j] + b[j]);
  return scores;
}

std::vector<uint8_t> FusedRecognizer::Save() const {
  if (!sift_) throw Error("fused recognizer is not trained: nothing to save");
  BlobWriter writer("fused", kVersion);
  WriteOptions(writer, options_);
  writer.WriteStrings(labels_.labels());
  sift_->Save(writer);
  color_->Save(writer);
  return writer.Finish();
}

void FusedRecognizer::Load(const std::vector<uint8_t>& blob) {
  BlobReader reader(blob, "fused", kVersion);
  BowOptions options = ReadOptions(reader, options_.threads);
  LabelSet labels(reader.ReadStrings());
  auto sift = std::make_unique<BowModel>();
  auto color = std::make_unique<BowModel>();
  sift->Load(reader);
  color->Load(reader);
  reader.Finish();
  if (sift->NumClasses() != labels.size() ||
      color->NumClasses() != labels.size())
    throw Error("fused model: corrupt label count");
  options_ = options;
  labels_ = std::move(labels);
  sift_ = std::move(sift);
  color_ = std::move(color);
}

}  // namespace objrec
