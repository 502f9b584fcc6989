// Yi, Song & Cho 2014 §3.4 - 3.5: eq. (8) patch features, the one-against-one RBF SVM over the
// terrain classes, dense classification; patch sampling of the supervised baseline (§5.2).
#include "terramap/vision/terrain_classifier.hpp"
#include "terramap/vision/terrain_settings.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <numeric>
#include <random>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/random.hpp"
#include "terramap/core/key_value.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/learning/ovo_svm.hpp"
#include "terramap/vision/edge_histogram.hpp"
#include "terramap/vision/float_rbf.hpp"

namespace terramap {

namespace {

constexpr int kTerrainModelVersion = 1;

void checkImage(const cv::Mat& bgr8, const char* what) {
  require(!bgr8.empty(), std::string(what) + ": empty image");
  require(bgr8.type() == CV_8UC3, std::string(what) + ": the image must be 8-bit BGR (CV_8UC3)");
}

}  // namespace

const char* terrainClassName(int cls) {
  switch (cls) {
    case kTerrainBackground: return "background";
    case kTerrainSidewalk: return "sidewalk";
    case kTerrainRoad: return "road";
  }
  return "?";
}

const std::vector<std::string>& terrainFeatureNames() {
  static const std::vector<std::string> n{"r", "g", "b", "L", "a", "bb", "v", "h", "d45", "d135", "non"};
  return n;
}

std::array<uint8_t, 3> terrainClassColorBgr(int cls) {
  switch (cls) {
    case kTerrainBackground: return {0, 0, 255};
    case kTerrainSidewalk: return {255, 0, 0};
    case kTerrainRoad: return {0, 200, 0};
  }
  return {0, 0, 0};
}

const Settings<TerrainClassifierParams>& terrainClassifierSettings() {
  using P = TerrainClassifierParams;
  static const Settings<P> t = [] {
    const auto& d = terrainClassifierSettingInfo();
    Settings<P> v = {
        setting::bound<P>(d, "patch", [](auto& p) -> auto& { return p.patch; }),
        setting::bound<P>(d, "stride", [](auto& p) -> auto& { return p.stride; }),
        setting::boundChoice<P>(d, "fill", [](auto& p) -> auto& { return p.fill; },
                                std::vector<std::pair<std::string, TerrainFill>>{{"vote", TerrainFill::kVote},
                                                                                 {"nearest", TerrainFill::kNearest}}),
        setting::bound<P>(d, "edge_threshold", [](auto& p) -> auto& { return p.edge_threshold; }),
        setting::bound<P>(d, "folds", [](auto& p) -> auto& { return p.cv_folds; }),
        setting::bound<P>(d, "c_grid", [](auto& p) -> auto& { return p.C_grid; }),
        setting::bound<P>(d, "gamma_grid", [](auto& p) -> auto& { return p.gamma_grid; }),
        setting::bound<P>(d, "cv_tolerance", [](auto& p) -> auto& { return p.cv_tolerance; }),
        setting::bound<P>(d, "seed", [](auto& p) -> auto& { return p.seed; }),
        setting::bound<P>(d, "weight_by_count", [](auto& p) -> auto& { return p.weight_by_count; }),
        setting::bound<P>(d, "min_class_patches", [](auto& p) -> auto& { return p.min_class_patches; }),
    };
    require(v.size() == d.size(), "terrainClassifierSettings: a described setting has no field");
    return v;
  }();
  return t;
}

void TerrainClassifierParams::validate() const {
  checkSettings(terrainClassifierSettings(), *this);  // each setting's range, from its description
  require(stride <= patch, "terrain classifier: stride must be in [1, patch]");
}

const Settings<TerrainSamplingParams>& TerrainSamplingParams::settings() {
  using P = TerrainSamplingParams;
  static const Settings<P> t = {
      setting::number<P>("patch", [](auto& p) -> auto& { return p.patch; }, "px", range::closed(4, 64),
                         "patch edge (paper 12)"),
      setting::integers<P>(setting::info("per_class", SettingType::kReals, "", range::closed(0, 1e7),
                                         "patches wanted of background, sidewalk and road (paper 400, 200, 200)", ""),
                           [](auto& p) -> auto& { return p.per_class; }),
      setting::number<P>("seed", [](auto& p) -> auto& { return p.seed; }, "", range::closed(0, 4294967295.0),
                         "sampling seed"),
  };
  return t;
}

void TerrainSamplingParams::validate() const { checkSettings(settings(), *this, "terrain sampling"); }

// ---------------------------------------------------------------------------------------------
// Features (eq. 8)

std::array<float, kTerrainFeatureDims> terrainPatchFeatures(const cv::Mat& patch, double edge_threshold) {
  checkImage(patch, "terrain features");
  require(patch.rows >= 2 && patch.cols >= 2, "terrain features: the patch must be at least 2x2");
  cv::Mat lab, gray;
  cv::cvtColor(patch, lab, cv::COLOR_BGR2Lab);
  cv::cvtColor(patch, gray, cv::COLOR_BGR2GRAY);
  double s[6] = {};
  for (int y = 0; y < patch.rows; ++y)
    for (int x = 0; x < patch.cols; ++x) {
      const cv::Vec3b c = patch.at<cv::Vec3b>(y, x), l = lab.at<cv::Vec3b>(y, x);
      for (int k = 0; k < 3; ++k) {
        s[k] += c[k];
        s[3 + k] += l[k];
      }
    }
  int hist[5] = {};
  const int32_t thr = edgeThresholdSq(edge_threshold);
  for (int y = 0; y + 1 < patch.rows; ++y)
    for (int x = 0; x + 1 < patch.cols; ++x)
      ++hist[edgeType(gray.at<uint8_t>(y, x), gray.at<uint8_t>(y, x + 1), gray.at<uint8_t>(y + 1, x),
                      gray.at<uint8_t>(y + 1, x + 1), thr)];
  const double n = double(patch.total()), nb = double((patch.rows - 1) * (patch.cols - 1));
  std::array<float, kTerrainFeatureDims> f{};
  // RGB order (BGR sums reversed), then L a b.
  f[0] = float(s[2] / n / 255.0);
  f[1] = float(s[1] / n / 255.0);
  f[2] = float(s[0] / n / 255.0);
  for (int k = 0; k < 3; ++k) f[size_t(3 + k)] = float(s[3 + k] / n / 255.0);
  for (int k = 0; k < 5; ++k) f[size_t(6 + k)] = float(hist[k] / nb);
  return f;
}

void TerrainFeatureImage::compute(const cv::Mat& bgr8, double edge_threshold) {
  checkImage(bgr8, "terrain features");
  require(bgr8.rows >= 2 && bgr8.cols >= 2, "terrain features: the image must be at least 2x2");
  w_ = bgr8.cols;
  h_ = bgr8.rows;
  cv::cvtColor(bgr8, lab_, cv::COLOR_BGR2Lab);
  cv::cvtColor(bgr8, gray_, cv::COLOR_BGR2GRAY);
  const size_t W1 = size_t(w_) + 1;
  // Only the integrals' first row and column need zeros; the rest is overwritten.
  colour_.resize(W1 * size_t(h_ + 1) * 6);
  std::fill(colour_.begin(), colour_.begin() + long(W1 * 6), 0);
  for (int y = 0; y < h_; ++y) {
    const uint8_t* c = bgr8.ptr<uint8_t>(y);
    const uint8_t* l = lab_.ptr<uint8_t>(y);
    const uint32_t* up = &colour_[size_t(y) * W1 * 6];
    uint32_t* row = &colour_[size_t(y + 1) * W1 * 6];
    for (int k = 0; k < 6; ++k) row[k] = 0;
    uint32_t acc[6] = {};
    for (int x = 0; x < w_; ++x) {
      for (int k = 0; k < 3; ++k) {
        acc[k] += c[3 * x + k];
        acc[3 + k] += l[3 * x + k];
      }
      const size_t o = size_t(x + 1) * 6;
      for (int k = 0; k < 6; ++k) row[o + size_t(k)] = up[o + size_t(k)] + acc[k];
    }
  }
  // Edge types of the block-origin grid (w - 1) x (h - 1), integral h x w x 4.
  const size_t EW = size_t(w_);  // (w - 1) + 1 columns of the integral
  edges_.resize(EW * size_t(h_) * 4);
  std::fill(edges_.begin(), edges_.begin() + long(EW * 4), 0);
  const uint32_t thr = edgeThresholdSq(edge_threshold);
  for (int y = 0; y + 1 < h_; ++y) {
    const uint8_t* g0 = gray_.ptr<uint8_t>(y);
    const uint8_t* g1 = gray_.ptr<uint8_t>(y + 1);
    const uint32_t* up = &edges_[size_t(y) * EW * 4];
    uint32_t* row = &edges_[size_t(y + 1) * EW * 4];
    for (int k = 0; k < 4; ++k) row[k] = 0;
    uint32_t acc[4] = {};
    for (int x = 0; x + 1 < w_; ++x) {
      const int t = edgeType(g0[x], g0[x + 1], g1[x], g1[x + 1], thr);
      if (t < 4) ++acc[t];
      const size_t o = size_t(x + 1) * 4;
      for (int k = 0; k < 4; ++k) row[o + size_t(k)] = up[o + size_t(k)] + acc[k];
    }
  }
}

void TerrainFeatureImage::features(int x, int y, int p, float* out) const {
  const size_t W1 = size_t(w_) + 1;
  const uint32_t* a = &colour_[(size_t(y) * W1 + size_t(x)) * 6];
  const uint32_t* b = &colour_[(size_t(y) * W1 + size_t(x + p)) * 6];
  const uint32_t* c = &colour_[(size_t(y + p) * W1 + size_t(x)) * 6];
  const uint32_t* d = &colour_[(size_t(y + p) * W1 + size_t(x + p)) * 6];
  const float inv = 1.0f / (float(p * p) * 255.0f);
  out[0] = float(d[2] - b[2] - c[2] + a[2]) * inv;
  out[1] = float(d[1] - b[1] - c[1] + a[1]) * inv;
  out[2] = float(d[0] - b[0] - c[0] + a[0]) * inv;
  for (int k = 3; k < 6; ++k) out[k] = float(d[k] - b[k] - c[k] + a[k]) * inv;
  const size_t EW = size_t(w_);
  const int q = p - 1;  // block origins x .. x + p - 2
  const uint32_t* ea = &edges_[(size_t(y) * EW + size_t(x)) * 4];
  const uint32_t* eb = &edges_[(size_t(y) * EW + size_t(x + q)) * 4];
  const uint32_t* ec = &edges_[(size_t(y + q) * EW + size_t(x)) * 4];
  const uint32_t* ed = &edges_[(size_t(y + q) * EW + size_t(x + q)) * 4];
  const uint32_t nb = uint32_t(q * q);
  uint32_t edges = 0;
  const float invb = 1.0f / float(nb);
  for (int k = 0; k < 4; ++k) {
    const uint32_t v = ed[k] - eb[k] - ec[k] + ea[k];
    edges += v;
    out[6 + k] = float(v) * invb;
  }
  out[10] = float(nb - edges) * invb;
}

// ---------------------------------------------------------------------------------------------
// Patch sampling (§3.4 / §5.2 supervised baseline)

std::vector<TerrainPatch> sampleTerrainPatches(const cv::Mat& truth, const TerrainSamplingParams& params,
                                               TerrainSamplingResult* result) {
  params.validate();
  require(!truth.empty(), "terrain sampling: empty truth image");
  require(truth.type() == CV_8UC1, "terrain sampling: the truth must be 8-bit class ids (CV_8UC1)");
  TerrainSamplingResult r;
  const int W = truth.cols, H = truth.rows, P = params.patch;
  std::vector<TerrainPatch> out;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) r.ignored_pixels += truth.at<uint8_t>(y, x) > 2;
  std::mt19937 rng(params.seed);
  if (W >= P && H >= P) {
    // Integral of each class's indicator: a patch lies wholly inside class c when its sum is P^2.
    const size_t W1 = size_t(W) + 1;
    std::vector<int32_t> I(W1 * size_t(H + 1) * 3, 0);
    for (int y = 0; y < H; ++y) {
      const uint8_t* t = truth.ptr<uint8_t>(y);
      int32_t acc[3] = {};
      for (int x = 0; x < W; ++x) {
        if (t[x] < 3) ++acc[t[x]];
        for (int c = 0; c < 3; ++c)
          I[(size_t(y + 1) * W1 + size_t(x + 1)) * 3 + size_t(c)] = I[(size_t(y) * W1 + size_t(x + 1)) * 3 + size_t(c)] + acc[c];
      }
    }
    auto sum = [&](int x, int y, int c) {
      auto at = [&](int xx, int yy) { return I[(size_t(yy) * W1 + size_t(xx)) * 3 + size_t(c)]; };
      return at(x + P, y + P) - at(x + P, y) - at(x, y + P) + at(x, y);
    };
    std::vector<int32_t> cand;
    for (int c = 0; c < 3; ++c) {
      cand.clear();
      for (int y = 0; y + P <= H; ++y)
        for (int x = 0; x + P <= W; ++x)
          if (sum(x, y, c) == P * P) cand.push_back(y * W + x);
      r.candidates[size_t(c)] = cand.size();
      takeRandom(cand, params.per_class[size_t(c)], rng);
      for (const int i : cand) out.push_back({i % W, i / W, uint8_t(c)});
      r.sampled[size_t(c)] = cand.size();
    }
  }
  r.status = Status::kOk;
  if (result) *result = r;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Model

int TerrainModel::predict(const float* features) const {
  require(trained(), "terrain model: not trained");
  return ovoMaxWins(pairs, classes, features);
}

namespace {

const char* fillName(TerrainFill f) { return f == TerrainFill::kNearest ? "nearest" : "vote"; }

}  // namespace

std::string TerrainModel::serialize() const {
  std::ostringstream o;
  o << std::setprecision(17);
  o << "terramap-terrain-model " << kTerrainModelVersion << "\n";
  o << "# Yi, Song & Cho 2014 §3.5: eq. (8) patch features, one-against-one RBF SVM, MaxWins\n";
  o << "patch " << patch << "\nedge_threshold " << edge_threshold << "\nstride " << stride << "\nfill "
    << fillName(fill) << "\n";
  o << "features";
  for (const auto& n : terrainFeatureNames()) o << ' ' << n;
  o << "\nclasses";
  for (int c : classes) o << ' ' << c;
  o << "\nC " << C << "\ngamma " << gamma << "\n";
  writeOvoPairs(o, pairs);
  return o.str();
}

namespace {

TerrainModel deserializeTerrainUnchecked(const std::string& text) {
  KeyValueReader in(text, "terrain model");
  in.readVersion("terramap-terrain-model", kTerrainModelVersion);
  in.allowRepeated({"pair"});
  TerrainModel m;
  while (in.next()) {
    const std::string& key = in.key();
    if (key == "patch") {
      m.patch = int(in.oneInteger(4, 64));
    } else if (key == "edge_threshold") {
      m.edge_threshold = in.oneReal();
      if (!(m.edge_threshold > 0 && m.edge_threshold <= 1000)) in.fail("edge_threshold must be in (0, 1000]");
    } else if (key == "stride") {
      m.stride = int(in.oneInteger(1, 64));
    } else if (key == "fill") {
      in.expect(1);
      if (in.value(0) == "nearest") m.fill = TerrainFill::kNearest;
      else if (in.value(0) == "vote") m.fill = TerrainFill::kVote;
      else in.fail("fill must be nearest or vote, got '" + std::string(in.value(0).substr(0, 40)) + "'");
    } else if (key == "features") {
      if (in.values() != terrainFeatureNames()) in.fail("features must be the eq. (8) list r g b L a bb v h d45 d135 non");
    } else if (readOvoKey(in, m.classes, m.C, m.gamma, m.pairs, kTerrainFeatureDims)) {
    } else {
      in.unknownKey();
    }
  }
  in.requireKeys({"patch", "edge_threshold", "stride", "fill", "features", "classes", "C", "gamma"});
  if (m.stride > m.patch) in.fail("stride must be <= patch");
  checkOvoPairs(m.pairs, m.classes, "terrain model");
  return m;
}

}  // namespace

TerrainModel TerrainModel::deserialize(const std::string& text) {
  try {
    return deserializeTerrainUnchecked(text);
  } catch (const Error& e) {
    throw Error(cleanText(e.what()));
  }
}

// ---------------------------------------------------------------------------------------------
// Training (§3.5)

TerrainTrainResult trainTerrainModel(const cv::Mat& bgr8, const std::vector<TerrainPatch>& patches,
                                     const TerrainClassifierParams& params, TerrainModel& model) {
  params.validate();
  checkImage(bgr8, "terrain training");
  Timer total, t;
  TerrainTrainResult r;
  for (const TerrainPatch& p : patches) {
    require(p.cls <= 2, "terrain training: class id " + std::to_string(int(p.cls)) + " is not 0, 1 or 2");
    require(p.x >= 0 && p.y >= 0 && p.x + params.patch <= bgr8.cols && p.y + params.patch <= bgr8.rows,
            "terrain training: patch at (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ") is outside the " +
                std::to_string(bgr8.cols) + "x" + std::to_string(bgr8.rows) + " image");
    ++r.patches[p.cls];
  }
  for (int c = 0; c < kNumTerrainClasses; ++c)
    if (r.patches[size_t(c)] >= params.min_class_patches) r.classes.push_back(c);
  if (r.classes.size() < 2) {
    r.status = Status::kFailed;
    r.message = "terrain training needs patches of at least two classes (background " + std::to_string(r.patches[0]) +
                ", sidewalk " + std::to_string(r.patches[1]) + ", road " + std::to_string(r.patches[2]) +
                "; at least " + std::to_string(params.min_class_patches) + " each)";
    r.total_ms = total.ms();
    return r;
  }
  r.two_class = r.classes.size() == 2;
  // Features of the patches of the classes kept.
  TerrainFeatureImage fimg;
  fimg.compute(bgr8, params.edge_threshold);
  const size_t D = kTerrainFeatureDims;
  std::vector<float> X;
  std::vector<uint8_t> y;
  for (const TerrainPatch& p : patches) {
    if (std::find(r.classes.begin(), r.classes.end(), int(p.cls)) == r.classes.end()) continue;
    float f[kTerrainFeatureDims];
    fimg.features(p.x, p.y, params.patch, f);
    X.insert(X.end(), f, f + D);
    y.push_back(p.cls);
  }
  const size_t n = y.size();
  // §3.5: weigh each class by its share of the data (balanced: N / (K N_c)).
  const std::vector<double> weight = ovoClassWeights(y, r.classes, params.weight_by_count);
  r.features_ms = t.lap();

