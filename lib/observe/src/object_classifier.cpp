// Yi, Song & Cho 2014 §3.2: the human / vehicle classifier. Eq. (3) edge histograms (global and
// per sub-image, MPEG-7 EHD style) plus optional shape data, a one-against-one RBF SVM
// (terramap/learning/ovo_svm.hpp, shared with the terrain classifier) with C and gamma chosen by
// grouped k-fold cross-validation.
#include "terramap/observe/object_classifier.hpp"
#include "terramap/observe/object_settings.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <numeric>
#include <random>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/random.hpp"
#include "terramap/core/key_value.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/vision/edge_histogram.hpp"

namespace terramap {

namespace {

constexpr int kObjectModelVersion = 1;
constexpr const char* kModelWhat = "object model";

}  // namespace

const char* objectClassName(int cls) {
  switch (cls) {
    case kObjectPerson: return "person";
    case kObjectVehicle: return "vehicle";
    case kObjectOther: return "other";
  }
  return "?";
}

double objectVote(int cls) {
  if (cls == kObjectPerson) return 1.0;
  if (cls == kObjectVehicle) return -1.0;
  return 0.0;
}

void ObjectFeatureParams::validate() const {
  checkSettings(objectFeatureSettings(), *this);  // each setting's range, from its description
  require(fit <= kKeepAspect, "object features: fit must be 0 (stretch) or 1 (keep aspect)");
  require(width - 1 >= grid && height - 1 >= grid, "object features: grid is larger than the resized region");
}

const Settings<ObjectFeatureParams>& objectFeatureSettings() {
  using P = ObjectFeatureParams;
  static const Settings<P> t = [] {
    const auto& d = objectFeatureSettingInfo();
    Settings<P> v = {
        setting::bound<P>(d, "grid", [](auto& p) -> auto& { return p.grid; }),
        setting::bound<P>(d, "edge_threshold", [](auto& p) -> auto& { return p.edge_threshold; }),
        setting::bound<P>(d, "shape", [](auto& p) -> auto& { return p.shape; }),
        setting::bound<P>(d, "width", [](auto& p) -> auto& { return p.width; }),
        setting::bound<P>(d, "height", [](auto& p) -> auto& { return p.height; }),
        setting::boundChoice<P>(d, "fit", [](auto& p) -> auto& { return p.fit; },
                                std::vector<std::pair<std::string, ObjectFeatureParams::Fit>>{
                                    {"keep-aspect", ObjectFeatureParams::kKeepAspect}, {"stretch", ObjectFeatureParams::kStretch}}),
    };
    require(v.size() == d.size(), "objectFeatureSettings: a described setting has no field");
    return v;
  }();
  return t;
}

const Settings<ObjectTrainParams>& objectTrainSettings() {
  using P = ObjectTrainParams;
  static const Settings<P> t = [] {
    const auto& d = objectTrainSettingInfo();
    Settings<P> v = {
        setting::bound<P>(d, "folds", [](auto& p) -> auto& { return p.folds; }),
        setting::bound<P>(d, "c_grid", [](auto& p) -> auto& { return p.C_grid; }),
        setting::bound<P>(d, "gamma_grid", [](auto& p) -> auto& { return p.gamma_grid; }),
        setting::bound<P>(d, "cv_tolerance", [](auto& p) -> auto& { return p.cv_tolerance; }),
        setting::bound<P>(d, "seed", [](auto& p) -> auto& { return p.seed; }),
        setting::bound<P>(d, "weight_by_count", [](auto& p) -> auto& { return p.weight_by_count; }),
    };
    require(v.size() == d.size(), "objectTrainSettings: a described setting has no field");
    return v;
  }();
  return t;
}

int ObjectFeatureParams::dims() const { return kEdgeBins * (grid > 1 ? 1 + grid * grid : 1) + (shape ? 1 : 0); }

void ObjectTrainParams::validate() const {
  checkSettings(objectTrainSettings(), *this);  // each setting's range, from its description
}

// ---------------------------------------------------------------------------------------------
// Features (eq. 3)

std::vector<std::string> objectFeatureNames(const ObjectFeatureParams& p) {
  static const char* bins[kEdgeBins] = {"v", "h", "d45", "d135", "non"};
  std::vector<std::string> n(bins, bins + kEdgeBins);
  if (p.grid > 1)
    for (int r = 0; r < p.grid; ++r)
      for (int c = 0; c < p.grid; ++c)
        for (const char* b : bins) n.push_back(std::string(b) + "_r" + std::to_string(r) + "c" + std::to_string(c));
  if (p.shape) n.push_back("aspect");
  return n;
}

std::vector<float> objectFeatures(const cv::Mat& crop, const cv::Mat& mask, const ObjectFeatureParams& p) {
  p.validate();
  require(!crop.empty(), "object features: empty crop");
  require(crop.depth() == CV_8U && (crop.channels() == 1 || crop.channels() == 3 || crop.channels() == 4),
          "object features: the crop must be 8-bit grey, BGR or BGRA");
  if (!mask.empty())
    require(mask.type() == CV_8UC1 && mask.size() == crop.size(),
            "object features: the mask must be CV_8UC1 of the crop's size");
  cv::Mat gray, small;
  if (crop.channels() == 3) cv::cvtColor(crop, gray, cv::COLOR_BGR2GRAY);
  else if (crop.channels() == 4) cv::cvtColor(crop, gray, cv::COLOR_BGRA2GRAY);
  else gray = crop;
  if (p.fit == ObjectFeatureParams::kKeepAspect) {
    // About width * height pixels with the crop's aspect.
    const double a = double(gray.cols) / double(gray.rows), area = double(p.width) * double(p.height);
    const int w = std::clamp(int(std::lround(std::sqrt(area * a))), std::max(8, p.grid + 1), 512);
    const int h = std::clamp(int(std::lround(std::sqrt(area / a))), std::max(8, p.grid + 1), 512);
    cv::resize(gray, small, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  } else {
    cv::resize(gray, small, cv::Size(p.width, p.height), 0, 0, cv::INTER_AREA);
  }
  // Block origins (x, y), x < W - 1, y < H - 1; sub-image of a block by its origin.
  const int BW = small.cols - 1, BH = small.rows - 1, G = p.grid;
  const int32_t thr = edgeThresholdSq(p.edge_threshold);
  std::vector<int> local(size_t(G * G * kEdgeBins), 0), count(size_t(G * G), 0);
  int global[kEdgeBins] = {};
  for (int y = 0; y < BH; ++y) {
    const uint8_t* g0 = small.ptr<uint8_t>(y);
    const uint8_t* g1 = small.ptr<uint8_t>(y + 1);
    const int gy = y * G / BH;
    for (int x = 0; x < BW; ++x) {
      const int t = edgeType(g0[x], g0[x + 1], g1[x], g1[x + 1], thr);
      ++global[t];
      const int cell = gy * G + x * G / BW;
      ++local[size_t(cell * kEdgeBins + t)];
      ++count[size_t(cell)];
    }
  }
  std::vector<float> f;
  f.reserve(size_t(p.dims()));
  const float nb = float(BW * BH);
  for (int k = 0; k < kEdgeBins; ++k) f.push_back(float(global[k]) / nb);
  if (G > 1)
    for (int c = 0; c < G * G; ++c)
      for (int k = 0; k < kEdgeBins; ++k) f.push_back(float(local[size_t(c * kEdgeBins + k)]) / float(count[size_t(c)]));
  if (p.shape) {
    cv::Rect box(0, 0, crop.cols, crop.rows);
    if (!mask.empty()) {
      const cv::Rect mb = cv::boundingRect(mask);
      if (mb.area() > 0) box = mb;
    }
    const double a = double(box.width) / double(box.height);
    f.push_back(float(a / (1.0 + a)));
  }
  return f;
}

// ---------------------------------------------------------------------------------------------
// Model

int ObjectModel::predict(const float* features) const {
  require(trained(), "object model: not trained");
  return ovoMaxWins(pairs, classes, features);
}

std::string ObjectModel::serialize() const {
  std::ostringstream o;
  o << std::setprecision(17);
  o << "terramap-object-model " << kObjectModelVersion << "\n";
  o << "# Yi, Song & Cho 2014 §3.2: eq. (3) edge histograms (global + grid) [+ aspect], one-against-one RBF SVM, "
       "MaxWins; classes 0 person, 1 vehicle, 2 other\n";
  o << "edge_threshold " << features.edge_threshold << "\nwidth " << features.width << "\nheight " << features.height
    << "\ngrid " << features.grid << "\nfit " << int(features.fit) << "\nshape " << (features.shape ? 1 : 0) << "\ndims " << features.dims() << "\n";
  o << "classes";
  for (int c : classes) o << ' ' << c;
  o << "\nC " << C << "\ngamma " << gamma << "\n";
  writeOvoPairs(o, pairs);
  return o.str();
}

namespace {

ObjectModel deserializeObjectUnchecked(const std::string& text) {
  KeyValueReader in(text, kModelWhat);
  in.readVersion("terramap-object-model", kObjectModelVersion);
  in.allowRepeated({"pair"});
  ObjectModel m;
  int dims = -1;
  while (in.next()) {
    const std::string& key = in.key();
    if (key == "edge_threshold") {
      m.features.edge_threshold = in.oneReal();
      if (!(m.features.edge_threshold > 0 && m.features.edge_threshold <= 1000)) in.fail("edge_threshold must be in (0, 1000]");
    } else if (key == "width") {
      m.features.width = int(in.oneInteger(8, 512));
    } else if (key == "height") {
      m.features.height = int(in.oneInteger(8, 512));
    } else if (key == "grid") {
      m.features.grid = int(in.oneInteger(1, 8));
    } else if (key == "fit") {
      m.features.fit = ObjectFeatureParams::Fit(in.oneInteger(0, 1));
    } else if (key == "shape") {
      m.features.shape = in.oneInteger(0, 1) == 1;
    } else if (key == "dims") {
      dims = int(in.oneInteger(1, 100000));
    } else if (key == "pair" && dims < 0) {
      in.fail("'pair' before 'dims'");
    } else if (readOvoKey(in, m.classes, m.C, m.gamma, m.pairs, dims)) {
    } else {
      in.unknownKey();
    }
  }
  in.requireKeys({"edge_threshold", "width", "height", "grid", "fit", "shape", "dims", "classes", "C", "gamma"});
  try {
    m.features.validate();
  } catch (const Error& e) {
    in.fail(e.what());
  }
  if (dims != m.features.dims())
    in.fail("dims " + std::to_string(dims) + " does not match the feature settings (" + std::to_string(m.features.dims()) +
            ")");
  if (!(m.C > 0 && m.gamma > 0)) in.fail("C and gamma must be > 0");
  checkOvoPairs(m.pairs, m.classes, kModelWhat);
  return m;
}

}  // namespace

ObjectModel ObjectModel::deserialize(const std::string& text) {
  try {
    return deserializeObjectUnchecked(text);
  } catch (const Error& e) {
    throw Error(cleanText(e.what()));
  }
}

int classifyObject(const ObjectModel& model, const cv::Mat& crop, const cv::Mat& mask) {
  require(model.trained(), "object model: not trained");
  const std::vector<float> f = objectFeatures(crop, mask, model.features);
  return model.predict(f.data());
}

ObjectClassifier::ObjectClassifier(const ObjectModel& model) : model_(model) {
  require(model_.trained(), "object classifier: the model is not trained");
  for (const auto& p : model_.pairs) {
    require(p.svm.dims() == model_.features.dims() && p.svm.params().kernel == SvmParams::Kernel::kRbf,
            "object classifier: the pair SVMs must be rbf over the model's features");
    evals_.push_back({p.a, p.b, FloatRbfSvm(p.svm)});
  }
}

int ObjectClassifier::predict(const float* raw) const {
  const size_t D = size_t(model_.features.dims());
  float zp[kEdgeBins * (1 + 8 * 8) + 1];  // the most features params allow (grid 8, shape)
  int votes[kMaxOvoClasses] = {};
  for (const PairEval& e : evals_) {
    for (size_t d = 0; d < D; ++d) zp[d] = raw[d] * e.rbf.a()[d] + e.rbf.b()[d];
    ++votes[e.rbf.decisionStandardized(zp) > 0 ? e.a : e.b];
  }
  int best = model_.classes.front();
  for (int c : model_.classes)
    if (votes[c] > votes[best]) best = c;
  return best;
}

int ObjectClassifier::classify(const cv::Mat& crop, const cv::Mat& mask) const {
  const std::vector<float> f = objectFeatures(crop, mask, model_.features);
  return predict(f.data());
}

// ---------------------------------------------------------------------------------------------
// Training

namespace {

void checkSamples(const ObjectSamples& s) {
  require(s.dims > 0, "object training: dims must be > 0");
  require(s.X.size() == s.y.size() * size_t(s.dims), "object training: X does not hold dims values per row");
  require(s.group.size() == s.y.size(), "object training: one group per row needed");
  for (uint8_t c : s.y) require(c <= 2, "object training: class ids must be 0, 1 or 2");
}

std::vector<int> presentClasses(const ObjectSamples& s, const std::vector<size_t>& rows) {
  bool has[3] = {};
  for (size_t r : rows) has[s.y[r]] = true;
  std::vector<int> c;
  for (int k = 0; k < 3; ++k)
    if (has[k]) c.push_back(k);
  return c;
}

/// Trains on `train` (the classes present there) and adds the predictions of `test` to `conf`.
void runSplit(const ObjectSamples& s, const std::vector<size_t>& train, const std::vector<size_t>& test, double C,
              double gamma, bool weight_by_count, std::array<std::array<size_t, 3>, 3>& conf) {
  const std::vector<int> classes = presentClasses(s, train);
  if (classes.size() < 2) {
    for (size_t r : test) ++conf[s.y[r]][size_t(classes.at(0))];
    return;
  }
  std::vector<uint8_t> ytr;
  for (size_t r : train) ytr.push_back(s.y[r]);
  const std::vector<double> w = ovoClassWeights(ytr, classes, weight_by_count);
  const std::vector<OvoPair> pairs = trainOvoSvm(s.X, s.dims, s.y, train, classes, w, C, gamma);
  for (size_t r : test) ++conf[s.y[r]][size_t(ovoMaxWins(pairs, classes, &s.X[r * size_t(s.dims)]))];
}

}  // namespace

std::vector<int> groupedFolds(const ObjectSamples& s, int folds, unsigned seed) {
  require(folds >= 1, "object training: folds must be >= 1");
  require(s.group.size() == s.y.size(), "object training: one group per row needed");
  // Rows of each group, in first-appearance order.
  std::map<int, size_t> index;
  std::vector<std::vector<size_t>> groups;
  for (size_t r = 0; r < s.y.size(); ++r) {
    auto it = index.find(s.group[r]);
    if (it == index.end()) {
      it = index.emplace(s.group[r], groups.size()).first;
      groups.emplace_back();
    }
    groups[it->second].push_back(r);
  }
  std::vector<int> gclass(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    size_t cnt[3] = {};
    for (size_t r : groups[g]) ++cnt[std::min<uint8_t>(s.y[r], 2)];
    gclass[g] = int(std::max_element(cnt, cnt + 3) - cnt);
  }
  std::mt19937 rng(seed);
  std::vector<int> fold(s.y.size(), 0);
  std::vector<size_t> total(size_t(folds), 0);
  for (int c = 0; c < 3; ++c) {
    std::vector<size_t> gs;
    for (size_t g = 0; g < groups.size(); ++g)
      if (gclass[g] == c) gs.push_back(g);
    for (size_t i = gs.size(); i > 1; --i) std::swap(gs[i - 1], gs[uniformIndex(rng, i)]);
    std::vector<size_t> mine(size_t(folds), 0);
    for (size_t g : gs) {
      size_t best = 0;
      for (size_t f = 1; f < size_t(folds); ++f)
        if (mine[f] < mine[best] || (mine[f] == mine[best] && total[f] < total[best])) best = f;
      for (size_t r : groups[g]) fold[r] = int(best);
      mine[best] += groups[g].size();
      total[best] += groups[g].size();
    }
  }
  return fold;
}

ObjectSplitResult evaluateObjectSplit(const ObjectSamples& s, const std::vector<size_t>& train,
                                      const std::vector<size_t>& test, double C, double gamma, bool weight_by_count) {
  checkSamples(s);
  require(!train.empty(), "object split: empty training set");
  require(C > 0 && gamma > 0, "object split: C and gamma must be > 0");
  for (size_t r : train) require(r < s.size(), "object split: training row out of range");
  for (size_t r : test) require(r < s.size(), "object split: test row out of range");
  ObjectSplitResult res;
  runSplit(s, train, test, C, gamma, weight_by_count, res.confusion);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      res.tested += res.confusion[size_t(i)][size_t(j)];
      if (i == j) res.correct += res.confusion[size_t(i)][size_t(j)];
    }
  res.accuracy = res.tested ? double(res.correct) / double(res.tested) : 0.0;
  return res;
}

ObjectTrainResult trainObjectModel(const ObjectSamples& s, const ObjectFeatureParams& features,
                                   const ObjectTrainParams& params, ObjectModel& model) {
  features.validate();
  params.validate();
  checkSamples(s);
  require(s.dims == features.dims(), "object training: the samples have " + std::to_string(s.dims) +
                                         " features, the feature settings give " + std::to_string(features.dims()));
  Timer t;
  ObjectTrainResult r;
  for (uint8_t c : s.y) ++r.samples[c];
  std::vector<size_t> all(s.size());
  std::iota(all.begin(), all.end(), size_t(0));
  const std::vector<int> classes = presentClasses(s, all);
  if (classes.size() < 2) {
    r.status = Status::kFailed;
    r.message = "object training needs crops of at least two classes (person " + std::to_string(r.samples[0]) +
                ", vehicle " + std::to_string(r.samples[1]) + ", other " + std::to_string(r.samples[2]) + ")";
    return r;
  }
  const std::vector<int> fold = groupedFolds(s, params.folds, params.seed);
  std::vector<std::vector<size_t>> tr(size_t(params.folds)), te(size_t(params.folds));
  for (size_t k = 0; k < s.size(); ++k)
    for (int f = 0; f < params.folds; ++f) (fold[k] == f ? te : tr)[size_t(f)].push_back(k);
  std::vector<std::array<std::array<size_t, 3>, 3>> confusions;
  for (double C : params.C_grid)
    for (double g : params.gamma_grid) {
      std::array<std::array<size_t, 3>, 3> conf{};
      for (int f = 0; f < params.folds; ++f)
        if (!te[size_t(f)].empty() && !tr[size_t(f)].empty())
          runSplit(s, tr[size_t(f)], te[size_t(f)], C, g, params.weight_by_count, conf);
      size_t tested = 0, correct = 0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          tested += conf[size_t(i)][size_t(j)];
          if (i == j) correct += conf[size_t(i)][size_t(j)];
        }
      r.cv.push_back({C, g, tested ? double(correct) / double(tested) : 0.0});
      confusions.push_back(conf);
    }
  const size_t pick = parsimoniousCell(r.cv, params.cv_tolerance);
  r.C = r.cv[pick].C;
  r.gamma = r.cv[pick].gamma;
  r.cv_accuracy = r.cv[pick].accuracy;
  r.confusion = confusions[pick];
  r.cv_ms = t.lap();

  ObjectModel m;
  m.features = features;
  m.classes = classes;
  m.C = r.C;
  m.gamma = r.gamma;
  const std::vector<double> w = ovoClassWeights(s.y, classes, params.weight_by_count);
  m.pairs = trainOvoSvm(s.X, s.dims, s.y, all, classes, w, r.C, r.gamma);
  size_t correct = 0;
  for (size_t k = 0; k < s.size(); ++k) correct += m.predict(&s.X[k * size_t(s.dims)]) == s.y[k];
  r.train_accuracy = double(correct) / double(s.size());
  for (const auto& p : m.pairs) r.support_vectors += p.svm.supportVectors().size();
  r.train_ms = t.lap();
  model = std::move(m);
  r.status = Status::kOk;
  return r;
}

}  // namespace terramap
