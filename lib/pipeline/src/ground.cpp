#include "terramap/pipeline/ground.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <iomanip>
#include <sstream>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/key_value.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

const char* toString(UpAxis up) {
  switch (up) {
    case UpAxis::kPlusX: return "x";
    case UpAxis::kPlusY: return "y";
    case UpAxis::kPlusZ: return "z";
    case UpAxis::kMinusX: return "-x";
    case UpAxis::kMinusY: return "-y";
    case UpAxis::kMinusZ: return "-z";
  }
  return "?";
}

Eigen::Matrix3f upRotation(UpAxis up) {
  Eigen::Matrix3f R;
  switch (up) {
    case UpAxis::kPlusX: R << 0, 0, -1, 0, 1, 0, 1, 0, 0; break;   // about y: x -> z
    case UpAxis::kPlusY: R << 1, 0, 0, 0, 0, -1, 0, 1, 0; break;   // about x: y -> z
    case UpAxis::kPlusZ: R.setIdentity(); break;
    case UpAxis::kMinusX: R << 0, 0, 1, 0, 1, 0, -1, 0, 0; break;  // about y: -x -> z
    case UpAxis::kMinusY: R << 1, 0, 0, 0, 0, 1, 0, -1, 0; break;  // about x: -y -> z (a camera frame)
    case UpAxis::kMinusZ: R << 1, 0, 0, 0, -1, 0, 0, 0, -1; break;  // about x by 180 degrees
  }
  return R;
}

namespace {

/// `in` rotated by R into `out` (points in input order, origin rotated alike). R is a signed
/// permutation: exact in float.
void rotateScan(const Scan& in, const Eigen::Matrix3f& R, Scan& out) {
  out.points.resize(in.points.size());
  for (size_t i = 0; i < in.points.size(); ++i) {
    const Point& p = in.points[i];
    const Eigen::Vector3f q = R * Eigen::Vector3f(p.x, p.y, p.z);
    out.points[i] = Point{q.x(), q.y(), q.z(), p.intensity};
  }
  out.origin = R.cast<double>() * in.origin;
  out.has_intensity = in.has_intensity;
}

/// The scan the pipeline works on: `in` itself with z up, else `in` rotated into z-up in `buf`.
const Scan& uprightScan(const Scan& in, UpAxis up, Scan& buf) {
  if (up == UpAxis::kPlusZ) return in;
  rotateScan(in, upRotation(up), buf);
  return buf;
}

/// The feature settings with the sensor origin in the z-up frame.
GroundFeatureParams uprightFeatures(const GroundParams& P) {
  GroundFeatureParams f = P.features;
  f.sensor_origin = upRotation(P.up) * P.features.sensor_origin;
  return f;
}

}  // namespace

