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

/// Does the segment o + t d, t in (1e-6, tmax), meet the axis-aligned box [lo, hi] (the origin may be
/// inside)? A cheap bound test before the exact primitives of a compound object.
inline bool segmentMeetsBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                            const Eigen::Vector3d& hi, double tmax) {
  double t0 = 1e-6, t1 = tmax;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    const double inv = 1.0 / d[a];
    double ta = (lo[a] - o[a]) * inv, tb = (hi[a] - o[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

/// Ray o + t d (d UNIT) against the capsule of segment [a, b] and radius r (after I. Quilez's
/// capsule intersection). On an entry t in (1e-6, tmax): sets t and the outward normal.
inline bool rayCapsule(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                       const Eigen::Vector3d& b, double r, double tmax, double& t, Eigen::Vector3d& n) {
  const Eigen::Vector3d ba = b - a, oa = o - a;
  const double baba = ba.dot(ba), bard = ba.dot(d), baoa = ba.dot(oa), rdoa = d.dot(oa), oaoa = oa.dot(oa);
  const double qa = baba - bard * bard, qb = baba * rdoa - baoa * bard, qc = baba * oaoa - baoa * baoa - r * r * baba;
  double th = -1;
  if (qa > 1e-12) {
    const double h = qb * qb - qa * qc;
    if (h < 0) return false;
    th = (-qb - std::sqrt(h)) / qa;
    const double y = baoa + th * bard;
    if (!(y > 0 && y < baba)) th = -1;  // beyond the cylinder part: the caps decide
  }
  if (th < 0) {  // the spheres at the ends (the nearer one by the axis position of the entry)
    double best = -1;
    for (const Eigen::Vector3d* c : {&a, &b}) {
      const Eigen::Vector3d oc = o - *c;
      const double bb = d.dot(oc), cc = oc.dot(oc) - r * r, h = bb * bb - cc;
      if (h <= 0) continue;
      const double ts = -bb - std::sqrt(h);
      if (ts > 1e-6 && (best < 0 || ts < best)) best = ts;
    }
    th = best;
  }
  if (th <= 1e-6 || th >= tmax) return false;
  const Eigen::Vector3d p = o + th * d;
  const double s = std::clamp((p - a).dot(ba) / std::max(1e-12, baba), 0.0, 1.0);
  t = th;
  n = (p - (a + s * ba)).normalized();
  return true;
}

/// Ray o + t d against the ellipsoid of centre c, semi-axes (ax, ay, az) along the local axes
/// x' = (cos h, sin h, 0), y' = (-sin h, cos h, 0), z' = z (yaw h). On an entry t in (1e-6, tmax):
/// sets t and the outward normal.
inline bool rayEllipsoid(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& c, double ch,
                         double sh, const Eigen::Vector3d& axes, double tmax, double& t, Eigen::Vector3d& n) {
  const Eigen::Vector3d w = o - c;
  const Eigen::Vector3d ol((ch * w.x() + sh * w.y()) / axes.x(), (-sh * w.x() + ch * w.y()) / axes.y(), w.z() / axes.z());
  const Eigen::Vector3d dl((ch * d.x() + sh * d.y()) / axes.x(), (-sh * d.x() + ch * d.y()) / axes.y(), d.z() / axes.z());
  const double qa = dl.dot(dl), qb = ol.dot(dl), qc = ol.dot(ol) - 1.0;
  const double h = qb * qb - qa * qc;
  if (h < 0 || qa < 1e-18) return false;
  const double th = (-qb - std::sqrt(h)) / qa;
  if (th <= 1e-6 || th >= tmax) return false;
  const Eigen::Vector3d pl = ol + th * dl;  // on the unit sphere
  const Eigen::Vector3d g(pl.x() / axes.x(), pl.y() / axes.y(), pl.z() / axes.z());
  t = th;
  n = Eigen::Vector3d(ch * g.x() - sh * g.y(), sh * g.x() + ch * g.y(), g.z()).normalized();
  return true;
}

}  // namespace terramap::sim::detail
