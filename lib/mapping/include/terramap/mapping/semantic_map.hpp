#pragma once
// The 3D semantic map (Yi, Song & Cho 2014 sec. 4-5.3): registered RGB-D frames fused into a
// voxel map with per-voxel colour and per-class label votes.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/geometry/pinhole.hpp"

namespace terramap {

/// Map classes (the terrain ids of the observation issue, 0 background, 1 sidewalk, 2 road, and
/// obstacle). With no terrain model, ground is kMapGround and the rest kMapObstacle.
enum MapClass : uint8_t { kMapBackground = 0, kMapSidewalk = 1, kMapRoad = 2, kMapObstacle = 3,
                          kMapGround = 4, kMapUnknown = 255 };
/// The paper's colours (BGR order as OpenCV): road blue, sidewalk green, obstacle red; ground
/// without a terrain class light grey, background ground dark yellow, unknown mid grey.
std::array<uint8_t, 3> mapClassColorBgr(uint8_t cls);
const char* mapClassName(uint8_t cls);

struct SemanticMapParams {
  double voxel_m = 0.02;      ///< voxel edge (m), (0.001, 1]
  double max_depth_m = 6.0;   ///< depth beyond this is not fused (m), > 0
  int pixel_stride = 2;       ///< fuse every n-th pixel in each direction, [1, 16]
  void validate() const;
};

/// SemanticMapParams' settings (semantic_map_settings.hpp) bound to their fields; validate() reads them.
const Settings<SemanticMapParams>& semanticMapSettings();

struct MapPoint {
  float x = 0, y = 0, z = 0;   ///< voxel centroid, world frame (m)
  uint8_t b = 0, g = 0, r = 0; ///< mean colour
  uint8_t label = kMapUnknown; ///< class with the most votes
  uint32_t observations = 0;
};

class SemanticVoxelMap {
 public:
  explicit SemanticVoxelMap(const SemanticMapParams& params = {});
  ~SemanticVoxelMap();
  /// Fuses one frame: color CV_8UC3, depth CV_32FC1 metres (0 = none), labels CV_8UC1 MapClass
  /// per pixel (empty = kMapUnknown everywhere), all intrinsics-sized. Every pixel_stride-th pixel
  /// with 0 < depth <= max_depth_m adds its world point, colour and label (kMapBackground ..
  /// kMapGround vote, others do not) to the voxel floor(X / voxel_m). Points farther than about
  /// 2^20 voxels from the origin are skipped. Throws Error on a wrong type or size.
  void integrate(const cv::Mat& color, const cv::Mat& depth, const cv::Mat& labels,
                 const PinholeIntrinsics& intrinsics, const Eigen::Isometry3d& T_world_cam);
  size_t voxels() const;
  /// One per voxel, sorted by voxel index (x, then y, then z): the same frames give the same
  /// points in the same order. label: the class with the most votes (a tie goes to the lower id;
  /// kMapUnknown when no pixel of the voxel had a class); colour rounded from the mean.
  std::vector<MapPoint> points() const;
  const SemanticMapParams& params() const;
  void clear();  ///< forgets every voxel

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace terramap
