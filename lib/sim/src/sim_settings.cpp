// The settings tables of the simulated scenes (sim_settings.hpp): the described settings bound to
// each scene's Params.
#include "terramap/sim/sim_settings.hpp"

#include "terramap/core/error.hpp"
#include "terramap/sim/forest.hpp"
#include "terramap/sim/rgbd.hpp"
#include "terramap/sim/street.hpp"

namespace terramap::sim {

const Settings<ForestParams>& forestSettings() {
  using P = ForestParams;
  static const Settings<P> t = [] {
    const auto& d = simulateSettingInfo();
    return Settings<P>{
        setting::bound<P>(d, "seed", [](auto& p) -> auto& { return p.seed; }),
        setting::boundChoice<P>(d, "lidar", [](auto& p) -> auto& { return p.lidar; },
                                std::vector<std::pair<std::string, P::Lidar>>{{"spinning", P::Lidar::kSpinning64},
                                                                              {"tilting", P::Lidar::kTilting2D}}),
        setting::boundChoice<P>(d, "undergrowth", [](auto& p) -> auto& { return p.undergrowth; },
                                std::vector<std::pair<std::string, P::Undergrowth>>{{"none", P::Undergrowth::kNone},
                                                                                    {"dense", P::Undergrowth::kDense}}),
    };
  }();
  return t;
}

const Settings<StreetParams>& streetSettings() {
  using P = StreetParams;
  static const Settings<P> t = {setting::bound<P>(simulateSettingInfo(), "seed", [](auto& p) -> auto& { return p.seed; })};
  return t;
}

const Settings<RgbdParams>& rgbdSettings() {
  using P = RgbdParams;
  static const Settings<P> t = {setting::bound<P>(simulateSettingInfo(), "seed", [](auto& p) -> auto& { return p.seed; })};
  return t;
}

}  // namespace terramap::sim
