#include "terramap/learning/fuzzy_svm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

const Settings<FuzzySvmParams>& FuzzySvmParams::settings() {
  using P = FuzzySvmParams;
  using setting::number;
  static const Settings<P> t = {
      setting::choice<P>("kernel", [](auto& p) -> auto& { return p.kernel; },
                         std::vector<std::pair<std::string, SvmParams::Kernel>>{{"linear", SvmParams::Kernel::kLinear},
                                                                                {"rbf", SvmParams::Kernel::kRbf}},
                         "kernel"),
      number<P>("C", [](auto& p) -> auto& { return p.C; }, "", range::above(0),
                "soft-margin cost before scaling by the membership"),
      number<P>("gamma", [](auto& p) -> auto& { return p.gamma; }, "", range::atLeast(0),
                "RBF width on standardised features (1 / std^2), 0 = 1 / dims"),
      number<P>("eps", [](auto& p) -> auto& { return p.eps; }, "", range::above(0), "KKT stopping tolerance"),
      number<P>("max_samples", [](auto& p) -> auto& { return p.max_samples; }, "", range::closed(2, 20000),
                "samples allowed (the kernel matrix holds max_samples^2 floats)"),
  };
  return t;
}

void FuzzySvmParams::validate() const { checkSettings(settings(), *this, "fuzzy SVM"); }

namespace {

double kernelValue(SvmParams::Kernel k, double gamma, const float* a, const float* b, int d) {
  double s = 0;
  if (k == SvmParams::Kernel::kLinear) {
    for (int i = 0; i < d; ++i) s += double(a[i]) * b[i];
    return s;
  }
  for (int i = 0; i < d; ++i) {
    const double e = double(a[i]) - b[i];
    s += e * e;
  }
  return std::exp(-gamma * s);
}

}  // namespace

