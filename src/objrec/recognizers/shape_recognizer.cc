#include "objrec/recognizers/shape_recognizer.h"

#include <algorithm>
#include <limits>

#include "objrec/core/blob.h"
#include "objrec/core/error.h"

namespace objrec {
namespace {

// "'mug' (scene3.pcd, view 2)" for error messages.
std::string DescribeView(const View& view) {
  std::string text = "'" + view.label + "'";
  std::string where = view.source;
  if (!view.view_name.empty())
    where += (where.empty() ? "view " : ", view ") + view.view_name;
  if (!where.empty()) text += " (" + where + ")";
  return text;
}

}  // namespace

void ShapeRecognizerOptions::Check() const {
  try {
    descriptor.Check();
  } catch (const Error& e) {
    throw Error(std::string(ShapeRecognizer::kName) + ": " + e.what());
  }
}

ShapeRecognizerOptions ShapeRecognizerOptions::FromMap(
    const RecognizerOptionMap& map) {
  ShapeRecognizerOptions options;
  OptionReader reader(ShapeRecognizer::kName, map);
  std::string descriptor = GlobalDescriptorTypeName(options.descriptor.type);
  std::string metric = DescriptorMetricName(options.metric);
  reader.Read("descriptor", descriptor);
  reader.Read("metric", metric);
  GlobalDescriptorOptions& d = options.descriptor;
  reader.Read("voxel_size_m", d.voxel_size_m);
  reader.Read("normal_radius_m", d.normal_radius_m);
  reader.Read("normal_k", d.normal_k);
  reader.Read("min_points", d.min_points);
  reader.Read("cluster_tolerance_m", d.cluster_tolerance_m);
  reader.Read("eps_angle_deg", d.eps_angle_deg);
  reader.Read("curvature_threshold", d.curvature_threshold);
  reader.Read("min_region_points", d.min_region_points);
  reader.Finish();
  try {
    d.type = ParseGlobalDescriptorType(descriptor);
    options.metric = ParseDescriptorMetric(metric);
  } catch (const Error& e) {
    throw Error(std::string(ShapeRecognizer::kName) + ": " + e.what());
  }
  options.Check();
  return options;
}

ShapeRecognizer::ShapeRecognizer(const ShapeRecognizerOptions& options)
    : options_(options) {
  options_.Check();
}

RecognizerInputs ShapeRecognizer::Inputs() const {
  RecognizerInputs inputs;
  inputs.color = false;
  inputs.depth = false;
  inputs.points = true;
  return inputs;
}

void ShapeRecognizer::DoTrain(const std::vector<View>& views,
                              const TrainingContext& context) {
  Learn(views, context, /*from_scratch=*/true);
}

bool ShapeRecognizer::DoAdd(const std::vector<View>& views,
                            const TrainingContext& context) {
  Learn(views, context, /*from_scratch=*/false);
  return true;
}

void ShapeRecognizer::Learn(const std::vector<View>& views,
                            const TrainingContext& context, bool from_scratch) {
  std::vector<std::vector<GlobalDescriptor>> per_view(views.size());
  context.ParallelFor(static_cast<int>(views.size()), [&](int i) {
    const View& view = views[i];
    if (!view.candidate.HasPoints())
      throw Error("shape: training view " + DescribeView(view) +
                  " has no 3-D points; the shape recognizer needs depth");
    per_view[i] =
        ComputeGlobalDescriptors(view.candidate.points, options_.descriptor);
    if (per_view[i].empty())
      throw Error("shape: training view " + DescribeView(view) + " has " +
                  std::to_string(view.candidate.points.size()) +
                  " points, too few for a descriptor (at least " +
                  std::to_string(options_.descriptor.min_points) +
                  " needed after downsampling to " +
                  std::to_string(options_.descriptor.voxel_size_m) +
                  " m voxels)");
  });
  views_.Learn(views, std::move(per_view), from_scratch);
}

Scores ShapeRecognizer::Score(const Candidate& candidate) const {
  if (views_.empty()) throw Error("shape: the recognizer is not trained");
  const int num_objects = views_.labels().size();
  if (!candidate.HasPoints())
    return Scores::CannotScore(num_objects, Polarity::kDistance);
  const std::vector<GlobalDescriptor> query =
      ComputeGlobalDescriptors(candidate.points, options_.descriptor);
  if (query.empty())
    return Scores::CannotScore(num_objects, Polarity::kDistance);

  return views_.Nearest([&](const GlobalDescriptor& view) {
    double best = std::numeric_limits<double>::infinity();
    for (const GlobalDescriptor& q : query)
      best = std::min(best, DescriptorDistance(q, view, options_.metric));
    return best;
  });
}

std::vector<uint8_t> ShapeRecognizer::Save() const {
  BlobWriter writer(kName, kFormatVersion);
  const GlobalDescriptorOptions& d = options_.descriptor;
  writer.Write<int32_t>(static_cast<int32_t>(d.type));
  writer.Write<int32_t>(static_cast<int32_t>(options_.metric));
  writer.Write<double>(d.voxel_size_m);
  writer.Write<double>(d.normal_radius_m);
  writer.Write<int32_t>(d.normal_k);
  writer.Write<int32_t>(d.min_points);
  writer.Write<double>(d.cluster_tolerance_m);
  writer.Write<double>(d.eps_angle_deg);
  writer.Write<double>(d.curvature_threshold);
  writer.Write<int32_t>(d.min_region_points);
  writer.WriteStrings(views_.labels().labels());
  writer.WriteVector(views_.objects());
  writer.WriteVector(views_.descriptors());
  return writer.Finish();
}

void ShapeRecognizer::Load(const std::vector<uint8_t>& blob) {
  BlobReader reader(blob, kName, kFormatVersion);
  ShapeRecognizerOptions options;
  GlobalDescriptorOptions& d = options.descriptor;
  const int32_t type = reader.Read<int32_t>();
  const int32_t metric = reader.Read<int32_t>();
  if (type < 0 || type > static_cast<int32_t>(GlobalDescriptorType::kOurCvfh))
    throw Error("shape model: unknown descriptor type " + std::to_string(type));
  if (metric < 0 || metric > static_cast<int32_t>(DescriptorMetric::kL1))
    throw Error("shape model: unknown metric " + std::to_string(metric));
  d.type = static_cast<GlobalDescriptorType>(type);
  options.metric = static_cast<DescriptorMetric>(metric);
  d.voxel_size_m = reader.Read<double>();
  d.normal_radius_m = reader.Read<double>();
  d.normal_k = reader.Read<int32_t>();
  d.min_points = reader.Read<int32_t>();
  d.cluster_tolerance_m = reader.Read<double>();
  d.eps_angle_deg = reader.Read<double>();
  d.curvature_threshold = reader.Read<double>();
  d.min_region_points = reader.Read<int32_t>();
  const std::vector<std::string> names = reader.ReadStrings();
  std::vector<ObjectId> objects = reader.ReadVector<ObjectId>();
  std::vector<GlobalDescriptor> descriptors =
      reader.ReadVector<GlobalDescriptor>();
  reader.Finish();

  try {
    options.Check();
  } catch (const Error& e) {
    throw Error(std::string("shape model: ") + e.what());
  }
  views_.Set(names, std::move(descriptors), std::move(objects), "shape model");
  options_ = options;
}

std::unique_ptr<Recognizer> CreateShapeRecognizer(
    const RecognizerOptionMap& options) {
  return std::make_unique<ShapeRecognizer>(
      ShapeRecognizerOptions::FromMap(options));
}

}  // namespace objrec
