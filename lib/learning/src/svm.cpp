// The only translation unit that includes libsvm.
#include "terramap/learning/svm.hpp"

#include <svm.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>
#include <string_view>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/key_value.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

const Settings<SvmParams>& SvmParams::settings() {
  using P = SvmParams;
  using setting::number;
  static const Settings<P> t = {
      setting::choice<P>("kernel", [](auto& p) -> auto& { return p.kernel; },
                         std::vector<std::pair<std::string, SvmParams::Kernel>>{{"linear", SvmParams::Kernel::kLinear},
                                                                                {"rbf", SvmParams::Kernel::kRbf}},
                         "kernel (Zhou et al. sec. 5.4: linear for LIDAR ground)"),
      number<P>("C", [](auto& p) -> auto& { return p.C; }, "", range::above(0), "soft-margin cost (paper 100)"),
      number<P>("gamma", [](auto& p) -> auto& { return p.gamma; }, "", range::atLeast(0),
                "RBF width (1 / feature units^2), 0 = 1 / dims"),
      number<P>("eps", [](auto& p) -> auto& { return p.eps; }, "", range::above(0), "libsvm stopping tolerance"),
      number<P>("cache_mb", [](auto& p) -> auto& { return p.cache_mb; }, "MB", range::above(0), "libsvm kernel cache"),
      number<P>("weight_positive", [](auto& p) -> auto& { return p.weight_positive; }, "", range::above(0),
                "C of the +1 class is C x this (libsvm -w; 1 = unweighted; training only)"),
      number<P>("weight_negative", [](auto& p) -> auto& { return p.weight_negative; }, "", range::above(0),
                "C of the -1 class is C x this (training only)"),
  };
  return t;
}

void SvmParams::validate() const { checkSettings(settings(), *this, "SVM"); }

void Standardizer::fit(const std::vector<float>& X, int dims) {
  const size_t n = X.size() / size_t(dims);
  mean.assign(size_t(dims), 0.0);
  scale.assign(size_t(dims), 1.0);
  if (n == 0) return;
  for (size_t r = 0; r < n; ++r)
    for (int d = 0; d < dims; ++d) mean[size_t(d)] += X[r * size_t(dims) + size_t(d)];
  for (auto& m : mean) m /= double(n);
  std::vector<double> var(size_t(dims), 0.0);
  for (size_t r = 0; r < n; ++r)
    for (int d = 0; d < dims; ++d) {
      const double e = X[r * size_t(dims) + size_t(d)] - mean[size_t(d)];
      var[size_t(d)] += e * e;
    }
  for (int d = 0; d < dims; ++d) {
    const double s = std::sqrt(var[size_t(d)] / double(n));
    scale[size_t(d)] = s > 1e-12 ? s : 1.0;  // a constant feature stays unscaled
  }
}

namespace {

void quiet(const char*) {}

struct Problem {
  svm_problem prob{};
  std::vector<double> y;
  std::vector<svm_node> nodes;
  std::vector<svm_node*> rows;
};

// Standardised dense rows in libsvm's sparse layout (index 1..dims, then -1).
void makeProblem(const std::vector<float>& X, const std::vector<int8_t>& y, int dims,
                 const Standardizer& sc, Problem& P) {
  const size_t n = y.size();
  P.y.resize(n);
  P.nodes.resize(n * size_t(dims + 1));
  P.rows.resize(n);
  for (size_t r = 0; r < n; ++r) {
    svm_node* row = &P.nodes[r * size_t(dims + 1)];
    for (int d = 0; d < dims; ++d) {
      row[d].index = d + 1;
      row[d].value = (X[r * size_t(dims) + size_t(d)] - sc.mean[size_t(d)]) / sc.scale[size_t(d)];
    }
    row[dims].index = -1;
    P.rows[r] = row;
    P.y[r] = y[r] > 0 ? 1.0 : -1.0;
  }
  P.prob.l = int(n);
  P.prob.y = P.y.data();
  P.prob.x = P.rows.data();
}

svm_parameter toLibsvm(const SvmParams& p, int dims) {
  svm_parameter s{};
  s.svm_type = C_SVC;
  s.kernel_type = p.kernel == SvmParams::Kernel::kLinear ? LINEAR : RBF;
  s.gamma = p.gamma > 0 ? p.gamma : 1.0 / dims;
  s.C = p.C;
  s.eps = p.eps;
  s.cache_size = p.cache_mb;
  s.shrinking = 1;
  s.probability = 0;
  s.nr_weight = 0;
  return s;
}

void checkInputs(const std::vector<float>& X, const std::vector<int8_t>& y, int dims) {
  require(dims >= 1, "SVM needs at least one feature");
  require(X.size() == y.size() * size_t(dims), "SVM rows and labels differ in count");
  const size_t pos = size_t(std::count_if(y.begin(), y.end(), [](int8_t v) { return v > 0; }));
  require(pos > 0 && pos < y.size(), "SVM training needs samples of both classes (got " +
                                         std::to_string(pos) + " positive of " +
                                         std::to_string(y.size()) + ")");
  for (float v : X) require(std::isfinite(v), "SVM training rows contain NaN or infinity");
}

}  // namespace

