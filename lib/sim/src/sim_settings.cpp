// The settings tables of the simulated scenes: the settings `simulate` takes (sim_settings.hpp) and
// every other setting of each scene's Params, bound to their fields; each validate() reads them.
#include "terramap/sim/sim_settings.hpp"

#include "terramap/core/error.hpp"
#include "terramap/sim/forest.hpp"
#include "terramap/sim/rgbd.hpp"
#include "terramap/sim/street.hpp"

namespace terramap::sim {

using setting::number;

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
        // The scene's other settings (no flags of `simulate`: library and binding users set them).
        number<P>("image_width", [](auto& p) -> auto& { return p.image_width; }, "px", range::closed(64, 4096), "image width"),
        number<P>("image_height", [](auto& p) -> auto& { return p.image_height; }, "px", range::closed(64, 4096), "image height"),
        number<P>("fx", [](auto& p) -> auto& { return p.fx; }, "px", range::above(0), "focal length along x"),
        number<P>("fy", [](auto& p) -> auto& { return p.fy; }, "px", range::above(0), "focal length along y"),
        number<P>("k1", [](auto& p) -> auto& { return p.k1; }, "", range::closed(-1, 1), "radial distortion k1 (eq. 4)"),
        number<P>("k2", [](auto& p) -> auto& { return p.k2; }, "", range::closed(-1, 1), "radial distortion k2 (eq. 4)"),
        number<P>("speed", [](auto& p) -> auto& { return p.speed; }, "m/s", range::leftOpen(0, 5), "vehicle speed"),
        number<P>("frame_period", [](auto& p) -> auto& { return p.frame_period; }, "s", range::leftOpen(0, 10), "time between frames"),
        number<P>("max_slope_deg", [](auto& p) -> auto& { return p.max_slope_deg; }, "degrees", range::leftOpen(0, 30), "steepest terrain slope"),
        number<P>("roughness", [](auto& p) -> auto& { return p.roughness; }, "m", range::closed(0, 0.1), "amplitude of the short terrain waves"),
        number<P>("tree_density", [](auto& p) -> auto& { return p.tree_density; }, "1/m^2", range::closed(0, 0.2), "trees per square metre"),
        number<P>("bush_density", [](auto& p) -> auto& { return p.bush_density; }, "1/m^2", range::closed(0, 0.5), "bushes per square metre"),
        number<P>("log_density", [](auto& p) -> auto& { return p.log_density; }, "1/m^2", range::closed(0, 0.1), "fallen logs per square metre"),
        number<P>("range_noise", [](auto& p) -> auto& { return p.range_noise; }, "m", range::closed(0, 0.5), "LIDAR range noise (1 sigma)"),
        number<P>("dropout", [](auto& p) -> auto& { return p.dropout; }, "", range::closed(0, 0.5), "share of LIDAR returns lost"),
        number<P>("max_range", [](auto& p) -> auto& { return p.max_range; }, "m", range::closed(5, 200), "LIDAR range"),
        number<P>("azimuth_steps", [](auto& p) -> auto& { return p.azimuth_steps; }, "", range::closed(64, 8192), "spinning scanner columns"),
    };
  }();
  return t;
}

const Settings<StreetParams>& streetSettings() {
  using P = StreetParams;
  static const Settings<P> t = {
        setting::bound<P>(simulateSettingInfo(), "seed", [](auto& p) -> auto& { return p.seed; }),
        number<P>("fps", [](auto& p) -> auto& { return p.fps; }, "frames/s", range::leftOpen(0, 60), "frame rate"),
        number<P>("people_rate", [](auto& p) -> auto& { return p.people_rate; }, "1/s", range::closed(0, 5), "pedestrians entering per second"),
        number<P>("vehicle_rate", [](auto& p) -> auto& { return p.vehicle_rate; }, "1/s", range::closed(0, 2), "vehicles entering per second"),
        number<P>("crossing_share", [](auto& p) -> auto& { return p.crossing_share; }, "", range::closed(0, 1), "share of pedestrians crossing the road"),
        number<P>("noise", [](auto& p) -> auto& { return p.noise; }, "", range::closed(0, 0.2), "image noise sigma (of 1)"),
  };
  return t;
}

const Settings<RgbdParams>& rgbdSettings() {
  using P = RgbdParams;
  static const Settings<P> t = {
        setting::bound<P>(simulateSettingInfo(), "seed", [](auto& p) -> auto& { return p.seed; }),
        number<P>("speed", [](auto& p) -> auto& { return p.speed; }, "m/s", range::leftOpen(0, 5), "camera speed"),
        number<P>("rate", [](auto& p) -> auto& { return p.rate; }, "frames/s", range::leftOpen(0, 100), "frame rate"),
        number<P>("holes", [](auto& p) -> auto& { return p.holes; }, "", range::closed(0, 0.5), "share of random speckle holes in the depth"),
        number<P>("obstacle_density", [](auto& p) -> auto& { return p.obstacle_density; }, "1/m", range::closed(0, 1), "obstacles per metre of street"),
  };
  return t;
}

}  // namespace terramap::sim