const Settings<GroundParams>& GroundParams::settings() {
  using P = GroundParams;
  using setting::number;
  static const Settings<P> t = [] {
    // The grid's and the features' settings are theirs (ColumnGridParams, GroundFeatureParams),
    // reached through the parts; densification's and SMRF's ranges are the parts' too.
    const auto feature = [](const char* key) {
      return setting::member<P>(*findSetting(GroundFeatureParams::settings(), key),
                                [](auto& p) -> auto& { return p.features; });
    };
    const auto like = [](const auto& part, const char* key, const char* as, const char* help, auto field) {
      return setting::bound<P>(setting::renamed(setting::findInfo(part, key), as, help), field);
    };
    const Setting<ColumnGridParams>& cell = *findSetting(ColumnGridParams::settings(), "cell_size");
    Settings<P> v = {
        setting::memberAs<P>(cell, [](auto& p) -> auto& { return p.grid; },
                             setting::renamed(cell, "column_size",
                                              "column edge (a model's features were computed with its own value)")),
        feature("voxel_size"),
        feature("pyramid_levels"),
        setting::learned(feature("ray_model")),
        feature("sensor_origin"),
        setting::learned(feature("rays_to_all_points")),
        setting::learned(feature("features")),
        number<P>("ground_above", [](auto& p) -> auto& { return p.ground_above; }, "m", range::closed(0, 10),
                  "points at most this far above the TIN are ground"),
        number<P>("ground_above_slope", [](auto& p) -> auto& { return p.ground_above_slope; }, "m", range::closed(0, 10),
                  "extra ground_above per unit gradient of the TIN triangle under the point"),
        number<P>("ground_below", [](auto& p) -> auto& { return p.ground_below; }, "m", range::closed(0, 100),
                  "points at most this far below the TIN are ground"),
        number<P>("hull_max_dist", [](auto& p) -> auto& { return p.hull_max_dist; }, "m", range::closed(0, 1e4),
                  "outside the TIN hull, judge points against the nearest TIN vertex within this distance; farther: not classified"),
        number<P>("decision_threshold", [](auto& p) -> auto& { return p.decision_threshold; }, "", range::any(),
                  "SVM decision value above which a column minimum is a ground seed"),
        number<P>("seed_radius", [](auto& p) -> auto& { return p.seed_radius; }, "m", range::closed(0, 50),
                  "seed check radius, 0 = off"),
        number<P>("seed_max_slope", [](auto& p) -> auto& { return p.seed_max_slope; }, "degrees", range::closed(0, 89),
                  "seed check: steepest ground slope"),
        number<P>("seed_tolerance", [](auto& p) -> auto& { return p.seed_tolerance; }, "m", range::closed(0, 10),
                  "seed check: allowed step"),
        number<P>("low_outlier_radius", [](auto& p) -> auto& { return p.low_outlier_radius; }, "m", range::closed(0, 50),
                  "low-outlier check radius, 0 = off"),
        number<P>("low_outlier_depth", [](auto& p) -> auto& { return p.low_outlier_depth; }, "m", range::above(0),
                  "a seed this far below the median of the column minima around it is dropped"),
        number<P>("densify_cell", [](auto& p) -> auto& { return p.densify_cell; }, "m", range::closed(1, 500).orOff(0),
                  "seed vetting by TIN densification: start cell, 0 = off"),
        number<P>("densify_phases", [](auto& p) -> auto& { return p.densify_phases; }, "", range::closed(1, 4),
                  "TIN densification: grids of start cells, each shifted by half a cell (1: Axelsson's one grid; "
                  "4: also shifted in x, in y and in both)"),
        number<P>("densify_votes", [](auto& p) -> auto& { return p.densify_votes; }, "", range::closed(1, 4),
                  "TIN densification: a seed stays when this many of the densify_phases densifications take it"),
        like(TinDensifyParams::settings(), "max_dist", "densify_max_dist", "TIN densification: largest distance to the TIN",
             [](auto& p) -> auto& { return p.densify_max_dist; }),
        like(TinDensifyParams::settings(), "max_angle", "densify_max_angle",
             "TIN densification: largest angle to the facet corners", [](auto& p) -> auto& { return p.densify_max_angle; }),
        number<P>("smrf_window", [](auto& p) -> auto& { return p.smrf_window; }, "m", range::closed(0, 500),
                  "seed vetting by the simple morphological filter: largest opening radius (at least the column size), 0 = off"),
        like(SmrfParams::settings(), "slope", "smrf_slope", "simple morphological filter: slope threshold (rise over run)",
             [](auto& p) -> auto& { return p.smrf_slope; }),
        number<P>("structure_low", [](auto& p) -> auto& { return p.structure_low; }, "m", range::closed(0, 10),
                  "vertical-structure columns: lowest structure height above the TIN"),
        number<P>("structure_high", [](auto& p) -> auto& { return p.structure_high; }, "m", range::above(0),
                  "vertical-structure columns: highest structure height above the TIN (above structure_low)"),
        number<P>("structure_ground_above", [](auto& p) -> auto& { return p.structure_ground_above; }, "m", range::atLeast(0),
                  "ground threshold in vertical-structure columns; >= ground_above = off"),
        feature("ray_max_length"),
    };
    // A property of the clouds, not of a model: not in model files; the flag's default is z.
    std::vector<std::pair<std::string, UpAxis>> axes;
    for (UpAxis a : {UpAxis::kPlusX, UpAxis::kPlusY, UpAxis::kPlusZ, UpAxis::kMinusX, UpAxis::kMinusY, UpAxis::kMinusZ})
      axes.emplace_back(toString(a), a);
    Setting<P> up = setting::choice<P>("up", [](auto& p) -> auto& { return p.up; }, axes,
                                       "the clouds' up axis, rotated into z-up before the pipeline (a depth camera's "
                                       "frame, y down: -y); not stored in model files");
    up.in_model = false;
    up.default_text = "z";
    v.push_back(std::move(up));
    return v;
  }();
  return t;
}

