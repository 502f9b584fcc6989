#include "terramap/pipeline/online.hpp"

#include <algorithm>
#include <cmath>

#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/vision/dense_classifier.hpp"
#include "terramap/vision/visual_features.hpp"

namespace terramap {

OnlineParams::OnlineParams() {
  database.capacity = selfsup.visual.max_train_samples;
  eval.island_candidates = false;  // see the header: the paper's true, measured worse
}

void OnlineParams::validate() const {
  selfsup.validate();
  eval.validate();
  database.validate();
  require(margin >= 0 && margin <= 1, "online: margin must be in [0, 1]");
  require(lidar_every >= 0 && lidar_every <= 1000000, "online: lidar_every must be in [0, 1000000]");
}

struct OnlineLearner::Impl {
  GroundModel ground_model;
  CameraModel camera;
  OnlineParams params;
  SelfSupParams used;         // selfsup after scaling to the image
  SelfEvalParams eval;        // with the morphology in force
  VisualModel model, first;
  std::unique_ptr<DenseClassifier> dense, fixed;
  std::unique_ptr<TrainingDatabase> db;
  double t_afp = 0, t_afn = 0, t_af = 0;
  size_t frames = 0, since_lidar = 0, retrainings = 0;
  bool trained = false;
  std::vector<cv::Mat> maps, selected;

  /// The selected feature maps of `bgr8` (SVM column order) into `selected`.
  void features(const cv::Mat& bgr8) {
    computeVisualFeatures(bgr8, model.features, visualFeatureMask(model.selected), maps);
    selected.resize(model.selected.size());
    for (size_t i = 0; i < model.selected.size(); ++i) selected[i] = maps[size_t(model.selected[i])];
  }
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
    dense = std::make_unique<DenseClassifier>(model, used.dense);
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
  return !impl_->trained || (impl_->params.lidar_every > 0 && impl_->since_lidar >= size_t(impl_->params.lidar_every));
}
void OnlineLearner::retrain() {
  require(impl_->trained, "online: no classifier yet");
  impl_->retrain();
}
size_t OnlineLearner::trainingSize() const { return impl_->db ? impl_->db->size() : 0; }
bool OnlineLearner::trained() const { return impl_->trained; }
size_t OnlineLearner::frames() const { return impl_->frames; }
size_t OnlineLearner::retrainings() const { return impl_->retrainings; }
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
    m.used = ss->used;
    if (!m.params.own_morphology) m.eval.morphology = ss->used.refine_mask ? ss->used.refine : MaskRefineParams{};
    if (!m.params.keep_horizon) m.eval.morphology.use_horizon = false;
    m.model = ss->model;
    m.first = ss->model;
    Timer t;
    m.dense = std::make_unique<DenseClassifier>(m.model, m.used.dense);
    if (m.params.compare_fixed) m.fixed = std::make_unique<DenseClassifier>(m.first, m.used.dense);
    m.features(bgr8);
    r.features_ms = t.lap();
    std::vector<float> X;
    std::vector<int8_t> y;
    m.rows(ss->training.pixels, X);
    for (const TrainingPixel& p : ss->training.pixels) y.push_back(p.label);
    TrainingDatabaseParams dbp = m.params.database;
    dbp.balance_classes = m.used.visual.balance_classes;  // the rows mirror the first SVM's training
    m.db = std::make_unique<TrainingDatabase>(int(m.selected.size()), dbp);
    m.db->reset(X, y);
    r.decision = ss->decision;
    r.mask_raw = ss->mask_raw;
    // E0 is judged as later frames are (no LIDAR support); the frame's mask is selfsup's.
    cv::Mat morph;
    r.eval = selfEvaluate(ss->decision, m.eval, morph);
    r.eval_ms = r.eval.ms;
    r.mask = ss->mask;
    m.t_afp = r.eval.eafp + m.params.margin;
    m.t_afn = r.eval.eafn + m.params.margin;
    m.t_af = r.eval.eaf + m.params.margin;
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

  Timer t;
  m.features(bgr8);
  r.features_ms = t.lap();
  m.dense->predictMaps(m.selected, r.decision);
  r.classify_ms = t.lap();
  r.eval = selfEvaluate(r.decision, m.eval, r.mask);
  r.eval_ms = t.lap();
  r.t_afp = m.t_afp;
  r.t_afn = m.t_afn;
  r.t_af = m.t_af;
  if (m.params.compare_fixed && m.fixed) {
    cv::Mat dec;
    m.fixed->predictMaps(m.selected, dec);
    selfEvaluate(dec, m.eval, r.fixed_mask);
    r.fixed_ms = t.lap();
  }

  bool rebase = false;
  if (lidar && !m.params.fixed) {
    // LIDAR refresh: the scan's training pixels (§6.1) join the database, trusted as they are.
    const GroundResult g = runGround(*scan, selfSupGroundModel(m.ground_model, m.used));
    if (g.status != Status::kOk) {
      r.message = "LIDAR refresh skipped: ground estimation failed: " + g.message;
    } else {
      const TrainingSetResult ts = makeTrainingSet(*scan, g.height, m.camera, m.used.training);
      if (ts.status != Status::kOk) {
        r.message = "LIDAR refresh skipped: " + ts.message;
      } else if (ts.ground < m.used.visual.min_class_pixels || ts.non_ground < m.used.visual.min_class_pixels) {
        r.message = "LIDAR refresh skipped: too few training pixels (" + std::to_string(ts.ground) + " ground, " +
                    std::to_string(ts.non_ground) + " non-ground)";
      } else {
        std::vector<float> X;
        std::vector<int8_t> y;
        m.rows(ts.pixels, X);
        for (const TrainingPixel& p : ts.pixels) y.push_back(p.label);
        // "Retrain from a LIDAR scan": the scan's pixels are trusted, so they replace the database
        // (the frame's appearance is what counts), and the thresholds restart from this frame.
        r.update.candidates = y.size();
        m.db->reset(X, y);
        r.update.added = m.db->size();
        r.update.size = m.db->size();
        r.update.ground = m.db->count(1);
        r.update.non_ground = m.db->count(-1);
        m.retrain();
        rebase = true;
        r.lidar_trained = true;
        r.trigger = "lidar";
        m.since_lidar = 0;
      }
    }
  } else if (!m.params.fixed) {
    const char* trig = r.eval.eafp > m.t_afp ? "EAFP" : r.eval.eafn > m.t_afn ? "EAFN" : r.eval.eaf > m.t_af ? "EAF" : nullptr;
    if (trig && !r.eval.candidates.empty()) {
      std::vector<float> X;
      std::vector<int8_t> y;
      m.rows(r.eval.candidates, X);
      for (const SelfEvalCandidate& c : r.eval.candidates) y.push_back(c.label);
      r.update = m.db->update(X, y, m.model.svm);
      if (r.update.added > 0 && r.update.ground > 0 && r.update.non_ground > 0) {
        m.retrain();
        r.retrained = true;
        r.trigger = trig;
        ++m.retrainings;
      }
    }
  }
  if (r.retrained || r.lidar_trained) {
    r.retrain_ms = t.lap();
    if (m.params.reclassify || rebase) {
      m.dense->predictMaps(m.selected, r.decision);
      const SelfEvalResult e = selfEvaluate(r.decision, m.eval, r.mask);
      if (rebase) {
        m.t_afp = e.eafp + m.params.margin;
        m.t_afn = e.eafn + m.params.margin;
        m.t_af = e.eaf + m.params.margin;
      }
      r.classify_ms += t.lap();
    }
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
