// Mean shift (Comaniciu & Meer 2002; Yi, Song & Cho 2014 §3.4): Gaussian blobs found with modes
// at their centres and consistent labels, the flat kernel, the merge radius, min_cluster, the
// speed on ~3000 x 11 points, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <set>

#include "terramap/core/error.hpp"
#include "terramap/learning/mean_shift.hpp"

namespace terramap {
namespace {

/// n points per centre (row-major, dims of the centres), Gaussian of `sigma` around each.
std::vector<float> blobs(const std::vector<std::vector<double>>& centres, size_t n, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, sigma);
  std::vector<float> X;
  for (const auto& c : centres)
    for (size_t i = 0; i < n; ++i)
      for (double v : c) X.push_back(float(v + g(rng)));
  return X;
}

double modeDistance(const MeanShiftResult& r, size_t k, const std::vector<double>& c) {
  double s = 0;
  for (size_t j = 0; j < c.size(); ++j) s += (r.modes[k * c.size() + j] - c[j]) * (r.modes[k * c.size() + j] - c[j]);
  return std::sqrt(s);
}

/// Every blob's points carry one label, different blobs different labels; returns blob -> label.
std::vector<int> checkLabels(const MeanShiftResult& r, size_t blobs_n, size_t per_blob) {
  std::vector<int> lab(blobs_n);
  std::set<int> seen;
  for (size_t b = 0; b < blobs_n; ++b) {
    lab[b] = r.labels[b * per_blob];
    EXPECT_GE(lab[b], 0);
    for (size_t i = 0; i < per_blob; ++i) EXPECT_EQ(r.labels[b * per_blob + i], lab[b]) << "blob " << b << " point " << i;
    EXPECT_TRUE(seen.insert(lab[b]).second) << "blobs share label " << lab[b];
  }
  return lab;
}

TEST(MeanShift, ThreeGaussianBlobs) {
  const std::vector<std::vector<double>> centres{{0, 0, 0}, {5, 0, 1}, {0, 5, -1}};
  const std::vector<float> X = blobs(centres, 200, 0.3, 7);
  MeanShiftParams p;
  p.bandwidth = 0.5;
  const MeanShiftResult r = meanShift(X, 3, p);
  ASSERT_EQ(r.status, Status::kOk);
  ASSERT_EQ(r.clusters(), 3u);
  ASSERT_EQ(r.labels.size(), 600u);
  const std::vector<int> lab = checkLabels(r, 3, 200);
  for (size_t b = 0; b < 3; ++b) {
    EXPECT_EQ(r.sizes[size_t(lab[b])], 200u);
    EXPECT_LT(modeDistance(r, size_t(lab[b]), centres[b]), 0.1) << "blob " << b;
  }
  EXPECT_GT(r.iterations, 600u);  // at least one update per point
}

TEST(MeanShift, FlatKernel) {
  const std::vector<std::vector<double>> centres{{0, 0}, {4, 0}, {0, 4}};
  const std::vector<float> X = blobs(centres, 150, 0.25, 3);
  MeanShiftParams p;
  p.bandwidth = 1.0;
  p.gaussian = false;
  const MeanShiftResult r = meanShift(X, 2, p);
  ASSERT_EQ(r.clusters(), 3u);
  const std::vector<int> lab = checkLabels(r, 3, 150);
  for (size_t b = 0; b < 3; ++b) EXPECT_LT(modeDistance(r, size_t(lab[b]), centres[b]), 0.1);
}

TEST(MeanShift, MergeRadius) {
  // Two tight blobs 1.5 apart: with bandwidth 0.3 their modes stay apart (5 bandwidths).
  const std::vector<std::vector<double>> centres{{0, 0}, {1.5, 0}};
  const std::vector<float> X = blobs(centres, 100, 0.05, 11);
  MeanShiftParams p;
  p.bandwidth = 0.3;
  p.merge_radius = 1.0;  // 0.3 < 1.5: two clusters
  const MeanShiftResult two = meanShift(X, 2, p);
  ASSERT_EQ(two.clusters(), 2u);
  checkLabels(two, 2, 100);
  p.merge_radius = 10.0;  // 3.0 > 1.5: one cluster
  const MeanShiftResult one = meanShift(X, 2, p);
  ASSERT_EQ(one.clusters(), 1u);
  EXPECT_EQ(one.sizes[0], 200u);
  for (int l : one.labels) EXPECT_EQ(l, 0);
}

TEST(MeanShift, MinClusterDropsSmallClusters) {
  std::vector<float> X = blobs({{0, 0}, {6, 6}}, 100, 0.3, 5);
  const std::vector<float> few = blobs({{-8, 8}}, 5, 0.1, 6);
  X.insert(X.end(), few.begin(), few.end());
  MeanShiftParams p;
  p.bandwidth = 0.6;
  const MeanShiftResult all = meanShift(X, 2, p);
  ASSERT_EQ(all.clusters(), 3u);
  EXPECT_EQ(all.sizes[2], 5u);  // size descending
  p.min_cluster = 10;
  const MeanShiftResult r = meanShift(X, 2, p);
  ASSERT_EQ(r.clusters(), 2u);
  EXPECT_EQ(r.sizes[0] + r.sizes[1], 200u);
  for (size_t i = 200; i < 205; ++i) EXPECT_EQ(r.labels[i], -1);
  for (size_t i = 0; i < 200; ++i) EXPECT_GE(r.labels[i], 0);
}

TEST(MeanShift, SpeedOn3000x11) {
  // The use in terrain data: ~3000 candidates x 11 standardised features, bandwidth 0.5.
  std::mt19937 rng(1);
  std::vector<std::vector<double>> centres;
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  for (int c = 0; c < 6; ++c) {
    centres.emplace_back();
    for (int k = 0; k < 11; ++k) centres.back().push_back(u(rng));
  }
  const std::vector<float> X = blobs(centres, 500, 0.35, 2);
  MeanShiftParams p;
  const MeanShiftResult r = meanShift(X, 11, p);
  std::printf("mean shift 3000 x 11, bandwidth %.2f: %zu clusters, %zu iterations, %.1f ms\n", p.bandwidth,
              r.clusters(), r.iterations, r.ms);
  EXPECT_LT(r.ms, 2000.0);  // well under a second on an idle machine; slack for a loaded one
  EXPECT_GE(r.clusters(), 6u);
  // The six largest clusters are the blobs.
  for (size_t k = 0; k < 6; ++k) EXPECT_GE(r.sizes[k], 400u);
}

TEST(MeanShift, BadInput) {
  MeanShiftParams p;
  EXPECT_THROW(meanShift({1.f, 2.f, 3.f}, 2, p), Error);              // not a multiple of dims
  EXPECT_THROW(meanShift({1.f, 2.f}, 0, p), Error);                   // dims < 1
  EXPECT_THROW(meanShift({1.f, NAN, 3.f, 4.f}, 2, p), Error);         // non-finite
  EXPECT_THROW(meanShift({1.f, INFINITY}, 2, p), Error);
  MeanShiftParams bad = p;
  bad.bandwidth = 0;
  EXPECT_THROW(meanShift({1.f, 2.f}, 2, bad), Error);
  bad = p;
  bad.merge_radius = 11;
  EXPECT_THROW(meanShift({1.f, 2.f}, 2, bad), Error);
  bad = p;
  bad.min_cluster = 0;
  EXPECT_THROW(meanShift({1.f, 2.f}, 2, bad), Error);
  const MeanShiftResult empty = meanShift({}, 3, p);
  EXPECT_EQ(empty.status, Status::kOk);
  EXPECT_EQ(empty.clusters(), 0u);
  const MeanShiftResult single = meanShift({1.f, 2.f}, 2, p);
  ASSERT_EQ(single.clusters(), 1u);
  EXPECT_NEAR(single.modes[0], 1.0, 1e-9);
  EXPECT_NEAR(single.modes[1], 2.0, 1e-9);
}

}  // namespace
}  // namespace terramap
