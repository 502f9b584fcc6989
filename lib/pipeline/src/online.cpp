#include "terramap/pipeline/online.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/core/settings.hpp"
#include "terramap/pipeline/online_settings.hpp"
#include "terramap/pipeline/selfsup_settings.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/vision/dense_classifier.hpp"
#include "terramap/vision/scan_labels.hpp"
#include "terramap/vision/visual_features.hpp"

namespace terramap {

const Settings<OnlineParams>& onlineSettings() {
  using P = OnlineParams;
  static const Settings<P> t = [] {
    const auto& d = onlineSettingInfo();
    // A part's setting reached through the part, described as onlineSettingInfo() describes it.
    const auto part = [&](const auto& table, const char* key, auto access) {
      return setting::memberAs<P>(*findSetting(table, key), access, setting::findInfo(d, key));
    };
    Settings<P> v = {
        setting::bound<P>(d, "lidar_every", [](auto& p) -> auto& { return p.lidar_every; }),
        setting::bound<P>(d, "margin", [](auto& p) -> auto& { return p.margin; }),
        part(trainingDatabaseSettings(), "capacity", [](auto& p) -> auto& { return p.database; }),
        part(selfEvalSettings(), "boundary_px", [](auto& p) -> auto& { return p.eval; }),
        part(selfEvalSettings(), "candidates", [](auto& p) -> auto& { return p.eval; }),
        setting::boundChoice<P>(d, "refresh", [](auto& p) -> auto& { return p.refresh; },
                                std::vector<std::pair<std::string, OnlineRefresh>>{
                                    {"reselect", OnlineRefresh::kReselect}, {"keep", OnlineRefresh::kKeepFeatures}}),
        setting::bound<P>(d, "refresh_drop", [](auto& p) -> auto& { return p.refresh_drop; }),
        setting::bound<P>(d, "refresh_min_gap", [](auto& p) -> auto& { return p.refresh_min_gap; }),
        setting::bound<P>(d, "refresh_samples", [](auto& p) -> auto& { return p.refresh_samples; }),
        setting::bound<P>(d, "lidar_labels", [](auto& p) -> auto& { return p.lidar_labels; }),
        setting::bound<P>(d, "lidar_label_radius", [](auto& p) -> auto& { return p.lidar_label_radius; }),
        setting::bound<P>(d, "lidar_label_t1", [](auto& p) -> auto& { return p.lidar_label_t1; }),
        setting::bound<P>(d, "guard", [](auto& p) -> auto& { return p.guard; }),
        setting::bound<P>(d, "own_morphology", [](auto& p) -> auto& { return p.own_morphology; }),
        setting::bound<P>(d, "keep_horizon", [](auto& p) -> auto& { return p.keep_horizon; }),
        setting::bound<P>(d, "fixed", [](auto& p) -> auto& { return p.fixed; }),
        setting::bound<P>(d, "reclassify", [](auto& p) -> auto& { return p.reclassify; }),
        setting::bound<P>(d, "compare_fixed", [](auto& p) -> auto& { return p.compare_fixed; }),
    };
    require(v.size() == d.size(), "onlineSettings: a described setting has no field");
    return v;
  }();
  return t;
}

OnlineParams::OnlineParams() {
  database.capacity = selfsup.visual.max_train_samples;
  eval.island_candidates = false;  // see the header: the paper's true, measured worse
}

OnlineParams OnlineParams::paper() {
  OnlineParams p;
  p.eval.island_candidates = true;  // §7.1.2: both kinds of disagreement
  p.lidar_every = 0;                // the LIDAR trains once, at the first frame
  p.refresh = OnlineRefresh::kKeepFeatures;
  p.lidar_labels = false;
  p.refresh_drop = 0;
  p.guard = false;
  p.selfsup.visual.texture = false;  // the paper's 15 candidate features
  return p;
}

void OnlineParams::validate() const {
  selfsup.validate();
  eval.validate();
  database.validate();
  checkSettings(onlineSettings(), *this);  // the own settings' ranges, from their descriptions
}

namespace {

/// Paints a lidarLabelImage over `mask` (255 ground, 0 non-ground); returns the pixels painted.
size_t paintLabels(const cv::Mat& label, cv::Mat& mask) {
  size_t painted = 0;
  for (int v = 0; v < mask.rows; ++v) {
    const uint8_t* l = label.ptr<uint8_t>(v);
    uint8_t* m = mask.ptr<uint8_t>(v);
    for (int u = 0; u < mask.cols; ++u)
      if (l[u]) {
        m[u] = l[u] == 1 ? 255 : 0;
        ++painted;
      }
  }
  return painted;
}

/// The points of `scan` in front of the camera that project within the image widened by a
/// quarter of its width on each side (the ground stage's neighbourhood for the pixels at the
/// image's edges): a frame's labels are needed in the picture only, and a spinning scanner sees
/// four to five times more than a camera.
Scan pointsInView(const Scan& scan, const CameraModel& cam) {
  Scan out;
  out.origin = scan.origin;
  out.has_intensity = scan.has_intensity;
  out.points.reserve(scan.points.size() / 2);
  const double lo = -0.25 * cam.width, hi = 1.25 * cam.width;
  Eigen::Vector2d px;
  double depth = 0;
  for (const Point& p : scan.points)
    if (cam.project(Eigen::Vector3d(p.x, p.y, p.z), px, depth) && px.x() >= lo && px.x() <= hi) out.points.push_back(p);
  return out;
}

/// Share of the training pixels whose label `mask` agrees with (-1 when there are none).
double lidarAgreement(const std::vector<TrainingPixel>& px, const cv::Mat& mask) {
  if (px.empty()) return -1;
  size_t right = 0;
  for (const TrainingPixel& p : px) right += ((mask.at<uint8_t>(p.v, p.u) > 127) == (p.label > 0)) ? 1 : 0;
  return double(right) / double(px.size());
}

}  // namespace

struct OnlineLearner::Impl {
  GroundModel ground_model;
  CameraModel camera;
  OnlineParams params;
  SelfSupParams used;         // selfsup after scaling to the image
  SelfEvalParams eval;        // with the morphology in force
  VisualModel model, first;
  std::shared_ptr<DenseClassifier> dense, fixed;
  std::unique_ptr<TrainingDatabase> db;
  double t_afp = 0, t_afn = 0, t_af = 0;
  double lidar_ref = -1;  // the classifier's agreement with its own training pixels at the last LIDAR training
  size_t frames = 0, since_lidar = 0, retrainings = 0, rejections = 0;
  bool trained = false;
  std::vector<cv::Mat> maps, selected, fixed_maps, fixed_selected;

