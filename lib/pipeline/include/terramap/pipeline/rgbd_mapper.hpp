#pragma once
// The RGB-D semantic mapping pipeline of Yi, Song & Cho 2014 (what `terramap rgbd-map` runs):
// RGB-D odometry (Algorithm 3), the V-disparity ground plane of each frame (sec. 4.1), terrain
// classes by MaxWins when a terrain classifier is given, and the frames fused into a semantic
// voxel map (sec. 5.3). No file I/O, no printing: a loop calls step() frame after frame.
//
// A frame's preparation (depth pyramid, normals and features for the odometry; ground plane and
// terrain labels) needs no pose, so a caller may overlap it with the previous frame's
// registration: prepare(k + 1) on a worker thread while commit(k) runs. step() is both in turn.
#include <atomic>
#include <cstddef>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/types.hpp"
#include "terramap/geometry/pinhole.hpp"
#include "terramap/geometry/trajectory_metrics.hpp"
#include "terramap/mapping/rgbd_odometry.hpp"
#include "terramap/mapping/semantic_map.hpp"
#include "terramap/vision/terrain_classifier.hpp"
#include "terramap/vision/vdisparity.hpp"

namespace terramap {

struct RgbdMapperParams {
  RgbdOdometryParams odometry;
  SemanticMapParams map;
  VDisparityParams vdisparity;
  int map_every = 1;    ///< fuse every n-th frame into the map (the odometry uses every frame), >= 1
  int label_every = 1;  ///< ground plane and terrain on every n-th fused frame, >= 1
  void validate() const;
};

/// RgbdMapperParams' own settings (rgbdMapperSettingInfo(), rgbd_mapper_settings.hpp) bound to
/// their fields; the odometry's are RgbdOdometryParams::settings() on `odometry`.
const Settings<RgbdMapperParams>& rgbdMapperSettings();

/// A frame prepare() made ready for commit(). Holds the images (shared, not copied).
struct RgbdMapperPrepared {
  size_t index = 0;
  double stamp = 0;
  cv::Mat color, depth;  ///< CV_8UC3 BGR, CV_32FC1 metres
  cv::Mat labels;        ///< CV_8UC1 MapClass per pixel; empty = no class votes
  bool labelled = false;      ///< a frame the ground plane (and terrain) ran on
  GroundPlaneResult plane;    ///< when labelled
  bool usable_depth = false;  ///< a depth pixel in (0, map.max_depth_m] m (what the map fuses)
  double label_ms = 0, terrain_ms = 0;
  int slot = -1;  ///< the mapper's odometry buffer it fills
};

/// One frame's record (a row of rgbd-map's frames.csv).
struct RgbdMapperFrame {
  size_t index = 0;
  double stamp = 0;
  RgbdOdometryResult odometry;  ///< the pose is odometry.T_world_cam
  bool labelled = false, fused = false, usable_depth = false;
  GroundPlaneResult plane;
  double label_ms = 0, terrain_ms = 0, fuse_ms = 0;
};

class RgbdMapper {
 public:
  /// `terrain`: the terrain classifier (road / sidewalk / background) or nullptr (ground and
  /// obstacles only). Throws Error on invalid params or intrinsics.
  RgbdMapper(const PinholeIntrinsics& intrinsics, const RgbdMapperParams& params = {},
             std::unique_ptr<TerrainClassifier> terrain = nullptr);
  ~RgbdMapper();
  RgbdMapper(const RgbdMapper&) = delete;
  RgbdMapper& operator=(const RgbdMapper&) = delete;

  /// Prepares the next frame (frames are numbered 0, 1, 2, ... in the order prepared): colour
  /// CV_8UC3 BGR and depth CV_32FC1 metres (0 or NaN: none), both of the intrinsics' size.
  /// May run on another thread while commit() registers the frame before it; at most one
  /// frame is prepared ahead of the commits (Error otherwise).
  RgbdMapperPrepared prepare(const cv::Mat& color, const cv::Mat& depth, double stamp);
  /// Registers a prepared frame, appends its pose to the trajectory and fuses it (every
  /// map_every-th frame); frames in the order prepared. A failed registration is a record with
  /// odometry.status kFailed.
  RgbdMapperFrame commit(RgbdMapperPrepared&& frame);
  /// prepare() then commit().
  RgbdMapperFrame step(const cv::Mat& color, const cv::Mat& depth, double stamp);

  const SemanticVoxelMap& map() const;
  const std::vector<TrajectoryPose>& trajectory() const;  ///< one pose a committed frame
  const PinholeIntrinsics& intrinsics() const;
  const RgbdMapperParams& params() const;
  bool hasTerrain() const;

 private:
  PinholeIntrinsics K_;
  RgbdMapperParams params_;
  std::unique_ptr<TerrainClassifier> terrain_;
  RgbdOdometry odometry_;
  SemanticVoxelMap map_;
  PreparedRgbdFrame slots_[2];  // frame k in slots_[k % 2]
  std::atomic<size_t> prepared_{0}, committed_{0};
  std::vector<TrajectoryPose> poses_;
};

}  // namespace terramap
