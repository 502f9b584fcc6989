#pragma once
// Zhou et al. 2012 §5.3 (after McDaniel et al. 2010): eight features of each column minimum
// P(i,j) and the minima of its eight neighbour columns.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/geometry/column_grid.hpp"

namespace terramap {

constexpr int kNumGroundFeatures = 8;
/// Names f1..f8, the order of every feature row.
const std::array<std::string, kNumGroundFeatures>& groundFeatureNames();

struct GroundFeatureParams {
  /// Cubic voxel edge for f7 and f8 (m); paper 0.5. Valid (0.01, 100].
  double voxel_size = 0.5;
  /// f7: depth of the downward pyramid under a point, in voxels; valid [1, 50].
  int pyramid_levels = 4;
  /// f8: where rays start. kOrigin: every ray from `sensor_origin` (ground vehicles, tilting
  /// scanners); kVertical: rays come straight down (airborne; f8 is then 0 for every column
  /// minimum, so airborne models switch it off).
  enum class RayModel { kOrigin, kVertical };
  RayModel ray_model = RayModel::kOrigin;
  Eigen::Vector3f sensor_origin = Eigen::Vector3f::Zero();  ///< f8 ray start (m, scan frame)
  /// f8 ray targets: false = the column minima only (fast, default), true = every valid point.
  bool rays_to_all_points = false;
  /// f8: a target farther than this from `sensor_origin` (3D, m) casts no ray: the sensor
  /// cannot have seen it (a cloud merged from scans far apart, or stray far returns). Bounds
  /// the cost of a ray, so f8 grows linearly with the cloud. 120 m is the rated range of the
  /// HDL-64E and OS1-64 (the KITTI and RELLIS-3D scans reach 80 and 108 m: unchanged).
  /// 0 = no cap; else [1, 1e5].
  double ray_max_length = 120.0;
  /// Which of f1..f8 are computed; a disabled feature is left out of the rows.
  std::array<bool, kNumGroundFeatures> enabled{{true, true, true, true, true, true, true, true}};

  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<GroundFeatureParams>& settings();
  void validate() const;
  int numEnabled() const;
  /// Enables exactly the named features (e.g. {"f1","f2","f5"}); throws on an unknown name.
  void setEnabled(const std::vector<std::string>& names);
  std::vector<std::string> enabledNames() const;
};

/// Feature rows, one per column minimum (grid.minima() order), numEnabled() values each,
/// row-major in `values`.
struct GroundFeatureMatrix {
  int dims = 0;
  std::vector<float> values;
  size_t rows() const { return dims ? values.size() / size_t(dims) : 0; }
  const float* row(size_t r) const { return values.data() + r * size_t(dims); }
};

/// Scratch buffers of computeGroundFeatures(); keep one per thread to avoid reallocating
/// them scan after scan. Sized to the occupied columns, entry 0 the value of an empty cell and
/// column c at c + 1 (so the grid's -1 for an empty cell reads entry 0).
struct GroundFeatureWorkspace {
  std::vector<std::array<int32_t, 3>> vox;  // f7: voxel index of each column's minimum
  std::vector<int32_t> cx;                   // f7: local x cell of each column (no sentinel)
  std::vector<float> bottom, score;          // f8: voxel bottom and ray count per column
  std::vector<float> block_max;              // f8: highest voxel bottom per block of cells
  std::vector<Point> mins;                   // the column minima, in minima() order
};

/// Computes f1..f8 for every column minimum of `grid` (built over `points`: the grid's minima
/// are indices into the view). Throws terramap::Error on invalid params.
void computeGroundFeatures(const PointView& points, const ColumnGrid& grid, const GroundFeatureParams& params,
                           GroundFeatureMatrix& out, GroundFeatureWorkspace* workspace = nullptr);
inline void computeGroundFeatures(const Scan& scan, const ColumnGrid& grid, const GroundFeatureParams& params,
                                  GroundFeatureMatrix& out, GroundFeatureWorkspace* workspace = nullptr) {
  computeGroundFeatures(PointView(scan), grid, params, out, workspace);
}

}  // namespace terramap