  // Class-stratified folds (seeded).
  std::mt19937 rng(params.seed);
  std::vector<int> fold(n, 0);
  for (int c : r.classes) {
    std::vector<size_t> rows;
    for (size_t k = 0; k < n; ++k)
      if (y[k] == c) rows.push_back(k);
    for (size_t i = rows.size(); i > 1; --i) std::swap(rows[i - 1], rows[uniformIndex(rng, i)]);
    for (size_t i = 0; i < rows.size(); ++i) fold[rows[i]] = int(i % size_t(params.cv_folds));
  }
  const int folds = int(std::min<size_t>(size_t(params.cv_folds), n));
  for (double C : params.C_grid)
    for (double g : params.gamma_grid) {
      size_t correct = 0, tested = 0;
      for (int f = 0; f < folds; ++f) {
        std::vector<size_t> tr, te;
        for (size_t k = 0; k < n; ++k) (fold[k] == f ? te : tr).push_back(k);
        if (te.empty()) continue;
        const std::vector<OvoPair> pairs = trainOvoSvm(X, int(D), y, tr, r.classes, weight, C, g);
        for (size_t k : te) correct += ovoMaxWins(pairs, r.classes, &X[k * D]) == y[k];
        tested += te.size();
      }
      r.cv.push_back({C, g, tested ? double(correct) / double(tested) : 0.0});
    }
  const CvCell& pick = r.cv[parsimoniousCell(r.cv, params.cv_tolerance)];
  r.C = pick.C;
  r.gamma = pick.gamma;
  r.cv_accuracy = pick.accuracy;
  r.cv_ms = t.lap();