SvmTrainResult SvmModel::train(const std::vector<float>& X, const std::vector<int8_t>& y,
                               int dims, const SvmParams& params) {
  params.validate();
  checkInputs(X, y, dims);
  Timer timer;
  svm_set_print_string_function(&quiet);
  params_ = params;
  scaler_.fit(X, dims);
  Problem P;
  makeProblem(X, y, dims, scaler_, P);
  svm_parameter sp = toLibsvm(params, dims);
  int weight_label[2] = {1, -1};
  double weight[2] = {params.weight_positive, params.weight_negative};
  if (weight[0] != 1.0 || weight[1] != 1.0) {
    sp.nr_weight = 2;
    sp.weight_label = weight_label;
    sp.weight = weight;
  }
  if (params_.gamma <= 0) params_.gamma = sp.gamma;
  if (const char* err = svm_check_parameter(&P.prob, &sp)) throw Error(std::string("libsvm: ") + err);
  svm_model* m = svm_train(&P.prob, &sp);
  std::unique_ptr<svm_model, void (*)(svm_model*)> guard(m, [](svm_model* p) { svm_free_and_destroy_model(&p); });
  // libsvm's decision is positive for label[0]; make it positive for +1.
  const double sign = (m->label[0] == 1) ? 1.0 : -1.0;
  b_ = -m->rho[0] * sign;
  w_.clear();
  coef_.clear();
  sv_.clear();
  if (params.kernel == SvmParams::Kernel::kLinear) {
    w_.assign(size_t(dims), 0.0);
    for (int i = 0; i < m->l; ++i)
      for (const svm_node* nd = m->SV[i]; nd->index != -1; ++nd)
        w_[size_t(nd->index - 1)] += sign * m->sv_coef[0][i] * nd->value;
  } else {
    for (int i = 0; i < m->l; ++i) {
      std::vector<float> v(size_t(dims), 0.f);
      for (const svm_node* nd = m->SV[i]; nd->index != -1; ++nd) v[size_t(nd->index - 1)] = float(nd->value);
      sv_.push_back(std::move(v));
      coef_.push_back(sign * m->sv_coef[0][i]);
    }
  }
  SvmTrainResult r;
  r.samples = y.size();
  r.positives = size_t(std::count_if(y.begin(), y.end(), [](int8_t v) { return v > 0; }));
  r.negatives = r.samples - r.positives;
  r.support_vectors = size_t(m->l);
  size_t correct = 0;
  for (size_t k = 0; k < y.size(); ++k)
    correct += ((decision(&X[k * size_t(dims)]) > 0) == (y[k] > 0));
  r.train_accuracy = double(correct) / double(y.size());
  r.train_ms = timer.ms();
  return r;
}

double SvmModel::decision(const float* row) const {
  const int d = dims();
  if (!w_.empty()) {
    double s = b_;
    for (int k = 0; k < d; ++k) s += w_[size_t(k)] * ((row[k] - scaler_.mean[size_t(k)]) / scaler_.scale[size_t(k)]);
    return s;
  }
  float x[64];
  std::vector<float> big;
  float* xs = x;
  if (d > 64) { big.resize(size_t(d)); xs = big.data(); }
  for (int k = 0; k < d; ++k) xs[k] = float((row[k] - scaler_.mean[size_t(k)]) / scaler_.scale[size_t(k)]);
  double s = b_;
  for (size_t i = 0; i < sv_.size(); ++i) {
    double d2 = 0;
    for (int k = 0; k < d; ++k) { const double e = double(xs[k]) - sv_[i][size_t(k)]; d2 += e * e; }
    s += coef_[i] * std::exp(-params_.gamma * d2);
  }
  return s;
}

