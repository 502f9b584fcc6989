#include "terramap/geometry/column_grid.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "terramap/core/error.hpp"

namespace terramap {

namespace {
// floor() without a libm call (the hot loops below run once per point).
// Column index floor(x * (1/s)) in float, as pcl::GridMinimum computes it.
inline int64_t fastFloor(float v) {
#ifdef __SSE4_1__
  return static_cast<int64_t>(std::floor(v));  // one roundss
#else
  const int64_t i = static_cast<int64_t>(v);
  return i - (v < static_cast<float>(i));
#endif
}
}  // namespace

void ColumnGridParams::validate() const {
  require(cell_size > 0.01 && cell_size <= 100.0,
          "column cell_size must be in (0.01, 100] m, got " + std::to_string(cell_size));
  require(max_cells >= 1, "column max_cells must be >= 1");
}

int ColumnGrid::cellX(float x) const { return static_cast<int>(fastFloor(x * inv_cell_) - i0_); }
int ColumnGrid::cellY(float y) const { return static_cast<int>(fastFloor(y * inv_cell_) - j0_); }

int64_t ColumnGrid::cellOf(float x, float y) const {
  const int ix = cellX(x), iy = cellY(y);
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return -1;
  return int64_t(ix) + int64_t(iy) * nx_;
}

void ColumnGrid::build(const Point* pts, size_t n, const ColumnGridParams& params) {
  params.validate();
  require(n < size_t(std::numeric_limits<int32_t>::max()), "scan too large for the column grid");
  cell_ = params.cell_size;
  inv_cell_ = float(1.0 / cell_);
  nx_ = ny_ = 0;
  n_valid_ = 0;
  cell_min_.clear();
  cell_of_point_.assign(n, -1);
  minima_.clear();
  minima_cells_.clear();

  float xmin = std::numeric_limits<float>::infinity(), ymin = xmin;
  float xmax = -xmin, ymax = -xmin, zmin = xmin, zmax = -xmin;
  // Pass 1: validity (kept in cell_of_point_: 0 valid, -1 not) and the x-y bounds.
  size_t valid = 0;
  int32_t* cell_of = cell_of_point_.data();
  for (size_t k = 0; k < n; ++k) {
    const Point& p = pts[k];
    if (isInvalid(p)) continue;
    cell_of[k] = 0;
    ++valid;
    xmin = std::min(xmin, p.x);
    xmax = std::max(xmax, p.x);
    ymin = std::min(ymin, p.y);
    ymax = std::max(ymax, p.y);
    zmin = std::min(zmin, p.z);
    zmax = std::max(zmax, p.z);
  }
  n_valid_ = valid;
  if (n_valid_ == 0) return;
  // Coordinates beyond +-1e12 m (or cells beyond int64) are not a scan: refuse them before
  // any integer conversion. z too: the features floor z into voxel indices.
  constexpr float kMaxCoord = 1e12f;
  if (!(xmin > -kMaxCoord && xmax < kMaxCoord && ymin > -kMaxCoord && ymax < kMaxCoord &&
        zmin > -kMaxCoord && zmax < kMaxCoord))
    throw Error("scan coordinates exceed +-1e12 m (x " + std::to_string(xmin) + " .. " +
                std::to_string(xmax) + ", y " + std::to_string(ymin) + " .. " + std::to_string(ymax) +
                ", z " + std::to_string(zmin) + " .. " + std::to_string(zmax) + ")");
  i0_ = fastFloor(xmin * inv_cell_);
  j0_ = fastFloor(ymin * inv_cell_);
  const int64_t nx = fastFloor(xmax * inv_cell_) - i0_ + 1;
  const int64_t ny = fastFloor(ymax * inv_cell_) - j0_ + 1;
  if (double(nx) * double(ny) > double(std::min<size_t>(params.max_cells, size_t(std::numeric_limits<int32_t>::max()))))
    throw Error("scan extent " + std::to_string(xmax - xmin) + " x " + std::to_string(ymax - ymin) +
                " m needs " + std::to_string(nx * ny) + " columns of " + std::to_string(cell_) +
                " m, more than max_cells " + std::to_string(params.max_cells) +
                " (crop the scan or use larger columns)");
  nx_ = static_cast<int>(nx);
  ny_ = static_cast<int>(ny);
  cell_min_.assign(size_t(nx) * size_t(ny), -1);
  // The running minimum z per cell lives in its own array: reading it back from the points
  // would be a cache miss per point.
  min_z_.assign(cell_min_.size(), std::numeric_limits<float>::infinity());
  const float inv = inv_cell_;
  const int64_t i0 = i0_, j0 = j0_;
  const int nxi = nx_, nyi = ny_;
  int32_t* cmin = cell_min_.data();
  float* mz = min_z_.data();
  for (size_t k = 0; k < n; ++k) {
    if (cell_of[k] < 0) continue;
    const Point& p = pts[k];
    // Clamped against float rounding at the far edge.
    const int ix = std::min(std::max(int(fastFloor(p.x * inv) - i0), 0), nxi - 1);
    const int iy = std::min(std::max(int(fastFloor(p.y * inv) - j0), 0), nyi - 1);
    const int32_t c = ix + iy * nxi;
    cell_of[k] = c;
    if (p.z < mz[c]) {
      mz[c] = p.z;
      cmin[c] = static_cast<int32_t>(k);
    }
  }
  for (size_t c = 0; c < cell_min_.size(); ++c) {
    if (cell_min_[c] >= 0) {
      minima_.push_back(cell_min_[c]);
      minima_cells_.push_back(int64_t(c));
    }
  }
}

}  // namespace terramap
