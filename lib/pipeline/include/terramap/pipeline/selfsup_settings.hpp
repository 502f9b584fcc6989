#pragma once
// The settings of the self-supervised chain (SelfSupParams, selfsup.hpp) and of online learning
// (OnlineParams, online.hpp) that commands take as flags, described once and without OpenCV:
// `terramap selfsup` takes the chain's, `terramap online` its own and the chain's of its first
// frame (select, texture, max_train, horizon_margin). The executable builds its flag tables from
// these lists; selfSupSettings() (selfsup.hpp) and onlineSettings() (online.hpp) bind each to its
// field.
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap {

/// Key, type, unit, range, help and default of each.
const std::vector<SettingInfo>& selfSupSettingInfo();
/// OnlineParams' own settings (Zhou et al. 2012 sec. 7 and what terramap adds), the defaults
/// OnlineParams{}'s (OnlineParams::paper() changes some).
const std::vector<SettingInfo>& onlineSettingInfo();

}  // namespace terramap