  TerrainModel m;
  m.patch = params.patch;
  m.edge_threshold = params.edge_threshold;
  m.stride = params.stride;
  m.fill = params.fill;
  m.classes = r.classes;
  m.C = r.C;
  m.gamma = r.gamma;
  std::vector<size_t> all(n);
  std::iota(all.begin(), all.end(), size_t(0));
  m.pairs = trainOvoSvm(X, int(D), y, all, r.classes, weight, r.C, r.gamma);
  size_t correct = 0;
  for (size_t k = 0; k < n; ++k) correct += m.predict(&X[k * D]) == y[k];
  r.train_accuracy = double(correct) / double(n);
  for (const auto& p : m.pairs) r.support_vectors += p.svm.supportVectors().size();
  r.train_ms = t.lap();
  model = std::move(m);
  r.status = Status::kOk;
  r.total_ms = total.ms();
  return r;
}

// ---------------------------------------------------------------------------------------------
// Dense classification

TerrainClassifier::TerrainClassifier(const TerrainModel& model) : model_(model) {
  require(model_.trained(), "terrain classifier: the model is not trained");
  stride_ = model_.stride;
  fill_ = model_.fill;
  const size_t D = kTerrainFeatureDims;
  for (const auto& p : model_.pairs) {
    require(p.svm.dims() == int(D) && p.svm.params().kernel == SvmParams::Kernel::kRbf,
            "terrain classifier: the pair SVMs must be rbf over 11 features");
    evals_.push_back({p.a, p.b, FloatRbfSvm(p.svm)});
  }
}

