#pragma once

// What the nearest-view recognizers (hs_histogram, silhouette, shape) keep
// and how they score: descriptors of the training views, each with the
// object its view shows; a candidate's score for an object is the smallest
// distance between the candidate's descriptors and any of the object's.

#include <algorithm>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "objrec/core/candidate.h"
#include "objrec/core/error.h"
#include "objrec/core/scores.h"

namespace objrec {

template <typename Descriptor>
class NearestViews {
 public:
  // Learns per_view[i], the descriptors of views[i] (of its label), after
  // the stored ones, or instead of them when `from_scratch`. The labels
  // become the sorted union (LabelSet) of the stored ones (unless from
  // scratch) and those of `views`; the stored descriptors keep their
  // objects under the new ids.
  void Learn(const std::vector<View>& views,
             std::vector<std::vector<Descriptor>> per_view, bool from_scratch) {
    OBJREC_CHECK(per_view.size() == views.size(),
                 "one descriptor list per view");
    std::vector<std::string> names;
    if (!from_scratch) names = labels_.labels();
    for (const View& view : views) names.push_back(view.label);
    LabelSet labels(std::move(names));
    std::vector<Descriptor> descriptors;
    std::vector<ObjectId> objects;
    if (!from_scratch) {
      descriptors = descriptors_;
      for (ObjectId old : objects_)
        objects.push_back(labels.Id(labels_.Label(old)));
    }
    for (size_t i = 0; i < views.size(); ++i) {
      const ObjectId object = labels.Id(views[i].label);
      for (Descriptor& d : per_view[i]) {
        descriptors.push_back(std::move(d));
        objects.push_back(object);
      }
    }
    labels_ = std::move(labels);
    descriptors_ = std::move(descriptors);
    objects_ = std::move(objects);
  }

  // Replaces the memory by a loaded one: `names` as saved (labels().labels(),
  // sorted and without repeats), the descriptors and their objects. Throws
  // objrec::Error, its message starting with `what`, when there are no
  // objects, the names are not a sorted list without repeats (the ids would
  // name other objects), the counts of descriptors and objects differ, an
  // object id is out of range or an object has no descriptor.
  void Set(const std::vector<std::string>& names,
           std::vector<Descriptor> descriptors, std::vector<ObjectId> objects,
           const std::string& what) {
    LabelSet labels(names);
    if (labels.empty()) throw Error(what + ": no objects");
    if (labels.labels() != names) throw Error(what + ": corrupt label list");
    if (objects.size() != descriptors.size())
      throw Error(what + ": descriptor and object counts differ");
    std::vector<bool> seen(labels.size(), false);
    for (ObjectId object : objects) {
      if (object < 0 || object >= labels.size())
        throw Error(what + ": object id " + std::to_string(object) +
                    " out of range");
      seen[object] = true;
    }
    if (std::find(seen.begin(), seen.end(), false) != seen.end())
      throw Error(what + ": an object has no descriptor");
    labels_ = std::move(labels);
    descriptors_ = std::move(descriptors);
    objects_ = std::move(objects);
  }

  // Distance scores (Polarity::kDistance) over labels(): per object the
  // smallest distance(d) over its descriptors d; an object without a
  // descriptor is not valid.
  template <typename Distance>
  Scores Nearest(const Distance& distance) const {
    Scores scores = Scores::Make(labels_.size(), Polarity::kDistance);
    std::fill(scores.values.begin(), scores.values.end(),
              std::numeric_limits<double>::infinity());
    std::vector<bool> seen(labels_.size(), false);
    for (size_t i = 0; i < descriptors_.size(); ++i) {
      double& best = scores.values[objects_[i]];
      best = std::min(best, static_cast<double>(distance(descriptors_[i])));
      seen[objects_[i]] = true;
    }
    for (int id = 0; id < labels_.size(); ++id) scores.valid[id] = seen[id];
    return scores;
  }

  bool empty() const { return labels_.empty(); }
  const LabelSet& labels() const { return labels_; }
  // The stored descriptors and, one per descriptor, the object it shows.
  const std::vector<Descriptor>& descriptors() const { return descriptors_; }
  const std::vector<ObjectId>& objects() const { return objects_; }

 private:
  LabelSet labels_;
  std::vector<Descriptor> descriptors_;
  std::vector<ObjectId> objects_;
};

}  // namespace objrec