  /// The pixels the LIDAR labels paint (scanLabelParams with lidar_label_t1).
  std::vector<TrainingPixel> labelPixels(const Scan& scan, const GroundResult& g) const {
    TrainingSetResult ts = makeTrainingSet(scan, g.height, camera, scanLabelParams(used.training, params.lidar_label_t1));
    return ts.status == Status::kOk ? std::move(ts.pixels) : std::vector<TrainingPixel>{};
  }
  /// Their label image: rows widened by lidar_label_radius (-1: a quarter of the purity radius),
  /// rings bridged up to 3 purity radii apart (width / 53 px: about 4 ring spacings of a 64-beam
  /// scanner), obstacle gaps up to 8.
  cv::Mat labelImage(const std::vector<TrainingPixel>& px, cv::Size size) const {
    const int pr = used.training.purity_radius;
    const int r = params.lidar_label_radius >= 0 ? params.lidar_label_radius : std::max(1, pr / 4);
    return lidarLabelImage(px, r, 3 * pr, 8 * pr, size);
  }
  /// Whether later frames use their scans (labels, guard, agreement refresh): then the scan's
  /// ground pixels also support the morphology's regions, on every frame alike.
  bool scanEachFrame() const { return params.lidar_labels || (!params.fixed && (params.guard || params.refresh_drop > 0)); }
  /// The support of the morphology: the ground training pixels, when scanEachFrame().
  std::vector<cv::Point> supportOf(const std::vector<TrainingPixel>& px) const {
    std::vector<cv::Point> support;
    if (scanEachFrame())
      for (const TrainingPixel& p : px)
        if (p.label > 0) support.emplace_back(p.u, p.v);
    return support;
  }
  /// Bookkeeping of a LIDAR training on frame result `r` (the database just restarted from
  /// `candidates` rows offered).
  void lidarTrained(OnlineStepResult& r, size_t candidates) {
    r.update.candidates = candidates;
    r.update.added = r.update.size = db->size();
    r.update.ground = db->count(1);
    r.update.non_ground = db->count(-1);
    r.lidar_trained = true;
    r.trigger = "lidar";
    since_lidar = 0;
  }
  /// The selected feature maps of `bgr8` for model `vm` (SVM column order) into `sel`.
  void features(const cv::Mat& bgr8, const VisualModel& vm, std::vector<cv::Mat>& all, std::vector<cv::Mat>& sel) {
    computeVisualFeatures(bgr8, vm.features, visualFeatureMask(vm.selected), all);
    sel.resize(vm.selected.size());
    for (size_t i = 0; i < vm.selected.size(); ++i) sel[i] = all[size_t(vm.selected[i])];
  }
  void features(const cv::Mat& bgr8) { features(bgr8, model, maps, selected); }
  /// Feature rows of the given pixels from `selected`.
  template <class P>
  void rows(const std::vector<P>& px, std::vector<float>& X) const {
    const size_t d = selected.size();
    X.resize(px.size() * d);
    for (size_t k = 0; k < px.size(); ++k)
      for (size_t f = 0; f < d; ++f) X[k * d + f] = selected[f].at<float>(px[k].v, px[k].u);
  }
  SvmModel fit() const {
    SvmParams sp;
    sp.kernel = SvmParams::Kernel::kRbf;
    sp.C = model.svm.params().C;
    sp.gamma = model.svm.params().gamma;
    SvmModel svm;
    svm.train(db->rows(), db->labels(), db->dims(), sp);
    return svm;
  }
  void retrain() {
    model.svm = fit();
    dense = std::make_shared<DenseClassifier>(model, used.dense);
  }
  /// Adopts a self-supervised run on `bgr8` (first frame, kReselect refresh): its classifier,
  /// morphology (horizon included) and training pixels as the new database.
  void adopt(const SelfSupResult& ss, const cv::Mat& bgr8) {
    used = ss.used;
    if (!params.own_morphology) eval.morphology = ss.used.refine_mask ? ss.used.refine : MaskRefineParams{};
    if (!params.keep_horizon) eval.morphology.use_horizon = false;
    model = ss.model;
    dense = ss.classifier ? ss.classifier : std::make_shared<DenseClassifier>(model, used.dense);
    features(bgr8);
    std::vector<float> X;
    std::vector<int8_t> y;
    rows(ss.training.pixels, X);
    for (const TrainingPixel& p : ss.training.pixels) y.push_back(p.label);
    TrainingDatabaseParams dbp = params.database;
    dbp.balance_classes = used.visual.balance_classes;  // the rows mirror the SVM's training
    db = std::make_unique<TrainingDatabase>(int(selected.size()), dbp);
    db->reset(X, y);
  }
  void rebase(const SelfEvalResult& e) {
    t_afp = e.eafp + params.margin;
    t_afn = e.eafn + params.margin;
    t_af = e.eaf + params.margin;
  }
  /// The selfsup parameters of a refresh: boosting and CV on refresh_samples pixels.
  SelfSupParams refreshParams() const {
    SelfSupParams p = params.selfsup;
    p.visual.selection.max_samples = std::min(p.visual.selection.max_samples, params.refresh_samples);
    p.visual.cv_max_samples = std::min(p.visual.cv_max_samples, params.refresh_samples);
    return p;
  }
};

OnlineLearner::OnlineLearner(const GroundModel& ground_model, const CameraModel& camera, const OnlineParams& params)
    : impl_(std::make_unique<Impl>()) {
  params.validate();
  camera.validate();
  impl_->ground_model = ground_model;
  impl_->camera = camera;
  impl_->params = params;
  impl_->used = scaledSelfSupParams(params.selfsup, camera.width);
  impl_->eval = params.eval;
}

OnlineLearner::~OnlineLearner() = default;

bool OnlineLearner::wantsScan() const {
  const Impl& m = *impl_;
  return !m.trained || m.scanEachFrame() ||
         (!m.params.fixed && m.params.lidar_every > 0 && m.since_lidar >= size_t(m.params.lidar_every));
}
void OnlineLearner::retrain() {
  require(impl_->trained, "online: no classifier yet");
  impl_->retrain();
}
size_t OnlineLearner::trainingSize() const { return impl_->db ? impl_->db->size() : 0; }
bool OnlineLearner::trained() const { return impl_->trained; }
size_t OnlineLearner::frames() const { return impl_->frames; }
size_t OnlineLearner::retrainings() const { return impl_->retrainings; }
size_t OnlineLearner::rejections() const { return impl_->rejections; }
const OnlineParams& OnlineLearner::params() const { return impl_->params; }
const SelfEvalParams& OnlineLearner::evalParams() const {
  require(impl_->trained, "online: no classifier yet");
  return impl_->eval;
}
const VisualModel& OnlineLearner::model() const {
  require(impl_->trained, "online: no classifier yet");
  return impl_->model;
}
const VisualModel& OnlineLearner::firstModel() const {
  require(impl_->trained, "online: no classifier yet");
  return impl_->first;
}

OnlineStepResult OnlineLearner::step(const cv::Mat& bgr8, const Scan* scan, const CameraModel* camera) {
  Impl& m = *impl_;
  if (camera) {
    camera->validate();
    require(camera->width == m.camera.width && camera->height == m.camera.height,
            "online: the frame's calibration is for " + std::to_string(camera->width) + "x" +
                std::to_string(camera->height) + " images, the sequence's for " + std::to_string(m.camera.width) +
                "x" + std::to_string(m.camera.height));
    m.camera = *camera;
  }
  require(!bgr8.empty() && bgr8.type() == CV_8UC3, "online: the image must be BGR 8-bit");
  require(bgr8.cols == m.camera.width && bgr8.rows == m.camera.height,
          "image is " + std::to_string(bgr8.cols) + "x" + std::to_string(bgr8.rows) + ", the calibration says " +
              std::to_string(m.camera.width) + "x" + std::to_string(m.camera.height));
  Timer total;
  OnlineStepResult r;
  r.frame = m.frames++;
  const bool refresh_due =
      m.trained && !m.params.fixed && m.params.lidar_every > 0 && m.since_lidar >= size_t(m.params.lidar_every);
  const bool lidar = scan != nullptr && wantsScan();

  if (!m.trained) {
    // The first frame: the whole self-supervised chain (§6), then the baseline E0 (§7.1.3).
    if (!scan) {
      r.status = Status::kFailed;
      r.message = "the first frame needs a LIDAR scan";
      r.total_ms = total.ms();
      return r;
    }
    auto ss = std::make_shared<SelfSupResult>(runSelfSupervised(*scan, m.ground_model, m.camera, bgr8, m.params.selfsup));
    r.selfsup = ss;
    if (ss->status != Status::kOk) {
      r.status = Status::kFailed;
      r.message = ss->message;
      r.total_ms = total.ms();
      return r;
    }
    Timer t;
    m.adopt(*ss, bgr8);
    m.first = ss->model;
    if (m.params.compare_fixed) m.fixed = m.dense;  // the same classifier, never retrained
    r.features_ms = t.lap();
    r.decision = ss->decision;
    r.mask_raw = ss->mask_raw;
    // E0 is judged as later frames are (with the scan's support when they have one); the frame's
    // mask is selfsup's.
    cv::Mat morph;
    r.eval = selfEvaluate(ss->decision, m.eval, morph, m.supportOf(ss->training.pixels));
    r.eval_ms = r.eval.ms;
    r.mask = ss->mask.clone();
    m.rebase(r.eval);
    r.lidar_agreement = m.lidar_ref = lidarAgreement(ss->training.pixels, r.mask);
    if (m.params.lidar_labels) r.lidar_pixels = paintLabels(m.labelImage(m.labelPixels(*scan, ss->ground), r.mask.size()), r.mask);
    if (m.params.compare_fixed) r.fixed_mask = r.mask.clone();
    m.trained = true;
    m.since_lidar = 1;
    r.lidar_trained = true;
    r.trigger = "lidar";
    r.status = Status::kOk;
    r.t_afp = m.t_afp;
    r.t_afn = m.t_afn;
    r.t_af = m.t_af;
    r.training_size = m.db->size();
    r.support_vectors = m.model.svm.supportVectors().size();
    r.total_ms = total.ms();
    return r;
  }

  // The scan's labels on this frame (labelPixels: for the agreement, the guard and the painting)
  // and its ground stage (a refresh keeping the features trains on its training pixels).
  std::vector<TrainingPixel> lidar_px, agree_px;  // painted labels; the training pixels judged
  GroundResult lidar_ground;
  Scan in_view;  // the frame's scan cropped to the camera's view (lidarPixels)
  bool have_lidar_px = false;
  auto lidarPixels = [&]() -> bool {
    Timer lt;
    in_view = pointsInView(*scan, m.camera);
    lidar_ground = runGround(in_view, selfSupGroundModel(m.ground_model, m.used));
    r.lidar_ground_ms = lt.lap();
    if (lidar_ground.status != Status::kOk) {
      r.message = "LIDAR skipped: ground estimation failed: " + lidar_ground.message;
      return false;
    }
    lidar_px = m.labelPixels(in_view, lidar_ground);
    TrainingSetResult ts = makeTrainingSet(in_view, lidar_ground.height, m.camera, m.used.training);
    if (ts.status == Status::kOk) agree_px = std::move(ts.pixels);
    r.lidar_labels_ms = lt.lap();
    if (lidar_px.empty() || agree_px.empty()) {
      r.message = "LIDAR skipped: no labelled point in view";
      return false;
    }
    return true;
  };

  // The scan first (when one is given and no refresh is due): its ground training pixels support
  // the ground regions they fall in, which the morphology then keeps besides the largest (as
  // selfsup's refinement does: lanes cut apart by vehicles), and its labels judge the classifier.
  Timer t;
  std::vector<cv::Point> support;
  if (lidar && !refresh_due && m.scanEachFrame()) {
    have_lidar_px = lidarPixels();
    if (have_lidar_px) support = m.supportOf(agree_px);
  }
  t.lap();
  m.features(bgr8);
  r.features_ms = t.lap();
  m.dense->predictMaps(m.selected, r.decision);
  r.classify_ms = t.lap();
  r.eval = selfEvaluate(r.decision, m.eval, r.mask, support);
  r.eval_ms = t.lap();
  r.t_afp = m.t_afp;
  r.t_afn = m.t_afn;
  r.t_af = m.t_af;
  if (m.params.compare_fixed && m.fixed) {
    cv::Mat dec;
    if (m.first.selected == m.model.selected) {
      m.fixed->predictMaps(m.selected, dec);
    } else {  // a reselecting refresh changed the features: the first classifier's own maps
      m.features(bgr8, m.first, m.fixed_maps, m.fixed_selected);
      m.fixed->predictMaps(m.fixed_selected, dec);
    }
    selfEvaluate(dec, m.eval, r.fixed_mask, support);
    r.fixed_ms = t.lap();
  }

  // The scan's verdict on the classifier, where it reaches: a refresh is also due when the
  // classifier's own mask agrees with the scan's training pixels by more than refresh_drop less
  // than on the last LIDAR training frame (at least refresh_min_gap frames after it).
  bool due = refresh_due;
  if (have_lidar_px) {
    r.lidar_agreement = lidarAgreement(agree_px, r.mask);
    due = !m.params.fixed && m.params.refresh_drop > 0 && m.lidar_ref >= 0 && r.lidar_agreement >= 0 &&
          m.since_lidar >= size_t(m.params.refresh_min_gap) && r.lidar_agreement < m.lidar_ref - m.params.refresh_drop;
    if (due) r.message.clear();
  }
  if (lidar && due && m.params.refresh == OnlineRefresh::kReselect) {
    // LIDAR refresh, the whole chain on this frame: features reselected, C and gamma by CV, the
    // horizon fitted on this scan; the database restarts from the scan's pixels.
    auto ss = std::make_shared<SelfSupResult>(runSelfSupervised(*scan, m.ground_model, m.camera, bgr8, m.refreshParams()));
    if (ss->status != Status::kOk) {
      r.message = "LIDAR refresh skipped: " + ss->message;
    } else {
      r.selfsup = ss;
      m.adopt(*ss, bgr8);
      m.lidarTrained(r, ss->training.pixels.size());
      r.decision = ss->decision;
      cv::Mat morph;
      m.rebase(selfEvaluate(ss->decision, m.eval, morph, m.supportOf(ss->training.pixels)));
      r.mask = ss->mask.clone();
      lidar_px = m.labelPixels(*scan, ss->ground);
      agree_px = ss->training.pixels;
      r.lidar_agreement = m.lidar_ref = lidarAgreement(agree_px, r.mask);
      have_lidar_px = true;
      r.retrain_ms = t.lap();
    }
  } else if (lidar && due) {
    // LIDAR refresh keeping the features: the scan's training pixels (§6.1) replace the database,
    // trusted as they are, and the thresholds restart from this frame.
    if (!have_lidar_px) have_lidar_px = lidarPixels();
    if (have_lidar_px) {
      size_t ground = 0;
      for (const TrainingPixel& p : agree_px) ground += p.label > 0 ? 1 : 0;
      const size_t non_ground = agree_px.size() - ground;
      if (ground < m.used.visual.min_class_pixels || non_ground < m.used.visual.min_class_pixels) {
        r.message = "LIDAR refresh skipped: too few training pixels (" + std::to_string(ground) + " ground, " +
                    std::to_string(non_ground) + " non-ground)";
      } else {
        std::vector<float> X;
        std::vector<int8_t> y;
        m.rows(agree_px, X);
        for (const TrainingPixel& p : agree_px) y.push_back(p.label);
        m.db->reset(X, y);
        m.lidarTrained(r, y.size());
        m.retrain();
        m.dense->predictMaps(m.selected, r.decision);
        m.rebase(selfEvaluate(r.decision, m.eval, r.mask, m.supportOf(agree_px)));
        r.lidar_agreement = m.lidar_ref = lidarAgreement(agree_px, r.mask);
        r.retrain_ms = t.lap();
      }
    }
  } else {
    const char* trig = r.eval.eafp > m.t_afp ? "EAFP" : r.eval.eafn > m.t_afn ? "EAFN" : r.eval.eaf > m.t_af ? "EAF" : nullptr;
    std::vector<float> X;
    std::vector<int8_t> y;
    if (!m.params.fixed && trig) {
      m.rows(r.eval.candidates, X);
      for (const SelfEvalCandidate& c : r.eval.candidates) y.push_back(c.label);
    }
    if (!y.empty()) {
      // What the guard restores when the retraining makes the frame worse.
      const TrainingDatabase old_db = *m.db;
      const SvmModel old_svm = m.model.svm;
      const std::shared_ptr<DenseClassifier> old_dense = m.dense;
      r.update = m.db->update(X, y, m.model.svm);
      if (r.update.added > 0 && r.update.ground > 0 && r.update.non_ground > 0) {
        m.retrain();
        r.trigger = trig;
        if (m.params.reclassify || m.params.guard) {
          cv::Mat dec, mask;
          const SelfEvalResult e = selfEvaluate([&] {
            m.dense->predictMaps(m.selected, dec);
            return dec;
          }(), m.eval, mask, support);
          bool worse = false;
          if (m.params.guard) {
            if (have_lidar_px && r.lidar_agreement >= 0)
              worse = lidarAgreement(agree_px, mask) < r.lidar_agreement;
            else
              worse = e.eaf > r.eval.eaf;
          }
          if (worse) {
            *m.db = old_db;
            m.model.svm = old_svm;
            m.dense = old_dense;
            r.rejected = true;
            ++m.rejections;
          } else {
            r.retrained = true;
            ++m.retrainings;
            if (m.params.reclassify) {
              r.decision = dec;
              r.mask = mask;
              if (have_lidar_px) r.lidar_agreement = lidarAgreement(agree_px, r.mask);
            }
          }
        } else {
          r.retrained = true;
          ++m.retrainings;
        }
        r.retrain_ms = t.lap();
      }
    }
  }
  if (have_lidar_px && r.lidar_agreement < 0) r.lidar_agreement = lidarAgreement(agree_px, r.mask);
  if (have_lidar_px && m.params.lidar_labels) {
    Timer pt;
    const cv::Mat labels = m.labelImage(lidar_px, r.mask.size());
    r.lidar_pixels = paintLabels(labels, r.mask);
    r.lidar_paint_ms = pt.lap();
    if (!r.fixed_mask.empty()) paintLabels(labels, r.fixed_mask);
  }
  ++m.since_lidar;
  r.mask_raw = r.decision > 0.f;
  r.training_size = m.db->size();
  r.support_vectors = m.model.svm.supportVectors().size();
  r.status = Status::kOk;
  r.total_ms = total.ms();
  return r;
}

}  // namespace terramap