void SvmModel::decisionsLibsvm(const float* rows, size_t n, double* out) const {
  require(trained(), "decisionsLibsvm: model is not trained");
  const int d = dims();
  svm_model m{};
  m.param = toLibsvm(params_, d);
  m.param.gamma = params_.gamma > 0 ? params_.gamma : 1.0 / d;
  m.nr_class = 2;
  // Linear models keep only collapsed weights: one pseudo support vector w with coefficient 1
  // gives the same decision (w.x' + b) through libsvm's linear kernel.
  const bool linear = !w_.empty();
  const size_t l = linear ? 1 : sv_.size();
  std::vector<svm_node> nodes(l * size_t(d + 1));
  std::vector<svm_node*> sv(l);
  std::vector<double> coef = linear ? std::vector<double>{1.0} : coef_;
  for (size_t i = 0; i < l; ++i) {
    svm_node* row = &nodes[i * size_t(d + 1)];
    for (int k = 0; k < d; ++k) {
      row[k].index = k + 1;
      row[k].value = linear ? w_[size_t(k)] : double(sv_[i][size_t(k)]);
    }
    row[d].index = -1;
    sv[i] = row;
  }
  double* coef_rows[1] = {coef.data()};
  double rho = -b_;
  int label[2] = {1, -1};
  int nsv[2] = {int(l), 0};
  m.l = int(l);
  m.SV = sv.data();
  m.sv_coef = coef_rows;
  m.rho = &rho;
  m.label = label;
  m.nSV = nsv;
  std::vector<svm_node> x(size_t(d + 1));
  x[size_t(d)].index = -1;
  for (size_t r = 0; r < n; ++r) {
    for (int k = 0; k < d; ++k) {
      x[size_t(k)].index = k + 1;
      const float z = float((rows[r * size_t(d) + size_t(k)] - scaler_.mean[size_t(k)]) /
                            scaler_.scale[size_t(k)]);
      x[size_t(k)].value = linear ? double(rows[r * size_t(d) + size_t(k)] - scaler_.mean[size_t(k)]) / scaler_.scale[size_t(k)] : double(z);
    }
    double dec = 0;
    svm_predict_values(&m, x.data(), &dec);
    out[r] = dec;
  }
}

std::string SvmModel::serialize() const {
  std::ostringstream o;
  o << std::setprecision(17);
  o << "svm_kernel " << (params_.kernel == SvmParams::Kernel::kLinear ? "linear" : "rbf") << "\n";
  o << "svm_C " << params_.C << "\nsvm_gamma " << params_.gamma << "\nsvm_dims " << dims() << "\n";
  o << "scale_mean";
  for (double v : scaler_.mean) o << ' ' << v;
  o << "\nscale_std";
  for (double v : scaler_.scale) o << ' ' << v;
  o << "\nsvm_bias " << b_ << "\n";
  if (!w_.empty()) {
    o << "svm_weights";
    for (double v : w_) o << ' ' << v;
    o << "\n";
  } else {
    o << "svm_support_vectors " << sv_.size() << "\n";
    for (size_t i = 0; i < sv_.size(); ++i) {
      o << coef_[i];
      for (float v : sv_[i]) o << ' ' << v;
      o << "\n";
    }
  }
  return o.str();
}

SvmModel SvmModel::deserialize(std::string_view text) {
  // Messages quote the file's own text (keys, tokens): control bytes become \xNN (one line).
  try {
    return deserializeUnchecked(text);
  } catch (const Error& e) {
    throw Error(cleanText(e.what()));
  }
}

