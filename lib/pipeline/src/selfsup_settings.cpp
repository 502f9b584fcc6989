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

}  // namespace terramap