void GroundParams::validate() const {
  grid.validate();
  features.validate();
  checkSettings(settings(), *this);
  // What one setting's range cannot say.
  if (densify_cell > 0) TinDensifyParams{densify_max_dist, densify_max_angle, 30}.validate();
  require(densify_votes <= densify_phases, "densify_votes must be at most densify_phases");
  require(smrf_window == 0 || smrf_window >= grid.cell_size, "smrf_window must be 0 or at least the column size");
  if (smrf_window > 0) smrfParams().validate();
  require(structure_high > structure_low, "structure_high must be above structure_low");
}

SmrfParams GroundParams::smrfParams() const {
  SmrfParams s;
  s.cell = grid.cell_size;
  s.window = smrf_window;
  s.slope = smrf_slope;
  return s;
}


namespace {

// Drops seeds that stand above a nearby seed by more than the slope allows (see GroundParams).
// seed_z holds, per column at column index + 1, the seed's z or +inf (entry 0: empty cells,
// +inf); returns the number dropped.
size_t filterSeeds(const Scan& scan, const ColumnGrid& grid, const GroundParams& P,
                   std::vector<float>& seed_z) {
  if (P.seed_radius <= 0) return 0;
  const int R = int(std::ceil(P.seed_radius / grid.cellSize()));
  const double slope = std::tan(P.seed_max_slope * M_PI / 180.0);
  const double r2max = P.seed_radius * P.seed_radius;
  const float tol = float(P.seed_tolerance);
  const int nx = grid.nx(), ny = grid.ny();
  std::vector<size_t> drop;
  const auto& cells = grid.minimaCells();
  const auto& minima = grid.minima();
  const int32_t* col = grid.columnIndex();
  const float* sz = seed_z.data() + 1;  // sz[-1]: empty cell
  for (size_t k = 0; k < cells.size(); ++k) {
    const int64_t c = cells[k];
    const float pz = sz[k];
    if (!(pz < std::numeric_limits<float>::infinity())) continue;
    const Point& p = scan.points[size_t(minima[k])];
    const int ix = int(c % nx), iy = int(c / nx);
    bool bad = false;
    for (int yy = std::max(0, iy - R); yy <= std::min(ny - 1, iy + R) && !bad; ++yy)
      for (int xx = std::max(0, ix - R); xx <= std::min(nx - 1, ix + R); ++xx) {
        const int32_t qc = col[size_t(xx) + size_t(yy) * size_t(nx)];
        if (pz - sz[qc] <= tol) continue;  // cheap test first: not lower by more than tol
        const Point& q = scan.points[size_t(minima[size_t(qc)])];
        const double ddx = double(p.x) - q.x, ddy = double(p.y) - q.y;
        const double d2 = ddx * ddx + ddy * ddy;
        if (d2 > r2max) continue;
        if (double(pz) - q.z > slope * std::sqrt(d2) + P.seed_tolerance) { bad = true; break; }
      }
    if (bad) drop.push_back(k + 1);
  }
  for (size_t c : drop) seed_z[c] = std::numeric_limits<float>::infinity();
  return drop.size();
}

// Low outliers: flags the columns whose minimum lies more than low_outlier_depth below the
// median of the column minima within low_outlier_radius (multipath and other low returns,
// which would pull the TIN and the morphological filter's surface down). With seed_z, only
// the seeds (seed_z[k + 1] finite) are tested; without it, every column.
void markLowOutliers(const Scan& scan, const ColumnGrid& grid, const GroundParams& P,
                     const std::vector<float>* seed_z, std::vector<uint8_t>& low) {
  low.assign(grid.numColumns(), 0);
  if (P.low_outlier_radius <= 0) return;
  const int R = int(std::ceil(P.low_outlier_radius / grid.cellSize()));
  const int nx = grid.nx(), ny = grid.ny();
  const float depth = float(P.low_outlier_depth);
  const auto& cells = grid.minimaCells();
  const auto& minima = grid.minima();
  // The column minima's heights on the dense cell grid (NaN: no column), so that the window below
  // reads contiguous rows instead of looking each cell up and then its point.
  std::vector<float> zgrid(size_t(nx) * size_t(ny), std::numeric_limits<float>::quiet_NaN());
  for (size_t k = 0; k < cells.size(); ++k) zgrid[size_t(cells[k])] = scan.points[size_t(minima[k])].z;
  for (size_t k = 0; k < cells.size(); ++k) {
    if (seed_z && !((*seed_z)[k + 1] < std::numeric_limits<float>::infinity())) continue;
    const int64_t c = cells[k];
    const int ix = int(c % nx), iy = int(c / nx);
    const float z = zgrid[size_t(c)];
    // z < median - depth, the median being the element at n / 2 of the sorted neighbours: as
    // z < v - depth is monotone in v, it holds exactly when at least n - n / 2 neighbours v
    // satisfy it (a count instead of a partial sort).
    size_t n = 0, below = 0;
    for (int yy = std::max(0, iy - R); yy <= std::min(ny - 1, iy + R); ++yy) {
      const float* row = &zgrid[size_t(yy) * size_t(nx)];
      for (int xx = std::max(0, ix - R); xx <= std::min(nx - 1, ix + R); ++xx) {
        const float v = row[xx];
        if (std::isnan(v) || (xx == ix && yy == iy)) continue;
        ++n;
        below += z < v - depth ? 1 : 0;
      }
    }
    if (n < 3) continue;
    if (below >= n - n / 2) low[k] = 1;
  }
}

// Drops the seeds of columns where keep[k] is 0; returns the number dropped.
size_t dropSeeds(const std::vector<uint8_t>& keep, std::vector<float>& seed_z) {
  size_t n = 0;
  for (size_t k = 0; k < keep.size(); ++k)
    if (!keep[k] && seed_z[k + 1] < std::numeric_limits<float>::infinity()) {
      seed_z[k + 1] = std::numeric_limits<float>::infinity();
      ++n;
    }
  return n;
}

}  // namespace

