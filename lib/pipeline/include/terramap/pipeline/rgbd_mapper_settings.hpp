#pragma once
// The settings of the RGB-D mapper (RgbdMapperParams, rgbd_mapper.hpp) beyond its odometry's
// (RgbdOdometryParams::settings()): its map's (semantic_map_settings.hpp) and its own, described once and without OpenCV (header-only: the
// executable's flag table of `terramap rgbd-map` includes it); rgbdMapperSettings()
// (rgbd_mapper.hpp) binds each to its field. Keys are the flags with '_'.
#include <vector>

#include "terramap/core/settings.hpp"
#include "terramap/mapping/semantic_map_settings.hpp"

namespace terramap {

inline const std::vector<SettingInfo>& rgbdMapperSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      semanticMapSettingInfo()[0], semanticMapSettingInfo()[1], semanticMapSettingInfo()[2],  // the map's own
      info("map_every", T::kInt, "", range::closed(1, 1000000),
           "fuse every n-th frame into the map (the odometry uses every frame)", "1"),
      info("label_every", T::kInt, "", range::closed(1, 1000000),
           "classify terrain and the ground plane on every n-th frame fused", "1"),
  };
  return t;
}

}  // namespace terramap
