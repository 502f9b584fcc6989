#include "terramap/pipeline/selfsup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include <Eigen/Eigenvalues>

#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/pipeline/selfsup_settings.hpp"

namespace terramap {

const Settings<SelfSupParams>& selfSupSettings() {
  using P = SelfSupParams;
  static const Settings<P> t = [] {
    const auto& d = selfSupSettingInfo();
    // A part's setting (its own key there) reached through the part, described as d describes it.
    const auto part = [&](const auto& table, const char* part_key, const char* key, auto access) {
      return setting::memberAs<P>(*findSetting(table, part_key), access, setting::findInfo(d, key));
    };
    const auto visual = [](auto& p) -> auto& { return p.visual; };
    const auto training = [](auto& p) -> auto& { return p.training; };
    Settings<P> v = {
        // [1, 18]: at most the candidates (the selection's own range has no upper end).
        setting::bound<P>(d, "select", [](auto& p) -> auto& { return p.visual.selection.select; }),
        part(VisualTrainParams::settings(), "texture", "texture", visual),
        part(VisualTrainParams::settings(), "max_train_samples", "max_train", visual),
        setting::bound<P>(d, "horizon_margin", [](auto& p) -> auto& { return p.horizon_margin; }),
        part(TrainingSetParams::settings(), "occlusion_radius", "occlusion_radius", training),
        part(TinLabelParams::settings(), "t1", "t1", [](auto& p) -> auto& { return p.training.tin; }),
        part(TinLabelParams::settings(), "t2", "t2", [](auto& p) -> auto& { return p.training.tin; }),
        part(TrainingSetParams::settings(), "min_purity", "min_purity", training),
        setting::bound<P>(d, "low_outlier_radius", [](auto& p) -> auto& { return p.low_outlier_radius; }),
        setting::bound<P>(d, "low_outlier_depth", [](auto& p) -> auto& { return p.low_outlier_depth; }),
        setting::bound<P>(d, "refine_mask", [](auto& p) -> auto& { return p.refine_mask; }),
        setting::bound<P>(d, "scale_to_image", [](auto& p) -> auto& { return p.scale_to_image; }),
    };
    require(v.size() == d.size(), "selfSupSettings: a described setting has no field");
    return v;
  }();
  return t;
}

SelfSupParams::SelfSupParams() {
  training.tin.t1 = 0.3;
  training.tin.t2 = 0.03;
  training.purity_radius = 4;
  training.min_purity = 0.5;
  refine.min_support = 20;
  visual.balance_classes = true;
}

void SelfSupParams::validate() const {
  checkSettings(selfSupSettings(), *this);  // the chain's flags' ranges, from their descriptions
  training.validate();
  visual.validate();
  dense.validate();
  refine.validate();
  require(horizon_margin <= 1 && std::isfinite(horizon_margin), "selfsup: horizon_margin must be <= 1 (negative = off)");
}

namespace {

/// Least-squares plane through the 3D points of the ground training pixels, its horizon in the
/// image oriented so that the ground pixels lie on the positive side.
bool groundHorizon(const Scan& scan, const std::vector<TrainingPixel>& px, const CameraModel& cam,
                   Eigen::Vector3d& line) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  size_t n = 0;
  for (const TrainingPixel& p : px)
    if (p.label > 0) {
      const Point& q = scan.points[size_t(p.point)];
      mean += Eigen::Vector3d(q.x, q.y, q.z);
      ++n;
    }
  if (n < 3) return false;
  mean /= double(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const TrainingPixel& p : px)
    if (p.label > 0) {
      const Point& q = scan.points[size_t(p.point)];
      const Eigen::Vector3d e = Eigen::Vector3d(q.x, q.y, q.z) - mean;
      cov += e * e.transpose();
    }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d normal = es.eigenvectors().col(0);  // smallest eigenvalue
  if (!horizonLine(cam, normal, line)) return false;
  double side = 0;
  for (const TrainingPixel& p : px)
    if (p.label > 0) side += line.x() * p.u + line.y() * p.v + line.z();
  if (side < 0) line = -line;
  return true;
}

}  // namespace