FuzzySvmResult FuzzySvm::train(const float* X, size_t n, int dims, const int8_t* y,
                               const double* s, const FuzzySvmParams& params) {
  params.validate();
  require(dims >= 1, "fuzzy SVM needs at least one feature");
  require(n <= params.max_samples, "fuzzy SVM: " + std::to_string(n) +
                                       " samples exceed max_samples " +
                                       std::to_string(params.max_samples));
  size_t pos = 0;
  for (size_t i = 0; i < n; ++i) pos += y[i] > 0;
  require(pos > 0 && pos < n, "fuzzy SVM training needs samples of both classes (got " +
                                  std::to_string(pos) + " positive of " + std::to_string(n) + ")");
  for (size_t i = 0; i < n * size_t(dims); ++i)
    require(std::isfinite(X[i]), "fuzzy SVM training rows contain NaN or infinity");
  if (s)
    for (size_t i = 0; i < n; ++i)
      require(s[i] > 0 && std::isfinite(s[i]), "fuzzy SVM memberships must be > 0 and finite");
  Timer timer;
  params_ = params;
  gamma_ = params.gamma > 0 ? params.gamma : 1.0 / dims;
  const size_t d = size_t(dims);
  scaler_.fit(std::vector<float>(X, X + n * d), dims);
  std::vector<float> Z(n * d);
  for (size_t r = 0; r < n; ++r)
    for (size_t k = 0; k < d; ++k)
      Z[r * d + k] = float((X[r * d + k] - scaler_.mean[k]) / scaler_.scale[k]);

  // Kernel matrix K (symmetric, full).
  std::vector<float> K(n * n);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i; j < n; ++j)
      K[i * n + j] = K[j * n + i] =
          float(kernelValue(params.kernel, gamma_, &Z[i * d], &Z[j * d], dims));

  std::vector<double> C(n), a(n, 0.0), G(n, -1.0);  // G = Q alpha - e
  std::vector<double> yy(n);
  for (size_t i = 0; i < n; ++i) {
    C[i] = params.C * (s ? s[i] : 1.0);
    yy[i] = y[i] > 0 ? 1.0 : -1.0;
  }
  const double tau = 1e-12;
  const long max_iter = std::max<long>(10000000L, long(100 * n));
  FuzzySvmResult r;
  long iter = 0;
  for (; iter < max_iter; ++iter) {
    // Working-set selection WSS2 (Fan, Chen & Lin 2005), as libsvm's Solver::select_working_set.
    double Gmax = -std::numeric_limits<double>::infinity();
    long ii = -1;
    for (size_t t = 0; t < n; ++t) {
      if (yy[t] > 0) {
        if (a[t] < C[t] && -G[t] >= Gmax) { Gmax = -G[t]; ii = long(t); }
      } else {
        if (a[t] > 0 && G[t] >= Gmax) { Gmax = G[t]; ii = long(t); }
      }
    }
    double Gmax2 = -std::numeric_limits<double>::infinity(), obj_min = std::numeric_limits<double>::infinity();
    long jj = -1;
    if (ii >= 0) {
      const size_t i = size_t(ii);
      const float* Ki = &K[i * n];
      for (size_t t = 0; t < n; ++t) {
        double grad_diff;
        if (yy[t] > 0) {
          if (!(a[t] > 0)) continue;
          grad_diff = Gmax + G[t];
          Gmax2 = std::max(Gmax2, G[t]);
        } else {
          if (!(a[t] < C[t])) continue;
          grad_diff = Gmax - G[t];
          Gmax2 = std::max(Gmax2, -G[t]);
        }
        if (grad_diff > 0) {
          double quad = double(Ki[i]) + K[t * n + t] - 2.0 * Ki[t];
          if (quad <= 0) quad = tau;
          const double obj = -(grad_diff * grad_diff) / quad;
          if (obj <= obj_min) { obj_min = obj; jj = long(t); }
        }
      }
    }
    if (ii < 0 || jj < 0 || Gmax + Gmax2 < params.eps) {
      r.converged = true;
      break;
    }
    const size_t i = size_t(ii), j = size_t(jj);
    const float* Ki = &K[i * n];
    const float* Kj = &K[j * n];
    const double Qij = yy[i] * yy[j] * Ki[j];
    const double ai_old = a[i], aj_old = a[j];
    double& ai = a[i];
    double& aj = a[j];
    if (yy[i] != yy[j]) {
      double quad = double(Ki[i]) + Kj[j] + 2 * Qij;
      if (quad <= 0) quad = tau;
      const double delta = (-G[i] - G[j]) / quad;
      const double diff = ai - aj;
      ai += delta;
      aj += delta;
      if (diff > 0) {
        if (aj < 0) { aj = 0; ai = diff; }
      } else {
        if (ai < 0) { ai = 0; aj = -diff; }
      }
      if (diff > C[i] - C[j]) {
        if (ai > C[i]) { ai = C[i]; aj = C[i] - diff; }
      } else {
        if (aj > C[j]) { aj = C[j]; ai = C[j] + diff; }
      }
    } else {
      double quad = double(Ki[i]) + Kj[j] - 2 * Qij;
      if (quad <= 0) quad = tau;
      const double delta = (G[i] - G[j]) / quad;
      const double sum = ai + aj;
      ai -= delta;
      aj += delta;
      if (sum > C[i]) {
        if (ai > C[i]) { ai = C[i]; aj = sum - C[i]; }
      } else {
        if (aj < 0) { aj = 0; ai = sum; }
      }
      if (sum > C[j]) {
        if (aj > C[j]) { aj = C[j]; ai = sum - C[j]; }
      } else {
        if (ai < 0) { ai = 0; aj = sum; }
      }
    }
    const double dai = (ai - ai_old) * yy[i], daj = (aj - aj_old) * yy[j];
    for (size_t t = 0; t < n; ++t) G[t] += yy[t] * (double(Ki[t]) * dai + double(Kj[t]) * daj);
  }
  r.iterations = iter;

  // rho as libsvm's Solver::calculate_rho.
  double ub = std::numeric_limits<double>::infinity(), lb = -ub, sum_free = 0;
  size_t nr_free = 0;
  for (size_t t = 0; t < n; ++t) {
    const double yG = yy[t] * G[t];
    if (a[t] >= C[t]) {
      if (yy[t] < 0) ub = std::min(ub, yG); else lb = std::max(lb, yG);
    } else if (a[t] <= 0) {
      if (yy[t] > 0) ub = std::min(ub, yG); else lb = std::max(lb, yG);
    } else {
      ++nr_free;
      sum_free += yG;
    }
  }
  rho_ = nr_free > 0 ? sum_free / double(nr_free) : (ub + lb) / 2;

  sv_.clear();
  coef_.clear();
  for (size_t t = 0; t < n; ++t) {
    if (a[t] <= 0) continue;
    sv_.insert(sv_.end(), &Z[t * d], &Z[t * d] + d);
    coef_.push_back(a[t] * yy[t]);
    r.bounded_support_vectors += a[t] >= C[t];
  }
  r.support_vectors = coef_.size();
  r.samples = n;
  r.status = Status::kOk;
  r.ms = timer.ms();
  return r;
}

double FuzzySvm::decision(const float* row) const {
  const size_t d = size_t(dims());
  float z[64];
  std::vector<float> big;
  float* zs = z;
  if (d > 64) { big.resize(d); zs = big.data(); }
  for (size_t k = 0; k < d; ++k) zs[k] = float((row[k] - scaler_.mean[k]) / scaler_.scale[k]);
  double f = -rho_;
  for (size_t i = 0; i < coef_.size(); ++i)
    f += coef_[i] * kernelValue(params_.kernel, gamma_, &sv_[i * d], zs, int(d));
  return f;
}

}  // namespace terramap