SvmModel SvmModel::deserializeUnchecked(std::string_view text) {
  KeyValueReader in(text, "SVM");
  SvmModel m;
  int64_t dims = -1;
  const auto readVec = [&](std::vector<double>& v) {
    if (dims <= 0) in.fail(in.key() + " before svm_dims");
    if (in.size() != size_t(dims))
      in.fail(in.key() + " has " + std::to_string(in.size()) + " values, svm_dims is " + std::to_string(dims));
    v.resize(size_t(dims));
    for (size_t k = 0; k < v.size(); ++k) v[k] = in.real(k);
  };
  const auto number = [](std::string_view tok, const char* what) {
    double v = 0;
    if (!parseDouble(tok, v)) throw Error(std::string("SVM: bad ") + what + " value " + describeBadNumber(tok));
    return v;
  };
  while (in.next()) {
    const std::string& key = in.key();
    if (key == "svm_kernel") {
      in.expect(1);
      const std::string_view k = in.value(0);
      if (k != "linear" && k != "rbf") in.fail("unknown svm_kernel '" + std::string(k.substr(0, 40)) + "'");
      m.params_.kernel = k == "linear" ? SvmParams::Kernel::kLinear : SvmParams::Kernel::kRbf;
    } else if (key == "svm_C") {
      m.params_.C = in.oneReal();
    } else if (key == "svm_gamma") {
      m.params_.gamma = in.oneReal();
    } else if (key == "svm_dims") {
      dims = in.oneInteger(1, 100000);
    } else if (key == "scale_mean") {
      readVec(m.scaler_.mean);
    } else if (key == "scale_std") {
      readVec(m.scaler_.scale);
    } else if (key == "svm_bias") {
      m.b_ = in.oneReal();
    } else if (key == "svm_weights") {
      readVec(m.w_);
    } else if (key == "svm_support_vectors") {
      if (dims <= 0) in.fail("svm_support_vectors before svm_dims");
      const uint64_t n = uint64_t(in.oneInteger(1, 10000000));
      if (n * uint64_t(dims) > 100000000)
        in.fail("svm_support_vectors " + std::to_string(n) + " rows of " + std::to_string(dims) + " values is too many (1e8 at most)");
      // The declared count against what the text can hold, before anything is allocated: a row
      // of dims + 1 numbers takes at least 2 (dims + 1) bytes ("0 0 ... 0\n").
      const uint64_t left = in.bytesLeft();
      if (n > left / (2 * (uint64_t(dims) + 1)))
        in.fail("svm_support_vectors says " + std::to_string(n) + " rows, the " + std::to_string(left) +
                " bytes left hold at most " + std::to_string(left / (2 * (uint64_t(dims) + 1))) + " (truncated?)");
      m.coef_.resize(size_t(n));
      m.sv_.assign(size_t(n), std::vector<float>(size_t(dims)));
      for (size_t i = 0; i < n; ++i) {
        std::string_view row;
        if (!in.rawLine(row)) in.fail("truncated support vectors (" + std::to_string(i) + " of " + std::to_string(n) + ")");
        const std::vector<std::string_view> r = splitBlankViews(row);
        if (r.size() != size_t(dims) + 1)
          in.fail("support vector " + std::to_string(i + 1) + " has " + std::to_string(r.size()) + " values, expected " +
                  std::to_string(dims + 1) + " (coefficient and svm_dims values)");
        m.coef_[i] = number(r[0], "support vector coefficient");
        for (size_t k = 0; k < size_t(dims); ++k) {
          const double v = number(r[k + 1], "support vector");
          if (!(std::fabs(v) <= double(std::numeric_limits<float>::max()))) in.fail("support vector value out of float range");
          m.sv_[i][k] = float(v);
        }
      }
    } else {
      in.unknownKey();
    }
  }
  in.requireKeys({"svm_kernel", "svm_C", "svm_gamma", "svm_dims", "scale_mean", "scale_std", "svm_bias"});
  const bool have_sv = in.seen("svm_support_vectors");
  require(!m.w_.empty() || have_sv, "SVM: the block has neither weights nor support vectors");
  if (m.params_.kernel == SvmParams::Kernel::kLinear)
    require(!m.w_.empty() && !have_sv, "SVM: a linear model needs svm_weights (and no support vectors)");
  else
    require(have_sv && m.w_.empty(), "SVM: an rbf model needs svm_support_vectors (and no svm_weights)");
  // Every value as train() leaves it: C > 0, gamma > 0 (train() sets 0 to 1/dims), std > 0.
  require(m.params_.C > 0, "SVM: svm_C must be > 0");
  require(m.params_.gamma > 0, "SVM: svm_gamma must be > 0");
  for (double sd : m.scaler_.scale) require(sd > 0, "SVM: scale_std values must be > 0");
  return m;
}

double crossValidateSvm(const std::vector<float>& X, const std::vector<int8_t>& y, int dims,
                        const SvmParams& params, int folds) {
  params.validate();
  checkInputs(X, y, dims);
  require(folds >= 2 && size_t(folds) <= y.size(), "cross-validation needs 2 <= folds <= samples");
  std::vector<size_t> order(y.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::mt19937 rng(12345);
  std::shuffle(order.begin(), order.end(), rng);
  size_t correct = 0, total = 0;
  for (int f = 0; f < folds; ++f) {
    std::vector<float> Xtr, Xte;
    std::vector<int8_t> ytr, yte;
    for (size_t k = 0; k < order.size(); ++k) {
      const size_t r = order[k];
      auto& Xd = (int(k % size_t(folds)) == f) ? Xte : Xtr;
      auto& yd = (int(k % size_t(folds)) == f) ? yte : ytr;
      Xd.insert(Xd.end(), X.begin() + long(r * size_t(dims)), X.begin() + long((r + 1) * size_t(dims)));
      yd.push_back(y[r]);
    }
    SvmModel m;
    m.train(Xtr, ytr, dims, params);
    for (size_t k = 0; k < yte.size(); ++k) correct += ((m.decision(&Xte[k * size_t(dims)]) > 0) == (yte[k] > 0));
    total += yte.size();
  }
  return double(correct) / double(total);
}

}  // namespace terramap
