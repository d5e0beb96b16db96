#pragma once

#include <vector>

#include "objrec/core/blob.h"

namespace objrec {

// One-vs-rest SVMs with the histogram-intersection kernel
// K(a, b) = sum_i min(a_i, b_i) (paper B, §3.2), trained with libsvm
// (C-SVC) on the precomputed kernel matrix. The decision value of class c
// for a histogram x is f_c(x) = sum_j alpha_cj y_j K(x, x_j) - rho_c over
// the support vectors x_j of machine c; positive means "class c".
class IntersectionSvm {
 public:
  // Trains one machine per class on `histograms` (all the same length) with
  // class indices `classes` in [0, num_classes); cost `c` > 0. Every class
  // needs at least one sample and num_classes >= 2; throws objrec::Error
  // otherwise. Deterministic (no probability estimates, no shuffling).
  void Train(const std::vector<std::vector<float>>& histograms,
             const std::vector<int>& classes, int num_classes, double c);

  bool trained() const { return !machines_.empty(); }
  int num_classes() const { return static_cast<int>(machines_.size()); }

  // f_c(x) for every class c. Thread-safe.
  std::vector<double> Decision(const std::vector<float>& histogram) const;

  // Exact binary round trip. Load() throws objrec::Error (and keeps the
  // current model) when the blob is corrupt or a support histogram does not
  // have `histogram_length` values.
  void Save(BlobWriter& writer) const;
  void Load(BlobReader& reader, size_t histogram_length);

 private:
  struct Machine {
    std::vector<int> support;    // Indices into support_histograms_.
    std::vector<double> weight;  // alpha_j * y_j.
    double rho = 0;
  };
  // The training histograms that are a support vector of some machine.
  std::vector<std::vector<float>> support_histograms_;
  std::vector<Machine> machines_;
};

}  // namespace objrec
