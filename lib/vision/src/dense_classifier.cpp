#include "terramap/vision/dense_classifier.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/vision/float_rbf.hpp"

namespace terramap {

namespace {
constexpr int kMaxDims = kNumVisualFeatures;

}  // namespace

const Settings<DenseClassifierParams>& DenseClassifierParams::settings() {
  using P = DenseClassifierParams;
  using setting::number;
  static const Settings<P> t = {
      setting::choice<P>("mode", [](auto& p) -> auto& { return p.mode; },
                         std::vector<std::pair<std::string, P::Mode>>{{"fast", P::Mode::kFast}, {"exact", P::Mode::kExact}},
                         "fast: the interpolated decision table; exact: the SVM at every pixel"),
      number<P>("cells_per_dim", [](auto& p) -> auto& { return p.cells_per_dim; }, "", range::closed(2, 64),
                "table cells per standardised feature (lowered to keep max_table_entries)"),
      number<P>("max_table_entries", [](auto& p) -> auto& { return p.max_table_entries; }, "", range::closed(8, 1e8),
                "table vertices at most"),
      number<P>("pad", [](auto& p) -> auto& { return p.pad; }, "", range::atLeast(0),
                "table pad beyond the support vectors' range (standardised units)"),
      number<P>("margin_scale", [](auto& p) -> auto& { return p.margin_scale; }, "", range::atLeast(0),
                "exact re-evaluation where |interpolated| <= this x the measured table error (0 = never)"),
      setting::boolean<P>("outside_exact", [](auto& p) -> auto& { return p.outside_exact; },
                          "pixels outside the table: exact, else clamped onto its boundary"),
  };
  return t;
}

void DenseClassifierParams::validate() const { checkSettings(settings(), *this, "dense classifier"); }

DenseClassifier::DenseClassifier(const VisualModel& model, const DenseClassifierParams& params)
    : model_(model), params_(params) {
  params.validate();
  require(model.svm.trained(), "dense classifier: the model is not trained");
  dims_ = model.svm.dims();
  require(dims_ == int(model.selected.size()) && dims_ >= 1 && dims_ <= kMaxDims,
          "dense classifier: model features and SVM dimensions differ");
  enabled_ = visualFeatureMask(model.selected);
  if (params.mode == DenseClassifierParams::Mode::kExact) return;
  require(model.svm.params().kernel == SvmParams::Kernel::kRbf && !model.svm.supportVectors().empty(),
          "dense classifier: the fast mode needs an RBF model");
  rbf_ = FloatRbfSvm(model.svm);
  Timer timer;
  const auto& sv = model.svm.supportVectors();
  const auto& coef = model.svm.coefficients();
  const Standardizer& sc = model.svm.standardizer();
  const double gamma = model.svm.params().gamma;
  const size_t D = size_t(dims_), nsv = sv.size();

  // Cells: as many as asked, but at most max_table_entries vertices.
  cells_ = params.cells_per_dim;
  while (cells_ > 2 && std::pow(double(cells_ + 1), double(D)) > double(params.max_table_entries)) --cells_;
  if (std::pow(double(cells_ + 1), double(D)) > double(params.max_table_entries)) {
    cells_ = 0;  // too many dimensions for a table: every pixel exact
    build_ms_ = timer.ms();
    return;
  }
  const size_t K = size_t(cells_ + 1);
  // Per-dimension vertex positions (standardised units): half uniform over [min - pad,
  // max + pad] of the support vectors, half at their quantiles, so cells are finer where the
  // support vectors (and so the decision function's detail) are dense.
  edges_.assign(D * K, 0.f);
  inv_width_.assign(D * size_t(cells_), 0.f);
  lut_.assign(D * kLut, 0);
  lut_lo_.resize(D);
  lut_scale_.resize(D);
  stride_.resize(D);
  std::vector<float> col(nsv);
  for (size_t d = 0; d < D; ++d) {
    for (size_t i = 0; i < nsv; ++i) col[i] = sv[i][d];
    std::sort(col.begin(), col.end());
    const double lo = col.front() - params.pad, hi = std::max(double(col.back()) + params.pad, lo + 1e-3);
    float* e = &edges_[d * K];
    for (size_t k = 0; k < K; ++k) {
      const double q = double(k) / double(cells_);
      const double uni = lo + q * (hi - lo);
      const double qua = k == 0 ? lo : k == K - 1 ? hi : col[std::min(nsv - 1, size_t(q * double(nsv)))];
      e[k] = float(0.5 * (uni + qua));
    }
    for (size_t k = 1; k < K; ++k) e[k] = std::max(e[k], e[k - 1] + float(1e-4 * (hi - lo)));
    for (size_t k = 0; k + 1 < K; ++k) inv_width_[d * size_t(cells_) + k] = 1.f / (e[k + 1] - e[k]);
    // Cell lookup: kLut bins over [e_0, e_cells]; each bin holds the cell of its lower end.
    lut_lo_[d] = e[0];
    lut_scale_[d] = float(double(kLut) / (double(e[K - 1]) - e[0]));
    size_t c = 0;
    for (size_t b = 0; b < kLut; ++b) {
      const double x = e[0] + double(b) / lut_scale_[d];
      while (c + 2 < K && x >= e[c + 1]) ++c;
      lut_[d * kLut + b] = uint8_t(c);
    }
    stride_[d] = d == 0 ? 1 : stride_[d - 1] * K;
  }
  table_.assign(stride_[D - 1] * K, 0.f);

  // E[d][i * K + k] = exp(-gamma (g_d(k) - sv_i,d)^2): the kernel factorises over dimensions.
  std::vector<std::vector<double>> E(D, std::vector<double>(nsv * K));
  for (size_t d = 0; d < D; ++d)
    for (size_t i = 0; i < nsv; ++i)
      for (size_t k = 0; k < K; ++k) {
        const double e = double(edges_[d * K + k]) - sv[i][d];
        E[d][i * K + k] = std::exp(-gamma * e * e);
      }
  // Table = bias + sum_i coef_i prod_d E[d][i][k_d]. The vertices split into the first D / 2
  // dimensions (rows) and the others (columns): with A[row][i] = coef_i prod_{d < D/2}
  // E[d][i][k_d] and B[i][col] = prod_{d >= D/2} E[d][i][k_d], the table is bias + A B, one matrix
  // product (Eigen's GEMM, double) instead of a sum over the support vectors at every vertex. The
  // even split keeps A and B near the square root of the table's size (6 features, 13 vertices a
  // dimension: 2197 rows and columns).
  const size_t Dr = D / 2;
  size_t rows = 1, cols = 1;
  for (size_t d = 0; d < D; ++d) (d < Dr ? rows : cols) *= K;
  Eigen::MatrixXd A(rows, nsv), B(nsv, cols);
  for (size_t i = 0; i < nsv; ++i) {
    for (size_t r = 0; r < rows; ++r) {
      double v = coef[i];
      size_t rem = r;
      for (size_t d = 0; d < Dr; ++d, rem /= K) v *= E[d][i * K + rem % K];
      A(Eigen::Index(r), Eigen::Index(i)) = v;
    }
    for (size_t c = 0; c < cols; ++c) {
      double v = 1;
      size_t rem = c;
      for (size_t d = Dr; d < D; ++d, rem /= K) v *= E[d][i * K + rem % K];
      B(Eigen::Index(i), Eigen::Index(c)) = v;
    }
  }
  const Eigen::MatrixXd T = A * B;  // rows x cols; vertex index = row + rows * col (stride_)
  const double bias = model.svm.bias();
  for (size_t c = 0; c < cols; ++c)
    for (size_t r = 0; r < rows; ++r) table_[r + rows * c] = float(T(Eigen::Index(r), Eigen::Index(c)) + bias);

  // Measured interpolation error at probe points: every support vector and two jittered copies.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jit(-0.5, 0.5);
  std::vector<float> raw(D), t(D);
  std::vector<double> errors;
  const size_t step = std::max<size_t>(1, nsv / 3000);
  for (size_t i = 0; i < nsv; i += step)
    for (int rep = 0; rep < 3; ++rep) {
      bool inside = true;
      for (size_t d = 0; d < D; ++d) {
        const double z = sv[i][d] + (rep == 0 ? 0.0 : jit(rng) * 0.25);
        raw[d] = float(z * sc.scale[d] + sc.mean[d]);
        t[d] = raw[d] * rbf_.a()[d] + rbf_.b()[d];
        inside = inside && t[d] >= edges_[d * K] && t[d] <= edges_[d * K + K - 1];
      }
      if (!inside) continue;
      const double err = std::abs(interpolate(t.data()) - exact(raw.data()));
      max_error_ = std::max(max_error_, err);
      errors.push_back(err);
    }
  if (!errors.empty()) {
    std::sort(errors.begin(), errors.end());
    p99_error_ = errors[std::min(errors.size() - 1, size_t(0.99 * double(errors.size())))];
  }
  margin_ = params.margin_scale * max_error_;
  build_ms_ = timer.ms();
}

double DenseClassifier::exact(const float* raw) const { return model_.svm.decision(raw); }


/// The table's per-dimension data, gathered once per call (the hot loop reads no member).
struct DenseClassifier::TableView {
  int dims = 0, cells = 0;
  const float* T = nullptr;
  float lo[kMaxDims], hi[kMaxDims], a[kMaxDims], b[kMaxDims], lut_lo[kMaxDims], lut_scale[kMaxDims];
  const float* edge[kMaxDims];
  const float* invw[kMaxDims];
  const uint8_t* lut[kMaxDims];
  size_t stride[kMaxDims];
};

DenseClassifier::TableView DenseClassifier::tableView() const {
  TableView v;
  v.dims = dims_;
  v.cells = cells_;
  v.T = table_.data();
  const size_t K = size_t(cells_ + 1), C = size_t(cells_);
  for (int d = 0; d < dims_; ++d) {
    const size_t sd = size_t(d);
    v.edge[d] = &edges_[sd * K];
    v.lo[d] = v.edge[d][0];
    v.hi[d] = v.edge[d][K - 1];
    v.a[d] = rbf_.a()[sd];
    v.b[d] = rbf_.b()[sd];
    v.lut_lo[d] = lut_lo_[sd];
    v.lut_scale[d] = lut_scale_[sd];
    v.invw[d] = &inv_width_[sd * C];
    v.lut[d] = &lut_[sd * kLut];
    v.stride[d] = stride_[sd];
  }
  return v;
}

namespace {

/// Kuhn-simplex interpolation of the table at standardised z (inside the grid). N > 0 fixes the
/// dimension count at compile time (loops unrolled); N = 0 reads it from the view.
template <int N, class View>
inline float interpolateTable(const View& t, const float* z) {
  constexpr int M = N > 0 ? N : kMaxDims;
  const int D = N > 0 ? N : t.dims;
  float f[M];
  size_t idx = 0;
  // Dimensions by decreasing fraction: keys pack the fraction (24 bits) and the dimension
  // (4 bits) into one int, sorted by a branch-free exchange network.
  int key[M];
  for (int d = 0; d < D; ++d) {
    int bin = int((z[d] - t.lut_lo[d]) * t.lut_scale[d]);
    bin = std::min(std::max(bin, 0), int(DenseClassifier::kLut) - 1);
    int c = t.lut[d][bin];
    c += (c + 1 < t.cells) & (z[d] >= t.edge[d][c + 1]);
    f[d] = std::min(std::max((z[d] - t.edge[d][c]) * t.invw[d][c], 0.f), 1.f);
    idx += size_t(c) * t.stride[d];
    key[d] = (int(f[d] * 16777215.f) << 4) | d;
  }
  for (int i = 0; i < D; ++i)
    for (int j = D - 1; j > i; --j) {
      const int hi_k = std::max(key[j - 1], key[j]), lo_k = std::min(key[j - 1], key[j]);
      key[j - 1] = hi_k;
      key[j] = lo_k;
    }
  // Sorted fractions straight from the keys (no dependent loads), then the D + 1 vertices.
  constexpr float kInvKey = 1.f / 16777215.f;
  float fs[M + 1];
  for (int k = 0; k < D; ++k) fs[k] = float(key[k] >> 4) * kInvKey;
  fs[D] = 0.f;
  float v = (1.f - fs[0]) * t.T[idx];
  for (int k = 0; k < D; ++k) {
    idx += t.stride[key[k] & 15];
    v += (fs[k] - fs[k + 1]) * t.T[idx];
  }
  return v;
}

}  // namespace

double DenseClassifier::interpolate(const float* z) const { return interpolateTable<0>(tableView(), z); }

template <int N>
size_t DenseClassifier::predictTable(const std::vector<cv::Mat>& maps, cv::Mat& decision) const {
  constexpr int M = N > 0 ? N : kMaxDims;
  const int D = N > 0 ? N : dims_;
  const TableView t = tableView();
  const float margin = float(margin_);
  const bool clamp = !params_.outside_exact;
  size_t exact_count = 0;
  const float* rows[M];
  for (int y = 0; y < decision.rows; ++y) {
    for (int d = 0; d < D; ++d) rows[d] = maps[size_t(d)].ptr<float>(y);
    float* out = decision.ptr<float>(y);
    for (int x = 0; x < decision.cols; ++x) {
      float z[M];
      bool inside = true;
      for (int d = 0; d < D; ++d) {
        z[d] = rows[d][x] * t.a[d] + t.b[d];
        inside &= (z[d] >= t.lo[d]) & (z[d] <= t.hi[d]);
        if (clamp) z[d] = std::min(std::max(z[d], t.lo[d]), t.hi[d]);
      }
      if (!inside && !clamp) {
        out[x] = rbf_.decisionStandardized(z);
        ++exact_count;
        continue;
      }
      float v = interpolateTable<N>(t, z);
      if (margin > 0.f && std::abs(v) <= margin) {
        v = rbf_.decisionStandardized(z);
        ++exact_count;
      }
      out[x] = v;
    }
  }
  return exact_count;
}

size_t DenseClassifier::predictMaps(const std::vector<cv::Mat>& maps, cv::Mat& decision) const {
  const int D = dims_;
  require(int(maps.size()) == D, "dense classifier: wrong number of feature maps");
  const cv::Size size = maps[0].size();
  for (const cv::Mat& m : maps)
    require(m.type() == CV_32F && m.size() == size, "dense classifier: feature maps differ in size or type");
  decision.create(size, CV_32F);
  const bool fast = params_.mode == DenseClassifierParams::Mode::kFast;
  const bool table = fast && cells_ > 0;
  if (table) {
    switch (D) {
      case 1: return predictTable<1>(maps, decision);
      case 2: return predictTable<2>(maps, decision);
      case 3: return predictTable<3>(maps, decision);
      case 4: return predictTable<4>(maps, decision);
      case 5: return predictTable<5>(maps, decision);
      case 6: return predictTable<6>(maps, decision);
      default: return predictTable<0>(maps, decision);
    }
  }
  // Exact evaluation of every pixel (exact mode, or a model too wide for a table).
  const float* rows[kMaxDims];
  float raw[kMaxDims], z[kMaxDims];
  for (int y = 0; y < size.height; ++y) {
    for (int d = 0; d < D; ++d) rows[d] = maps[size_t(d)].ptr<float>(y);
    float* out = decision.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      for (int d = 0; d < D; ++d) raw[d] = rows[d][x];
      if (fast) {
        for (int d = 0; d < D; ++d) z[d] = raw[d] * rbf_.a()[size_t(d)] + rbf_.b()[size_t(d)];
        out[x] = rbf_.decisionStandardized(z);
      } else {
        out[x] = float(exact(raw));
      }
    }
  }
  return size_t(size.area());
}

