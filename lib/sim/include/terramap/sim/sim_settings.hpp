#pragma once
// The settings `terramap simulate` takes (ForestParams, StreetParams, RgbdParams), described once
// and without OpenCV (header-only: the executable's flag table includes it); forestSettings(),
// streetSettings() and rgbdSettings() (forest.hpp, street.hpp, rgbd.hpp) bind the ones of their
// scene. Keys are the flags with '_'.
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap::sim {

inline const std::vector<SettingInfo>& simulateSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("seed", T::kInt, "", range::closed(0, 4294967295.0), "random seed (the same seed gives the same bytes)", "1"),
      info("lidar", T::kChoice, "", range::any(),
           "forest: 64-beam spinning scanner, or the paper's tilting 2D scanner (eq. 1)", "spinning",
           {"spinning", "tilting"}),
      info("undergrowth", T::kChoice, "", range::any(),
           "forest: no undergrowth (the default scene), or dense undergrowth", "none", {"none", "dense"}),
  };
  return t;
}

}  // namespace terramap::sim
