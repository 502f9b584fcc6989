#include "terramap/vision/visual_classifier.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/random.hpp"
#include "terramap/core/key_value.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/vision/visual_train_settings.hpp"

namespace terramap {

namespace {
constexpr int kVisualModelVersion = 1;
}

const Settings<VisualTrainParams>& VisualTrainParams::settings() {
  using P = VisualTrainParams;
  static const Settings<P> t = [] {
    const auto& d = visualTrainSettingInfo();
    Settings<P> v = {
        setting::bound<P>(d, "C_grid", [](auto& p) -> auto& { return p.C_grid; }),
        setting::bound<P>(d, "gamma_grid", [](auto& p) -> auto& { return p.gamma_grid; }),
        setting::bound<P>(d, "cv_tolerance", [](auto& p) -> auto& { return p.cv_tolerance; }),
        setting::bound<P>(d, "cv_folds", [](auto& p) -> auto& { return p.cv_folds; }),
        setting::bound<P>(d, "cv_max_samples", [](auto& p) -> auto& { return p.cv_max_samples; }),
        setting::bound<P>(d, "max_train_samples", [](auto& p) -> auto& { return p.max_train_samples; }),
        setting::bound<P>(d, "balance_classes", [](auto& p) -> auto& { return p.balance_classes; }),
        setting::bound<P>(d, "texture", [](auto& p) -> auto& { return p.texture; }),
        setting::bound<P>(d, "min_class_pixels", [](auto& p) -> auto& { return p.min_class_pixels; }),
        setting::bound<P>(d, "seed", [](auto& p) -> auto& { return p.seed; }),
    };
    require(v.size() == d.size(), "VisualTrainParams::settings: a described setting has no field");
    return v;
  }();
  return t;
}

void VisualTrainParams::validate() const {
  features.validate();
  selection.validate();
  checkSettings(settings(), *this, "visual training");
  require(selection.select <= (texture ? kNumVisualFeatures : kNumPaperVisualFeatures),
          "visual training: select must be <= " + std::to_string(texture ? kNumVisualFeatures : kNumPaperVisualFeatures));
}

void sampleVisualFeatures(const std::vector<cv::Mat>& maps, const std::vector<TrainingPixel>& pixels,
                          std::vector<float>& X, std::vector<int8_t>& y) {
  require(maps.size() == size_t(kNumVisualFeatures), "sampleVisualFeatures needs all " + std::to_string(kNumVisualFeatures) + " maps");
  const cv::Mat* first = nullptr;
  for (const cv::Mat& m : maps) {
    if (m.empty()) continue;
    require(m.type() == CV_32F, "sampleVisualFeatures: a map is not CV_32F");
    require(!first || m.size() == first->size(), "sampleVisualFeatures: the maps differ in size");
    if (!first) first = &m;
  }
  require(first != nullptr, "sampleVisualFeatures: no map was computed");
  X.resize(pixels.size() * size_t(kNumVisualFeatures));
  y.resize(pixels.size());
  for (size_t k = 0; k < pixels.size(); ++k) {
    const TrainingPixel& p = pixels[k];
    require(p.u >= 0 && p.v >= 0 && p.u < first->cols && p.v < first->rows,
            "training pixel (" + std::to_string(p.u) + ", " + std::to_string(p.v) +
                ") is outside the image");
    for (int f = 0; f < kNumVisualFeatures; ++f) {
      const cv::Mat& m = maps[size_t(f)];
      X[k * size_t(kNumVisualFeatures) + size_t(f)] = m.empty() ? 0.f : m.at<float>(p.v, p.u);
    }
    y[k] = p.label > 0 ? 1 : -1;
  }
}

namespace {

void gather(const std::vector<float>& X, const std::vector<int8_t>& y, int dims,
            const std::vector<size_t>& rows, const std::vector<int>& cols, std::vector<float>& Xo,
            std::vector<int8_t>& yo) {
  Xo.clear();
  yo.clear();
  Xo.reserve(rows.size() * cols.size());
  for (size_t r : rows) {
    for (int c : cols) Xo.push_back(X[r * size_t(dims) + size_t(c)]);
    yo.push_back(y[r]);
  }
}

/// The rows the CV / the final SVM train on: class-stratified (each class keeps its share), or
/// with `balance` an equal number of each class (up to max / 2, fixed seed, sorted).
std::vector<size_t> trainingRows(const std::vector<int8_t>& y, size_t max, unsigned seed, bool balance) {
  if (!balance) return stratifiedSubset(y, max, seed);
  std::vector<size_t> pos, neg;
  for (size_t i = 0; i < y.size(); ++i) (y[i] > 0 ? pos : neg).push_back(i);
  const size_t k = std::min({pos.size(), neg.size(), max / 2});
  // takeRandom: the same rows on every standard library, which std::shuffle does not promise.
  std::mt19937 rng(seed);
  takeRandom(pos, k, rng);
  takeRandom(neg, k, rng);
  std::vector<size_t> out = pos;
  out.insert(out.end(), neg.begin(), neg.end());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

namespace {

VisualTrainResult train(const cv::Mat& bgr8, const std::vector<TrainingPixel>& pixels,
                        const VisualTrainParams& params, const std::vector<int>* given,
                        VisualModel& model) {
  params.validate();
  require(!bgr8.empty() && bgr8.type() == CV_8UC3, "visual training needs a BGR 8-bit image");
  Timer total, lap;
  VisualTrainResult r;
  for (const TrainingPixel& p : pixels) (p.label > 0 ? r.ground_pixels : r.non_ground_pixels)++;
  if (r.ground_pixels < params.min_class_pixels || r.non_ground_pixels < params.min_class_pixels) {
    r.status = Status::kFailed;
    r.message = "too few training pixels: " + std::to_string(r.ground_pixels) + " ground, " +
                std::to_string(r.non_ground_pixels) + " non-ground (each class needs at least " +
                std::to_string(params.min_class_pixels) + ")";
    r.total_ms = total.ms();
    return r;
  }
  // The candidates: the paper's 15, and the texture features with params.texture (and those of
  // a given list).
  VisualFeatureMask candidates;
  candidates.fill(false);
  const int pool = params.texture ? kNumVisualFeatures : kNumPaperVisualFeatures;
  for (int i = 0; i < pool; ++i) candidates[i] = true;
  if (given)
    for (int i : *given)
      if (i >= 0 && i < kNumVisualFeatures) candidates[i] = true;
  std::vector<cv::Mat> maps;
  computeVisualFeatures(bgr8, params.features, candidates, maps);
  std::vector<float> X;
  std::vector<int8_t> y;
  sampleVisualFeatures(maps, pixels, X, y);
  r.features_ms = lap.lap();

  // Algorithm 1: AdaBoost + fuzzy SVM picks the features (unless they are given).
  std::vector<int> sel;
  if (given) {
    sel = *given;
    visualFeatureMask(sel);  // range check
    std::vector<int> sorted = sel;
    std::sort(sorted.begin(), sorted.end());
    require(!sel.empty() && std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end(),
            "visual training: the feature list is empty or repeats a feature");
  } else {
    if (pool == kNumVisualFeatures) {
      r.selection = selectFeaturesAdaBoost(X, y, kNumVisualFeatures, params.selection);
    } else {
      std::vector<int> cols(static_cast<size_t>(pool));
      for (int i = 0; i < pool; ++i) cols[size_t(i)] = i;
      std::vector<size_t> all(y.size());
      for (size_t i = 0; i < all.size(); ++i) all[i] = i;
      std::vector<float> Xp;
      std::vector<int8_t> yp;
      gather(X, y, kNumVisualFeatures, all, cols, Xp, yp);
      r.selection = selectFeaturesAdaBoost(Xp, yp, pool, params.selection);
    }
    sel = r.selection.selected;
  }
  r.selection_ms = lap.lap();

  // C and gamma by k-fold cross-validation on a stratified (or class-balanced) subset.
  std::vector<float> Xs;
  std::vector<int8_t> ys;
  gather(X, y, kNumVisualFeatures, trainingRows(y, params.cv_max_samples, params.seed + 1, params.balance_classes),
         sel, Xs, ys);
  SvmParams best;
  best.kernel = SvmParams::Kernel::kRbf;
  r.cv_accuracy = -1;
  for (double C : params.C_grid)
    for (double g : params.gamma_grid) {
      SvmParams p;
      p.kernel = SvmParams::Kernel::kRbf;
      p.C = C;
      p.gamma = g;
      const double acc = crossValidateSvm(Xs, ys, int(sel.size()), p, params.cv_folds);
      r.cv.push_back({C, g, acc});
      r.cv_accuracy = std::max(r.cv_accuracy, acc);
    }
  {
    const CvCell* pick = nullptr;
    for (const CvCell& c : r.cv) {
      if (c.accuracy < r.cv_accuracy - params.cv_tolerance - 1e-12) continue;
      if (!pick || c.gamma < pick->gamma || (c.gamma == pick->gamma && c.C < pick->C)) pick = &c;
    }
    best.C = pick->C;
    best.gamma = pick->gamma;
    r.cv_accuracy = pick->accuracy;
  }
  r.C = best.C;
  r.gamma = best.gamma;
  r.cv_ms = lap.lap();

  // The final RBF SVM.
  gather(X, y, kNumVisualFeatures,
         trainingRows(y, params.max_train_samples, params.seed + 2, params.balance_classes), sel, Xs, ys);
  VisualModel m;
  m.features = params.features;
  m.selected = sel;
  const SvmTrainResult t = m.svm.train(Xs, ys, int(sel.size()), best);
  r.train_samples = t.samples;
  r.support_vectors = t.support_vectors;
  r.train_accuracy = t.train_accuracy;
  r.train_ms = lap.lap();
  model = std::move(m);
  r.status = Status::kOk;
  r.total_ms = total.ms();
  return r;
}

}  // namespace

VisualTrainResult trainVisualModel(const cv::Mat& bgr8, const std::vector<TrainingPixel>& pixels,
                                   const VisualTrainParams& params, VisualModel& model) {
  return train(bgr8, pixels, params, nullptr, model);
}

VisualTrainResult trainVisualModelOn(const cv::Mat& bgr8, const std::vector<TrainingPixel>& pixels,
                                     const VisualTrainParams& params, const std::vector<int>& features,
                                     VisualModel& model) {
  return train(bgr8, pixels, params, &features, model);
}

std::string VisualModel::serialize() const {
  std::ostringstream o;
  o << std::setprecision(17);
  o << "terramap-visual-model " << kVisualModelVersion << "\n";
  o << "# Zhou et al. 2012 §6.2: features chosen by AdaBoost + fuzzy SVM, RBF SVM on them\n";
  o << "haar_sizes " << features.haar_sizes[0] << ' ' << features.haar_sizes[1] << ' '
    << features.haar_sizes[2] << "\n";
  o << "smoothing " << features.smoothing << "\n";
  o << "features";
  for (int i : selected) o << ' ' << visualFeatureNames()[size_t(i)];
  o << "\nsvm\n" << svm.serialize();
  return o.str();
}

static VisualModel deserializeVisualUnchecked(const std::string& text);

VisualModel VisualModel::deserialize(const std::string& text) {
  // Messages quote the file's own text (keys, tokens): control bytes become \xNN (one line).
  try {
    return deserializeVisualUnchecked(text);
  } catch (const Error& e) {
    throw Error(cleanText(e.what()));
  }
}

static VisualModel deserializeVisualUnchecked(const std::string& text) {
  KeyValueReader in(text, "visual model");
  in.readVersion("terramap-visual-model", kVisualModelVersion);
  VisualModel m;
  while (in.next()) {
    const std::string& key = in.key();
    if (key == "svm") {
      in.expect(0);
      m.svm = SvmModel::deserialize(in.takeRest());
    } else if (key == "haar_sizes") {
      in.expect(3);
      for (size_t k = 0; k < 3; ++k) m.features.haar_sizes[k] = int(in.integer(k, 0, 1000000));
    } else if (key == "smoothing") {
      m.features.smoothing = int(in.oneInteger(0, 1000000));
    } else if (key == "features") {
      for (size_t k = 0; k < in.size(); ++k) {
        int idx = -1;
        try {
          idx = visualFeatureIndex(std::string(in.value(k)));
        } catch (const Error& e) {
          in.fail(e.what());
        }
        if (std::find(m.selected.begin(), m.selected.end(), idx) != m.selected.end())
          in.fail("feature '" + std::string(in.value(k)) + "' listed twice");
        m.selected.push_back(idx);
      }
    } else {
      in.unknownKey();
    }
  }
  try {
    m.features.validate();
  } catch (const Error& e) {
    in.fail(e.what());
  }
  if (m.selected.empty()) in.fail("no 'features' line");
  if (!m.svm.trained()) in.fail("no 'svm' block");
  if (m.svm.params().kernel != SvmParams::Kernel::kRbf)
    in.fail("the SVM must be rbf (the visual classifier is an RBF SVM)");
  if (m.svm.dims() != int(m.selected.size()))
    in.fail("SVM has " + std::to_string(m.svm.dims()) + " features, 'features' names " + std::to_string(m.selected.size()));
  return m;
}

}  // namespace terramap
