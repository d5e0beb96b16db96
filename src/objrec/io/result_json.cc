#include "objrec/io/result_json.h"

#include <nlohmann/json.hpp>

#include "objrec/io/output.h"

namespace objrec {
namespace {

using Json = nlohmann::ordered_json;

template <typename Matrix>
Json Rows(const Matrix& m) {
  Json rows = Json::array();
  for (int r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

Json Vector3(const std::optional<Eigen::Vector3d>& v) {
  if (!v) return nullptr;
  return Json::array({v->x(), v->y(), v->z()});
}

Json CandidateJson(const CandidateResult& c) {
  Json j;
  j["id"] = c.id;
  j["label"] = c.label ? Json(*c.label) : Json(nullptr);
  j["confidence"] = c.confidence;
  Json ranking = Json::array();
  for (const CandidateResult::Ranked& r : c.ranking)
    ranking.push_back({{"object", r.object}, {"confidence", r.confidence}});
  j["ranking"] = ranking;
  j["bbox"] = {c.bbox.x, c.bbox.y, c.bbox.width, c.bbox.height};
  j["centroid_m"] = Vector3(c.centroid_m);
  j["centroid_world_m"] = Vector3(c.centroid_world_m);
  j["extent_m"] = Vector3(c.extent_m);
  if (c.pose) {
    Json pose = {{"recognizer", c.pose->recognizer},
                 {"inliers", c.pose->inliers}};
    if (c.pose->camera_from_object)
      pose["camera_from_object"] = Rows(c.pose->camera_from_object->matrix());
    if (c.pose->image_from_model)
      pose["image_from_model"] = Rows(*c.pose->image_from_model);
    j["pose"] = pose;
  }
  Json recognizers = Json::array();
  for (const CandidateResult::RecognizerAnswer& a : c.recognizers) {
    Json top = Json::array();
    for (const auto& [object, score] : a.top)
      top.push_back({{"object", object}, {"score", score}});
    recognizers.push_back({{"recognizer", a.recognizer},
                           {"status", a.status},
                           {"named", a.named ? Json(*a.named) : Json(nullptr)},
                           {"higher_is_better", a.higher_is_better},
                           {"top", top},
                           {"time_ms", a.time_ms}});
  }
  j["recognizers"] = recognizers;
  j["time_ms"] = c.time_ms;
  return j;
}

}  // namespace

std::string RecognitionResultsJson(const std::vector<InputResult>& results,
                                   double threshold) {
  Json root;
  root["threshold"] = threshold;
  Json list = Json::array();
  for (const InputResult& r : results) {
    Json j;
    j["input"] = r.input;
    j["status"] = r.status;
    if (r.status != "ok") j["error"] = r.error;
    j["scene"] = r.is_scene;
    j["timing_ms"] = {{"read", r.read_ms},
                      {"segment", r.segment_ms},
                      {"recognize", r.recognize_ms}};
    Json candidates = Json::array();
    for (const CandidateResult& c : r.candidates)
      candidates.push_back(CandidateJson(c));
    j["candidates"] = candidates;
    list.push_back(j);
  }
  root["results"] = list;
  return root.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

void WriteRecognitionResults(const std::string& path,
                             const std::vector<InputResult>& results,
                             double threshold) {
  WriteOutputFile(path, RecognitionResultsJson(results, threshold));
}

}  // namespace objrec
