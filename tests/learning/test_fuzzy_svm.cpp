// Tests of the fuzzy SVM (own SMO with per-sample C) and of AdaBoost feature selection.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/learning/feature_selection.hpp"
#include "terramap/learning/fuzzy_svm.hpp"
#include "terramap/learning/svm.hpp"

namespace terramap {
namespace {

struct Data {
  std::vector<float> X;
  std::vector<int8_t> y;
};

/// Two overlapping 2D Gaussian classes with a curved boundary.
Data blobs(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, 1.f);
  Data d;
  for (size_t i = 0; i < n; ++i) {
    const int8_t label = (i % 3 == 0) ? 1 : -1;
    const float a = g(rng), b = g(rng);
    d.X.push_back(label > 0 ? 10.f + 2.f * a : 12.f + a);
    d.X.push_back(label > 0 ? 0.01f * b : 0.01f * (b + a * a));
    d.y.push_back(label);
  }
  return d;
}

TEST(FuzzySvm, UnitMembershipsMatchLibsvm) {
  const Data train = blobs(600, 3), test = blobs(2000, 4);
  for (const auto kernel : {SvmParams::Kernel::kRbf, SvmParams::Kernel::kLinear}) {
    FuzzySvmParams fp;
    fp.kernel = kernel;
    fp.C = 5.0;
    fp.gamma = 0.7;
    FuzzySvm f;
    const FuzzySvmResult r = f.train(train.X.data(), train.y.size(), 2, train.y.data(), nullptr, fp);
    EXPECT_EQ(r.status, Status::kOk);
    EXPECT_TRUE(r.converged);
    EXPECT_GT(r.support_vectors, 10u);
    EXPECT_LE(r.bounded_support_vectors, r.support_vectors);

    SvmParams sp;
    sp.kernel = kernel;
    sp.C = 5.0;
    sp.gamma = 0.7;
    SvmModel lib;
    lib.train(train.X, train.y, 2, sp);
    size_t agree = 0;
    double max_diff = 0;
    for (size_t k = 0; k < test.y.size(); ++k) {
      const double a = f.decision(&test.X[2 * k]), b = lib.decision(&test.X[2 * k]);
      max_diff = std::max(max_diff, std::abs(a - b));
      agree += (a > 0) == (b > 0);
    }
    // Both stop at the same KKT tolerance (1e-3), not at the same iterate.
    EXPECT_LT(max_diff, 0.02) << "kernel " << int(kernel);
    EXPECT_GE(double(agree) / double(test.y.size()), 0.995);
  }
}

TEST(FuzzySvm, MembershipPullsTheBoundary) {
  // 1D: positives N(0,1), negatives N(1.5,1). Heavy positives push the boundary right.
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0.f, 1.f);
  std::vector<float> X;
  std::vector<int8_t> y;
  for (int i = 0; i < 400; ++i) {
    const bool p = i % 2 == 0;
    X.push_back(p ? g(rng) : 1.5f + g(rng));
    y.push_back(p ? 1 : -1);
  }
  auto positivesRight = [&](const std::vector<double>* s) {
    FuzzySvm f;
    FuzzySvmParams fp;
    fp.C = 1.0;
    f.train(X.data(), X.size(), 1, y.data(), s ? s->data() : nullptr, fp);
    int ok = 0;
    for (size_t k = 0; k < X.size(); ++k) ok += y[k] > 0 && f.decision(&X[k]) > 0;
    return ok;
  };
  std::vector<double> heavy(X.size());
  for (size_t k = 0; k < X.size(); ++k) heavy[k] = y[k] > 0 ? 10.0 : 0.1;
  const int uniform = positivesRight(nullptr), weighted = positivesRight(&heavy);
  EXPECT_GT(weighted, uniform + 20) << "uniform " << uniform << " weighted " << weighted;
  EXPECT_GE(weighted, 190);  // of 200
}

