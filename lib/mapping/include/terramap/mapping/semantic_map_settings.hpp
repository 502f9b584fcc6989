#pragma once
// The settings of the semantic voxel map (SemanticMapParams, semantic_map.hpp; Yi, Song & Cho 2014
// sec. 4.3), described once and without OpenCV (header-only: the RGB-D mapper's table and the
// executable's flag table of `terramap rgbd-map` read it). semanticMapSettings() binds it;
// validate() reads it. The keys are rgbd-map's flags with '_'.
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap {

inline const std::vector<SettingInfo>& semanticMapSettingInfo() {
  using setting::info;
  using T = SettingType;
  static const std::vector<SettingInfo> t = {
      info("voxel", T::kReal, "m", range::leftOpen(0.001, 1), "map voxel edge", "0.02"),
      info("map_max_depth", T::kReal, "m", range::above(0), "depth beyond this is not fused into the map", "6"),
      info("pixel_stride", T::kInt, "", range::closed(1, 16), "fuse every n-th pixel in each direction", "2"),
  };
  return t;
}

}  // namespace terramap
