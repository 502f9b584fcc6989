#pragma once
// Procedural forest traverse with exact ground truth (issue: scene simulator, part 1).
//
// The world: a height field (a few long sinusoids scaled so the slope stays below
// max_slope_deg, plus short-wavelength roughness) sampled on a 0.1 m grid and read bilinearly;
// soil and grass patches on it (a smooth noise field); trees (vertical cylinder trunks with an
// ellipsoid canopy), bushes (ellipsoids) and logs (ellipsoids elongated along a horizontal axis)
// scattered by Poisson sampling, with a 2.5 m corridor kept clear along the robot's path.
// A robot drives along the path at `speed`, one frame every frame_period, tilting with the
// ground. Each frame:
//   - a LIDAR scan: a 64-beam spinning scanner (+2 .. -24.8 degrees, azimuth_steps columns)
//     or the paper's tilting 2D scanner through eq. (1) (scan angle -45 .. 45 degrees every
//     0.5 degrees, stage pitch -30 .. +10 degrees in 64 steps); Gaussian range noise; lost
//     returns (dropout, and nothing within max_range) written as (0,0,0) with label 0;
//   - a pinhole camera image with radial distortion (k1, k2) and the per-pixel truth: the
//     camera and the LIDAR cast rays into the same geometry, so their labels agree exactly
//     up to occlusion between the two viewpoints and pixel rounding;
//   - light that changes along the traverse: sun direction and strength, a colour cast, and
//     static shadow patches on the ground and objects.
// Undergrowth::kDense adds, from a random stream of its own (the rest of the world is the default
// world, bit for bit): tall grass clumps (0.3-1 m high, the ground grass's colour), bushes, logs
// and rocks (soil-like colours), dense enough to cover at least a quarter of the image below the
// horizon, with only a 2.5 m wide strip along the path kept clear (the robot's path, and the
// ground the LIDAR trains the camera on).
// Class ids (points and pixels): ForestClass.
// Deterministic: the same params (seed included) give the same frames, bit for bit, on a build.
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/geometry/camera.hpp"

namespace terramap::sim {

/// Drivable ground = {1 soil, 2 grass}; left out of metrics = {0 unknown, 7 sky}; obstacles =
/// every other id (3 trunk, 4 canopy, 5 bush, 6 log, 8 rock, 9 tall grass, and any id added later).
/// Ids are never renumbered: new classes go after the last one.
enum ForestClass : uint8_t {
  kUnknown = 0,  ///< no return (points only)
  kSoil = 1,
  kGrass = 2,
  kTrunk = 3,
  kCanopy = 4,
  kBush = 5,
  kLog = 6,
  kSky = 7,        ///< pixels only
  kRock = 8,       ///< undergrowth kDense only
  kTallGrass = 9,  ///< undergrowth kDense only
};
/// The number of ForestClass ids (the largest + 1).
constexpr int kForestClasses = 10;
/// Drivable ground (soil, grass).
constexpr bool isForestGround(uint32_t id) { return id == kSoil || id == kGrass; }
/// An obstacle: neither ground nor left out (unknown, sky).
constexpr bool isForestObstacle(uint32_t id) { return id != kUnknown && id != kSky && !isForestGround(id); }

struct ForestParams {
  unsigned seed = 1;
  enum class Lidar { kSpinning64, kTilting2D };
  Lidar lidar = Lidar::kSpinning64;
  int image_width = 640, image_height = 480;  ///< px, [64, 4096]
  double fx = 420, fy = 420;                  ///< px, > 0
  double k1 = -0.12, k2 = 0.02;               ///< radial distortion (eq. 4), |k| <= 1
  double speed = 1.0;                         ///< m/s, (0, 5]
  double frame_period = 1.0;                  ///< s, (0, 10]
  double max_slope_deg = 15;                  ///< (0, 30]
  double roughness = 0.02;                    ///< m amplitude of the short waves, [0, 0.1]
  double tree_density = 0.012;                ///< per m^2, [0, 0.2]
  double bush_density = 0.03;                 ///< per m^2, [0, 0.5]
  double log_density = 0.004;                 ///< per m^2, [0, 0.1]
  double range_noise = 0.02;                  ///< m, 1 sigma, [0, 0.5]
  double dropout = 0.01;                      ///< share of returns lost, [0, 0.5]
  double max_range = 60;                      ///< m, [5, 200]
  int azimuth_steps = 1024;                   ///< spinning scanner columns, [64, 8192]
  /// kNone: the scene above (the default). kDense: tall grass, bushes, logs and rocks added below
  /// the horizon (see the top of this file).
  enum class Undergrowth { kNone, kDense };
  Undergrowth undergrowth = Undergrowth::kNone;
  void validate() const;
};

/// Every setting of the scene bound to its field: the ones `simulate` takes as described by
/// simulateSettingInfo() (sim_settings.hpp), and the rest; validate() checks their ranges.
const Settings<ForestParams>& forestSettings();

struct ForestFrame {
  Scan scan;                       ///< LIDAR frame (x forward, y left, z up)
  std::vector<uint32_t> labels;    ///< per point, ForestClass
  cv::Mat image;                   ///< CV_8UC3 BGR
  cv::Mat truth;                   ///< CV_8UC1, ForestClass per pixel
  Eigen::Isometry3d T_world_lidar = Eigen::Isometry3d::Identity();
};

class ForestSimulator {
 public:
  /// Builds the world for `frames` frames (the terrain covers the whole traverse). Throws
  /// terramap::Error on invalid params or frames < 1.
  ForestSimulator(const ForestParams& params, int frames);
  ~ForestSimulator();
  /// The camera (calibration relative to the LIDAR, image size, distortion).
  const CameraModel& camera() const;
  /// Frame k in [0, frames).
  ForestFrame frame(int k) const;
  /// Frame k's T_world_lidar alone (as frame(k) gives it, without casting a ray); the robot's
  /// ground point is 1.6 m down its z axis.
  Eigen::Isometry3d pose(int k) const;

 private:
  struct World;
  std::unique_ptr<World> w_;
};

}  // namespace terramap::sim
