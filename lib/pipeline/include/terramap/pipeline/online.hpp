#pragma once
// Online learning along a traverse (Zhou et al. 2012 §7, §8.3): the classifier is trained from
// the LIDAR at the first frame (runSelfSupervised: AdaBoost feature selection, RBF SVM), then
// each camera frame is classified, judged by the morphological self-evaluation (§7.1,
// eq. 17-20, self_eval.hpp) and, when EAFP, EAFN or EAF exceeds the first frame's value plus a
// margin (0.02, §7.1.3), retrained (§7.2) on a bounded training database (training_database.hpp)
// updated with the potentially misclassified pixels farther than 20 px from the morphological
// boundary. A vision retraining keeps the features, C and gamma of the last LIDAR training: it is
// one SVM fit on the database plus the dense table. A LIDAR scan, when given on a frame where
// one is due (lidar_every), retrains from its training pixels instead (OnlineParams::refresh).
// No file I/O, no printing: a robot's loop calls step() frame after frame.
#include <cstddef>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "terramap/core/types.hpp"
#include "terramap/geometry/camera.hpp"
#include "terramap/pipeline/ground.hpp"
#include "terramap/pipeline/selfsup.hpp"
#include "terramap/vision/self_eval.hpp"
#include "terramap/vision/training_database.hpp"

namespace terramap {

/// What a LIDAR refresh does with the classifier (see OnlineParams::refresh).
enum class OnlineRefresh {
  kKeepFeatures,  ///< the first frame's features, C, gamma and horizon; one SVM fit on the scan's pixels
  kReselect,      ///< the whole self-supervised chain on the refresh frame (features, C, gamma, horizon)
};

/// Defaults beyond the paper (its configuration is OnlineParams::paper()): only the filled holes
/// are retraining candidates, the LIDAR refreshes the classifier with the whole self-supervised
/// chain when the scan finds it worse, the scan's own labels override the mask wherever it hits, and a vision
/// retraining is kept only when it does not make the frame's classification worse. Measured on
/// simulated forests and the real KITTI traverse (README, "Online learning"; issue 21).
struct OnlineParams {
  OnlineParams();
  /// The paper's configuration (Zhou et al. 2012 §7): the LIDAR trains at the first frame only,
  /// both kinds of disagreement are retraining candidates (§7.1.2), no LIDAR labels on later
  /// frames, every retraining kept. The self-supervised chain keeps terramap's defaults.
  static OnlineParams paper();
  /// The first frame (and LIDAR refresh frames): the whole self-supervised chain.
  SelfSupParams selfsup;
  /// The self-evaluation (default here: island_candidates = false, see above); its morphology is
  /// the selfsup refinement (set from selfsup.refine after scaling to the image, with the horizon
  /// of the last LIDAR training) unless own_morphology is true.
  SelfEvalParams eval;
  bool own_morphology = false;
  /// The morphology of later frames keeps the last LIDAR training's horizon constraint
  /// (selfsup.horizon_margin; a kReselect refresh fits it again on its frame). false: no horizon
  /// after frame 0.
  bool keep_horizon = true;
  /// Thresholds T = E0 + margin for EAFP, EAFN and EAF, E0 the LIDAR-trained frame's values
  /// (§7.1.3: 0.02, "the margin of error tolerance"); [0, 1].
  double margin = 0.02;
  /// The bounded training database (§7.2).
  TrainingDatabaseParams database;
  /// LIDAR refresh: retrain from a scan every lidar_every frames (0 = the first frame only, the
  /// paper); [0, 1000000]. Frames are counted from the last LIDAR training. Default 0: a refresh
  /// comes when the scan finds the classifier worse (refresh_drop), not by the clock: a refresh
  /// by the clock replaces a good classifier by one trained on whichever frame the clock falls
  /// on (docs/results/defaults.md).
  int lidar_every = 0;
  /// What a refresh does. kReselect (default): runSelfSupervised on the frame, its boosting and
  /// cross-validation on refresh_samples pixels (the first frame uses selfsup's own counts), so
  /// that a refresh is as good as a fresh `selfsup` and fits in about a second; kKeepFeatures:
  /// terramap before issue 21 (a refresh then lost to a fresh selfsup on a real traverse).
  OnlineRefresh refresh = OnlineRefresh::kReselect;
  /// A refresh is also due, on a frame given a scan, when the classifier's own mask agrees with
  /// the scan's training pixels by more than refresh_drop ([0, 1], 0 = off) less than it did on
  /// the last LIDAR training frame, refresh_min_gap frames after it at the earliest ([1, 1e6]):
  /// where the scan reaches, it judges the classifier better than the morphology can, and a
  /// classifier that has drifted (light, scenery) is trained again on the frame itself.
  double refresh_drop = 0.1;
  int refresh_min_gap = 3;
  /// Pixels the refresh's AdaBoost selection and its CV run on, [50, 100000].
  size_t refresh_samples = 400;
  /// LIDAR labels (beyond the paper): on every frame given a scan, the scan's label image
  /// (scan_labels.hpp: eq. 16 labels of every in-view point, occlusion-tested, spread over the
  /// pixels the scanner sampled, obstacle gaps and glass bridged) overrides the mask
  /// where the scan samples the scene. The classifier decides the rest of the image, beyond the
  /// scan's reach. wantsScan() is then true on every frame.
  bool lidar_labels = true;
  /// How far along its row each labelled pixel is widened (px, the scanner's azimuth step);
  /// -1 = a quarter of the training set's purity radius (width / 640); [-1, 64]. Rings are
  /// bridged up to 3 purity radii apart, obstacle gaps up to 8 (lidarLabelImage).
  int lidar_label_radius = -1;
  /// T1 of the painted labels (m, (0, 2]; scanLabelParams): a point more than this above the TIN
  /// is an obstacle there. The training pixels keep selfsup's T1 = 0.3 m, whose uncertain band
  /// 0.03-0.3 m holds the bottoms of cars and bushes, which the classifier then called ground;
  /// 0.15 m: a kerb is ground, a bumper is not (docs/results/defaults.md).
  double lidar_label_t1 = 0.15;
  /// Retraining guard (beyond the paper): a vision retraining is undone when the frame, classified
  /// again with the new classifier, agrees less with the frame's LIDAR labels (when a scan is
  /// given) or, without a scan, has a larger EAF than before: the self-evaluation's own measure.
  /// The classifier then cannot drift frame after frame (e.g. shrink the ground region).
  bool guard = true;
  /// Never retrain after the first frame (the paper's "nononline" classifier).
  bool fixed = false;
  /// After a retraining, classify the frame again with the new classifier (the frame's mask
  /// then comes from it); false: the new classifier is used from the next frame on. The guard
  /// needs it (guard implies reclassify).
  bool reclassify = true;
  /// Also classify every frame with the first frame's classifier (result.fixed_mask), to
  /// compare the two on the same frames at the cost of a second classification.
  bool compare_fixed = false;
  void validate() const;
};

/// OnlineParams' own settings (onlineSettingInfo(), selfsup_settings.hpp) bound to their fields;
/// the first frame's chain has selfSupSettings() on `selfsup`.
const Settings<OnlineParams>& onlineSettings();

struct OnlineStepResult {
  Status status = Status::kNotRun;
  std::string message;   ///< why status is kFailed (first frame: selfsup's message), or why a
                         ///< due LIDAR refresh was skipped (status kOk, lidar_trained false)
  size_t frame = 0;      ///< 0-based count of step() calls
  bool lidar_trained = false;  ///< trained from a LIDAR scan on this frame
  bool retrained = false;      ///< retrained from the self-evaluation on this frame (and kept)
  bool rejected = false;       ///< a retraining was tried and undone by the guard
  double lidar_agreement = -1; ///< share of the frame's LIDAR training pixels the classifier's own
                               ///< morphological mask agrees with (-1: no scan used on this frame)
  size_t lidar_pixels = 0;     ///< LIDAR training pixels painted over the mask (lidar_labels)
  std::string trigger;         ///< "EAFP", "EAFN", "EAF" (the first exceeded), "lidar", or empty
  SelfEvalResult eval;         ///< self-evaluation of the classification before any retraining
  double t_afp = 0, t_afn = 0, t_af = 0;  ///< thresholds in force
  TrainingDatabaseUpdate update;          ///< when retrained
  size_t training_size = 0;               ///< database rows after the frame
  size_t support_vectors = 0;             ///< of the classifier in force after the frame
  cv::Mat mask;        ///< CV_8UC1 255 ground: the refined mask of the frame's final classification
  cv::Mat mask_raw;    ///< decision > 0
  cv::Mat decision;    ///< CV_32F
  cv::Mat fixed_mask;  ///< compare_fixed: the first frame's classifier, refined the same way
  /// first frame / LIDAR frames: the self-supervised run (training pixels, selection, ...)
  std::shared_ptr<const SelfSupResult> selfsup;
  double features_ms = 0, classify_ms = 0, eval_ms = 0, retrain_ms = 0, fixed_ms = 0, total_ms = 0;
  /// The scan's labels on a frame without a refresh: ground stage, eq. (16) labels, painting.
  double lidar_ground_ms = 0, lidar_labels_ms = 0, lidar_paint_ms = 0;
};

class OnlineLearner {
 public:
  /// Throws terramap::Error on invalid params or camera.
  OnlineLearner(const GroundModel& ground_model, const CameraModel& camera, const OnlineParams& params);
  ~OnlineLearner();
  OnlineLearner(const OnlineLearner&) = delete;
  OnlineLearner& operator=(const OnlineLearner&) = delete;

