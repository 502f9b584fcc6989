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

const Settings<ColumnGridParams>& ColumnGridParams::settings() {
  using P = ColumnGridParams;
  using setting::number;
  static const Settings<P> t = {
      number<P>("cell_size", [](auto& p) -> auto& { return p.cell_size; }, "m", range::leftOpen(0.01, 100),
                "column edge (paper 0.5)"),
      number<P>("max_cells", [](auto& p) -> auto& { return p.max_cells; }, "", range::atLeast(1),
                "dense-grid cap: a scan whose extent needs more columns is refused"),
  };
  return t;
}

void ColumnGridParams::validate() const { checkSettings(settings(), *this, "column grid"); }

int ColumnGrid::cellX(float x) const { return static_cast<int>(fastFloor(x * inv_cell_) - i0_); }
int ColumnGrid::cellY(float y) const { return static_cast<int>(fastFloor(y * inv_cell_) - j0_); }

int64_t ColumnGrid::cellOf(float x, float y) const {
  const int ix = cellX(x), iy = cellY(y);
  if (ix < 0 || iy < 0 || ix >= nx_ || iy >= ny_) return -1;
  return int64_t(ix) + int64_t(iy) * nx_;
}

std::vector<int32_t> ColumnGrid::cellOfPoint() const {
  std::vector<int32_t> v(col_of_point_.size(), -1);
  for (size_t k = 0; k < v.size(); ++k)
    if (col_of_point_[k] >= 0) v[k] = int32_t(minima_cells_[size_t(col_of_point_[k])]);
  return v;
}

template <class Get>
void ColumnGrid::buildWith(Get xyz, size_t n, const ColumnGridParams& params) {
  params.validate();
  require(n < size_t(std::numeric_limits<int32_t>::max()), "scan too large for the column grid");
  cell_ = params.cell_size;
  inv_cell_ = float(1.0 / cell_);
  nx_ = ny_ = 0;
  n_valid_ = 0;
  col_of_cell_.clear();
  row_start_.clear();
  col_of_point_.assign(n, -1);
  min_z_.clear();
  minima_.clear();
  minima_cells_.clear();

  float xmin = std::numeric_limits<float>::infinity(), ymin = xmin;
  float xmax = -xmin, ymax = -xmin, zmin = xmin, zmax = -xmin;
  // Pass 1: validity (kept in col_of_point_: 0 valid, -1 not) and the x-y bounds.
  size_t valid = 0;
  int32_t* col_of = col_of_point_.data();
  for (size_t k = 0; k < n; ++k) {
    const float* p = xyz(k);
    if (isInvalidXyz(p)) continue;
    col_of[k] = 0;
    ++valid;
    xmin = std::min(xmin, p[0]);
    xmax = std::max(xmax, p[0]);
    ymin = std::min(ymin, p[1]);
    ymax = std::max(ymax, p[1]);
    zmin = std::min(zmin, p[2]);
    zmax = std::max(zmax, p[2]);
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
  const size_t ncell = size_t(nx) * size_t(ny);
  // Pass 2: the cell of every point (kept in col_of_point_), occupied cells marked 0.
  col_of_cell_.assign(ncell, -1);
  const float inv = inv_cell_;
  const int64_t i0 = i0_, j0 = j0_;
  const int nxi = nx_, nyi = ny_;
  int32_t* cidx = col_of_cell_.data();
  for (size_t k = 0; k < n; ++k) {
    if (col_of[k] < 0) continue;
    const float* p = xyz(k);
    // Clamped against float rounding at the far edge.
    const int ix = std::min(std::max(int(fastFloor(p[0] * inv) - i0), 0), nxi - 1);
    const int iy = std::min(std::max(int(fastFloor(p[1] * inv) - j0), 0), nyi - 1);
    const int32_t c = ix + iy * nxi;
    col_of[k] = c;
    cidx[c] = 0;
  }
  // Column indices in row-major cell order.
  int32_t ncol = 0;
  row_start_.resize(size_t(nyi) + 1);
  for (int iy = 0; iy < nyi; ++iy) {
    row_start_[size_t(iy)] = ncol;
    const size_t c0 = size_t(iy) * size_t(nxi);
    for (size_t c = c0; c < c0 + size_t(nxi); ++c)
      if (cidx[c] == 0) {
        cidx[c] = ncol++;
        minima_cells_.push_back(int64_t(c));
      }
  }
  row_start_[size_t(nyi)] = ncol;
  // Pass 3: cell -> column, and the lowest point of each column (the first one on ties). The
  // running minimum z lives in its own array: reading it back from the points would be a
  // cache miss per point.
  minima_.assign(size_t(ncol), -1);
  min_z_.assign(size_t(ncol), std::numeric_limits<float>::infinity());
  int32_t* cmin = minima_.data();
  float* mz = min_z_.data();
  for (size_t k = 0; k < n; ++k) {
    if (col_of[k] < 0) continue;
    const int32_t c = cidx[col_of[k]];
    col_of[k] = c;
    const float z = xyz(k)[2];
    if (z < mz[c]) {
      mz[c] = z;
      cmin[c] = static_cast<int32_t>(k);
    }
  }
}

void ColumnGrid::build(const Point* pts, size_t n, const ColumnGridParams& params) {
  build(PointView(n ? &pts[0].x : nullptr, sizeof(Point), n), params);
}

void ColumnGrid::build(const PointView& view, const ColumnGridParams& params) {
  const unsigned char* base = view.base;
  const size_t stride = view.stride;
  if (view.index) {
    const int32_t* index = view.index;
    buildWith([=](size_t k) { return reinterpret_cast<const float*>(base + stride * size_t(index[k])); }, view.size(), params);
  } else {
    buildWith([=](size_t k) { return reinterpret_cast<const float*>(base + stride * k); }, view.size(), params);
  }
}

}  // namespace terramap
