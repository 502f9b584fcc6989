#pragma once
// The settings of the visual classifier's training (VisualTrainParams, visual_classifier.hpp;
// Zhou et al. 2012 sec. 5-6) and of the LIDAR training set (TrainingSetParams, training_set.hpp;
// sec. 4 and eq. 16) and of the Fig. 14 feature-set comparison, described once and without OpenCV (header-only: the self-supervised chain's
// description, which the executable's flag tables read, takes some of them).
// VisualTrainParams::settings() and TrainingSetParams::settings() bind them; each validate() reads
// them.
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap {

inline const std::vector<SettingInfo>& visualTrainSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("C_grid", T::kReals, "", range::above(0), "candidate C of the final RBF SVM, by cross-validation", "1,10,100"),
      info("gamma_grid", T::kReals, "", range::above(0),
           "candidate gamma of the final RBF SVM (standardised features), by cross-validation", "0.1,0.3,1"),
      info("cv_tolerance", T::kReal, "", range::closed(0, 0.1),
           "parsimony: of the cells within this of the best CV accuracy, the smallest gamma, then C, wins (0 = the "
           "best cell)",
           "0.01"),
      info("cv_folds", T::kInt, "", range::closed(2, 20), "folds of the cross-validation", "5"),
      info("cv_max_samples", T::kInt, "", range::closed(50, 10000000), "pixels the cross-validation runs on", "1500"),
      info("max_train_samples", T::kInt, "", range::closed(50, 10000000),
           "pixels the final SVM is trained on (at most; a class-stratified subset)", "3000"),
      info("balance_classes", T::kBool, "", range::any(),
           "the cross-validation and the SVM train on as many ground as non-ground pixels (beyond the paper)", "off"),
      info("texture", T::kBool, "", range::any(),
           "texture candidates beyond the paper: the local standard deviations std3, std7 and std11 join the 15 "
           "colour and Haar features AdaBoost selects from",
           "off"),
      info("min_class_pixels", T::kInt, "", range::atLeast(5), "fewer training pixels of a class fail the training",
           "30"),
      info("seed", T::kInt, "", range::closed(0, 4294967295.0), "seed of the subsets and the folds", "1"),
  };
  return t;
}

inline const std::vector<SettingInfo>& trainingSetSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("occlusion_radius", T::kInt, "px", range::closed(0, 20),
           "occlusion test: a point is dropped when a nearer point projects within this (Chebyshev) distance", "2"),
      info("occlusion_depth_margin", T::kReal, "m", range::atLeast(0),
           "occlusion test: ... and is nearer by more than this", "0.5"),
      info("ground_occluded_by_obstacles_only", T::kBool, "", range::any(),
           "occlusion test: a ground point is occluded only by a nearer non-ground point (beyond the paper)", "off"),
      info("purity_radius", T::kInt, "px", range::closed(0, 200),
           "label purity test: the neighbourhood of a labelled point (0 = off)", "0"),
      info("min_purity", T::kReal, "", range::closed(0, 1),
           "label purity test: share of nearby projected points with the same label (0 = off)", "0"),
  };
  return t;
}

/// The Fig. 14 comparison of feature sets (FeatureSetRocParams, visual_roc.hpp).
inline const std::vector<SettingInfo>& featureSetRocSettingInfo() {
  static const std::vector<SettingInfo> t = {
      setting::info("roc_pixels", SettingType::kInt, "", range::closed(100, 100000000),
                    "truth pixels sampled (a regular sample) for the ROC curves", "100000"),
  };
  return t;
}

}  // namespace terramap