GroundEstimator::GroundEstimator(GroundModel model) : model_(std::move(model)) {
  const GroundParams& P = model_.params;
  P.validate();
  feature_params_ = uprightFeatures(P);
  require(model_.svm.trained(), "ground model holds no trained SVM");
  require(model_.svm.dims() == P.features.numEnabled(),
          "ground model SVM has " + std::to_string(model_.svm.dims()) + " features, parameters enable " +
              std::to_string(P.features.numEnabled()));
}

const GroundResult& GroundEstimator::run(const Scan& input) {
  const GroundParams& P = model_.params;
  const Scan& scan = uprightScan(input, P.up, upright_);
  GroundResult& r = result_;
  labels_buf_.swap(r.labels);  // keep the per-point buffers across the reset
  height_buf_.swap(r.height);
  r = GroundResult{};
  r.labels.swap(labels_buf_);
  r.height.swap(height_buf_);
  r.points = scan.size();
  Timer total, t;
  grid_.build(scan, P.grid);
  r.grid_ms = t.lap();
  r.invalid = scan.size() - grid_.numValidPoints();
  r.columns = grid_.numColumns();
  r.labels.assign(scan.size(), kUnclassified);
  r.height.assign(scan.size(), std::numeric_limits<float>::quiet_NaN());
  if (r.columns == 0) {
    r.status = Status::kFailed;
    r.message = scan.empty() ? "empty cloud" : "no valid point (all NaN or no-return)";
    r.unclassified = scan.size();
    return r;
  }
  computeGroundFeatures(scan, grid_, feature_params_, features_, &workspace_);
  r.features_ms = t.lap();

  // Per-column buffers are sized to the occupied columns, not to the grid's bounding box.
  const auto& minima = grid_.minima();
  const size_t ncol = minima.size();
  seed_z_.assign(ncol + 1, std::numeric_limits<float>::infinity());  // column k at k + 1
  for (size_t k = 0; k < features_.rows(); ++k)
    if (model_.svm.decision(features_.row(k)) > P.decision_threshold)
      seed_z_[k + 1] = scan.points[size_t(minima[k])].z;
  r.classify_ms = t.lap();
  // Low outliers are tested on every column when the morphological filter needs them (they are
  // left out of its surface), else on the seeds only.
  const bool smrf = P.smrf_window > 0;
  markLowOutliers(scan, grid_, P, smrf ? nullptr : &seed_z_, low_);
  if (smrf) {  // a seed must also be ground to the morphological filter
    const auto& cells = grid_.minimaCells();
    smrf_z_.assign(size_t(grid_.nx()) * size_t(grid_.ny()), std::numeric_limits<float>::quiet_NaN());
    for (size_t k = 0; k < ncol; ++k)
      if (!low_[k]) smrf_z_[size_t(cells[k])] = scan.points[size_t(minima[k])].z;
    smrfRaster(smrf_z_, grid_.nx(), grid_.ny(), P.smrfParams(), smrf_ground_);
    keep_.resize(ncol);
    for (size_t k = 0; k < ncol; ++k) keep_[k] = smrf_ground_[size_t(cells[k])];  // low columns: empty, not ground
  } else {
    keep_.resize(ncol);
    for (size_t k = 0; k < ncol; ++k) keep_[k] = !low_[k];
  }
  r.seeds_dropped = dropSeeds(keep_, seed_z_);
  r.seeds_dropped += filterSeeds(scan, grid_, P, seed_z_);
  seeds_.clear();
  for (size_t k = 0; k < minima.size(); ++k)
    if (seed_z_[k + 1] < std::numeric_limits<float>::infinity())
      seeds_.push_back(scan.points[size_t(minima[k])]);
  if (P.densify_cell > 0 && !seeds_.empty()) {
    // Lowest seed of every densify_cell square starts the TIN; the rest must join it
    // (Axelsson 2000's progressive TIN densification).
    float x0 = seeds_[0].x, y0 = seeds_[0].y, x1 = x0, y1 = y0;
    for (const Point& q : seeds_) {
      x0 = std::min(x0, q.x); x1 = std::max(x1, q.x);
      y0 = std::min(y0, q.y); y1 = std::max(y1, q.y);
    }
    // The squares are anchored at multiples of densify_cell in the world's coordinates (the
    // scan's origin added), not at the seeds' corner: a tile run with its neighbours' buffer
    // (ground --buffer) then starts from the same seeds as one run over the merged tiles.
    const double cs = P.densify_cell;
    // densify_phases > 1: as many densifications as phases, each grid shifted by half a cell in
    // x, in y, or both; a seed stays when at least densify_votes of them take it (an ensemble:
    // the start seeds, and with them the result, no longer hang on one grid's phase).
    const int phases = P.densify_phases, votes_needed = P.densify_votes;
    std::vector<int> votes(seeds_.size(), 0);
    for (int ph = 0; ph < phases; ++ph) {
      const double sx = (ph == 1 || ph == 3) ? 0.5 * cs : 0.0, sy = (ph == 2 || ph == 3) ? 0.5 * cs : 0.0;
      const double ax = std::floor((double(x0) + scan.origin.x() + sx) / cs) * cs - scan.origin.x() - sx;
      const double ay = std::floor((double(y0) + scan.origin.y() + sy) / cs) * cs - scan.origin.y() - sy;
      const int cx = int((double(x1) - ax) / cs) + 1, cy = int((double(y1) - ay) / cs) + 1;
      std::vector<int32_t> low(size_t(cx) * size_t(cy), -1);
      for (size_t k = 0; k < seeds_.size(); ++k) {
        const int ix = std::max(0, std::min(cx - 1, int((double(seeds_[k].x) - ax) / cs)));
        const int iy = std::max(0, std::min(cy - 1, int((double(seeds_[k].y) - ay) / cs)));
        int32_t& m = low[size_t(ix) + size_t(iy) * size_t(cx)];
        if (m < 0 || seeds_[k].z < seeds_[size_t(m)].z) m = int32_t(k);
      }
      std::vector<uint8_t> is_initial(seeds_.size(), 0);
      std::vector<Point> initial, cand;
      std::vector<size_t> cand_index;
      for (int32_t m : low)
        if (m >= 0) { is_initial[size_t(m)] = 1; initial.push_back(seeds_[size_t(m)]); ++votes[size_t(m)]; }
      for (size_t k = 0; k < seeds_.size(); ++k)
        if (!is_initial[k]) cand.push_back(seeds_[k]), cand_index.push_back(k);
      const std::vector<uint8_t> ok =
          densifyTin(initial, cand, TinDensifyParams{P.densify_max_dist, P.densify_max_angle, 30});
      for (size_t k = 0; k < cand.size(); ++k)
        if (ok[k]) ++votes[cand_index[k]];
    }
    std::vector<Point> initial;
    for (size_t k = 0; k < seeds_.size(); ++k)
      if (votes[k] >= votes_needed) initial.push_back(seeds_[k]);
      else ++r.seeds_dropped;
    seeds_.swap(initial);
  }
  r.seeds = seeds_.size();
  r.seed_ms = t.lap();

  tin_.build(seeds_);
  r.tin_ms = t.lap();
  if (seeds_.empty()) {
    r.status = Status::kFailed;
    r.message = "no column minimum was classified as ground";
    r.unclassified = scan.size();
    return r;
  }
  // Height above the TIN of every point (eq. 13-15); the per-column face cache makes this
  // locate-free for most points. Then columns holding a vertical structure (a point between
  // structure_low and structure_high above the TIN) are flagged: their ground limit is
  // structure_ground_above.
  const auto& col_of = grid_.columnOfPoint();
  face_cache_.assign(ncol, -1);
  const float hull_max = float(P.hull_max_dist);
  const bool use_structure = P.structure_ground_above < P.ground_above;
  structure_.assign(use_structure ? ncol : 0, 0);
  const float s_lo = float(P.structure_low), s_hi = float(P.structure_high);
  const bool slope_term = P.ground_above_slope > 0;
  grad_.assign(slope_term ? scan.size() : 0, 0.f);
  outside_.clear();
  r.outside_hull = tin_.heights(scan.points.data(), col_of.data(), scan.size(), face_cache_.data(),
                                hull_max, r.height.data(), slope_term ? grad_.data() : nullptr, &outside_);
  // Outside the hull: height against the nearest TIN vertex within hull_max_dist, found by a
  // ring search over the seed columns (every TIN vertex is its column's minimum).
  if (!outside_.empty()) {
    seed_cell_.assign(ncol, 0);
    for (const Point& q : seeds_) {
      const int64_t c = grid_.cellOf(q.x, q.y);
      const int32_t qc = c >= 0 ? grid_.columnOf(c) : -1;
      if (qc >= 0) seed_cell_[size_t(qc)] = 1;
    }
    const int32_t* col = grid_.columnIndex();
    const auto& cells = grid_.minimaCells();
    const double cs = grid_.cellSize(), max2 = double(hull_max) * double(hull_max);
    const int nx = grid_.nx(), ny = grid_.ny();
    const int rings = int(std::ceil(double(hull_max) / cs)) + 1;
    for (const uint32_t k : outside_) {
      const Point& p = scan.points[k];
      const int64_t c = cells[size_t(col_of[k])];
      const int cx = int(c % nx), cy = int(c / nx);
      double best = max2;
      int32_t best_point = -1;
      auto visit = [&](int xx, int yy) {
        if (xx < 0 || yy < 0 || xx >= nx || yy >= ny) return;
        const int32_t qc = col[size_t(xx) + size_t(yy) * size_t(nx)];
        if (qc < 0 || !seed_cell_[size_t(qc)]) return;
        const int32_t m = minima[size_t(qc)];
        const Point& q = scan.points[size_t(m)];
        const double dx = double(p.x) - q.x, dy = double(p.y) - q.y, d2 = dx * dx + dy * dy;
        if (d2 < best || (d2 == best && best_point < 0)) { best = d2; best_point = m; }
      };
      for (int ring = 0; ring <= rings; ++ring) {
        if (ring >= 1 && double(ring - 1) * cs * double(ring - 1) * cs > best) break;  // lower bound
        if (ring == 0) { visit(cx, cy); continue; }
        for (int xx = cx - ring; xx <= cx + ring; ++xx) { visit(xx, cy - ring); visit(xx, cy + ring); }
        for (int yy = cy - ring + 1; yy <= cy + ring - 1; ++yy) { visit(cx - ring, yy); visit(cx + ring, yy); }
      }
      if (best_point >= 0) r.height[k] = p.z - scan.points[size_t(best_point)].z;
    }
  }
  if (use_structure)
    for (size_t k = 0; k < scan.size(); ++k) {
      const float h = r.height[k];
      if (h >= s_lo && h <= s_hi) structure_[size_t(col_of[k])] = 1;  // NaN compares false
    }
  for (size_t k = 0; k < scan.size(); ++k) {
    const float h = r.height[k];
    if (!(h == h)) continue;  // NaN: not classified
    const bool g = groundByHeight(h, slope_term ? grad_[k] : 0.f, use_structure && structure_[size_t(col_of[k])], P);
    r.labels[k] = g ? kGround : kNonGround;
    (g ? r.ground : r.non_ground)++;
  }
  r.unclassified = scan.size() - r.ground - r.non_ground;
  r.label_ms = t.lap();
  r.total_ms = total.ms();
  r.status = Status::kOk;
  return r;
}

