#pragma once
// The self-supervised visual ground classifier (Zhou et al. 2012 §6.2): the 15 candidate visual
// features sampled at the LIDAR training pixels, AdaBoost with a fuzzy-SVM weak learner selecting
// 5 of them (Algorithm 1), then an RBF SVM on the selected features with C and gamma chosen by
// cross-validation on the training pixels. Dense prediction of every pixel is in
// dense_classifier.hpp.
#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/learning/feature_selection.hpp"
#include "terramap/learning/svm.hpp"
#include "terramap/vision/training_set.hpp"
#include "terramap/vision/visual_features.hpp"

namespace terramap {

struct VisualTrainParams {
  VisualFeatureParams features;
  /// Algorithm 1: select 5 (paper), weak learner RBF fuzzy SVM (C 10, gamma 1 on standardised
  /// units), boosted on at most 1500 pixels.
  FeatureSelectionParams selection;
  /// Candidate C and gamma (gamma on standardised features) for the final RBF SVM, by
  /// cv_folds-fold cross-validation. Each value > 0, grids non-empty.
  std::vector<double> C_grid{1.0, 10.0, 100.0};
  std::vector<double> gamma_grid{0.1, 0.3, 1.0};
  /// Parsimony: of the cells within cv_tolerance of the best CV accuracy, the one of smallest
  /// gamma, then smallest C, wins (the smoothest decision function the data allow; it is also
  /// the one the dense table interpolates best). 0 = the best cell (ties: the earlier). [0, 0.1].
  double cv_tolerance = 0.01;
  /// Folds of the cross-validation; [2, 20].
  int cv_folds = 5;
  /// Pixels the cross-validation runs on (class-stratified subset, fixed seed); >= 50.
  size_t cv_max_samples = 1500;
  /// Pixels the final SVM is trained on (class-stratified subset); >= 50. The dense prediction
  /// cost grows with the support vectors, which grow with this.
  size_t max_train_samples = 3000;
  /// Class balance (beyond the paper): the cross-validation and the final SVM train on equal
  /// numbers of ground and non-ground pixels (each class up to half of cv_max_samples /
  /// max_train_samples, the larger class subsampled) instead of a class-stratified subset, as
  /// Algorithm 1 already weighs the two classes equally (initial weights 1/(2m), 1/(2l)). The
  /// decision then does not lean to whichever class the scan happened to label more pixels of.
  /// false = stratified (this struct's default); SelfSupParams turns it on.
  bool balance_classes = false;
  /// Texture candidates (beyond the paper): Algorithm 1 also weighs the three local standard
  /// deviations (std3, std7, std11: visual_features.hpp) beside the paper's 15 features. false =
  /// the paper's 15 candidates (this struct's default); SelfSupParams turns it on.
  bool texture = false;
  /// Fewer training pixels of either class than this fails the training ("too few"); >= 5.
  size_t min_class_pixels = 30;
  unsigned seed = 1;
  /// Its own settings (visual_train_settings.hpp; the parts have theirs: features, selection).
  static const Settings<VisualTrainParams>& settings();
  void validate() const;
};

/// A trained visual classifier: which features, how they are computed, and the SVM on them.
struct VisualModel {
  VisualFeatureParams features;
  std::vector<int> selected;  ///< indices into visualFeatureNames(), SVM column order
  SvmModel svm;

  /// Text file "terramap-visual-model 1" with the feature names and the SVM block.
  std::string serialize() const;
  /// Parses serialize() output; throws terramap::Error naming the problem (and the key): no
  /// final newline (a file cut inside its last number), a key unknown or given twice, a number
  /// that is not a strict decimal, haar_sizes / smoothing out of VisualFeatureParams' ranges, an
  /// unknown or repeated feature name, an SVM that is not rbf, whose size differs from the
  /// feature list, or whose values are invalid (SvmModel::deserialize: gamma, C > 0, ...).
  static VisualModel deserialize(const std::string& text);
};

struct VisualTrainResult {
  Status status = Status::kNotRun;
  std::string message;  ///< why status is kFailed
  size_t ground_pixels = 0, non_ground_pixels = 0;  ///< training pixels given
  size_t train_samples = 0, support_vectors = 0;
  FeatureSelectionResult selection;
  std::vector<CvCell> cv;  ///< every cell, grid order (C outer)
  double C = 0, gamma = 0, cv_accuracy = 0, train_accuracy = 0;
  double features_ms = 0, selection_ms = 0, cv_ms = 0, train_ms = 0, total_ms = 0;
};

/// The 18 feature values of every training pixel: row k = maps[f].at(pixels[k].v, pixels[k].u),
/// f = 0..17 (maps as computeVisualFeatures gives them, 18 entries; a map not computed, empty,
/// samples as 0, and at least one map must be present). Labels in `y`.
void sampleVisualFeatures(const std::vector<cv::Mat>& maps, const std::vector<TrainingPixel>& pixels,
                          std::vector<float>& X, std::vector<int8_t>& y);

/// Trains `model` on the image and its training pixels (Algorithm 1, then the RBF SVM).
/// Too few pixels of a class gives status kFailed with a message naming the counts; an empty
/// or non-CV_8UC3 image, a pixel outside the image or invalid params throw terramap::Error.
VisualTrainResult trainVisualModel(const cv::Mat& bgr8, const std::vector<TrainingPixel>& pixels,
                                   const VisualTrainParams& params, VisualModel& model);

/// As trainVisualModel, but on the given features (indices into visualFeatureNames(), no
/// duplicates) instead of selecting them: how the paper's "all features" and "remaining
/// features" classifiers (Fig. 14) are trained. result.selection is left empty.
VisualTrainResult trainVisualModelOn(const cv::Mat& bgr8, const std::vector<TrainingPixel>& pixels,
                                     const VisualTrainParams& params, const std::vector<int>& features,
                                     VisualModel& model);

}  // namespace terramap
