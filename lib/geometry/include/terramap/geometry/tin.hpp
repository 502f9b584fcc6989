#pragma once
// Triangulated irregular network (Zhou et al. 2012 §6.1): a 2.5D Delaunay triangulation of
// ground points in the x-y plane, and heights of other points above it (eq. 13-15).
// CGAL stays inside tin.cpp behind this facade.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"

namespace terramap {

/// Height of a query point above the TIN.
struct TinHeight {
  float height = 0.f;      ///< z - z_TIN(x, y) (m); inside the hull: eq. (15) on the enclosing triangle
  bool inside = false;     ///< the point lies inside the TIN's convex hull
  float hull_dist = 0.f;   ///< outside the hull: x-y distance to the nearest TIN vertex (m)
  float gradient = 0.f;    ///< inside: |grad z| of the enclosing triangle (tan of its slope)
};

class Tin {
 public:
  Tin();
  ~Tin();
  Tin(Tin&&) noexcept;
  Tin& operator=(Tin&&) noexcept;

  /// Builds the Delaunay triangulation of the given points (x, y distinct; duplicates in x-y
  /// keep the first). Fewer than 3 non-collinear points give a TIN with no triangles.
  void build(const std::vector<Point>& vertices);
  size_t numVertices() const;
  size_t numTriangles() const;

  /// Height of (x, y, z) above the TIN. Inside the hull it is z minus the plane of the
  /// enclosing triangle (eq. 13-15); outside it is z minus the nearest vertex's z. Queries made
  /// in spatial order (consecutive points close together) are fastest: the last triangle is
  /// the hint for the next search. Not thread-safe (keeps that hint).
  TinHeight height(float x, float y, float z) const;

  /// Same as height(), with a caller-kept face cache: `slot` is that caller's cache entry for
  /// the query's neighbourhood (e.g. its column), initialised to -1. Points of one column
  /// mostly fall in the same or an adjacent triangle, which is then tested directly, without a
  /// point location. This is the fast path for labelling whole scans.
  TinHeight height(float x, float y, float z, int32_t& slot) const;

  /// Batch form of the cached height(), for labelling whole scans: for every k with
  /// slot_of[k] >= 0, height[k] (and gradient[k] when not null) of points[k], using
  /// cache[slot_of[k]] as its face cache. Points outside the hull farther than hull_max_dist
  /// from every vertex, and points with slot_of[k] < 0, get NaN. Returns how many were outside
  /// the hull. When `outside_points` is given, points outside the hull are not judged here:
  /// they get NaN and their indices are appended to it (for a caller with a faster
  /// nearest-vertex search, e.g. over its column grid).
  size_t heights(const Point* points, const int32_t* slot_of, size_t n, int32_t* cache,
                 float hull_max_dist, float* height, float* gradient,
                 std::vector<uint32_t>* outside_points = nullptr) const;

  /// Triangles as vertex triples (indices into vertices()), for writing a mesh.
  std::vector<std::array<uint32_t, 3>> triangles() const;
  const std::vector<Point>& vertices() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Progressive TIN densification (Axelsson 2000), a terramap addition used to vet ground seeds
/// of airborne scans: starting from a TIN of `initial` points, a candidate joins when it lies
/// within max_dist of the facet under it (perpendicular distance) and every angle between the
/// facet and the lines to its three corners is at most max_angle; repeated until no candidate
/// joins or max_iterations.
struct TinDensifyParams {
  double max_dist = 1.0;       ///< m, > 0
  double max_angle = 15.0;     ///< degrees, (0, 90)
  int max_iterations = 30;     ///< >= 1
  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<TinDensifyParams>& settings();
  void validate() const;
};
/// Returns, per candidate, 1 when it joined the TIN.
std::vector<uint8_t> densifyTin(const std::vector<Point>& initial,
                                const std::vector<Point>& candidates, const TinDensifyParams& p);

/// Eq. (16): three-way training label from the height above the TIN. T1 > T2.
struct TinLabelParams {
  double t1 = 1.0;   ///< T1 (m): at or above zQ + T1 a point is non-ground; paper 1000 mm
  double t2 = 0.01;  ///< T2 (m): at or below zQ + T2 a point is ground; paper 10 mm
  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<TinLabelParams>& settings();
  void validate() const;
};
/// +1 ground, -1 non-ground, 0 uncertain (eq. 16).
inline int tinThreeWay(float height_above, const TinLabelParams& p) {
  if (height_above <= p.t2) return 1;
  if (height_above >= p.t1) return -1;
  return 0;
}

}  // namespace terramap
