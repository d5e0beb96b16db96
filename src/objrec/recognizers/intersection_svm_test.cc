#include "objrec/recognizers/intersection_svm.h"

#include <gtest/gtest.h>

#include "objrec/core/blob.h"
#include "objrec/core/error.h"

namespace objrec {
namespace {

// Histograms over 6 words: class k puts most mass on words 2k and 2k+1.
std::vector<float> ClassHistogram(int k, float jitter) {
  std::vector<float> h(6, 0.05f);
  h[2 * k] = 0.4f + jitter;
  h[2 * k + 1] = 0.4f - jitter;
  float sum = 0;
  for (float v : h) sum += v;
  for (float& v : h) v /= sum;
  return h;
}

TEST(IntersectionSvmTest, SeparatesClassesAndRoundTrips) {
  std::vector<std::vector<float>> histograms;
  std::vector<int> classes;
  for (int k = 0; k < 3; ++k)
    for (float jitter : {-0.1f, 0.0f, 0.1f}) {
      histograms.push_back(ClassHistogram(k, jitter));
      classes.push_back(k);
    }
  IntersectionSvm svm;
  svm.Train(histograms, classes, 3, 10.0);
  ASSERT_EQ(svm.num_classes(), 3);
  for (int k = 0; k < 3; ++k) {
    const std::vector<double> d = svm.Decision(ClassHistogram(k, 0.05f));
    for (int j = 0; j < 3; ++j) {
      if (j == k)
        EXPECT_GT(d[j], 0.5) << k;
      else
        EXPECT_LT(d[j], -0.5) << k << " " << j;
    }
  }
  // Training samples lie on or beyond the margin: |f| >= 1 - eps.
  for (size_t i = 0; i < histograms.size(); ++i) {
    const std::vector<double> d = svm.Decision(histograms[i]);
    EXPECT_GT(d[classes[i]], 0.99);
  }
  BlobWriter writer("svm", 1);
  svm.Save(writer);
  const std::vector<uint8_t> blob = writer.Finish();
  const std::vector<float> probe = ClassHistogram(1, 0.03f);
  const size_t length = probe.size();
  BlobReader reader(blob, "svm", 1);
  IntersectionSvm loaded;
  loaded.Load(reader, length);
  reader.Finish();
  EXPECT_EQ(svm.Decision(probe), loaded.Decision(probe));
  // Support histograms of another length than the caller's are corrupt,
  // and the model already loaded stays.
  BlobReader longer(blob, "svm", 1);
  EXPECT_THROW(loaded.Load(longer, length + 1), Error);
  EXPECT_EQ(svm.Decision(probe), loaded.Decision(probe));
}

TEST(IntersectionSvmTest, RejectsBadInput) {
  IntersectionSvm svm;
  EXPECT_THROW(svm.Train({{1.0f}}, {0}, 1, 10.0), Error);
  EXPECT_THROW(svm.Train({{1.0f}, {0.5f}}, {0, 0}, 2, 10.0),
               Error);  // Class 1 empty.
  EXPECT_THROW(svm.Train({{1.0f}, {0.5f}}, {0, 1}, 2, 0.0), Error);
}

}  // namespace
}  // namespace objrec