GroundResult runGround(const Scan& scan, const GroundModel& model, Tin* tin_out) {
  GroundEstimator est(model);
  GroundResult r = est.run(scan);
  if (tin_out) *tin_out = est.releaseTin();
  return r;
}

void appendGroundSamples(const Scan& input, const std::vector<uint32_t>& truth,
                         const GroundParams& params, GroundSamples& out) {
  params.validate();
  require(truth.size() == input.size(), std::to_string(truth.size()) + " labels, scan has " +
                                            std::to_string(input.size()) + " points");
  Scan buf;
  const Scan& scan = uprightScan(input, params.up, buf);
  const GroundFeatureParams fp = uprightFeatures(params);
  ColumnGrid grid;
  grid.build(scan, params.grid);
  GroundFeatureMatrix F;
  computeGroundFeatures(scan, grid, fp, F);
  require(out.dims == 0 || out.dims == F.dims, "feature count differs between scans");
  out.dims = F.dims;
  const auto& minima = grid.minima();
  for (size_t k = 0; k < F.rows(); ++k) {
    const uint32_t t = truth[size_t(minima[k])];
    if (t > 1) continue;
    out.X.insert(out.X.end(), F.row(k), F.row(k) + F.dims);
    out.y.push_back(t == 1 ? 1 : -1);
  }
}

