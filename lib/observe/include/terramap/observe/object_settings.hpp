#pragma once
// The settings of the object classifier's features and training (ObjectFeatureParams,
// ObjectTrainParams, object_classifier.hpp; Yi, Song & Cho 2014 sec. 3.2), described once and
// without OpenCV (header-only: the executable's flag table of `terramap object-train` includes
// it); objectFeatureSettings() and objectTrainSettings() bind each to its field.
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap {

inline const std::vector<SettingInfo>& objectFeatureSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("grid", T::kInt, "", range::closed(1, 8),
           "sub-images per side of the local edge histograms (1 = only the global one)", "4"),
      info("edge_threshold", T::kReal, "", range::leftOpen(0, 1000),
           "eq. (3): a 2x2 block is an edge when its strongest filter response exceeds this", "11"),
      info("shape", T::kBool, "", range::any(),
           "the crop's aspect ratio as a feature (off: in crop sets it is the crop's, not the object's)", "off"),
      info("width", T::kInt, "px", range::closed(8, 512), "width the crop is fitted into", "24"),
      info("height", T::kInt, "px", range::closed(8, 512), "height the crop is fitted into", "32"),
      info("fit", T::kChoice, "", range::any(), "how a crop is fitted: keep its aspect (padded), or stretch",
           "keep-aspect", {"keep-aspect", "stretch"}),
  };
  return t;
}

inline const std::vector<SettingInfo>& objectTrainSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("folds", T::kInt, "", range::closed(2, 50), "cross-validation folds", "10"),
      info("c_grid", T::kReals, "", range::above(0), "candidate C of the cross-validation", "1,10,100,1000"),
      info("gamma_grid", T::kReals, "", range::above(0),
           "candidate gamma of the cross-validation (standardised features)", "0.003,0.01,0.03,0.1,0.3"),
      info("cv_tolerance", T::kReal, "", range::closed(0, 0.1),
           "of the cells this close to the best accuracy, the smallest gamma, then C, wins", "0"),
      info("seed", T::kInt, "", range::closed(0, 4294967295.0), "random seed of the folds", "1"),
      info("weight_by_count", T::kBool, "", range::any(),
           "C of class c is C N / (K N_c): the classes weigh the same whatever their crop counts", "on"),
  };
  return t;
}

}  // namespace terramap
