#include "terramap/learning/feature_selection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

const Settings<FeatureSelectionParams>& FeatureSelectionParams::settings() {
  using P = FeatureSelectionParams;
  using setting::number;
  static const Settings<P> t = {
      number<P>("select", [](auto& p) -> auto& { return p.select; }, "", range::atLeast(1),
                "features to select = boosting rounds, at most the candidates (Algorithm 1; paper 5)"),
      number<P>("max_samples", [](auto& p) -> auto& { return p.max_samples; }, "", range::closed(20, 20000),
                "samples boosted on, at most the weak learner's (above: a class-stratified subset)"),
      number<P>("seed", [](auto& p) -> auto& { return p.seed; }, "", range::closed(0, 4294967295.0),
                "seed of that subset"),
  };
  return t;
}

void FeatureSelectionParams::validate() const {
  checkSettings(settings(), *this, "feature selection");
  weak.validate();
  require(max_samples <= weak.max_samples, "feature selection: max_samples must be at most the weak learner's");
}

std::vector<size_t> stratifiedSubset(const std::vector<int8_t>& y, size_t max, unsigned seed) {
  std::vector<size_t> all(y.size());
  std::iota(all.begin(), all.end(), size_t(0));
  if (y.size() <= max) return all;
  std::vector<size_t> pos, neg;
  for (size_t i = 0; i < y.size(); ++i) (y[i] > 0 ? pos : neg).push_back(i);
  std::mt19937 rng(seed);
  std::shuffle(pos.begin(), pos.end(), rng);
  std::shuffle(neg.begin(), neg.end(), rng);
  size_t kp = size_t(std::llround(double(max) * double(pos.size()) / double(y.size())));
  kp = std::min(pos.size(), std::max<size_t>(kp, pos.empty() ? 0 : 1));
  const size_t kn = std::min(neg.size(), max - kp);
  std::vector<size_t> out(pos.begin(), pos.begin() + long(kp));
  out.insert(out.end(), neg.begin(), neg.begin() + long(kn));
  std::sort(out.begin(), out.end());
  return out;
}

FeatureSelectionResult selectFeaturesAdaBoost(const std::vector<float>& X,
                                              const std::vector<int8_t>& y, int dims,
                                              const FeatureSelectionParams& params) {
  params.validate();
  require(dims >= 1 && X.size() == y.size() * size_t(dims),
          "feature selection: rows and labels differ in count");
  require(params.select <= dims, "feature selection: cannot select " +
                                     std::to_string(params.select) + " of " +
                                     std::to_string(dims) + " features");
  Timer timer;
  const std::vector<size_t> rows = stratifiedSubset(y, params.max_samples, params.seed);
  const size_t n = rows.size();
  std::vector<int8_t> ys(n);
  for (size_t k = 0; k < n; ++k) ys[k] = y[rows[k]] > 0 ? 1 : -1;
  const size_t m = size_t(std::count(ys.begin(), ys.end(), int8_t(1)));
  require(m > 0 && m < n, "feature selection needs samples of both classes (got " +
                              std::to_string(m) + " positive of " + std::to_string(n) + ")");
  std::vector<double> w(n);
  for (size_t k = 0; k < n; ++k) w[k] = ys[k] > 0 ? 0.5 / double(m) : 0.5 / double(n - m);

  FeatureSelectionResult r;
  r.samples = n;
  std::vector<bool> used(size_t(dims), false);
  std::vector<float> col(n);
  std::vector<double> s(n);
  std::vector<uint8_t> wrong(n), best_wrong(n);
  for (int t = 0; t < params.select; ++t) {
    const double total = std::accumulate(w.begin(), w.end(), 0.0);
    for (double& v : w) v /= total;
    for (size_t k = 0; k < n; ++k) s[k] = std::max(w[k] * double(n), 1e-6);  // mean 1
    std::vector<double> errs(size_t(dims), std::numeric_limits<double>::quiet_NaN());
    int best = -1;
    double best_err = std::numeric_limits<double>::infinity();
    for (int j = 0; j < dims; ++j) {
      if (used[size_t(j)]) continue;
      for (size_t k = 0; k < n; ++k) col[k] = X[rows[k] * size_t(dims) + size_t(j)];
      FuzzySvm h;
      h.train(col.data(), n, 1, ys.data(), s.data(), params.weak);
      double e = 0;
      for (size_t k = 0; k < n; ++k) {
        wrong[k] = (h.decision(&col[k]) > 0) != (ys[k] > 0);
        if (wrong[k]) e += w[k];
      }
      errs[size_t(j)] = e;
      if (e < best_err) {
        best_err = e;
        best = j;
        best_wrong = wrong;
      }
    }
    used[size_t(best)] = true;
    r.selected.push_back(best);
    r.round_error.push_back(best_err);
    r.round_errors.push_back(errs);
    // beta_t = eps / (1 - eps); a weak learner no better than chance (eps >= 0.5) changes nothing.
    const double eps = std::clamp(best_err, 1e-10, 0.5);
    const double beta = eps / (1.0 - eps);
    r.alpha.push_back(std::log(1.0 / beta));
    for (size_t k = 0; k < n; ++k)
      if (!best_wrong[k]) w[k] *= beta;
  }
  r.status = Status::kOk;
  r.ms = timer.ms();
  return r;
}

}  // namespace terramap
