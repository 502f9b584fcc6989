#pragma once
// A picture of the 3D semantic map (Yi, Song & Cho 2014 Fig. 11) without a viewer: map points
// splatted with a z-buffer into an image from an oblique bird's-eye perspective fitted to the
// map's extent, in the paper's class colours (or the true colours), with the camera path and a
// legend. PCL- and VTK-free (OpenCV core + imgproc).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/mapping/semantic_map.hpp"

namespace terramap {

struct MapRenderParams {
  int width = 1280, height = 960;   ///< image size (pixels), [16, 16384]
  bool true_color = false;          ///< true: the mean colours; false: mapClassColorBgr(label)
  /// The world's up direction. With auto_up, the normal of the ground-labelled points (road,
  /// sidewalk, ground, background; least squares) replaces it when there are >= 100 of them,
  /// signed to agree with it. Default: -y of the first camera (the world of `rgbd-map`).
  Eigen::Vector3d up = Eigen::Vector3d(0, -1, 0);
  bool auto_up = true;
  double elevation_deg = 50;        ///< view direction below the horizon (deg), [5, 90]; 90 = straight down
  /// View azimuth about up (deg), [-360, 360]: 0 looks along the world's +z (the first camera's
  /// forward direction) projected on the ground, from behind the map; 90 looks along -x.
  double azimuth_deg = 0;
  double distance_factor = 2.5;     ///< viewer distance / map radius, [1.2, 100]; larger is flatter
  double margin = 0.04;             ///< free border, share of the image size, [0, 0.4]
  double clip_share = 0.01;         ///< fit the view to the [clip, 1 - clip] quantiles of the points, [0, 0.2]
  double point_size_m = 0.02;       ///< splat edge in the world (m; the voxel size), > 0
  int min_splat_px = 1, max_splat_px = 9;  ///< splat edge limits (pixels), 1 <= min <= max <= 64
  double depth_shading = 0.35;      ///< darkening of the farthest points, [0, 1]
  double edge_shading = 1.0;        ///< eye-dome lighting strength (outlines at depth steps), [0, 10]; 0 = off
  std::array<uint8_t, 3> background_bgr = {32, 32, 32};
  std::array<uint8_t, 3> path_bgr = {0, 230, 255};  ///< camera path colour (BGR; yellow)
  int path_thickness_px = 2;        ///< 0: no path, [0, 20]
  bool legend = true;               ///< class names, colours and point counts (semantic colours only)
  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<MapRenderParams>& settings();
  void validate() const;
};

/// Renders `points` (world frame) and the camera `path` (world positions, may be empty) into a
/// CV_8UC3 BGR image of params.width x params.height. An empty map gives the background with
/// the words "empty map". The view is fitted to the quantiles of the points and the whole path.
/// Deterministic.
cv::Mat renderMap(const std::vector<MapPoint>& points, const std::vector<Eigen::Vector3d>& path,
                  const MapRenderParams& params = {});
inline cv::Mat renderMap(const std::vector<MapPoint>& points, const MapRenderParams& params = {}) {
  return renderMap(points, {}, params);
}

}  // namespace terramap
