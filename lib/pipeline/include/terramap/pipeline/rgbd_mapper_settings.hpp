#pragma once
// The settings of the RGB-D mapper (RgbdMapperParams, rgbd_mapper.hpp) beyond its odometry's
// (RgbdOdometryParams::settings()), described once and without OpenCV (header-only: the
// executable's flag table of `terramap rgbd-map` includes it); rgbdMapperSettings()
// (rgbd_mapper.hpp) binds each to its field. Keys are the flags with '_'.
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap {

inline const std::vector<SettingInfo>& rgbdMapperSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("voxel", T::kReal, "m", range::leftOpen(0.001, 1), "map voxel edge", "0.02"),
      info("map_max_depth", T::kReal, "m", range::above(0), "depth beyond this is not fused into the map", "6"),
      info("pixel_stride", T::kInt, "", range::closed(1, 16), "fuse every n-th pixel in each direction", "2"),
      info("map_every", T::kInt, "", range::closed(1, 1000000),
           "fuse every n-th frame into the map (the odometry uses every frame)", "1"),
      info("label_every", T::kInt, "", range::closed(1, 1000000),
           "classify terrain and the ground plane on every n-th frame fused", "1"),
  };
  return t;
}

}  // namespace terramap
