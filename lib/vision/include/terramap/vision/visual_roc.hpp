#pragma once
// Zhou et al. 2012 Fig. 14: how much the AdaBoost selection is worth. On one image and its LIDAR
// training pixels, RBF SVMs on the selected features, on all 15 and on the remaining ones are
// compared by their ROC curves over a regular sample of the truth pixels (each classifier
// evaluated exactly, no table).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/learning/metrics.hpp"
#include "terramap/vision/training_set.hpp"
#include "terramap/vision/visual_classifier.hpp"

namespace terramap {

struct FeatureSetRocParams {
  /// Truth pixels sampled (every k-th evaluated pixel in row order); [100, 10^8].
  size_t roc_pixels = 100000;
  /// Each setting described once (visual_train_settings.hpp): visual-eval's --roc-pixels.
  static const Settings<FeatureSetRocParams>& settings();
  void validate() const;
};

struct FeatureSetRoc {
  std::string name;           ///< "selected", "all", "remaining"
  std::vector<int> features;  ///< VisualFeature indices the classifier uses
  RocCurve curve;
  double accuracy = 0;        ///< at decision 0, on the sample
  size_t support_vectors = 0;
  double ms = 0;              ///< training (none for "selected": the given model) and scoring
};

struct FeatureSetRocResult {
  Status status = Status::kNotRun;
  std::string message;  ///< why status is kFailed (a comparison classifier could not be trained)
  size_t sampled = 0;   ///< truth pixels in the sample
  std::vector<FeatureSetRoc> sets;  ///< selected, all, remaining (a set with no feature left out)
};

/// The comparison on `bgr8` (CV_8UC3) with the training pixels `pixels` and `selected` (the
/// selfsup model: its features and its SVM; the others are trained with its feature settings).
/// `truth`: CV_8UC1 of the image's size, 1 ground, 0 non-ground, 2 left out. Throws
/// terramap::Error on sizes or types that differ, invalid params, or a truth with one class only
/// in the sample.
FeatureSetRocResult compareFeatureSets(const cv::Mat& bgr8, const std::vector<TrainingPixel>& pixels,
                                       const VisualModel& selected, const cv::Mat& truth,
                                       const FeatureSetRocParams& params = {});

}  // namespace terramap
