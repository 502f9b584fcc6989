#pragma once
// Core data types, PCL-free. A Scan is an array of (x, y, z, intensity) points in input order,
// local coordinates (an origin may have been subtracted; it is kept in `origin`).
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace terramap {

/// One LIDAR return. Same memory layout as a KITTI .bin record (16 bytes).
struct Point {
  float x = 0.f, y = 0.f, z = 0.f, intensity = 0.f;
};
static_assert(sizeof(Point) == 16, "Point must match the KITTI record layout");

/// A point cloud in input order. Coordinates are local: world = local + origin.
struct Scan {
  std::vector<Point> points;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< subtracted offset (m), e.g. UTM tile corner
  bool has_intensity = false;
  /// Rows of an organised cloud as read (PCD HEIGHT, a PLY range grid's num_rows: more than 1
  /// for a camera / depth frame of width x rows points), 1 otherwise.
  size_t rows = 1;
  size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
};

/// Output label values: 1 ground, 0 non-ground, 2 not classified.
enum Label : uint32_t { kNonGround = 0, kGround = 1, kUnclassified = 2 };

/// A read-only view of points whose x, y and z are three consecutive floats, `stride` bytes from
/// one point to the next, optionally through an index list (point k is the index[k]-th): a Scan,
/// a pcl::PointCloud of any point type with x, y, z (PCL_ADD_POINT4D), or a subset of one,
/// without a copy.
struct PointView {
  const unsigned char* base = nullptr;  ///< the first point's x
  size_t stride = sizeof(Point);        ///< bytes between points
  size_t count = 0;                     ///< points in the view
  const int32_t* index = nullptr;       ///< nullptr: points 0 .. count - 1
  PointView() = default;
  PointView(const float* first_x, size_t stride_bytes, size_t n, const int32_t* indices = nullptr)
      : base(reinterpret_cast<const unsigned char*>(first_x)), stride(stride_bytes), count(n), index(indices) {}
  explicit PointView(const Scan& s) : PointView(s.points.empty() ? nullptr : &s.points[0].x, sizeof(Point), s.size()) {}
  size_t size() const { return count; }
  /// x, y, z of point k of the view.
  const float* xyz(size_t k) const {
    return reinterpret_cast<const float*>(base + stride * (index ? size_t(index[k]) : k));
  }
};

/// True when a point cannot be classified: a NaN/inf coordinate or an exact (0,0,0) no-return
/// (x, y, z at p[0..2]).
inline bool isInvalidXyz(const float* p) {
  const bool finite = (p[0] - p[0] == 0.f) && (p[1] - p[1] == 0.f) && (p[2] - p[2] == 0.f);
  return !finite || (p[0] == 0.f && p[1] == 0.f && p[2] == 0.f);
}
inline bool isInvalid(const Point& p) { return isInvalidXyz(&p.x); }

/// Per-run status; "not run" until an algorithm ran (as Ceres Summary sentinels).
enum class Status { kNotRun, kOk, kFailed };
inline const char* toString(Status s) {
  switch (s) {
    case Status::kNotRun: return "not run";
    case Status::kOk: return "ok";
    case Status::kFailed: return "failed";
  }
  return "?";
}

}  // namespace terramap
