#pragma once
// The settings of `terramap observe` (ObserveParams, observer.hpp), described once and without
// OpenCV (header-only: the executable's flag table of the camera command includes it);
// observeSettings() (observer.hpp) binds each to its field. Keys are the flags with '_'.
#include <string>
#include <utility>
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap {

/// Key, type, unit, range, help and default of each (Yi, Song & Cho 2014 sec. 3).
inline const std::vector<SettingInfo>& observeSettingInfo() {
  static const std::vector<SettingInfo> t = [] {
    using T = SettingType;
    using setting::info;
    return std::vector<SettingInfo>{
        // Detection (MOG2, sec. 3.1)
        info("scale", T::kReal, "", range::leftOpen(0, 1), "detection image scale", "0.5"),
        info("history", T::kInt, "frames", range::closed(1, 100000), "MOG2 history", "500"),
        info("var_threshold", T::kReal, "", range::leftOpen(0, 1000), "MOG2 squared Mahalanobis threshold", "16"),
        info("detect_shadows", T::kBool, "", range::any(), "MOG2 shadow detection (shadows are not foreground)", "on"),
        info("min_area", T::kReal, "px", range::closed(1, 1e7), "smallest blob, at the detection scale", "150"),
        info("warmup", T::kInt, "frames", range::closed(0, 100000), "frames that only train the background", "20"),
        // Tracking (Algorithm 1)
        info("max_centre_distance", T::kReal, "", range::leftOpen(0, 5),
             "a detection matches an object within this share of its box diagonal from its predicted centre", "0.8"),
        info("max_size_ratio", T::kReal, "", range::closed(1, 10),
             "... and with width and height each within this ratio of the object's", "1.8"),
        info("max_missed", T::kInt, "frames", range::closed(0, 1000), "an object unmatched this long is finished",
             "10"),
        info("extract_every", T::kInt, "", range::closed(1, 1000),
             "T of Algorithm 1 step 3: paths are extracted every T observations (paper 5)", "5"),
        info("crop_margin", T::kReal, "", range::closed(0, 1),
             "each side of a blob's box grows by this share before the object classifier sees the crop", "0.1"),
        // Paths (Algorithm 2)
        info("min_observations", T::kInt, "", range::closed(1, 100000),
             "M of Algorithm 2: observations that make an object a mover (paper 30)", "30"),
        info("min_span", T::kReal, "", range::closed(0, 1),
             "a path class is usable when its pixels span this share of the image diagonal (paper 0.4)", "0.4"),
        // Terrain data (eq. 5-7) and the terrain SVM (sec. 3.5)
        info("sidewalk", T::kInt, "", range::closed(0, 1000000), "sidewalk training patches (paper 200)", "200"),
        info("road", T::kInt, "", range::closed(0, 1000000), "road training patches (paper 200)", "200"),
        info("background", T::kInt, "", range::closed(0, 1000000), "background training patches (paper 400)", "400"),
        info("lambda", T::kReal, "", range::leftOpen(0, 10),
             "eq. (6): Dist is this many standard deviations of a path class (paper 2)", "2"),
        info("gap_weight", T::kReal, "", range::leftOpen(0, 10),
             "eq. (5): weight w of a cluster's gap to a path class (paper 2)", "2"),
        info("spread", T::kChoice, "", range::any(),
             "path class centre and spread: mean and standard deviation (sd, paper), or median and MAD (robust)", "sd",
             {"sd", "robust"}),
        info("min_feature_sd", T::kReal, "", range::leftOpen(0, 1),
             "floor of the standardisation scale of the eq. (8) features", "0.05"),
        info("seed", T::kInt, "", range::closed(0, 4294967295.0), "random seed of the patch sampling and the folds",
             "1"),
    };
  }();
  return t;
}

}  // namespace terramap