GroundModel selfSupGroundModel(const GroundModel& model, const SelfSupParams& params) {
  GroundModel checked = model;
  if (params.low_outlier_radius > 0 && model.params.low_outlier_radius <= 0) {
    checked.params.low_outlier_radius = params.low_outlier_radius;
    checked.params.low_outlier_depth = params.low_outlier_depth;
  }
  return checked;
}

SelfSupParams scaledSelfSupParams(SelfSupParams p, int width) {
  if (!p.scale_to_image) return p;
  const VisualFeatureParams scaled = scaledVisualFeatureParams(width);
  p.visual.features.haar_sizes = scaled.haar_sizes;
  p.visual.features.smoothing = scaled.smoothing;
  p.training.purity_radius = std::max(2, int(std::lround(width / 160.0)));
  p.refine.decision_smoothing = scaledDecisionSmoothing(width);
  return p;
}

SelfSupResult runSelfSupervised(const Scan& scan, const GroundModel& ground_model,
                                const CameraModel& camera, const cv::Mat& bgr8,
                                const SelfSupParams& params) {
  // Where the image and the calibration meet: a calibration made for another image size (its
  // principal point outside this image, e.g. KITTI's calib with a 2x2 image) is refused here,
  // naming both, instead of failing later as "no LIDAR point in view", which blames the scan.
  if (!bgr8.empty() && std::isfinite(camera.cx) && std::isfinite(camera.cy) &&
      !(camera.cx >= 0 && camera.cx <= bgr8.cols && camera.cy >= 0 && camera.cy <= bgr8.rows)) {
    char pp[96];
    std::snprintf(pp, sizeof pp, "(%.6g, %.6g)", camera.cx, camera.cy);
    throw Error("the calibration does not fit the " + std::to_string(bgr8.cols) + "x" + std::to_string(bgr8.rows) +
                " image: its principal point " + pp + " is outside it (a calibration for another image size?)");
  }
  camera.validate();
  const SelfSupParams used = scaledSelfSupParams(params, bgr8.empty() ? 1 : bgr8.cols);
  used.validate();
  require(!bgr8.empty() && bgr8.type() == CV_8UC3, "self-supervised run needs a BGR 8-bit image");
  require(bgr8.cols == camera.width && bgr8.rows == camera.height,
          "image is " + std::to_string(bgr8.cols) + "x" + std::to_string(bgr8.rows) +
              ", the calibration says " + std::to_string(camera.width) + "x" +
              std::to_string(camera.height));
  Timer total;
  SelfSupResult r;
  r.used = used;
  auto fail = [&](const std::string& msg) {
    r.status = Status::kFailed;
    r.message = msg;
    r.total_ms = total.ms();
    return r;
  };
  r.ground = runGround(scan, selfSupGroundModel(ground_model, used));
  throwIfInterrupted();  // SIGINT / SIGTERM: stop between stages (the command leaves no output)
  if (r.ground.status != Status::kOk) return fail("ground estimation failed: " + r.ground.message);
  r.training = makeTrainingSet(scan, r.ground.height, camera, used.training);
  throwIfInterrupted();
  if (r.training.status != Status::kOk) return fail(r.training.message);
  r.visual = trainVisualModel(bgr8, r.training.pixels, used.visual, r.model);
  throwIfInterrupted();
  if (r.visual.status != Status::kOk) return fail(r.visual.message);
  Timer t;
  r.classifier = std::make_shared<DenseClassifier>(r.model, used.dense);
  r.table_ms = t.ms();
  r.dense = r.classifier->classify(bgr8, r.mask_raw, &r.decision);
  if (used.refine_mask) {
    MaskRefineParams rp = used.refine;
    if (used.horizon_margin >= 0 && groundHorizon(scan, r.training.pixels, camera, r.horizon)) {
      r.have_horizon = true;
      rp.use_horizon = true;
      rp.horizon = {r.horizon.x(), r.horizon.y(), r.horizon.z()};
      rp.horizon_margin = used.horizon_margin * bgr8.rows;
    }
    std::vector<cv::Point> support;
    for (const TrainingPixel& p : r.training.pixels)
      if (p.label > 0) support.emplace_back(p.u, p.v);
    r.refine = refineGroundMask(r.decision, rp, r.mask, support);
    r.used.refine = rp;
  } else {
    r.mask = r.mask_raw;
  }
  r.status = Status::kOk;
  r.total_ms = total.ms();
  return r;
}

}  // namespace terramap