void TerrainClassifier::setStride(int stride) {
  require(stride >= 1 && stride <= model_.patch, "terrain classifier: stride must be in [1, patch]");
  stride_ = stride;
}

int TerrainClassifier::predictRow(const float* raw) const {
  constexpr size_t D = kTerrainFeatureDims;
  int votes[kNumTerrainClasses] = {};
  for (const PairEval& e : evals_) {
    float z[D];
    for (size_t d = 0; d < D; ++d) z[d] = raw[d] * e.rbf.a()[d] + e.rbf.b()[d];
    const float sum = e.rbf.decisionStandardized(z);
    ++votes[sum > 0 ? e.a : e.b];
  }
  int best = model_.classes.front();
  for (int c : model_.classes)
    if (votes[c] > votes[best]) best = c;
  return best;
}

namespace {

/// Patch origins along one axis: 0, s, 2s, ... while inside, and the last one flush with the
/// border (so the grid covers every pixel).
std::vector<int> gridOrigins(int size, int patch, int stride) {
  std::vector<int> o;
  for (int x = 0; x + patch <= size; x += stride) o.push_back(x);
  if (o.back() != size - patch) o.push_back(size - patch);
  return o;
}

/// For each pixel: the nearest patch centre's index, and the range of patches covering it.
void axisMaps(const std::vector<int>& org, int size, int patch, std::vector<int>& nearest, std::vector<int>& lo,
              std::vector<int>& hi) {
  nearest.resize(size_t(size));
  lo.resize(size_t(size));
  hi.resize(size_t(size));
  const int n = int(org.size());
  int k = 0, a = 0, b = 0;
  for (int x = 0; x < size; ++x) {
    // Centres at org + patch / 2 (twice, to stay in integers).
    while (k + 1 < n && std::abs(2 * (org[size_t(k + 1)]) + patch - 2 * x - 1) <= std::abs(2 * org[size_t(k)] + patch - 2 * x - 1)) ++k;
    nearest[size_t(x)] = k;
    while (a < n && org[size_t(a)] + patch <= x) ++a;
    while (b + 1 < n && org[size_t(b + 1)] <= x) ++b;
    lo[size_t(x)] = a;
    hi[size_t(x)] = b;
  }
}

}  // namespace

