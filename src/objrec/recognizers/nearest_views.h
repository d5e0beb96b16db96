#pragma once

// What the nearest-view recognizers (hs_histogram, correlogram, silhouette,
// shape) keep and how they score: descriptors of the training views, each
// with the object its view shows, and optionally blends of an object's
// descriptors; a candidate's score for an object is the smallest distance
// between the candidate's descriptors and any of the object's descriptors
// or blends. NearestViewRecognizer is the recognizer built on it for one
// descriptor per view (hs_histogram, correlogram, silhouette).

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <set>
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
    std::vector<std::vector<Descriptor>> blends(labels.size());
    std::vector<bool> stale(labels.size(), true);
    if (!from_scratch) {
      descriptors = descriptors_;
      for (ObjectId old : objects_)
        objects.push_back(labels.Id(labels_.Label(old)));
      for (ObjectId old = 0; old < labels_.size(); ++old) {
        const ObjectId id = labels.Id(labels_.Label(old));
        blends[id] = blends_[old];
        stale[id] = stale_[old];
      }
    }
    for (size_t i = 0; i < views.size(); ++i) {
      const ObjectId object = labels.Id(views[i].label);
      stale[object] = true;
      for (Descriptor& d : per_view[i]) {
        descriptors.push_back(std::move(d));
        objects.push_back(object);
      }
    }
    labels_ = std::move(labels);
    descriptors_ = std::move(descriptors);
    objects_ = std::move(objects);
    blends_ = std::move(blends);
    stale_ = std::move(stale);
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
    blends_.assign(labels_.size(), {});
    stale_.assign(labels_.size(), true);
  }

  // Makes the blends of every object whose descriptors changed since the
  // last call (all after Set(); those of the objects that got views after
  // Learn()): each descriptor is blended, mix(a, b), with each of its
  // `neighbours` nearest other descriptors of the same object by
  // distance(a, b) (ties to the earlier one), every pair once, in the order
  // of the pairs' first and second descriptor. A view between two learned
  // views shows parts of both, so its histogram-like descriptor lies near
  // their mean. `neighbours` 0 keeps no blends. The blends depend only on
  // each object's descriptors in their stored order, so Learn() after
  // Learn() blends as one Learn() of all the views does.
  template <typename Distance, typename Mix>
  void Blend(int neighbours, const Distance& distance, const Mix& mix) {
    OBJREC_CHECK(neighbours >= 0, "a negative number of blend neighbours");
    std::vector<std::vector<int>> members(labels_.size());
    for (size_t i = 0; i < objects_.size(); ++i)
      if (stale_[objects_[i]]) members[objects_[i]].push_back(i);
    for (ObjectId object = 0; object < labels_.size(); ++object) {
      if (!stale_[object]) continue;
      stale_[object] = false;
      std::vector<Descriptor>& blends = blends_[object];
      blends.clear();
      const std::vector<int>& own = members[object];
      const int n = static_cast<int>(own.size());
      if (neighbours == 0 || n < 2) continue;
      // One row of distances at a time: memory linear in the views, however
      // many an object has (a loaded blob may hold any number).
      const int k = std::min(neighbours, n - 1);
      std::set<std::pair<int, int>> pairs;
      std::vector<double> row(n);
      std::vector<int> others;
      for (int a = 0; a < n; ++a) {
        others.clear();
        for (int b = 0; b < n; ++b) {
          if (b == a) continue;
          const double d = distance(descriptors_[own[a]], descriptors_[own[b]]);
          // NaN (a corrupt loaded descriptor) sorts last, keeping the
          // comparison a strict weak order.
          row[b] = std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
          others.push_back(b);
        }
        std::partial_sort(others.begin(), others.begin() + k, others.end(),
                          [&](int x, int y) {
                            return row[x] < row[y] ||
                                   (row[x] == row[y] && x < y);
                          });
        for (int t = 0; t < k; ++t)
          pairs.insert({std::min(a, others[t]), std::max(a, others[t])});
      }
      for (const auto& [a, b] : pairs)
        blends.push_back(mix(descriptors_[own[a]], descriptors_[own[b]]));
    }
  }

  // Distance scores (Polarity::kDistance) over labels(): per object the
  // smallest distance(d) over its descriptors and blends d; an object
  // without a descriptor is not valid.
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
    for (size_t object = 0; object < blends_.size(); ++object)
      for (const Descriptor& d : blends_[object]) {
        double& best = scores.values[object];
        best = std::min(best, static_cast<double>(distance(d)));
      }
    for (int id = 0; id < labels_.size(); ++id) scores.valid[id] = seen[id];
    return scores;
  }

  bool empty() const { return labels_.empty(); }
  const LabelSet& labels() const { return labels_; }
  // The stored descriptors and, one per descriptor, the object it shows.
  const std::vector<Descriptor>& descriptors() const { return descriptors_; }
  const std::vector<ObjectId>& objects() const { return objects_; }
  // The blends of `object` as of the last Blend() (none before it).
  const std::vector<Descriptor>& blends(ObjectId object) const {
    return blends_.at(object);
  }

 private:
  LabelSet labels_;
  std::vector<Descriptor> descriptors_;
  std::vector<ObjectId> objects_;
  // Per object id: its blends, and whether its descriptors changed since
  // they were made.
  std::vector<std::vector<Descriptor>> blends_;
  std::vector<bool> stale_;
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
// * A subclass whose BlendNeighbours() is above 0 also scores each object
//   by blends of its views (NearestViews::Blend; Blend(), by default the
//   mean of two descriptors, which suits histograms): made after Train()
//   and Add() for the objects that got views, and after Load() by
//   SetLoadedViews(). They are not saved: a saved model holds the views
//   only.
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
  // How many nearest views of its object each view is blended with; 0 (the
  // default) for none.
  virtual int BlendNeighbours() const { return 0; }
  // The blend of two descriptors of one object: their mean by default.
  virtual Descriptor Blend(const Descriptor& a, const Descriptor& b) const {
    return Mean(a, b);
  }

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
  // NearestViews::Set does; the caller passes the result to SetLoadedViews()
  // once the rest of the blob is read.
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
  // For Load(), after the loaded options are assigned (BlendNeighbours()
  // reads them): makes `views` this recognizer's memory, with its blends.
  void SetLoadedViews(NearestViews<Descriptor> views) {
    views_ = std::move(views);
    RefreshBlends();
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
  static cv::Mat Mean(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat mean;
    cv::addWeighted(a, 0.5, b, 0.5, 0.0, mean);
    return mean;
  }
  static std::vector<float> Mean(const std::vector<float>& a,
                                 const std::vector<float>& b) {
    std::vector<float> mean(a.size());
    for (size_t k = 0; k < a.size(); ++k) mean[k] = 0.5f * (a[k] + b[k]);
    return mean;
  }
  static Descriptor ReadOne(BlobReader& reader) {
    if constexpr (std::is_same_v<Descriptor, cv::Mat>)
      return reader.ReadMat();
    else
      return reader.template ReadVector<typename Descriptor::value_type>();
  }

  // Makes the blends of the objects whose views changed.
  void RefreshBlends() {
    views_.Blend(
        BlendNeighbours(),
        [&](const Descriptor& a, const Descriptor& b) {
          return Distance(a, b);
        },
        [&](const Descriptor& a, const Descriptor& b) { return Blend(a, b); });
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
    RefreshBlends();
  }
};

}  // namespace objrec