TEST(FuzzySvm, RejectsBadInput) {
  std::vector<float> X = {0.f, 1.f, 2.f, 3.f};
  std::vector<int8_t> y = {1, 1, -1, -1}, one = {1, 1, 1, 1};
  std::vector<double> s = {1, 1, 0, 1};
  FuzzySvm f;
  const FuzzySvmParams p;
  EXPECT_THROW(f.train(X.data(), 4, 1, one.data(), nullptr, p), Error);
  EXPECT_THROW(f.train(X.data(), 4, 1, y.data(), s.data(), p), Error);
  EXPECT_THROW(f.train(X.data(), 4, 0, y.data(), nullptr, p), Error);
  FuzzySvmParams small = p;
  small.max_samples = 3;
  EXPECT_THROW(f.train(X.data(), 4, 1, y.data(), nullptr, small), Error);
  X[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(f.train(X.data(), 4, 1, y.data(), nullptr, p), Error);
  FuzzySvmParams bad = p;
  bad.C = 0;
  EXPECT_THROW(bad.validate(), Error);
  bad = p;
  bad.gamma = -1;
  EXPECT_THROW(bad.validate(), Error);
}

/// Six features: f0 tells the class except on a subset A (30 %), where it is noise; f3 is f0
/// plus a little noise (redundant); f2 tells the class only on A; f1, f4, f5 are noise.
Data boostingData(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.f, 1.f);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  Data d;
  for (size_t i = 0; i < n; ++i) {
    const int8_t label = (i % 2 == 0) ? 1 : -1;
    const bool in_a = u(rng) < 0.3f;
    const float sgn = label;
    const float f0 = in_a ? 2.f * g(rng) : 2.f * sgn + 0.5f * g(rng);
    const float f2 = in_a ? 2.f * sgn + 0.5f * g(rng) : 2.f * g(rng);
    d.X.insert(d.X.end(), {f0, g(rng), f2, f0 + 0.05f * g(rng), g(rng), g(rng)});
    d.y.push_back(label);
  }
  return d;
}

TEST(FeatureSelection, BoostingPrefersComplementOverRedundant) {
  const Data d = boostingData(800, 11);
  FeatureSelectionParams p;
  p.select = 3;
  const FeatureSelectionResult r = selectFeaturesAdaBoost(d.X, d.y, 6, p);
  ASSERT_EQ(r.status, Status::kOk);
  ASSERT_EQ(r.selected.size(), 3u);
  EXPECT_TRUE(r.selected[0] == 0 || r.selected[0] == 3) << r.selected[0];
  EXPECT_EQ(r.selected[1], 2) << "round 2 must take the complementary feature";
  ASSERT_EQ(r.round_errors.size(), 3u);
  // Individually the redundant twin is better than f2 ...
  EXPECT_LT(r.round_errors[0][size_t(r.selected[0] == 0 ? 3 : 0)], r.round_errors[0][2]);
  // ... but after reweighting its error rises well above what it was, and above f2's.
  const size_t twin = size_t(r.selected[0] == 0 ? 3 : 0);
  EXPECT_GT(r.round_errors[1][twin], r.round_errors[0][twin] + 0.1);
  EXPECT_GT(r.round_errors[1][twin], r.round_errors[1][2]);
  EXPECT_TRUE(std::isnan(r.round_errors[1][size_t(r.selected[0])]));
  EXPECT_LT(r.round_error[0], 0.25);
  EXPECT_GT(r.alpha[0], 0.0);
  // Distinct features.
  EXPECT_NE(r.selected[2], r.selected[0]);
  EXPECT_NE(r.selected[2], r.selected[1]);
  EXPECT_EQ(r.samples, 800u);
}

TEST(FeatureSelection, SubsetIsStratifiedAndDeterministic) {
  std::vector<int8_t> y(1000, -1);
  for (size_t i = 0; i < 250; ++i) y[i * 4] = 1;
  const auto a = stratifiedSubset(y, 100, 5), b = stratifiedSubset(y, 100, 5);
  EXPECT_EQ(a, b);
  ASSERT_EQ(a.size(), 100u);
  size_t pos = 0;
  for (size_t i : a) pos += y[i] > 0;
  EXPECT_EQ(pos, 25u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(stratifiedSubset(y, 5000, 5).size(), 1000u);
}

TEST(FeatureSelection, RejectsBadInput) {
  const Data d = boostingData(100, 1);
  FeatureSelectionParams p;
  p.select = 7;
  EXPECT_THROW(selectFeaturesAdaBoost(d.X, d.y, 6, p), Error);
  p.select = 2;
  std::vector<int8_t> one(d.y.size(), 1);
  EXPECT_THROW(selectFeaturesAdaBoost(d.X, one, 6, p), Error);
  EXPECT_THROW(selectFeaturesAdaBoost(d.X, d.y, 5, p), Error);
  p.max_samples = 10;
  EXPECT_THROW(p.validate(), Error);
}

}  // namespace
}  // namespace terramap
