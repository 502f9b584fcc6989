#pragma once
// The settings of the terrain classifier's training (TerrainClassifierParams,
// terrain_classifier.hpp; Yi, Song & Cho 2014 sec. 3.4-3.5), described once and without OpenCV
// (header-only: the executable's flag table of `terramap terrain-train` includes it);
// terrainClassifierSettings() (terrain_classifier.hpp) binds each to its field.
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap {

inline const std::vector<SettingInfo>& terrainClassifierSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("patch", T::kInt, "px", range::closed(4, 64), "patch edge (paper 12)", "12"),
      info("stride", T::kInt, "px", range::closed(1, 64),
           "patch grid step of dense classification stored in the model, at most the patch", "6"),
      info("fill", T::kChoice, "", range::any(),
           "pixel class from the grid: majority of the covering patches (vote), or the nearest patch", "vote",
           {"vote", "nearest"}),
      info("edge_threshold", T::kReal, "", range::leftOpen(0, 1000),
           "eq. (3): a 2x2 block is an edge when its strongest filter response exceeds this (grey levels)", "24"),
      info("folds", T::kInt, "", range::closed(2, 20), "cross-validation folds", "5"),
      info("c_grid", T::kReals, "", range::above(0), "candidate C of the cross-validation", "1,10,100"),
      info("gamma_grid", T::kReals, "", range::above(0),
           "candidate gamma of the cross-validation (standardised features)", "0.03,0.1,0.3,1"),
      info("cv_tolerance", T::kReal, "", range::closed(0, 0.1),
           "of the cells this close to the best accuracy, the smallest gamma, then C, wins", "0.01"),
      info("seed", T::kInt, "", range::closed(0, 4294967295.0), "random seed of the patch sampling and the folds",
           "1"),
      info("weight_by_count", T::kBool, "", range::any(),
           "C of class c is C N / (K N_c): the classes weigh the same whatever their patch counts (sec. 3.5)", "on"),
      info("min_class_patches", T::kInt, "", range::atLeast(2),
           "a class with fewer training patches is left out (a 2-class model)", "5"),
  };
  return t;
}

}  // namespace terramap
