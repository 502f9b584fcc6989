#pragma once
// Stage 1 of McDaniel et al. 2010 / Zhou et al. 2012 §5.2: square vertical columns, i = floor(x / s),
// j = floor(y / s); only the lowest point of each occupied column may be ground.
#include <cstdint>
#include <vector>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"

namespace terramap {

struct ColumnGridParams {
  double cell_size = 0.5;       ///< column edge (m), paper value 0.5; valid (0.01, 100]
  size_t max_cells = 1u << 26;  ///< dense-grid cap (cells); a larger extent is an error; >= 1
  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<ColumnGridParams>& settings();
  void validate() const;
};

/// Column grid over a scan's valid points (NaN and (0,0,0) no-returns are skipped). The
/// bounding box holds one int32 per cell (the index of its column, -1 when empty); everything
/// else is sized to the occupied columns, so a sparse extent (scans far apart in one cloud)
/// costs little more than its points.
class ColumnGrid {
 public:
  /// Builds the grid. Throws terramap::Error if params are invalid or the extent needs more
  /// than max_cells columns. An input with no valid point gives an empty grid (no columns).
  void build(const Point* points, size_t n, const ColumnGridParams& params);
  /// The same over a view (a PCL cloud of any point type, a subset through indices), without a
  /// copy: point indices below are positions in the view.
  void build(const PointView& points, const ColumnGridParams& params);
  void build(const Scan& scan, const ColumnGridParams& params) {
    build(scan.points.data(), scan.size(), params);
  }

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  double cellSize() const { return cell_; }
  /// Global column index of grid cell 0 (i0 = floor(xmin / s), j0 likewise).
  int64_t i0() const { return i0_; }
  int64_t j0() const { return j0_; }
  /// Cell id (row-major, ix + iy * nx) of a position, or -1 outside the grid.
  int64_t cellOf(float x, float y) const;
  int cellX(float x) const;  ///< unclamped local column index along x
  int cellY(float y) const;
  /// Column index (into minima()) of cell c, or -1 when the cell is empty.
  int32_t columnOf(int64_t cell) const { return col_of_cell_[static_cast<size_t>(cell)]; }
  /// Column index of local cell (ix, iy), -1 when empty or outside the grid.
  int32_t columnAt(int ix, int iy) const {
    return (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) ? -1
                                                       : col_of_cell_[size_t(ix) + size_t(iy) * size_t(nx_)];
  }
  /// The row-major cell -> column index table (nx * ny entries, -1 = empty), for neighbour loops.
  const int32_t* columnIndex() const { return col_of_cell_.data(); }
  /// Column indices by row: the columns of row iy are rowStart()[iy] .. rowStart()[iy + 1] - 1,
  /// in increasing x (ny + 1 entries).
  const std::vector<int32_t>& rowStart() const { return row_start_; }
  /// Index (into the input points) of the lowest point of cell c, or -1 when empty.
  int32_t minOf(int64_t cell) const {
    const int32_t c = columnOf(cell);
    return c < 0 ? -1 : minima_[size_t(c)];
  }
  int32_t minAt(int ix, int iy) const {
    const int32_t c = columnAt(ix, iy);
    return c < 0 ? -1 : minima_[size_t(c)];
  }
  /// Point indices of every column minimum, in row-major cell order (index = column index).
  const std::vector<int32_t>& minima() const { return minima_; }
  /// Cell id of each entry of minima().
  const std::vector<int64_t>& minimaCells() const { return minima_cells_; }
  size_t numColumns() const { return minima_.size(); }
  /// Column index of every input point (-1 for NaN / no-return points).
  const std::vector<int32_t>& columnOfPoint() const { return col_of_point_; }
  /// Cell id of every input point (-1 for NaN / no-return points); computed on each call.
  std::vector<int32_t> cellOfPoint() const;
  size_t numValidPoints() const { return n_valid_; }

 private:
  template <class Get>
  void buildWith(Get xyz, size_t n, const ColumnGridParams& params);
  int nx_ = 0, ny_ = 0;
  int64_t i0_ = 0, j0_ = 0;
  double cell_ = 0.5;
  float inv_cell_ = 2.f;
  size_t n_valid_ = 0;
  std::vector<int32_t> col_of_cell_;   // nx * ny: column index or -1
  std::vector<int32_t> col_of_point_;  // per input point: column index or -1
  std::vector<int32_t> row_start_;     // ny + 1: first column index of each row
  std::vector<float> min_z_;           // per column
  std::vector<int32_t> minima_;
  std::vector<int64_t> minima_cells_;
};

}  // namespace terramap
