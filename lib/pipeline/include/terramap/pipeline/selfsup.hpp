#pragma once
// The self-supervised visual pipeline (Zhou et al. 2012 §6): LIDAR ground estimation -> TIN
// heights -> eq. (16) three-way labels projected into the camera image (training pixels) ->
// AdaBoost + fuzzy-SVM feature selection -> RBF SVM -> dense classification of every pixel.
// No file I/O: the caller reads the scan, image and calibration and writes the outputs.
#include <string>

#include <opencv2/core.hpp>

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
  /// TinLabelParams' default) and the label purity test at min_purity 0.5.
  TrainingSetParams training;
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
  double table_ms = 0;  ///< building the dense classifier's table
  double total_ms = 0;
};

/// Runs the whole chain on one scan and its image. Throws terramap::Error when the image is not
/// CV_8UC3, when its size differs from the camera's ("image is 1242x375, the calibration says
/// 1224x370"), or on invalid params. Data that cannot train a classifier (ground estimation
/// failing, no LIDAR point in view, too few training pixels of a class) gives status kFailed
/// with a one-line message.
SelfSupResult runSelfSupervised(const Scan& scan, const GroundModel& ground_model,
                                const CameraModel& camera, const cv::Mat& bgr8,
                                const SelfSupParams& params);

}  // namespace terramap
