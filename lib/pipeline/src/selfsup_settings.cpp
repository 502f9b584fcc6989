#include "terramap/pipeline/selfsup_settings.hpp"

#include "terramap/geometry/tin.hpp"
#include "terramap/pipeline/ground.hpp"
#include "terramap/vision/visual_train_settings.hpp"  // header-only, OpenCV-free

namespace terramap {

using setting::info;

const std::vector<SettingInfo>& selfSupSettingInfo() {
  static const std::vector<SettingInfo> t = [] {
    return std::vector<SettingInfo>{
        info("select", SettingType::kInt, "", range::closed(1, 18),
             "features AdaBoost selects of the 15 candidates (18 with texture; paper 5)", "5"),
        setting::findInfo(visualTrainSettingInfo(), "texture"),
        setting::renamed(setting::findInfo(visualTrainSettingInfo(), "max_train_samples"), "max_train",
                         "pixels the SVM is trained on (at most; as many ground as non-ground)"),
        info("horizon_margin", SettingType::kReal, "", range::any(),
             "refinement: no ground above the ground plane's horizon by more than this x image height (negative = off)",
             "0.03"),
        setting::findInfo(trainingSetSettingInfo(), "occlusion_radius"),
        setting::renamed(setting::findInfo(TinLabelParams::settings(), "t1"), "t1",
                         "eq. (16) T1: points this far above the TIN are non-ground training pixels", "0.3"),
        setting::renamed(setting::findInfo(TinLabelParams::settings(), "t2"), "t2",
                         "eq. (16) T2: points at most this far above the TIN are ground training pixels", "0.03"),
        setting::renamed(setting::findInfo(trainingSetSettingInfo(), "min_purity"), "min_purity", {}, "0.5"),
        // The LIDAR stage's low-outlier seed check, described as GroundParams describes it, on by default.
        setting::renamed(setting::findInfo(GroundParams::settings(), "low_outlier_radius"), "low_outlier_radius", {}, "3"),
        setting::renamed(setting::findInfo(GroundParams::settings(), "low_outlier_depth"), "low_outlier_depth", {}, "0.35"),
        info("refine_mask", SettingType::kBool, "", range::any(),
             "refine the mask (sec. 7.1.1: the largest ground region and those the LIDAR supports kept, holes "
             "filled); off: the classifier's plain per-pixel mask",
             "on"),
        info("scale_to_image", SettingType::kBool, "", range::any(),
             "scale the pixel sizes (Haar windows, smoothing, purity radius, decision box) to the image width, "
             "640 pixels the reference; off: the values as set",
             "on"),
    };
  }();
  return t;
}

}  // namespace terramap
