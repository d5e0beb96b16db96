#include "objrec/recognizers/intersection_svm.h"

#include <svm.h>

#include <algorithm>
#include <map>
#include <memory>

#include "objrec/core/error.h"
#include "objrec/features/bag_of_words.h"

namespace objrec {
namespace {

void Silent(const char*) {}

}  // namespace

void IntersectionSvm::Train(const std::vector<std::vector<float>>& histograms,
                            const std::vector<int>& classes, int num_classes,
                            double c) {
  const int n = static_cast<int>(histograms.size());
  OBJREC_CHECK(static_cast<int>(classes.size()) == n,
               "one class per histogram");
  if (num_classes < 2) throw Error("SVM training needs at least 2 objects");
  if (!(c > 0)) throw Error("SVM cost must be > 0");
  std::vector<int> counts(num_classes, 0);
  for (int k : classes) {
    OBJREC_CHECK(k >= 0 && k < num_classes, "class " << k << " out of range");
    ++counts[k];
  }
  for (int k = 0; k < num_classes; ++k)
    if (counts[k] == 0)
      throw Error("SVM training: object " + std::to_string(k) + " has no view");

  // libsvm's precomputed format: node 0 holds the sample's 1-based serial
  // number, node j the kernel value with sample j, then the terminator.
  std::vector<svm_node> nodes(static_cast<size_t>(n) * (n + 2));
  std::vector<svm_node*> rows(n);
  for (int i = 0; i < n; ++i) {
    svm_node* row = &nodes[static_cast<size_t>(i) * (n + 2)];
    rows[i] = row;
    row[0] = {0, static_cast<double>(i + 1)};
    row[n + 1] = {-1, 0.0};
  }
  for (int i = 0; i < n; ++i) {
    for (int j = i; j < n; ++j) {
      const double k = HistogramIntersection(histograms[i], histograms[j]);
      rows[i][j + 1] = {j + 1, k};
      rows[j][i + 1] = {i + 1, k};
    }
  }
  svm_parameter param{};
  param.svm_type = C_SVC;
  param.kernel_type = PRECOMPUTED;
  param.C = c;
  param.eps = 1e-3;
  param.cache_size = 64;
  param.shrinking = 1;
  param.probability = 0;
  param.nr_weight = 0;
  svm_set_print_string_function(&Silent);

  std::vector<double> y(n);
  svm_problem problem{};
  problem.l = n;
  problem.y = y.data();
  problem.x = rows.data();
  if (const char* error = svm_check_parameter(&problem, &param))
    throw Error(std::string("libsvm: ") + error);

  machines_.assign(num_classes, Machine());
  std::map<int, int> support_index;  // Training sample -> support_histograms_.
  support_histograms_.clear();
  for (int k = 0; k < num_classes; ++k) {
    for (int i = 0; i < n; ++i) y[i] = classes[i] == k ? 1.0 : -1.0;
    svm_model* model = svm_train(&problem, &param);
    // libsvm's decision value is positive for model->label[0], the label of
    // the first sample: flip when that was a negative.
    const double sign = model->label[0] == 1 ? 1.0 : -1.0;
    Machine& machine = machines_[k];
    machine.rho = sign * model->rho[0];
    for (int s = 0; s < model->l; ++s) {
      const int sample = static_cast<int>(model->SV[s][0].value) - 1;
      auto [it, inserted] = support_index.emplace(
          sample, static_cast<int>(support_histograms_.size()));
      if (inserted) support_histograms_.push_back(histograms[sample]);
      machine.support.push_back(it->second);
      machine.weight.push_back(sign * model->sv_coef[0][s]);
    }
    svm_free_and_destroy_model(&model);
  }
}

std::vector<double> IntersectionSvm::Decision(
    const std::vector<float>& histogram) const {
  OBJREC_CHECK(trained(), "SVM is not trained");
  std::vector<double> kernel(support_histograms_.size());
  for (size_t j = 0; j < kernel.size(); ++j)
    kernel[j] = HistogramIntersection(histogram, support_histograms_[j]);
  std::vector<double> decision(machines_.size());
  for (size_t k = 0; k < machines_.size(); ++k) {
    const Machine& m = machines_[k];
    double sum = 0;
    for (size_t s = 0; s < m.support.size(); ++s)
      sum += m.weight[s] * kernel[m.support[s]];
    decision[k] = sum - m.rho;
  }
  return decision;
}

void IntersectionSvm::Save(BlobWriter& writer) const {
  writer.Write<uint64_t>(support_histograms_.size());
  for (const auto& h : support_histograms_) writer.WriteVector(h);
  writer.Write<uint64_t>(machines_.size());
  for (const Machine& m : machines_) {
    writer.WriteVector(m.support);
    writer.WriteVector(m.weight);
    writer.Write(m.rho);
  }
}

void IntersectionSvm::Load(BlobReader& reader, size_t histogram_length) {
  const uint64_t num_support = reader.Read<uint64_t>();
  std::vector<std::vector<float>> support;
  for (uint64_t i = 0; i < num_support; ++i) {
    support.push_back(reader.ReadVector<float>());
    if (support.back().size() != histogram_length)
      throw Error("SVM model: corrupt support histogram");
  }
  const uint64_t num_machines = reader.Read<uint64_t>();
  std::vector<Machine> machines;
  for (uint64_t k = 0; k < num_machines; ++k) {
    Machine m;
    m.support = reader.ReadVector<int>();
    m.weight = reader.ReadVector<double>();
    m.rho = reader.Read<double>();
    if (m.support.size() != m.weight.size())
      throw Error("SVM model: corrupt machine");
    for (int s : m.support)
      if (s < 0 || s >= static_cast<int>(support.size()))
        throw Error("SVM model: corrupt support index");
    machines.push_back(std::move(m));
  }
  support_histograms_ = std::move(support);
  machines_ = std::move(machines);
}

}  // namespace objrec