void subsampleGroundSamples(GroundSamples& S, size_t max_rows, uint32_t seed) {
  if (S.y.size() <= max_rows) return;
  std::vector<size_t> idx(S.y.size());
  std::iota(idx.begin(), idx.end(), size_t(0));
  std::mt19937 rng(seed);
  std::shuffle(idx.begin(), idx.end(), rng);
  idx.resize(max_rows);
  std::sort(idx.begin(), idx.end());
  GroundSamples T;
  T.dims = S.dims;
  for (size_t i : idx) {
    T.X.insert(T.X.end(), S.X.begin() + long(i * size_t(S.dims)), S.X.begin() + long((i + 1) * size_t(S.dims)));
    T.y.push_back(S.y[i]);
  }
  S = std::move(T);
}

ColumnAnalysis analyzeColumns(const Scan& scan, const std::vector<uint32_t>& truth,
                              const ColumnGridParams& params) {
  require(truth.size() == scan.size(), std::to_string(truth.size()) + " labels, scan has " +
                                           std::to_string(scan.size()) + " points");
  ColumnGrid grid;
  grid.build(scan, params);
  ColumnAnalysis a;
  a.points = scan.size();
  a.columns = grid.numColumns();
  // Per cell: bit 0 = has a ground point, bit 1 = has a non-ground point.
  std::vector<uint8_t> flags(size_t(grid.nx()) * size_t(grid.ny()), 0);
  for (size_t k = 0; k < scan.size(); ++k) {
    if (isInvalid(scan.points[k]) || truth[k] > 1) continue;
    const int64_t c = grid.cellOf(scan.points[k].x, scan.points[k].y);
    if (c >= 0) flags[size_t(c)] |= truth[k] == 1 ? 1 : 2;
  }
  const auto& cells = grid.minimaCells();
  const auto& minima = grid.minima();
  for (size_t k = 0; k < cells.size(); ++k) {
    const uint8_t f = flags[size_t(cells[k])];
    if (f == 0) ++a.no_truth;
    else if (f == 1) ++a.only_ground;
    else if (f == 2) ++a.only_non_ground;
    else if (truth[size_t(minima[k])] == 1) ++a.both_ground_selected;
    else ++a.both_non_ground_selected;
  }
  return a;
}

