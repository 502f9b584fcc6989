#include "terramap/pipeline/selfsup.hpp"

#include <algorithm>
#include <cmath>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

SelfSupParams::SelfSupParams() {
  training.tin.t1 = 0.3;
  training.purity_radius = 4;
  training.min_purity = 0.5;
}

void SelfSupParams::validate() const {
  training.validate();
  visual.validate();
  dense.validate();
  refine.validate();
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
  r.ground = runGround(scan, ground_model);
  if (r.ground.status != Status::kOk) return fail("ground estimation failed: " + r.ground.message);
  r.training = makeTrainingSet(scan, r.ground.height, camera, used.training);
  if (r.training.status != Status::kOk) return fail(r.training.message);
  r.visual = trainVisualModel(bgr8, r.training.pixels, used.visual, r.model);
  if (r.visual.status != Status::kOk) return fail(r.visual.message);
  Timer t;
  DenseClassifier dense(r.model, used.dense);
  r.table_ms = t.ms();
  r.dense = dense.classify(bgr8, r.mask_raw, &r.decision);
  if (used.refine_mask) r.refine = refineGroundMask(r.decision, used.refine, r.mask);
  else r.mask = r.mask_raw;
  r.status = Status::kOk;
  r.total_ms = total.ms();
  return r;
}

}  // namespace terramap