DenseResult DenseClassifier::classify(const cv::Mat& bgr8, cv::Mat& mask, cv::Mat* decision) {
  require(!bgr8.empty() && bgr8.type() == CV_8UC3, "dense classifier needs a non-empty BGR 8-bit image");
  Timer total, lap;
  DenseResult r;
  computeVisualFeatures(bgr8, model_.features, enabled_, maps_);
  selected_.resize(model_.selected.size());
  for (size_t k = 0; k < model_.selected.size(); ++k) selected_[k] = maps_[size_t(model_.selected[k])];
  r.features_ms = lap.lap();
  cv::Mat& dec = decision ? *decision : decision_;
  r.exact_pixels = predictMaps(selected_, dec);
  mask.create(bgr8.size(), CV_8UC1);
  for (int y = 0; y < dec.rows; ++y) {
    const float* s = dec.ptr<float>(y);
    uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < dec.cols; ++x) {
      m[x] = s[x] > 0.f ? 255 : 0;
      r.ground += s[x] > 0.f;
    }
  }
  r.predict_ms = lap.lap();
  r.pixels = size_t(bgr8.total());
  r.status = Status::kOk;
  r.total_ms = total.ms();
  return r;
}

ImageClassifyResult classifyImage(const VisualModel& model, const cv::Mat& bgr8, const ImageClassifyParams& params,
                                  cv::Mat& mask) {
  ImageClassifyResult r;
  Timer t;
  DenseClassifier dense(model, params.dense);
  r.table_ms = t.lap();
  cv::Mat decision;
  r.dense = dense.classify(bgr8, mask, &decision);
  r.refine_params.decision_smoothing = scaledDecisionSmoothing(bgr8.cols);
  if (params.refine) r.refine = refineGroundMask(decision, r.refine_params, mask);
  return r;
}

}  // namespace terramap