// ---- model file -------------------------------------------------------------------------

std::string GroundModel::serialize() const {
  std::ostringstream o;
  o << std::setprecision(17);
  const GroundParams& p = params;
  o << "terramap-ground-model " << kFormatVersion << "\n";
  o << "# features f1..f8: Zhou et al. 2012 eq. 6-12 (f7 pyramid filter, f8 ray tracing)\n";
  auto oneLine = [](std::string v) {
    for (auto& c : v) if (c == '\n' || c == '\r') c = ' ';
    return v;
  };
  o << "name " << (name.empty() ? std::string("custom") : oneLine(name)) << "\n";
  o << "trained_on " << (trained_on.empty() ? std::string("-") : oneLine(trained_on)) << "\n";
  o << "cv_accuracy " << cv_accuracy << "\n";
  for (const auto& st : GroundParams::settings())
    if (st.in_model) o << st.key << ' ' << formatSetting(st, st.get(p)) << "\n";
  o << "svm\n" << svm.serialize();
  return o.str();
}

static GroundModel deserializeGroundUnchecked(const std::string& text);

GroundModel GroundModel::deserialize(const std::string& text) {
  // Messages quote the file's own text (keys, tokens): control bytes become \xNN (one line).
  try {
    return deserializeGroundUnchecked(text);
  } catch (const Error& e) {
    throw Error(cleanText(e.what()));
  }
}