  /// Whether the next step() would use a scan (no classifier yet, or lidar_every frames since
  /// the last LIDAR training): the caller can skip reading scans that are not used.
  bool wantsScan() const;
  /// One frame: a CV_8UC3 image of the camera's size and, optionally, the LIDAR scan of the same
  /// moment (used when wantsScan()). The first call needs a scan; without one, or when the
  /// first frame cannot train (selfsup fails), status is kFailed and the learner stays
  /// untrained (the next call tries again). `camera`, when given, is this frame's calibration
  /// (KITTI gives one a frame): it is used for the frame's LIDAR training and from then on; its
  /// image size must not change. Throws terramap::Error on a wrong image type or size.
  OnlineStepResult step(const cv::Mat& bgr8, const Scan* scan = nullptr, const CameraModel* camera = nullptr);

  /// Retrains now on the training database as it is (what a trigger does: one SVM fit with the
  /// first frame's features, C and gamma, then the dense table); throws when untrained.
  void retrain();
  /// Rows in the training database (0 when untrained).
  size_t trainingSize() const;

  bool trained() const;
  size_t frames() const;       ///< step() calls so far
  size_t retrainings() const;  ///< vision retrainings kept so far (LIDAR trainings not counted)
  size_t rejections() const;   ///< vision retrainings undone by the guard so far
  const VisualModel& model() const;       ///< the classifier in force (throws when untrained)
  const VisualModel& firstModel() const;  ///< the first frame's (throws when untrained)
  const OnlineParams& params() const;     ///< as given (selfsup unscaled)
  /// The self-evaluation in force (its morphology: selfsup's refinement scaled to the image, with
  /// the first frame's horizon); throws when untrained.
  const SelfEvalParams& evalParams() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace terramap
