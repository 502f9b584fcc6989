#pragma once
// Procedural RGB-D street sequence with exact truth (issue: scene simulator, part 3).
//
// The world: a straight street along +x: a road (|y| < 3.5 m, asphalt with dashed centre line),
// sidewalks 0.15 m higher (3.5 <= |y| < 6 m, paving tiles), building walls at |y| = 8 m, and
// obstacles (boxes: parked cars and bins, on the road edge and the sidewalks; poles on the
// sidewalks) placed from the seed. A Kinect-like camera (640x480, fx = fy = 525, cx 319.5,
// cy 239.5, as the TUM benchmark's) at 1.2 m moves along the street at `speed` with a slight
// sway, `rate` frames a second, looking forward and 10 degrees down.
// Depth: the camera z of the first surface, with Kinect noise sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2
// (Nguyen et al. 2012), holes (0) beyond 8 m or nearer than 0.5 m, on depth discontinuities and at
// random speckles. Terrain truth per pixel: 0 background, 1 sidewalk, 2 road.
#include <Eigen/Geometry>
#include <memory>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"

namespace terramap::sim {

struct RgbdParams {
  unsigned seed = 1;
  double speed = 1.0;     ///< m/s, (0, 5]
  double rate = 30.0;     ///< frames per second, (0, 100]
  double holes = 0.01;    ///< share of random speckle holes, [0, 0.5]
  double obstacle_density = 0.08;  ///< obstacles per metre of street, [0, 1]
  void validate() const;
};

/// Every setting of the scene bound to its field: the ones `simulate` takes as described by
/// simulateSettingInfo() (sim_settings.hpp), and the rest; validate() checks their ranges.
const Settings<RgbdParams>& rgbdSettings();

struct RgbdFrame {
  double stamp = 0;          ///< s
  cv::Mat rgb;               ///< CV_8UC3 BGR, 640x480
  cv::Mat depth;             ///< CV_16UC1, metres x 5000, 0 = no measurement
  cv::Mat terrain;           ///< CV_8UC1: 0 background, 1 sidewalk, 2 road
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();  ///< optical frame (x right, y down, z forward)
};

class RgbdSimulator {
 public:
  RgbdSimulator(const RgbdParams& params, int frames);
  ~RgbdSimulator();
  RgbdFrame frame(int k) const;
  static constexpr double kDepthFactor = 5000.0;

 private:
  struct World;
  std::unique_ptr<World> w_;
};

}  // namespace terramap::sim