static GroundModel deserializeGroundUnchecked(const std::string& text) {
  KeyValueReader in(text, "ground model");
  in.readVersion("terramap-ground-model", GroundModel::kFormatVersion);
  GroundModel m;
  GroundParams& p = m.params;
  while (in.next()) {
    const std::string& key = in.key();
    if (key == "svm") {
      in.expect(0);
      m.svm = SvmModel::deserialize(in.takeRest());
    } else if (key == "name") {
      m.name = std::string(in.rest());
      if (m.name.empty()) in.fail("empty name");
    } else if (key == "trained_on") {
      m.trained_on = std::string(in.rest());
      if (m.trained_on == "-") m.trained_on.clear();
    } else if (key == "cv_accuracy") {
      m.cv_accuracy = in.oneReal();
      if (!(m.cv_accuracy == -1 || (m.cv_accuracy >= 0 && m.cv_accuracy <= 1)))
        in.fail("cv_accuracy must be in [0, 1] (or -1: not run)");
    } else if (const Setting<GroundParams>* st = findSetting(GroundParams::settings(), key); st && st->in_model) {
      try {
        st->set(p, parseSettingTokens(*st, in.values()));
      } catch (const Error& e) {
        in.fail(e.what());
      }
    } else {
      in.unknownKey();
    }
  }
  if (!in.seen("features")) in.fail("no 'features' line");
  if (!m.svm.trained()) in.fail("no 'svm' block");
  try {
    p.validate();
  } catch (const Error& e) {
    in.fail(e.what());
  }
  if (m.svm.dims() != p.features.numEnabled())
    in.fail("SVM has " + std::to_string(m.svm.dims()) + " features, 'features' names " +
            std::to_string(p.features.numEnabled()));
  return m;
}

}  // namespace terramap
