#pragma once

// What the nearest-view recognizers (hs_histogram, correlogram, silhouette,
// shape) keep and how they score: descriptors of the training views, each
// with the object its view shows; a candidate's score for an object is the
// smallest distance between the candidate's descriptors and any of the
// object's. NearestViewRecognizer is the recognizer built on it for one
// descriptor per view (hs_histogram, correlogram, silhouette).

#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "objrec/core/blob.h"
#include "objrec/core/candidate.h"
#include "objrec/core/error.h"
#include "objrec/core/scores.h"
#include "objrec/core/training_context.h"
#include "objrec/recognizers/recognizer.h"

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

// A recognizer that keeps one descriptor per training view in a
// NearestViews and scores each object by its nearest view's distance
// (Polarity::kDistance). A subclass says how a candidate is described and
// how two descriptors compare; training, exact incremental adding and
// scoring are done here:
// * Train() and Add() describe every view on the context's pool and throw
//   objrec::Error naming the first view without a descriptor; Add() is exact
//   (the same model as Train() on the old and the new views).
// * Score() throws objrec::Error when not trained and gives
//   Scores::CannotScore to a candidate without a descriptor.
template <typename Descriptor>
class NearestViewRecognizer : public Recognizer {
 public:
  const LabelSet& Labels() const override { return views_.labels(); }

  Scores Score(const Candidate& candidate) const override {
    if (views_.empty()) throw Error(Name() + ": not trained");
    const std::optional<Descriptor> query = Describe(candidate);
    if (!query)
      return Scores::CannotScore(views_.labels().size(), Polarity::kDistance);
    return views_.Nearest(
        [&](const Descriptor& view) { return Distance(*query, view); });
  }

 protected:
  // The descriptor of `candidate`, or nullopt when it has none.
  virtual std::optional<Descriptor> Describe(
      const Candidate& candidate) const = 0;
  // The distance between a candidate's and a training view's descriptor.
  virtual double Distance(const Descriptor& query,
                          const Descriptor& view) const = 0;
  // Why a training view has no descriptor, as the end of a sentence that
  // starts with the view ("has no object pixels").
  virtual std::string NoDescriptorReason() const = 0;

  void DoTrain(const std::vector<View>& views,
               const TrainingContext& context) override {
    Learn(views, context, /*from_scratch=*/true);
  }
  bool DoAdd(const std::vector<View>& views,
             const TrainingContext& context) override {
    Learn(views, context, /*from_scratch=*/false);
    return true;
  }

  // For Save(), after the options: the labels, each view's object and its
  // descriptor. Throws objrec::Error "<name>: not trained" without views.
  void WriteViews(BlobWriter& writer) const {
    if (views_.empty()) throw Error(Name() + ": not trained");
    writer.WriteStrings(views_.labels().labels());
    writer.WriteVector(views_.objects());
    for (const Descriptor& d : views_.descriptors()) WriteOne(writer, d);
  }
  // For Load(): reads what WriteViews() wrote. `fits(descriptor)` says
  // whether a descriptor fits the loaded options. Throws objrec::Error
  // "<name> model: corrupt view i" for one that does not, and as
  // NearestViews::Set does; the caller assigns the result to views_ once the
  // rest of the blob is read.
  template <typename Fits>
  NearestViews<Descriptor> ReadViews(BlobReader& reader,
                                     const Fits& fits) const {
    const std::vector<std::string> names = reader.ReadStrings();
    std::vector<ObjectId> objects = reader.ReadVector<ObjectId>();
    std::vector<Descriptor> descriptors;
    for (size_t i = 0; i < objects.size(); ++i) {
      descriptors.push_back(ReadOne(reader));
      if (!fits(descriptors.back()))
        throw Error(Name() + " model: corrupt view " + std::to_string(i));
    }
    NearestViews<Descriptor> views;
    views.Set(names, std::move(descriptors), std::move(objects),
              Name() + " model");
    return views;
  }

  // The stored descriptors.
  NearestViews<Descriptor> views_;

 private:
  static void WriteOne(BlobWriter& writer, const cv::Mat& d) {
    writer.WriteMat(d);
  }
  static void WriteOne(BlobWriter& writer, const std::vector<float>& d) {
    writer.WriteVector(d);
  }
  static Descriptor ReadOne(BlobReader& reader) {
    if constexpr (std::is_same_v<Descriptor, cv::Mat>)
      return reader.ReadMat();
    else
      return reader.template ReadVector<typename Descriptor::value_type>();
  }

  void Learn(const std::vector<View>& views, const TrainingContext& context,
             bool from_scratch) {
    std::vector<std::optional<Descriptor>> described(views.size());
    context.ParallelFor(static_cast<int>(views.size()), [&](int i) {
      described[i] = Describe(views[i].candidate);
    });
    std::vector<std::vector<Descriptor>> per_view(views.size());
    for (size_t i = 0; i < views.size(); ++i) {
      if (!described[i])
        throw Error(Name() + ": training view '" + views[i].source + "' " +
                    NoDescriptorReason());
      per_view[i].push_back(std::move(*described[i]));
    }
    views_.Learn(views, std::move(per_view), from_scratch);
  }
};

}  // namespace objrec
