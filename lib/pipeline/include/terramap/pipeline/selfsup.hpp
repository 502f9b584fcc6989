#pragma once
// The self-supervised visual pipeline (Zhou et al. 2012 §6): LIDAR ground estimation -> TIN
// heights -> eq. (16) three-way labels projected into the camera image (training pixels) ->
// AdaBoost + fuzzy-SVM feature selection -> RBF SVM -> dense classification of every pixel.
// No file I/O: the caller reads the scan, image and calibration and writes the outputs.
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/geometry/camera.hpp"
#include "terramap/pipeline/ground.hpp"
#include "terramap/vision/dense_classifier.hpp"
#include "terramap/vision/mask_refine.hpp"
#include "terramap/vision/training_set.hpp"
#include "terramap/vision/visual_classifier.hpp"

namespace terramap {

struct SelfSupParams {
  SelfSupParams();
  /// Training pixels. Defaults beyond the paper: T1 = 0.3 m (the vehicle ground model's
  /// ground_above: a bush 0.3-1 m tall is an obstacle, not "uncertain"; the paper's 1.0 m is
  /// TinLabelParams' default), T2 = 0.03 m (the paper's 0.01 m is below the range noise of the
  /// scanners used here: the TIN runs through column minima, so most ground returns lie 1-5 cm
  /// above it) and the label purity test at min_purity 0.5. The figures: docs/results/defaults.md.
  TrainingSetParams training;
  /// Low-outlier seed check of the LIDAR stage (GroundParams::low_outlier_radius /
  /// low_outlier_depth, a terramap addition, not in the paper), applied to a copy of the ground
  /// model when the model's own check is off (radius 0, as in the shipped vehicle model): a
  /// seed more than low_outlier_depth below the median of the column minima within
  /// low_outlier_radius is dropped. A return from below the ground surface (multipath, the
  /// mirror images of a car ahead) otherwise becomes a TIN vertex metres too low, and the ground
  /// around it, standing metres above that TIN, is labelled non-ground. Defaults 3 m (the
  /// airborne model's radius) and 0.35 m (docs/results/defaults.md). Radius in [0, 50] m (0 = the
  /// model's setting is used as it is), depth > 0.
  double low_outlier_radius = 3.0;
  double low_outlier_depth = 0.35;
  /// Visual training. Default beyond the paper: visual.balance_classes = true (the SVM trains on
  /// as many ground as non-ground pixels; a scene with two to three times more non-ground than ground
  /// training pixels otherwise pulls the decision onto the ground's rarer looks, e.g. shade).
  VisualTrainParams visual;
  DenseClassifierParams dense;
  MaskRefineParams refine;
  /// Refine the mask (paper §7.1.1 morphology, see mask_refine.hpp); mask_raw keeps the plain one.
  /// Defaults: besides the largest ground region, every region holding at least 20 LIDAR ground
  /// training pixels is kept (refine.min_support).
  bool refine_mask = true;
  /// Horizon constraint: a plane is fitted (least squares) to the 3D points of the ground
  /// training pixels; no pixel more than horizon_margin x image height above its horizon is
  /// ground. Negative = off. [0, 1] otherwise.
  double horizon_margin = 0.03;
  /// Scale the pixel sizes to the image width (640-pixel reference): visual.features by
  /// scaledVisualFeatureParams, training.purity_radius = width / 160, refine.decision_smoothing
  /// by scaledDecisionSmoothing. false: the values set here are used as they are.
  bool scale_to_image = true;
  void validate() const;
};

/// The pixel sizes scale_to_image picks for an image `width` pixels wide (applied to a copy).
SelfSupParams scaledSelfSupParams(SelfSupParams p, int width);

/// selfSupSettingInfo() (selfsup_settings.hpp) bound to the fields of SelfSupParams: the flags
/// of `terramap selfsup` and `terramap online` are parsed through these.
const Settings<SelfSupParams>& selfSupSettings();

struct SelfSupResult {
  Status status = Status::kNotRun;
  std::string message;  ///< why status is kFailed (e.g. "no LIDAR point in view")
  GroundResult ground;
  TrainingSetResult training;
  VisualTrainResult visual;
  DenseResult dense;
  VisualModel model;
  MaskRefineResult refine;
  bool have_horizon = false;
  Eigen::Vector3d horizon = Eigen::Vector3d::Zero();  ///< a u + b v + c > 0 on the ground side
  SelfSupParams used;  ///< the parameters after scaling to the image
  cv::Mat mask;      ///< CV_8UC1, image size: 255 ground, 0 non-ground (refined when asked)
  cv::Mat mask_raw;  ///< the classifier's own per-pixel mask (decision > 0)
  cv::Mat decision;  ///< CV_32F decision values (> 0 ground)
  /// The dense classifier built for `model` (its table): online learning keeps it instead of
  /// building the same table again.
  std::shared_ptr<DenseClassifier> classifier;
  double table_ms = 0;  ///< building the dense classifier's table
  double total_ms = 0;
};

/// The ground model the LIDAR stage runs with: `model`, with the low-outlier seed check of
/// `params` when the model has none of its own.
GroundModel selfSupGroundModel(const GroundModel& model, const SelfSupParams& params);

/// Runs the whole chain on one scan and its image. Throws terramap::Error when the image is not
/// CV_8UC3, when its size differs from the camera's ("image is 1242x375, the calibration says
/// 1224x370"), or on invalid params. Data that cannot train a classifier (ground estimation
/// failing, no LIDAR point in view, too few training pixels of a class) gives status kFailed
/// with a one-line message.
SelfSupResult runSelfSupervised(const Scan& scan, const GroundModel& ground_model,
                                const CameraModel& camera, const cv::Mat& bgr8,
                                const SelfSupParams& params);

}  // namespace terramap
