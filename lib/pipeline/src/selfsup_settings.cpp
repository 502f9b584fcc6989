#include "terramap/pipeline/selfsup_settings.hpp"

namespace terramap {

using setting::info;

const std::vector<SettingInfo>& selfSupSettingInfo() {
  static const std::vector<SettingInfo> t = [] {
    return std::vector<SettingInfo>{
        info("select", SettingType::kInt, "", range::closed(1, 18),
             "features AdaBoost selects of the 15 candidates (18 with texture; paper 5)", "5"),
        info("texture", SettingType::kBool, "", range::any(),
             "texture candidates beyond the paper: the local standard deviations std3, std7 and std11 join the 15 "
             "colour and Haar features AdaBoost selects from",
             "off"),
        info("max_train", SettingType::kInt, "", range::closed(50, 10000000),
             "pixels the SVM is trained on (at most; as many ground as non-ground)", "3000"),
        info("horizon_margin", SettingType::kReal, "", range::any(),
             "refinement: no ground above the ground plane's horizon by more than this x image height (negative = off)",
             "0.03"),
        info("occlusion_radius", SettingType::kInt, "px", range::closed(0, 20), "occlusion test neighbourhood", "2"),
        info("t1", SettingType::kReal, "m", range::above(0),
             "eq. (16) T1: points this far above the TIN are non-ground training pixels", "0.3"),
        info("t2", SettingType::kReal, "m", range::atLeast(0),
             "eq. (16) T2: points at most this far above the TIN are ground training pixels", "0.03"),
        info("min_purity", SettingType::kReal, "", range::closed(0, 1),
             "label purity test: share of nearby projected points with the same label (0 = off)", "0.5"),
    };
  }();
  return t;
}

const std::vector<SettingInfo>& onlineSettingInfo() {
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("lidar_every", T::kInt, "", range::closed(0, 1000000),
           "also retrain from the LIDAR scan every K frames (0 = at the first frame, then only when refresh_drop "
           "finds the classifier worse; with refresh_drop 0 the paper's setting)",
           "0"),
      info("margin", T::kReal, "", range::closed(0, 1),
           "retrain when EAFP, EAFN or EAF (eq. 17-19) exceeds the first frame's value + this (paper 0.02)", "0.02"),
      info("capacity", T::kInt, "", range::closed(50, 1000000),
           "training database rows at most (sec. 7.2; the command's default: max_train)", "3000"),
      info("boundary_px", T::kInt, "px", range::closed(0, 1000),
           "no retraining candidates nearer than this to the morphological boundary (paper 20)", "20"),
      info("candidates", T::kChoice, "", range::any(),
           "retraining candidates: holes (the filled holes, as ground) or both (also the removed ground regions, as "
           "non-ground: the paper's sec. 7.1.2)",
           "holes", {"holes", "both"}),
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
  };
  return t;
}

}  // namespace terramap
