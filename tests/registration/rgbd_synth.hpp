#pragma once
// A synthetic RGB-D scene for the odometry / registration tests: the inside of a room
// (6 x 4 x 7 m) with a cube in it, every surface painted with random grey squares (0.25 m, so
// Harris corners at their junctions), ray cast by a pinhole camera at a known pose. Exact depth.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <opencv2/core.hpp>

#include "terramap/geometry/pinhole.hpp"

namespace terramap::testing {

inline uint8_t synthShade(const Eigen::Vector3d& p) {
  const auto cell = [](double v) { return static_cast<int64_t>(std::floor(v / 0.25 + 1e-9)); };
  uint64_t h = static_cast<uint64_t>(cell(p.x()) * 73856093LL ^ cell(p.y()) * 19349663LL ^ cell(p.z()) * 83492791LL);
  h ^= h >> 13;
  h *= 0x9E3779B97F4A7C15ULL;
  h ^= h >> 29;
  return static_cast<uint8_t>(40 + (h % 176));
}

/// Renders colour (CV_8UC3) and depth (CV_32F metres) seen from T_world_cam (camera: x right,
/// y down, z forward). The room spans x [-3, 3], y [-2, 2], z [-1, 6]; the cube x [-0.6, 0.4],
/// y [-0.2, 0.8], z [2.5, 3.5].
inline void renderSynthRgbd(const PinholeIntrinsics& K, const Eigen::Isometry3d& T_world_cam,
                            cv::Mat& color, cv::Mat& depth) {
  color.create(K.height, K.width, CV_8UC3);
  depth.create(K.height, K.width, CV_32F);
  const Eigen::Vector3d o = T_world_cam.translation();
  const Eigen::Matrix3d R = T_world_cam.linear();
  const Eigen::Vector3d room_lo(-3, -2, -1), room_hi(3, 2, 6), cube_lo(-0.6, -0.2, 2.5), cube_hi(0.4, 0.8, 3.5);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d dc((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);  // z = 1: t is the depth
      const Eigen::Vector3d d = R * dc;
      double t_room = std::numeric_limits<double>::max();  // exit of the room box
      double t_in = -std::numeric_limits<double>::max(), t_out = std::numeric_limits<double>::max();
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) continue;
        const double t1 = ((d[a] > 0 ? room_hi[a] : room_lo[a]) - o[a]) / d[a];
        t_room = std::min(t_room, t1);
        double c0 = (cube_lo[a] - o[a]) / d[a], c1 = (cube_hi[a] - o[a]) / d[a];
        if (c0 > c1) std::swap(c0, c1);
        t_in = std::max(t_in, c0);
        t_out = std::min(t_out, c1);
      }
      double t = t_room;
      if (t_in <= t_out && t_in > 0 && t_in < t) t = t_in;
      const Eigen::Vector3d p = o + (t - 1e-6) * d;  // just before the surface: no cell flicker
      const uint8_t g = synthShade(p);
      color.at<cv::Vec3b>(v, u) = cv::Vec3b(g, static_cast<uint8_t>(g * 0.9), static_cast<uint8_t>(255 - g));
      depth.at<float>(v, u) = static_cast<float>(t);
    }
}

}  // namespace terramap::testing
