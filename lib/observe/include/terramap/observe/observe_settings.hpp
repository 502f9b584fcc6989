#pragma once
// The settings of `terramap observe` and of the parts it is made of (Yi, Song & Cho 2014 sec. 3),
// described once and without OpenCV (header-only: the executable's flag table of the camera
// command includes it). Each part's list covers its whole Params, whose validate() reads it
// (motionSettings(), trackerSettings(), pathSettings(), terrainDataSettings() bind them);
// observeSettingInfo() picks the ones `observe` takes as flags, and observeSettings()
// (observer.hpp) binds those through the parts. Keys are the flags with '_'.
#include <string>
#include <utility>
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap {

/// MotionParams (MOG2 background subtraction and blobs, sec. 3.1).
inline const std::vector<SettingInfo>& motionSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("scale", T::kReal, "", range::leftOpen(0, 1), "detection image scale", "0.5"),
      info("history", T::kInt, "frames", range::closed(1, 100000), "MOG2 history", "500"),
      info("var_threshold", T::kReal, "", range::leftOpen(0, 1000), "MOG2 squared Mahalanobis threshold", "16"),
      info("detect_shadows", T::kBool, "", range::any(), "MOG2 shadow detection (shadows are not foreground)", "on"),
      info("shadow_threshold", T::kReal, "", range::open(0, 1),
           "MOG2 tau: a shadow is at least this bright relative to the background", "0.4"),
      info("learning_rate", T::kReal, "", range::closed(-1, 1), "MOG2 learning rate (-1 = 1 / history)", "-1"),
      info("open_radius", T::kInt, "px", range::closed(0, 10), "opening radius removing speckle (0 = off)", "0"),
      info("close_radius", T::kInt, "px", range::closed(0, 20), "closing radius joining an object's parts", "2"),
      info("min_area", T::kReal, "px", range::closed(1, 1e7), "smallest blob (full-resolution pixels)", "150"),
      info("max_box_fraction", T::kReal, "", range::leftOpen(0, 1), "largest blob box as a share of the image",
           "0.25"),
      info("min_fill", T::kReal, "", range::closed(0, 1), "smallest share of its box a blob's foreground fills",
           "0.3"),
      info("warmup", T::kInt, "frames", range::closed(0, 100000), "frames that only train the background", "20"),
  };
  return t;
}

/// TrackerParams (Algorithm 1).
inline const std::vector<SettingInfo>& trackerSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("max_centre_distance", T::kReal, "", range::leftOpen(0, 5),
           "a detection matches an object within this share of its box diagonal from its predicted centre", "0.8"),
      info("max_size_ratio", T::kReal, "", range::closed(1, 10),
           "... and with width and height each within this ratio of the object's", "1.8"),
      info("max_missed", T::kInt, "frames", range::closed(0, 1000), "an object unmatched this long is finished",
           "10"),
      info("extract_every", T::kInt, "", range::closed(1, 1000),
           "T of Algorithm 1 step 3: paths are extracted every T observations (paper 5)", "5"),
  };
  return t;
}

/// PathParams (Algorithm 2).
inline const std::vector<SettingInfo>& pathSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("min_observations", T::kInt, "", range::closed(1, 100000),
           "M of Algorithm 2: observations that make an object a mover (paper 30)", "30"),
      info("line_thickness", T::kInt, "px", range::closed(1, 50), "drawn path lines", "1"),
      info("min_span", T::kReal, "", range::closed(0, 1),
           "a path class is usable when its pixels span this share of the image diagonal (paper 0.4)", "0.4"),
      info("min_vote_share", T::kReal, "", range::closed(0, 1),
           "|l| / n below this makes an object neither human nor vehicle", "0"),
  };
  return t;
}

/// TerrainDataParams (the training patches from the paths and the background, eq. 5-7).
inline const std::vector<SettingInfo>& terrainDataSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("patch", T::kInt, "px", range::closed(4, 64), "patch edge (paper 12)", "12"),
      info("sidewalk", T::kInt, "", range::closed(0, 1000000), "sidewalk training patches (paper 200)", "200"),
      info("road", T::kInt, "", range::closed(0, 1000000), "road training patches (paper 200)", "200"),
      info("background", T::kInt, "", range::closed(0, 1000000), "background training patches (paper 400)", "400"),
      info("candidates", T::kInt, "", range::closed(1, 100000), "global random background candidates", "1500"),
      info("lambda", T::kReal, "", range::leftOpen(0, 10),
           "eq. (6): Dist is this many standard deviations of a path class (paper 2)", "2"),
      info("spread", T::kChoice, "", range::any(),
           "path class centre and spread: mean and standard deviation (sd, paper), or median and MAD (robust)", "sd",
           {"sd", "robust"}),
      info("min_feature_sd", T::kReal, "", range::leftOpen(0, 1),
           "floor of the standardisation scale of the eq. (8) features", "0.05"),
      info("gap_weight", T::kReal, "", range::leftOpen(0, 10),
           "eq. (5): weight w of a cluster's gap to a path class (paper 2)", "2"),
      info("edge_threshold", T::kReal, "", range::leftOpen(0, 1000), "eq. (8) edge threshold", "24"),
      info("exclude_paths", T::kBool, "", range::any(), "a candidate whose patch covers a path pixel is not one",
           "on"),
      info("seed", T::kInt, "", range::closed(0, 4294967295.0), "random seed of the patch sampling", "1"),
  };
  return t;
}

/// The settings `observe` takes as flags, in the order its help shows them: picked from the parts'
/// lists above (their descriptions), plus its own crop_margin and seed.
inline const std::vector<SettingInfo>& observeSettingInfo() {
  static const std::vector<SettingInfo> t = [] {
    using setting::info;
    using T = SettingType;
    const auto pick = [](const std::vector<SettingInfo>& from, std::initializer_list<const char*> keys,
                         std::vector<SettingInfo>& to) {
      for (const char* k : keys) to.push_back(setting::findInfo(from, k));
    };
    std::vector<SettingInfo> v;
    pick(motionSettingInfo(), {"scale", "history", "var_threshold", "detect_shadows", "min_area", "warmup"}, v);
    pick(trackerSettingInfo(), {"max_centre_distance", "max_size_ratio", "max_missed", "extract_every"}, v);
    v.push_back(info("crop_margin", T::kReal, "", range::closed(0, 1),
                     "each side of a blob's box grows by this share before the object classifier sees the crop",
                     "0.1"));
    v.push_back(info("skip_border_blobs", T::kBool, "", range::any(),
                     "blobs touching the image border are tracked but not classified (part of the object is out of "
                     "view)",
                     "on"));
    pick(pathSettingInfo(), {"min_observations", "min_span"}, v);
    pick(terrainDataSettingInfo(), {"sidewalk", "road", "background", "lambda", "gap_weight", "spread", "min_feature_sd"},
         v);
    v.push_back(info("seed", T::kInt, "", range::closed(0, 4294967295.0),
                     "random seed of the patch sampling and the folds", "1"));
    return v;
  }();
  return t;
}

}  // namespace terramap
