#include "terramap/geometry/ground_features.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "terramap/core/error.hpp"

namespace terramap {

const std::array<std::string, kNumGroundFeatures>& groundFeatureNames() {
  static const std::array<std::string, kNumGroundFeatures> names{
      {"f1", "f2", "f3", "f4", "f5", "f6", "f7", "f8"}};
  return names;
}

const Settings<GroundFeatureParams>& GroundFeatureParams::settings() {
  using P = GroundFeatureParams;
  using setting::number;
  static const Settings<P> t = {
      number<P>("voxel_size", [](auto& p) -> auto& { return p.voxel_size; }, "m", range::leftOpen(0.01, 100),
                "voxel edge of f7 and f8"),
      number<P>("pyramid_levels", [](auto& p) -> auto& { return p.pyramid_levels; }, "", range::closed(1, 50),
                "f7 pyramid depth (voxels)"),
      setting::choice<P>("ray_model", [](auto& p) -> auto& { return p.ray_model; },
                         std::vector<std::pair<std::string, P::RayModel>>{{"origin", P::RayModel::kOrigin},
                                                                          {"vertical", P::RayModel::kVertical}},
                         "f8 rays from the sensor origin, or vertical (airborne)"),
      setting::custom<P>(
          {"sensor_origin", SettingType::kReals, "m", range::any(), {}, 3,
           "sensor position in the scan frame, the start of the f8 rays"},
          [](const P& p) -> SettingValue {
            return std::vector<double>{p.sensor_origin.x(), p.sensor_origin.y(), p.sensor_origin.z()};
          },
          [](P& p, const SettingValue& v) {
            const auto& o = std::get<std::vector<double>>(v);
            require(o.size() == 3, "'sensor_origin' needs 3 values");
            p.sensor_origin = Eigen::Vector3f(float(o[0]), float(o[1]), float(o[2]));
          }),
      setting::boolean<P>("rays_to_all_points", [](auto& p) -> auto& { return p.rays_to_all_points; },
                          "f8 rays to every valid point, not only to the column minima"),
      setting::custom<P>(
          {"features", SettingType::kNames, "", range::any(),
           std::vector<std::string>(groundFeatureNames().begin(), groundFeatureNames().end()), 0,
           "the features f1..f8 the SVM uses"},
          [](const P& p) -> SettingValue { return p.enabledNames(); },
          [](P& p, const SettingValue& v) { p.setEnabled(std::get<std::vector<std::string>>(v)); }),
      number<P>("ray_max_length", [](auto& p) -> auto& { return p.ray_max_length; }, "m",
                range::closed(1, 1e5).orOff(0), "f8: targets farther than this from the sensor origin cast no ray, 0 = no cap"),
  };
  return t;
}

void GroundFeatureParams::validate() const {
  checkSettings(settings(), *this, "ground features");
  require(numEnabled() >= 1, "at least one ground feature must be enabled");
}

int GroundFeatureParams::numEnabled() const {
  return int(std::count(enabled.begin(), enabled.end(), true));
}

void GroundFeatureParams::setEnabled(const std::vector<std::string>& names) {
  enabled.fill(false);
  const auto& all = groundFeatureNames();
  for (const auto& n : names) {
    auto it = std::find(all.begin(), all.end(), n);
    if (it == all.end()) throw Error("unknown ground feature '" + n + "' (known: f1..f8)");
    enabled[size_t(it - all.begin())] = true;
  }
}

std::vector<std::string> GroundFeatureParams::enabledNames() const {
  std::vector<std::string> v;
  for (int k = 0; k < kNumGroundFeatures; ++k)
    if (enabled[size_t(k)]) v.push_back(groundFeatureNames()[size_t(k)]);
  return v;
}

namespace {

constexpr int kRayBlock = 4;  // f8: cells per side of the coarse blocks rays skip over

// f8: 2D DDA over the column grid along the ray origin -> target (Amanatides & Woo). Every
// occupied column the ray crosses with its whole in-column segment below the bottom of the
// voxel holding that column's minimum gets one count; the target's own column is skipped.
// The walk is two-level: kRayBlock^2 blocks whose highest voxel bottom lies below the ray are
// crossed in one step (most of a ray's length, over open ground).
void traceRay(const ColumnGrid& grid, const Eigen::Vector3f& o, const Point& t,
              const float* voxel_bottom, const std::vector<float>& block_max, float* score) {
  const float s = float(grid.cellSize());
  // Grid-local coordinates in cells: cell (0,0) spans [0,1)^2. Float is ample: a scan spans
  // at most a few thousand cells.
  const float ox = o.x() / s - float(grid.i0()), oy = o.y() / s - float(grid.j0());
  const float tx = t.x / s - float(grid.i0()), ty = t.y / s - float(grid.j0());
  const float dx = tx - ox, dy = ty - oy, dz = t.z - o.z();
  const int nx = grid.nx(), ny = grid.ny();
  // Clip the segment to the grid box [0,nx] x [0,ny].
  float t0 = 0.f, t1 = 1.f;
  auto clip = [&](float p, float d, float lo, float hi) {
    if (std::abs(d) < 1e-9f) return p >= lo && p <= hi;
    float a = (lo - p) / d, b = (hi - p) / d;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    return t0 <= t1;
  };
  if (!clip(ox, dx, 0.f, float(nx)) || !clip(oy, dy, 0.f, float(ny))) return;
  const int tix = int(std::floor(tx)), tiy = int(std::floor(ty));
  const int stx = dx > 0 ? 1 : -1, sty = dy > 0 ? 1 : -1;
  constexpr float inf = std::numeric_limits<float>::infinity();
  const bool movex = std::abs(dx) > 1e-9f, movey = std::abs(dy) > 1e-9f;
  const float oz = o.z();
  // Per column, at column index + 1 (entry 0: empty cells, bottom -inf, never counted).
  const int32_t* col = grid.columnIndex();
  const float* bottom = voxel_bottom + 1;
  float* sc = score + 1;
  const int B = kRayBlock, nbx = (nx + B - 1) / B, nby = (ny + B - 1) / B;
  // Coarse walk over blocks.
  int bx = std::min(std::max(int(std::floor((ox + t0 * dx) / float(B))), 0), nbx - 1);
  int by = std::min(std::max(int(std::floor((oy + t0 * dy) / float(B))), 0), nby - 1);
  float bmx = movex ? (float((bx + (dx > 0)) * B) - ox) / dx : inf;
  float bmy = movey ? (float((by + (dy > 0)) * B) - oy) / dy : inf;
  const float bdx = movex ? float(B) / std::abs(dx) : inf, bdy = movey ? float(B) / std::abs(dy) : inf;
  float btin = t0;
  while (true) {
    const float btout = std::min(std::min(bmx, bmy), t1);
    const float zmin = oz + std::min(btin * dz, btout * dz);
    if (zmin < block_max[size_t(bx) + size_t(by) * size_t(nbx)]) {
      // Fine walk over the cells of this block, parameters [btin, btout].
      const int cx0 = bx * B, cx1 = std::min(nx, cx0 + B) - 1;
      const int cy0 = by * B, cy1 = std::min(ny, cy0 + B) - 1;
      const float tm = btin;  // entry point, clamped into the block below
      int ix = std::min(std::max(int(std::floor(ox + tm * dx)), cx0), cx1);
      int iy = std::min(std::max(int(std::floor(oy + tm * dy)), cy0), cy1);
      float tmx = movex ? (float(ix + (dx > 0)) - ox) / dx : inf;
      float tmy = movey ? (float(iy + (dy > 0)) - oy) / dy : inf;
      const float tdx = movex ? 1.f / std::abs(dx) : inf, tdy = movey ? 1.f / std::abs(dy) : inf;
      float tin = btin;
      while (true) {
        const float tout = std::min(std::min(tmx, tmy), btout);
        if (!(ix == tix && iy == tiy)) {
          const float zmax = oz + std::max(tin * dz, tout * dz);  // top of the in-column segment
          const int32_t c = col[size_t(ix) + size_t(iy) * size_t(nx)];
          if (zmax < bottom[c]) sc[c] += 1.f;  // empty cells read -inf
        }
        if (tout >= btout) break;
        if (tmx < tmy) {
          ix += stx;
          tin = tmx;
          tmx += tdx;
          if (ix < cx0 || ix > cx1) break;
        } else {
          iy += sty;
          tin = tmy;
          tmy += tdy;
          if (iy < cy0 || iy > cy1) break;
        }
      }
    }
    if (btout >= t1) break;
    if (bmx < bmy) {
      bx += stx;
      btin = bmx;
      bmx += bdx;
      if (bx < 0 || bx >= nbx) break;
    } else {
      by += sty;
      btin = bmy;
      bmy += bdy;
      if (by < 0 || by >= nby) break;
    }
  }
}

}  // namespace

inline int64_t fastFloor(double v) {
  const int64_t i = static_cast<int64_t>(v);
  return i - (v < static_cast<double>(i));
}

void computeGroundFeatures(const PointView& P, const ColumnGrid& grid,
                           const GroundFeatureParams& params, GroundFeatureMatrix& out,
                           GroundFeatureWorkspace* workspace) {
  params.validate();
  const auto& minima = grid.minima();
  const auto& cells = grid.minimaCells();
  const size_t n = minima.size();
  out.dims = params.numEnabled();
  out.values.assign(n * size_t(out.dims), 0.f);
  if (n == 0) return;
  const int nx = grid.nx();
  const auto& en = params.enabled;
  const double vox = params.voxel_size;

  GroundFeatureWorkspace local;
  GroundFeatureWorkspace& ws = workspace ? *workspace : local;
  const int32_t* col = grid.columnIndex();  // cell -> column index, -1 empty
  // The column minima, gathered once (the only random reads of the scan), in column order.
  std::vector<Point>& mins = ws.mins;
  mins.resize(n);
  for (size_t r = 0; r < n; ++r) {
    const float* q = P.xyz(size_t(minima[r]));
    mins[r] = Point{q[0], q[1], q[2], 0.f};
  }
  // Voxel indices of every column minimum (f7) and the bottom of its voxel (f8), per column
  // at r + 1; entry 0 stands for an empty cell.
  std::vector<float>& score = ws.score;
  score.clear();
  if (en[6]) {
    // Empty cells get a z index far above everything: they never fall inside a pyramid.
    ws.vox.resize(n + 1);
    ws.vox[0] = {0, 0, std::numeric_limits<int32_t>::max() / 2};
    ws.cx.resize(n);
    for (size_t r = 0; r < n; ++r) {
      ws.vox[r + 1] = {int32_t(fastFloor(mins[r].x / vox)), int32_t(fastFloor(mins[r].y / vox)),
                       int32_t(fastFloor(mins[r].z / vox))};
      ws.cx[r] = int32_t(cells[r] % nx);
    }
  }
  if (en[7] && params.ray_model == GroundFeatureParams::RayModel::kOrigin) {
    std::vector<float>& bottom = ws.bottom;
    bottom.resize(n + 1);
    bottom[0] = -std::numeric_limits<float>::infinity();
    // Highest voxel bottom of every kRayBlock^2 block of columns.
    const int B = kRayBlock, nbx = (nx + B - 1) / B, nby = (grid.ny() + B - 1) / B;
    ws.block_max.assign(size_t(nbx) * size_t(nby), -std::numeric_limits<float>::infinity());
    for (size_t r = 0; r < n; ++r) {
      const float b = float(double(fastFloor(double(mins[r].z) / vox)) * vox);
      bottom[r + 1] = b;
      const int cx = int(cells[r] % nx), cy = int(cells[r] / nx);
      float& m = ws.block_max[size_t(cx / B) + size_t(cy / B) * size_t(nbx)];
      m = std::max(m, b);
    }
    score.assign(n + 1, 0.f);
    const Eigen::Vector3f& o = params.sensor_origin;
    // Targets beyond ray_max_length cast no ray (0: no cap).
    const float cap2 = params.ray_max_length > 0 ? float(params.ray_max_length * params.ray_max_length)
                                                 : std::numeric_limits<float>::infinity();
    auto inRange = [&](const Point& p) {
      const float dx = p.x - o.x(), dy = p.y - o.y(), dz = p.z - o.z();
      return dx * dx + dy * dy + dz * dz <= cap2;
    };
    if (params.rays_to_all_points) {
      for (size_t k = 0; k < P.size(); ++k) {
        const float* q = P.xyz(k);
        const Point p{q[0], q[1], q[2], 0.f};
        if (!isInvalid(p) && inRange(p)) traceRay(grid, o, p, bottom.data(), ws.block_max, score.data());
      }
    } else {
      for (size_t r = 0; r < n; ++r)
        if (inRange(mins[r])) traceRay(grid, o, mins[r], bottom.data(), ws.block_max, score.data());
    }
  }

  // f7 search radius in columns for a pyramid of `levels` voxels.
  const int L = params.pyramid_levels;
  // A voxel L steps away in x-y can start up to (L + 1) voxels away, hence L + 1.
  const int R7 = int(std::ceil((L + 1) * vox / grid.cellSize()));
  // Voxels the size of the columns share their x-y grid (both floor(x / s)): a faster f7.
  const bool aligned = vox == grid.cellSize();
  const int ny = grid.ny();
  // f7 window: half-width in columns, and the run of occupied columns per window row.
  const int W = aligned ? L : R7;
  std::vector<int32_t> win_first(en[6] ? size_t(2 * W + 1) : 0), win_last(win_first.size());
  int win_iy = -1;

  for (size_t r = 0; r < n; ++r) {
    const Point& p = mins[r];
    const int ix = int(cells[r] % nx), iy = int(cells[r] / nx);
    // Neighbourhood: the column itself and its occupied 8-neighbours.
    float nz[9];
    Eigen::Vector3d pts[9];
    int N = 0, occ = 0;
    float zmin_nb = std::numeric_limits<float>::infinity();
    pts[N++] = Eigen::Vector3d(p.x, p.y, p.z);
    nz[0] = p.z;
    for (int yy = std::max(0, iy - 1); yy <= std::min(ny - 1, iy + 1); ++yy)
      for (int xx = std::max(0, ix - 1); xx <= std::min(nx - 1, ix + 1); ++xx) {
        const int32_t qc = col[size_t(xx) + size_t(yy) * size_t(nx)];
        if (qc < 0 || (xx == ix && yy == iy)) continue;
        const Point& q = mins[size_t(qc)];
        ++occ;
        zmin_nb = std::min(zmin_nb, q.z);
        nz[N] = q.z;
        pts[N++] = Eigen::Vector3d(q.x, q.y, q.z);
      }
    float f[kNumGroundFeatures] = {0, 0, 0, 0, 0, 0, 0, 0};
    f[0] = float(occ);                                     // eq. (6)
    f[1] = occ ? zmin_nb - p.z : 0.f;                      // eq. (7)
    f[2] = p.z;                                            // eq. (8)
    float zsum = 0.f;                                      // eq. (9), as the mean of the N values
    for (int k = 0; k < N; ++k) zsum += nz[k];
    f[3] = zsum / float(N);
    if ((en[4] || en[5]) && N >= 3) {                      // eq. (10)-(12), PCA plane fit
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int k = 0; k < N; ++k) mean += pts[k];
      mean /= N;
      Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
      for (int k = 0; k < N; ++k) {
        const Eigen::Vector3d d = pts[k] - mean;
        C.noalias() += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
      es.computeDirect(C);
      const Eigen::Vector3d nrm = es.eigenvectors().col(0);  // smallest eigenvalue
      f[4] = float(std::abs(nrm.z()));                         // eq. (11), sign-free
      f[5] = float(std::max(0.0, es.eigenvalues()(0)) / N);    // eq. (12)
    }
    if (en[6]) {
      // f7 visits only the occupied columns of each row of the window: the columns of a row
      // are a run of column indices in increasing x (empty cells never count).
      const std::array<int32_t, 3>* vx = ws.vox.data() + 1;
      const int32_t* cxs = ws.cx.data();
      const int32_t* rs = grid.rowStart().data();
      const int y0 = std::max(0, iy - W), y1 = std::min(ny - 1, iy + W);
      const int x0 = ix - W, x1 = ix + W;
      // The window's run [first, last) in each of its rows: searched when the window moves
      // to a new row of columns, then only pushed forwards (columns come in increasing x).
      const bool new_row = iy != win_iy;
      win_iy = iy;
      const auto pv = vx[r];
      int count = 0;
      for (int yy = y0; yy <= y1; ++yy) {
        const int32_t e = rs[yy + 1];
        int32_t& first = win_first[size_t(yy - iy + W)];
        int32_t& last = win_last[size_t(yy - iy + W)];
        if (new_row) {
          first = int32_t(std::lower_bound(cxs + rs[yy], cxs + e, x0) - cxs);
          last = int32_t(std::upper_bound(cxs + first, cxs + e, x1) - cxs);
        } else {
          while (first < e && cxs[first] < x0) ++first;
          if (last < first) last = first;
          while (last < e && cxs[last] <= x1) ++last;
        }
        if (aligned) {  // voxels = columns: the x-y voxel distance is the column offset
          const int ady = std::abs(yy - iy);
          for (int32_t q = first; q < last; ++q) {
            const int lvl = pv[2] - vx[q][2];  // the point itself has level 0
            const int lo = std::max(std::max(std::abs(cxs[q] - ix), ady), 1);
            count += (lvl >= lo) & (lvl <= L);
          }
        } else {  // other candidates inside the downward pyramid of voxels under p
          for (int32_t q = first; q < last; ++q) {
            const auto& qv = vx[q];
            const int lvl = pv[2] - qv[2];
            const int d = std::max(std::abs(qv[0] - pv[0]), std::abs(qv[1] - pv[1]));
            count += (lvl >= 1) & (lvl <= L) & (d <= lvl);
          }
        }
      }
      f[6] = float(count);
    }
    if (en[7] && !score.empty()) f[7] = score[r + 1];
    float* row = out.values.data() + r * size_t(out.dims);
    for (int k = 0, c = 0; k < kNumGroundFeatures; ++k)
      if (en[size_t(k)]) row[c++] = f[k];
  }
}

}  // namespace terramap
