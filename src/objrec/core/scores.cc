#include "objrec/core/scores.h"

#include <algorithm>
#include <numeric>

#include "objrec/core/error.h"

namespace objrec {

LabelSet::LabelSet(std::vector<std::string> labels)
    : labels_(std::move(labels)) {
  std::sort(labels_.begin(), labels_.end());
  labels_.erase(std::unique(labels_.begin(), labels_.end()), labels_.end());
}

ObjectId LabelSet::Find(const std::string& label) const {
  auto it = std::lower_bound(labels_.begin(), labels_.end(), label);
  if (it == labels_.end() || *it != label) return -1;
  return static_cast<ObjectId>(it - labels_.begin());
}

ObjectId LabelSet::Id(const std::string& label) const {
  const ObjectId id = Find(label);
  if (id >= 0) return id;
  std::string known;
  for (size_t i = 0; i < labels_.size() && i < 10; ++i) {
    known += (i ? ", " : "") + labels_[i];
  }
  if (labels_.size() > 10) known += ", ...";
  throw Error("unknown object '" + label +
              "' (known: " + (known.empty() ? "none" : known) + ")");
}

const std::string& LabelSet::Label(ObjectId id) const {
  if (id < 0 || id >= size())
    throw Error("object id " + std::to_string(id) + " out of range (" +
                std::to_string(size()) + " objects)");
  return labels_[id];
}

Scores Scores::Make(int num_objects, Polarity polarity) {
  Scores scores;
  scores.values.assign(num_objects, 0.0);
  scores.valid.assign(num_objects, true);
  scores.polarity = polarity;
  return scores;
}

Scores Scores::CannotScore(int num_objects, Polarity polarity) {
  Scores scores = Make(num_objects, polarity);
  scores.valid.assign(num_objects, false);
  scores.abstention = Abstention::kCannotScore;
  return scores;
}

Scores Scores::NoEvidence(int num_objects, Polarity polarity) {
  Scores scores = Make(num_objects, polarity);
  scores.valid.assign(num_objects, false);
  scores.abstention = Abstention::kNoEvidence;
  return scores;
}

bool Scores::AnyValid() const {
  return std::find(valid.begin(), valid.end(), true) != valid.end();
}

std::vector<ObjectId> Scores::Ranking() const {
  std::vector<ObjectId> order;
  for (int i = 0; i < size(); ++i) {
    if (valid[i]) order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [this](ObjectId a, ObjectId b) {
    return Better(values[a], values[b]);
  });
  return order;
}

}  // namespace objrec

namespace objrec {

ObjectId Scores::Named() const {
  ObjectId best = -1, second = -1;
  for (int i = 0; i < size(); ++i) {
    if (!valid[i]) continue;
    if (best < 0 || Better(values[i], values[best])) {
      second = best;
      best = i;
    } else if (second < 0 || Better(values[i], values[second])) {
      second = i;
    }
  }
  if (best >= 0 && second >= 0 && values[best] == values[second]) return -1;
  return best;
}

std::string Scores::StatusName() const {
  if (AnyValid()) return "ok";
  return abstention == Abstention::kNoEvidence ? "no_evidence" : "cannot_score";
}

}  // namespace objrec
