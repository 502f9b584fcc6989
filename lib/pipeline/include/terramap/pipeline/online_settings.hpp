#pragma once
// The settings of online learning (OnlineParams, online.hpp; Zhou et al. 2012 sec. 7 and what
// terramap adds), described once and without OpenCV (header-only: the executable's flag table of
// `terramap online` includes it): its own, and those of its parts in lib/vision (the
// self-evaluation's and the training database's descriptions, online_parts_settings.hpp, with
// OnlineParams' defaults). onlineSettings() (online.hpp) binds them. The defaults are
// OnlineParams{}'s; OnlineParams::paper() changes some.
#include <string>
#include <vector>

#include "terramap/core/settings.hpp"
#include "terramap/vision/online_parts_settings.hpp"

namespace terramap {

/// The self-supervised chain's settings (selfSupSettingInfo()) `online` takes for its first frame
/// and every reselecting refresh: its flags and its params.yaml.
inline const std::vector<std::string>& onlineSelfSupKeys() {
  static const std::vector<std::string> k = {"select", "texture", "max_train", "horizon_margin"};
  return k;
}

inline const std::vector<SettingInfo>& onlineSettingInfo() {
  using setting::info;
  using T = SettingType;
  // A part's own description (its range and help), with OnlineParams' default where it differs,
  // and what online adds to its help.
  const auto part = [](const std::vector<SettingInfo>& from, const char* key, const char* def = nullptr,
                       const char* more = nullptr) {
    SettingInfo s = setting::findInfo(from, key);
    if (def) s.default_text = def;
    if (more) s.help += more;
    return s;
  };
  static const std::vector<SettingInfo> t = {
      info("lidar_every", T::kInt, "", range::closed(0, 1000000),
           "also retrain from the LIDAR scan every K frames (0 = at the first frame, then only when refresh_drop "
           "finds the classifier worse; with refresh_drop 0 the paper's setting)",
           "0"),
      info("margin", T::kReal, "", range::closed(0, 1),
           "retrain when EAFP, EAFN or EAF (eq. 17-19) exceeds the first frame's value + this (paper 0.02)", "0.02"),
      part(trainingDatabaseSettingInfo(), "capacity", nullptr, "; the command's default: max_train"),
      part(selfEvalSettingInfo(), "boundary_px"),
      part(selfEvalSettingInfo(), "candidates", "holes"),  // OnlineParams: the filled holes only
      info("refresh", T::kChoice, "", range::any(),
           "what a LIDAR refresh does: reselect (the whole selfsup chain on the frame: features, C and gamma, "
           "horizon) or keep (frame 0's features, C, gamma and horizon; one SVM fit)",
           "reselect", {"reselect", "keep"}),
      info("refresh_drop", T::kReal, "", range::closed(0, 1),
           "also refresh when the classifier agrees with the scan's training pixels by more than this less than on "
           "the last LIDAR training frame (0 = off)",
           "0.1"),
      info("refresh_min_gap", T::kInt, "", range::closed(1, 1000000),
           "frames between such a refresh and the last LIDAR training, at least", "3"),
      info("refresh_samples", T::kInt, "", range::closed(50, 100000),
           "pixels a reselecting refresh's AdaBoost selection and cross-validation run on", "400"),
      info("lidar_labels", T::kBool, "", range::any(),
           "on every frame with a scan, the scan's labels override the mask where it hits (the scans of those "
           "frames are then read)",
           "on"),
      info("lidar_label_radius", T::kInt, "px", range::closed(-1, 64),
           "how far each LIDAR label is widened along its image row (-1 = image width / 640)", "-1"),
      info("lidar_label_t1", T::kReal, "m", range::leftOpen(0, 2),
           "a scan point more than this above the TIN is an obstacle label (the training pixels keep t1)", "0.15"),
      info("guard", T::kBool, "", range::any(),
           "undo a retraining that makes the frame worse (less agreement with its scan's labels, or a larger EAF "
           "without a scan)",
           "on"),
      // Not flags of `online` (--fixed is a bare flag that turns `fixed` on; the command sets
      // compare_fixed itself): library and binding users set them.
      info("own_morphology", T::kBool, "", range::any(),
           "the self-evaluation keeps its own morphology settings, not the selfsup refinement's", "off"),
      info("keep_horizon", T::kBool, "", range::any(),
           "later frames' morphology keeps the last LIDAR training's horizon constraint", "on"),
      info("fixed", T::kBool, "", range::any(), "never retrain after the first frame (the paper's fixed classifier)",
           "off"),
      info("reclassify", T::kBool, "", range::any(),
           "after a retraining, classify the frame again with the new classifier (the guard needs it)", "on"),
      info("compare_fixed", T::kBool, "", range::any(),
           "also classify every frame with the first frame's classifier, to compare the two", "off"),
  };
  return t;
}

}  // namespace terramap
