#pragma once
// Ray-casting helpers shared by the scene simulators (internal to lib/sim).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace terramap::sim::detail {

/// Integer hash -> [0, 1): deterministic value noise.
inline double hash01(int64_t x, int64_t y, uint32_t seed) {
  uint64_t h = uint64_t(x) * 0x9E3779B97F4A7C15ULL ^ (uint64_t(y) + 0x632BE59BD9B4E019ULL) * 0xC2B2AE3D27D4EB4FULL;
  h ^= seed * 0x165667B19E3779F9ULL;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ULL;
  h ^= h >> 29;
  return double(h >> 11) * (1.0 / 9007199254740992.0);
}

/// Ray o + t d (d need not be unit) against the vertical cylinder of axis (cx, cy), radius r,
/// z in [z0, z1] (no caps). On an entry t in (1e-6, tmax): sets t and the outward normal.
inline bool rayCylinder(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double cx, double cy, double r,
                        double z0, double z1, double tmax, double& t, Eigen::Vector3d& n) {
  const double ox = o.x() - cx, oy = o.y() - cy;
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a < 1e-12) return false;
  const double b = ox * d.x() + oy * d.y(), c = ox * ox + oy * oy - r * r;
  const double disc = b * b - a * c;
  if (disc < 0) return false;
  const double th = (-b - std::sqrt(disc)) / a;
  if (th <= 1e-6 || th >= tmax) return false;
  const double z = o.z() + th * d.z();
  if (z < z0 || z > z1) return false;
  t = th;
  n = Eigen::Vector3d(ox + th * d.x(), oy + th * d.y(), 0).normalized();
  return true;
}

/// Ray against the axis-aligned box [lo, hi] (slab test). On an entry t in (1e-6, tmax): sets t
/// and the face normal.
inline bool rayBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                   const Eigen::Vector3d& hi, double tmax, double& t, Eigen::Vector3d& n) {
  double t0 = 1e-6, t1 = tmax;
  int axis = -1;
  double sign = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a], s = -1;
    if (ta > tb) {
      std::swap(ta, tb);
      s = 1;
    }
    if (ta > t0) {
      t0 = ta;
      axis = a;
      sign = s;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (axis < 0 || t0 >= tmax) return false;
  t = t0;
  n = Eigen::Vector3d::Zero();
  n[axis] = sign;
  return true;
}

}  // namespace terramap::sim::detail
