#pragma once
// Self-evaluation of a ground classification without labels (Zhou et al. 2012 §7.1): the
// morphological operation of §7.1.1 (keep the largest connected ground region, fill the holes
// inside it; refineGroundMask) splits the image into one ground region (V1) and non-ground
// regions (V2..VN). Pixels where the classifier and the morphology disagree are the
// "potentially misclassified" pixels of §7.1.2; eq. (17)-(20) turn them into three rates:
//   EAFP = |{classifier != morphology} in the ground region| / |ground region|        (17)
//   EAFN = |{classifier != morphology} in non-ground regions| / |non-ground regions|  (18)
//   EAF  = |{classifier != morphology}| / |image|                                     (19)
// (eq. 20: V_j(r, c) = 1 where the two disagree). The names follow the paper: EAFP counts the
// ground region's pixels the classifier called non-ground (holes filled), EAFN the classifier's
// ground pixels the morphology removed (islands). An empty region gives a rate of 0.
#include <cstddef>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/vision/mask_refine.hpp"

namespace terramap {

struct SelfEvalParams {
  /// The morphological operation (§7.1.1). Its decision_smoothing also applies to the
  /// classification that is compared with it (a pixel's class = smoothed decision > 0).
  MaskRefineParams morphology;
  /// §7.2 item 3: pixels nearer than this to the boundary between the morphological ground and
  /// non-ground regions are not candidates for retraining (px, paper 20, [0, 1000]).
  int boundary_px = 20;
  /// Candidate pixels are taken on a regular grid of this step (px, [1, 64]; 1 = every pixel):
  /// neighbouring pixels carry nearly the same features.
  int candidate_step = 4;
  /// §7.1.2 counts both kinds of disagreement as potentially misclassified: pixels in holes the
  /// morphology filled (candidates labelled ground) and classifier ground the morphology removed
  /// (labelled non-ground). false keeps only the first kind: removed ground regions are often
  /// real ground cut off by an obstacle or a shadow (see the closing note).
  bool island_candidates = true;
  void validate() const;
};

/// SelfEvalParams' settings (online_parts_settings.hpp) bound to their fields; validate() reads them.
const Settings<SelfEvalParams>& selfEvalSettings();

/// One potentially misclassified pixel (§7.1.2) kept as a retraining candidate (§7.2).
struct SelfEvalCandidate {
  int u = 0, v = 0;       ///< column, row
  int8_t label = 0;       ///< the morphology's label: +1 ground, -1 non-ground
  float decision = 0.f;   ///< the classifier's (unsmoothed) decision value there
};

struct SelfEvalResult {
  Status status = Status::kNotRun;
  double eafp = 0, eafn = 0, eaf = 0;   ///< eq. (17), (18), (19)
  size_t ground_region = 0;             ///< pixels of V1
  size_t non_ground_region = 0;         ///< pixels of V2..VN
  size_t filled = 0;                    ///< disagreements in V1 (classifier non-ground)
  size_t removed = 0;                   ///< disagreements in V2..VN (classifier ground)
  std::vector<SelfEvalCandidate> candidates;  ///< disagreements beyond boundary_px, on the grid
  MaskRefineResult morphology;
  double ms = 0;
};

/// Evaluates `decision` (CV_32F, > 0 ground). `morph` receives the morphological mask
/// (CV_8UC1, 255 ground), which is also the refined ground mask of the frame. `support` as in
/// refineGroundMask. Throws terramap::Error on an empty / non-CV_32F map or invalid params.
SelfEvalResult selfEvaluate(const cv::Mat& decision, const SelfEvalParams& params, cv::Mat& morph,
                            const std::vector<cv::Point>& support = {});

}  // namespace terramap
