#pragma once
// The settings of the self-supervised chain (SelfSupParams, selfsup.hpp) that commands take as
// flags, described once and without OpenCV: `terramap selfsup` takes them all, `terramap online`
// the ones of its first frame (select, texture, max_train, horizon_margin). The executable builds
// both flag tables from this list; selfSupSettings() (selfsup.hpp) binds each to its field.
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap {

/// Key, type, unit, range, help and default of each.
const std::vector<SettingInfo>& selfSupSettingInfo();
// OnlineParams' settings: onlineSettingInfo(), online_settings.hpp.

}  // namespace terramap