TerrainResult TerrainClassifier::classify(const cv::Mat& bgr8, cv::Mat& labels) {
  checkImage(bgr8, "terrain classifier");
  const int P = model_.patch;
  require(bgr8.cols >= P && bgr8.rows >= P,
          "terrain classifier: the image (" + std::to_string(bgr8.cols) + "x" + std::to_string(bgr8.rows) +
              ") is smaller than a " + std::to_string(P) + "x" + std::to_string(P) + " patch");
  Timer total, t;
  TerrainResult r;
  fimg_.compute(bgr8, model_.edge_threshold);
  r.features_ms = t.lap();
  const std::vector<int> xs = gridOrigins(bgr8.cols, P, stride_), ys = gridOrigins(bgr8.rows, P, stride_);
  const int gw = int(xs.size()), gh = int(ys.size());
  grid_.create(gh, gw, CV_8UC1);
  float f[kTerrainFeatureDims];
  for (int j = 0; j < gh; ++j) {
    uint8_t* g = grid_.ptr<uint8_t>(j);
    for (int i = 0; i < gw; ++i) {
      fimg_.features(xs[size_t(i)], ys[size_t(j)], P, f);
      g[i] = uint8_t(predictRow(f));
    }
  }
  r.patches = size_t(gw) * size_t(gh);
  r.predict_ms = t.lap();

  std::vector<int> nx, x0, x1, ny, y0, y1;
  axisMaps(xs, bgr8.cols, P, nx, x0, x1);
  axisMaps(ys, bgr8.rows, P, ny, y0, y1);
  labels.create(bgr8.size(), CV_8UC1);
  if (fill_ == TerrainFill::kNearest) {
    for (int y = 0; y < bgr8.rows; ++y) {
      const uint8_t* g = grid_.ptr<uint8_t>(ny[size_t(y)]);
      uint8_t* out = labels.ptr<uint8_t>(y);
      for (int x = 0; x < bgr8.cols; ++x) out[x] = g[nx[size_t(x)]];
    }
  } else {
    // Per row: per grid column the class counts over the covering grid rows, prefix-summed; a
    // pixel's votes are then a difference of two prefixes a class.
    const size_t G1 = size_t(gw) + 1;
    votes_.assign(G1 * 3, 0);
    int last0 = -1, last1 = -1;
    for (int y = 0; y < bgr8.rows; ++y) {
      const int r0 = y0[size_t(y)], r1 = y1[size_t(y)];
      if (r0 != last0 || r1 != last1) {
        std::fill(votes_.begin(), votes_.end(), 0);
        for (int i = 0; i < gw; ++i) {
          int cnt[3] = {};
          for (int j = r0; j <= r1; ++j) ++cnt[grid_.at<uint8_t>(j, i)];
          for (int c = 0; c < 3; ++c) votes_[size_t(i + 1) * 3 + size_t(c)] = votes_[size_t(i) * 3 + size_t(c)] + cnt[c];
        }
        last0 = r0;
        last1 = r1;
      }
      const uint8_t* gn = grid_.ptr<uint8_t>(ny[size_t(y)]);
      uint8_t* out = labels.ptr<uint8_t>(y);
      for (int x = 0; x < bgr8.cols; ++x) {
        const size_t a = size_t(x0[size_t(x)]) * 3, b = size_t(x1[size_t(x)] + 1) * 3;
        const int v[3] = {votes_[b] - votes_[a], votes_[b + 1] - votes_[a + 1], votes_[b + 2] - votes_[a + 2]};
        const int near = gn[nx[size_t(x)]];
        int best = near;
        for (int c = 0; c < 3; ++c)
          if (v[c] > v[best]) best = c;
        out[x] = uint8_t(best);
      }
    }
  }
  for (int y = 0; y < labels.rows; ++y) {
    const uint8_t* l = labels.ptr<uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) ++r.counts[l[x]];
  }
  r.pixels = labels.total();
  r.labels_ms = t.lap();
  r.status = Status::kOk;
  r.total_ms = total.ms();
  return r;
}

cv::Mat classifyTerrainDense(const cv::Mat& bgr8, const TerrainModel& model, TerrainResult* result) {
  TerrainClassifier tc(model);
  cv::Mat labels;
  const TerrainResult r = tc.classify(bgr8, labels);
  if (result) *result = r;
  return labels;
}

}  // namespace terramap
