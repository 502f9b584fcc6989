#include "terramap/sim/forest.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "terramap/core/error.hpp"
#include "raycast.hpp"

namespace terramap::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kCorridor = 2.5;   // m kept clear on each side of the path
constexpr double kGrid = 0.1;       // terrain sample spacing (m)
constexpr double kCell = 4.0;       // object grid cell (m)
constexpr double kLidarHeight = 1.6;
// Dense undergrowth: the half width of the strip kept clear along the path (the robot's own
// path), and the cell of the undergrowth's own object grid (small objects, a low top).
constexpr double kUnderCorridor = 1.25;
constexpr double kUCell = 2.0;
constexpr double kTallGrassDensity = 0.20, kUnderBushDensity = 0.06, kRockDensity = 0.05, kUnderLogDensity = 0.02;

using detail::hash01;

/// Smooth value noise in [0, 1] at scale `s` (m).
inline double noise2(double x, double y, double s, uint32_t seed) {
  const double fx = x / s, fy = y / s;
  const double ix = std::floor(fx), iy = std::floor(fy);
  double tx = fx - ix, ty = fy - iy;
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  const int64_t X = int64_t(ix), Y = int64_t(iy);
  const double a = hash01(X, Y, seed), b = hash01(X + 1, Y, seed), c = hash01(X, Y + 1, seed),
               d = hash01(X + 1, Y + 1, seed);
  return (a * (1 - tx) + b * tx) * (1 - ty) + (c * (1 - tx) + d * tx) * ty;
}

struct Ellipsoid {  // rotated about z by `yaw`
  Eigen::Vector3d c, r;
  double cos_yaw, sin_yaw;
  uint8_t label;
};
struct Trunk {
  double x, y, radius, z0, z1;
};

}  // namespace

void ForestParams::validate() const { checkSettings(forestSettings(), *this, "forest"); }

struct ForestSimulator::World {
  ForestParams p;
  int frames = 0;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;  // terrain extent
  int nx = 0, ny = 0;
  std::vector<float> h;                   // terrain samples
  double hmax = 0, slope_bound = 0;
  std::vector<Ellipsoid> ell;
  std::vector<Trunk> trunks;
  int cx = 0, cy = 0;
  std::vector<std::vector<int>> cells;    // object ids: >= 0 ellipsoid, < 0 trunk -(i+1)
  double objects_top = 0;
  // Dense undergrowth (empty without): ellipsoids ell[i], i >= first_under, in a grid of their own
  // with the highest top of each cell.
  size_t first_under = 0;
  int ucx = 0, ucy = 0;
  std::vector<std::vector<int>> ucells;
  std::vector<double> ucell_top;
  double under_top = -kInf;
  CameraModel cam;
  std::vector<Eigen::Vector3d> pixel_dirs;  // camera-frame unit rays, row-major

  double pathY(double x) const { return 3.0 * std::sin(2 * kPi * x / 80.0); }
  double pathSlope(double x) const { return 3.0 * 2 * kPi / 80.0 * std::cos(2 * kPi * x / 80.0); }
  /// Distance from (x, y) to the path curve, sampled every 0.05 m within 6 m along x: the curve's
  /// slope is at most 0.24, so for a point within 11 m of it in y its nearest point is less than
  /// 3 m away along x.
  double pathDistance(double x, double y) const {
    double best = kInf;
    for (double xs = x - 6.0; xs <= x + 6.0; xs += 0.05) best = std::min(best, std::hypot(x - xs, y - pathY(xs)));
    return best;
  }
  void addUndergrowth();

  double height(double x, double y) const {
    const double gx = std::clamp((x - x0) / kGrid, 0.0, double(nx - 1) - 1e-9);
    const double gy = std::clamp((y - y0) / kGrid, 0.0, double(ny - 1) - 1e-9);
    const int ix = int(gx), iy = int(gy);
    const double tx = gx - ix, ty = gy - iy;
    const float* r0 = &h[size_t(iy) * size_t(nx) + size_t(ix)];
    const float* r1 = r0 + nx;
    return (r0[0] * (1 - tx) + r0[1] * tx) * (1 - ty) + (r1[0] * (1 - tx) + r1[1] * tx) * ty;
  }
  Eigen::Vector3d terrainNormal(double x, double y) const {
    const double e = kGrid;
    const double dx = (height(x + e, y) - height(x - e, y)) / (2 * e);
    const double dy = (height(x, y + e) - height(x, y - e)) / (2 * e);
    return Eigen::Vector3d(-dx, -dy, 1).normalized();
  }
  uint8_t groundClass(double x, double y) const {
    return noise2(x, y, 6.0, p.seed * 7 + 3) > 0.5 ? kGrass : kSoil;
  }

  struct Hit {
    double t = kInf;
    uint8_t label = kSky;
    Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  };

  /// Terrain: march with the Lipschitz bound (slope <= slope_bound), then bisect.
  void terrain(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tmax, Hit& hit) const {
    const double rate = std::abs(d.z()) + slope_bound * std::hypot(d.x(), d.y());
    double t = 0;
    double g = o.z() - height(o.x(), o.y());
    if (g <= 0) return;  // origin under the terrain: no hit
    for (int it = 0; it < 400 && t < tmax; ++it) {
      if (d.z() >= 0 && o.z() + t * d.z() > hmax + 0.01) return;  // rising above all terrain
      const double step = std::max(g / rate, 1e-4);
      const double tn = t + step;
      const Eigen::Vector3d q = o + tn * d;
      const double gn = q.z() - height(q.x(), q.y());
      if (gn <= 1e-4) {
        double lo = t, hi = tn;  // gap > 0 at lo, <= 0 (or tiny) at hi
        for (int k = 0; k < 30; ++k) {
          const double m = 0.5 * (lo + hi);
          const Eigen::Vector3d qm = o + m * d;
          (qm.z() - height(qm.x(), qm.y()) > 0 ? lo : hi) = m;
        }
        if (hi < tmax && hi < hit.t) {
          const Eigen::Vector3d qh = o + hi * d;
          hit.t = hi;
          hit.label = groundClass(qh.x(), qh.y());
          hit.n = terrainNormal(qh.x(), qh.y());
        }
        return;
      }
      t = tn;
      g = gn;
    }
  }

  void ellipsoid(const Ellipsoid& e, const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit& hit) const {
    // Local frame: rotate by -yaw about z around the centre, then scale to the unit sphere.
    const Eigen::Vector3d q = o - e.c;
    const Eigen::Vector3d ol((e.cos_yaw * q.x() + e.sin_yaw * q.y()) / e.r.x(),
                             (-e.sin_yaw * q.x() + e.cos_yaw * q.y()) / e.r.y(), q.z() / e.r.z());
    const Eigen::Vector3d dl((e.cos_yaw * d.x() + e.sin_yaw * d.y()) / e.r.x(),
                             (-e.sin_yaw * d.x() + e.cos_yaw * d.y()) / e.r.y(), d.z() / e.r.z());
    const double a = dl.squaredNorm(), b = ol.dot(dl), c = ol.squaredNorm() - 1;
    const double disc = b * b - a * c;
    if (disc < 0) return;
    double t = (-b - std::sqrt(disc)) / a;
    if (t <= 1e-6) t = (-b + std::sqrt(disc)) / a;
    if (t <= 1e-6 || t >= hit.t) return;
    const Eigen::Vector3d pl = ol + t * dl;  // on the unit sphere
    // Normal: gradient of the quadric, back to the world frame.
    const Eigen::Vector3d gl(pl.x() / e.r.x(), pl.y() / e.r.y(), pl.z() / e.r.z());
    hit.t = t;
    hit.label = e.label;
    hit.n = Eigen::Vector3d(e.cos_yaw * gl.x() - e.sin_yaw * gl.y(), e.sin_yaw * gl.x() + e.cos_yaw * gl.y(), gl.z()).normalized();
  }

  void trunk(const Trunk& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit& hit) const {
    if (detail::rayCylinder(o, d, c.x, c.y, c.radius, c.z0, c.z1, hit.t, hit.t, hit.n)) hit.label = kTrunk;
  }

  /// The undergrowth along the ray up to tend: a 2D DDA over its grid, a cell skipped when the ray
  /// passes above its highest object.
  void undergrowth(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tend, Hit& hit) const {
    const double gx = (o.x() - x0) / kUCell, gy = (o.y() - y0) / kUCell;
    int ix = int(std::floor(gx)), iy = int(std::floor(gy));
    const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
    const double tdx = std::abs(d.x()) > 1e-12 ? kUCell / std::abs(d.x()) : kInf;
    const double tdy = std::abs(d.y()) > 1e-12 ? kUCell / std::abs(d.y()) : kInf;
    double tx = std::abs(d.x()) > 1e-12 ? ((sx > 0 ? (ix + 1 - gx) : (gx - ix)) * kUCell) / std::abs(d.x()) : kInf;
    double ty = std::abs(d.y()) > 1e-12 ? ((sy > 0 ? (iy + 1 - gy) : (gy - iy)) * kUCell) / std::abs(d.y()) : kInf;
    double tcell = 0;
    for (;;) {
      const double tlim = std::min(tend, hit.t);
      if (tcell > tlim) break;
      const double zin = o.z() + tcell * d.z();
      if (d.z() >= 0 && zin > under_top) break;  // above all undergrowth, rising
      if (ix >= 0 && iy >= 0 && ix < ucx && iy < ucy) {
        const size_t c = size_t(iy) * size_t(ucx) + size_t(ix);
        const double zout = o.z() + std::min(std::min(tx, ty), tlim) * d.z();
        if (std::min(zin, zout) <= ucell_top[c])
          for (int id : ucells[c]) ellipsoid(ell[size_t(id)], o, d, hit);
      }
      if ((ix < 0 && sx < 0) || (ix >= ucx && sx > 0) || (iy < 0 && sy < 0) || (iy >= ucy && sy > 0)) break;
      if (tx < ty) { tcell = tx; tx += tdx; ix += sx; }
      else { tcell = ty; ty += tdy; iy += sy; }
    }
  }

  /// The nearest surface along a unit ray, up to tmax.
  Hit cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double tmax) const {
    Hit hit;
    terrain(o, d, tmax, hit);
    const double tend = std::min(tmax, hit.t);
    // Objects: 2D DDA over the object grid along the ray's ground track.
    const double dxy = std::hypot(d.x(), d.y());
    double gx = (o.x() - x0) / kCell, gy = (o.y() - y0) / kCell;
    int ix = int(std::floor(gx)), iy = int(std::floor(gy));
    const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
    const double tdx = std::abs(d.x()) > 1e-12 ? kCell / std::abs(d.x()) : kInf;
    const double tdy = std::abs(d.y()) > 1e-12 ? kCell / std::abs(d.y()) : kInf;
    double tx = std::abs(d.x()) > 1e-12 ? ((sx > 0 ? (ix + 1 - gx) : (gx - ix)) * kCell) / std::abs(d.x()) : kInf;
    double ty = std::abs(d.y()) > 1e-12 ? ((sy > 0 ? (iy + 1 - gy) : (gy - iy)) * kCell) / std::abs(d.y()) : kInf;
    double tcell = 0;
    const int max_cells = dxy < 1e-9 ? 1 : int(tend * dxy / kCell) + 3;
    for (int k = 0; k < max_cells + 2 && tcell <= std::min(tend, hit.t); ++k) {
      if (ix >= 0 && iy >= 0 && ix < cx && iy < cy) {
        for (int id : cells[size_t(iy) * size_t(cx) + size_t(ix)]) {
          if (id >= 0) ellipsoid(ell[size_t(id)], o, d, hit);
          else trunk(trunks[size_t(-id - 1)], o, d, hit);
        }
      }
      if (d.z() > 0 && o.z() + tcell * d.z() > objects_top) break;
      if ((ix < 0 && sx < 0) || (ix >= cx && sx > 0) || (iy < 0 && sy < 0) || (iy >= cy && sy > 0)) break;
      if (tx < ty) { tcell = tx; tx += tdx; ix += sx; }
      else { tcell = ty; ty += tdy; iy += sy; }
    }
    if (!ucells.empty()) undergrowth(o, d, tend, hit);
    if (hit.t > tmax) hit = Hit{};
    return hit;
  }

  Eigen::Isometry3d pose(int k) const {
    const double x = 5.0 + p.speed * p.frame_period * k;
    const double y = pathY(x);
    const double yaw = std::atan(pathSlope(x));
    const Eigen::Vector3d n = terrainNormal(x, y);
    // Tilt with the ground: the body z axis is the terrain normal, x along the heading.
    const Eigen::Vector3d heading(std::cos(yaw), std::sin(yaw), 0);
    const Eigen::Vector3d zb = n;
    const Eigen::Vector3d yb = zb.cross(heading).normalized();
    const Eigen::Vector3d xb = yb.cross(zb);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear().col(0) = xb;
    T.linear().col(1) = yb;
    T.linear().col(2) = zb;
    T.translation() = Eigen::Vector3d(x, y, height(x, y)) + kLidarHeight * zb;
    return T;
  }
};

/// Dense undergrowth from a random stream of its own (the default world's draws are untouched):
/// Poisson-scattered tall grass clumps, bushes, rocks and logs off the path's clear strip, in a
/// grid of their own.
void ForestSimulator::World::addUndergrowth() {
  World& w = *this;
  std::seed_seq seq{w.p.seed, 0x756e6465u, 21u};  // "unde", issue 21
  std::mt19937 rng(seq);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double area = (w.x1 - w.x0) * (w.y1 - w.y0);
  auto poisson = [&](double density) { return std::poisson_distribution<int>(density * area)(rng); };
  // Per m^2: tall grass, bushes, rocks, logs.
  const int ngrass = poisson(kTallGrassDensity), nbush = poisson(kUnderBushDensity), nrock = poisson(kRockDensity),
            nlog = poisson(kUnderLogDensity);
  w.first_under = w.ell.size();
  auto site = [&](double clearance, double& x, double& y) {
    x = w.x0 + (w.x1 - w.x0) * u01(rng);
    y = w.y0 + (w.y1 - w.y0) * u01(rng);
    // Far off in y the site is clear for sure (the distance is at least 0.97 |y - pathY(x)|).
    return std::abs(y - w.pathY(x)) > kUnderCorridor + clearance + 7.0 || w.pathDistance(x, y) > kUnderCorridor + clearance;
  };
  auto add = [&](double x, double y, double zc, double rx, double ry, double rz, uint8_t label) {
    const double yaw = 2 * kPi * u01(rng);
    w.ell.push_back({Eigen::Vector3d(x, y, zc), Eigen::Vector3d(rx, ry, rz), std::cos(yaw), std::sin(yaw), label});
  };
  for (int i = 0; i < ngrass; ++i) {  // clumps 0.3-1 m high
    const double r = 0.35 + 0.65 * u01(rng), ry = r * (0.6 + 0.5 * u01(rng)), hz = 0.3 + 0.7 * u01(rng);
    double x, y;
    if (site(r, x, y)) add(x, y, w.height(x, y), r, ry, hz, kTallGrass);
  }
  for (int i = 0; i < nbush; ++i) {  // as the default bushes
    const double r = 0.4 + 0.8 * u01(rng), ry = r * (0.7 + 0.5 * u01(rng)), hz = 0.3 + 0.6 * u01(rng);
    double x, y;
    if (site(r, x, y)) add(x, y, w.height(x, y) + 0.6 * hz, r, ry, hz, kBush);
  }
  for (int i = 0; i < nrock; ++i) {  // 0.25-0.6 m above the ground
    const double r = 0.25 + 0.5 * u01(rng), ry = r * (0.6 + 0.4 * u01(rng)), hz = 0.3 + 0.4 * u01(rng);
    double x, y;
    if (site(r, x, y)) add(x, y, w.height(x, y) - 0.15 * hz, r, ry, std::min(hz, 1.2 * r), kRock);
  }
  for (int i = 0; i < nlog; ++i) {  // 0.3-0.7 m thick
    const double len = 0.8 + 1.7 * u01(rng), r = 0.15 + 0.2 * u01(rng);
    double x, y;
    if (site(len, x, y)) add(x, y, w.height(x, y) + 0.6 * r, len, r, r, kLog);
  }
  // Their grid.
  w.ucx = int(std::ceil((w.x1 - w.x0) / kUCell)) + 1;
  w.ucy = int(std::ceil((w.y1 - w.y0) / kUCell)) + 1;
  w.ucells.assign(size_t(w.ucx) * size_t(w.ucy), {});
  w.ucell_top.assign(w.ucells.size(), -kInf);
  for (size_t i = w.first_under; i < w.ell.size(); ++i) {
    const Ellipsoid& e = w.ell[i];
    const double r = std::max(e.r.x(), e.r.y()), top = e.c.z() + e.r.z();
    w.under_top = std::max(w.under_top, top);
    const int ax = std::max(0, int(std::floor((e.c.x() - r - w.x0) / kUCell))),
              bx = std::min(w.ucx - 1, int(std::floor((e.c.x() + r - w.x0) / kUCell)));
    const int ay = std::max(0, int(std::floor((e.c.y() - r - w.y0) / kUCell))),
              by = std::min(w.ucy - 1, int(std::floor((e.c.y() + r - w.y0) / kUCell)));
    for (int iy = ay; iy <= by; ++iy)
      for (int ix = ax; ix <= bx; ++ix) {
        const size_t c = size_t(iy) * size_t(w.ucx) + size_t(ix);
        w.ucells[c].push_back(int(i));
        w.ucell_top[c] = std::max(w.ucell_top[c], top);
      }
  }
}

ForestSimulator::ForestSimulator(const ForestParams& params, int frames) : w_(std::make_unique<World>()) {
  params.validate();
  require(frames >= 1, "forest: frames must be >= 1");
  World& w = *w_;
  w.p = params;
  w.frames = frames;
  const double travel = params.speed * params.frame_period * (frames - 1);
  w.x0 = -params.max_range - 5;
  w.x1 = 5.0 + travel + params.max_range + 5;
  w.y0 = -params.max_range - 5;
  w.y1 = params.max_range + 5;
  w.nx = int((w.x1 - w.x0) / kGrid) + 2;
  w.ny = int((w.y1 - w.y0) / kGrid) + 2;

  std::mt19937 rng(params.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  // Long waves, scaled so that the sum of |A w| keeps the slope under max_slope (80 %), and
  // roughness as two short crossed waves (their slope counted in the bound too).
  struct Wave { double kx, ky, ph, amp; };
  std::vector<Wave> waves;
  double slope = 0;
  for (int i = 0; i < 4; ++i) {
    const double lambda = 25.0 + 60.0 * u01(rng), ang = 2 * kPi * u01(rng);
    const double k = 2 * kPi / lambda;
    Wave wv{k * std::cos(ang), k * std::sin(ang), 2 * kPi * u01(rng), 1.0 / (i + 1)};
    slope += wv.amp * k;
    waves.push_back(wv);
  }
  const double rough_k1 = 2 * kPi / 1.3, rough_k2 = 2 * kPi / 1.7;
  const double rough_slope = params.roughness * (rough_k1 + rough_k2);
  const double target = std::tan(params.max_slope_deg * kPi / 180.0);
  const double scale = std::max(0.0, (0.8 * target - rough_slope)) / slope;
  for (auto& wv : waves) wv.amp *= scale;
  const double rp1 = 2 * kPi * u01(rng), rp2 = 2 * kPi * u01(rng);
  w.h.resize(size_t(w.nx) * size_t(w.ny));
  w.hmax = -kInf;
  for (int iy = 0; iy < w.ny; ++iy)
    for (int ix = 0; ix < w.nx; ++ix) {
      const double x = w.x0 + ix * kGrid, y = w.y0 + iy * kGrid;
      double z = 0;
      for (const auto& wv : waves) z += wv.amp * std::sin(wv.kx * x + wv.ky * y + wv.ph);
      z += params.roughness * std::sin(rough_k1 * x + rp1) * std::sin(rough_k2 * y + rp2);
      w.h[size_t(iy) * size_t(w.nx) + size_t(ix)] = float(z);
      w.hmax = std::max(w.hmax, z);
    }
  // The bilinear surface's slope can exceed the sampled function's by up to sqrt(2).
  w.slope_bound = std::sqrt(2.0) * std::max(0.8 * target, 1e-3) + 0.05;

  // Objects by Poisson sampling over the extent, none in the path corridor.
  const double area = (w.x1 - w.x0) * (w.y1 - w.y0);
  auto poisson = [&](double density) { return std::poisson_distribution<int>(density * area)(rng); };
  auto place = [&](double clearance, double& x, double& y) {
    for (int tries = 0; tries < 50; ++tries) {
      x = w.x0 + (w.x1 - w.x0) * u01(rng);
      y = w.y0 + (w.y1 - w.y0) * u01(rng);
      if (std::abs(y - w.pathY(x)) > kCorridor + clearance) return true;
    }
    return false;
  };
  const int ntrees = poisson(params.tree_density), nbush = poisson(params.bush_density),
            nlog = poisson(params.log_density);
  for (int i = 0; i < ntrees; ++i) {
    double x, y;
    const double radius = 0.12 + 0.25 * u01(rng), height = 6.0 + 10.0 * u01(rng);
    const double crown = 1.5 + 2.5 * u01(rng);
    if (!place(crown, x, y)) continue;
    const double g = w.height(x, y);
    w.trunks.push_back({x, y, radius, g - 0.5, g + height});
    const double yaw = 2 * kPi * u01(rng);
    w.ell.push_back({Eigen::Vector3d(x, y, g + height + 0.3 * crown), Eigen::Vector3d(crown, crown * (0.8 + 0.4 * u01(rng)), 1.3 * crown),
                     std::cos(yaw), std::sin(yaw), kCanopy});
  }
  for (int i = 0; i < nbush; ++i) {
    double x, y;
    const double r = 0.4 + 0.8 * u01(rng);
    if (!place(r, x, y)) continue;
    const double yaw = 2 * kPi * u01(rng), hz = 0.3 + 0.6 * u01(rng);
    w.ell.push_back({Eigen::Vector3d(x, y, w.height(x, y) + 0.6 * hz), Eigen::Vector3d(r, r * (0.7 + 0.5 * u01(rng)), hz),
                     std::cos(yaw), std::sin(yaw), kBush});
  }
  for (int i = 0; i < nlog; ++i) {
    double x, y;
    const double len = 1.0 + 2.0 * u01(rng), r = 0.12 + 0.15 * u01(rng);
    if (!place(len, x, y)) continue;
    const double yaw = 2 * kPi * u01(rng);
    w.ell.push_back({Eigen::Vector3d(x, y, w.height(x, y) + 0.6 * r), Eigen::Vector3d(len, r, r), std::cos(yaw),
                     std::sin(yaw), kLog});
  }
  // Object grid.
  w.cx = int(std::ceil((w.x1 - w.x0) / kCell)) + 1;
  w.cy = int(std::ceil((w.y1 - w.y0) / kCell)) + 1;
  w.cells.assign(size_t(w.cx) * size_t(w.cy), {});
  w.objects_top = w.hmax;
  auto insert = [&](int id, double x, double y, double r, double top) {
    w.objects_top = std::max(w.objects_top, top);
    const int ax = std::max(0, int(std::floor((x - r - w.x0) / kCell))), bx = std::min(w.cx - 1, int(std::floor((x + r - w.x0) / kCell)));
    const int ay = std::max(0, int(std::floor((y - r - w.y0) / kCell))), by = std::min(w.cy - 1, int(std::floor((y + r - w.y0) / kCell)));
    for (int iy = ay; iy <= by; ++iy)
      for (int ix = ax; ix <= bx; ++ix) w.cells[size_t(iy) * size_t(w.cx) + size_t(ix)].push_back(id);
  };
  for (size_t i = 0; i < w.ell.size(); ++i) {
    const Ellipsoid& e = w.ell[i];
    insert(int(i), e.c.x(), e.c.y(), std::max(e.r.x(), e.r.y()), e.c.z() + e.r.z());
  }
  for (size_t i = 0; i < w.trunks.size(); ++i)
    insert(-int(i) - 1, w.trunks[i].x, w.trunks[i].y, w.trunks[i].radius, w.trunks[i].z1);
  if (params.undergrowth == ForestParams::Undergrowth::kDense) w.addUndergrowth();

  // Camera: 0.3 m below and 0.1 m ahead of the LIDAR, looking forward, 12 degrees up (the rotation
  // below puts the horizon about 90 px below the image centre).
  CameraModel& c = w.cam;
  c.width = params.image_width;
  c.height = params.image_height;
  c.fx = params.fx;
  c.fy = params.fy;
  c.cx = (c.width - 1) / 2.0;
  c.cy = (c.height - 1) / 2.0;
  c.k1 = params.k1;
  c.k2 = params.k2;
  Eigen::Matrix3d forward;
  forward << 0, -1, 0, 0, 0, -1, 1, 0, 0;  // LIDAR x forward -> camera z
  const Eigen::Matrix3d R = Eigen::AngleAxisd(-12.0 * kPi / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix() * forward;
  c.R_cam_lidar = R;
  c.t_cam_lidar = -R * Eigen::Vector3d(0.1, 0.0, -0.3);  // camera centre at (0.1, 0, -0.3) in the LIDAR frame
  c.validate();
  // Per-pixel rays: undo eq. (4) by fixed-point iteration, then normalise.
  w.pixel_dirs.resize(size_t(c.width) * size_t(c.height));
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const double xd = (u - c.cx) / c.fx, yd = (v - c.cy) / c.fy;
      double x = xd, y = yd;
      for (int it = 0; it < 30; ++it) {
        const double r2 = x * x + y * y;
        const double f = 1 + c.k1 * r2 + c.k2 * r2 * r2;
        x = xd / f;
        y = yd / f;
      }
      w.pixel_dirs[size_t(v) * size_t(c.width) + size_t(u)] = Eigen::Vector3d(x, y, 1).normalized();
    }
}

ForestSimulator::~ForestSimulator() = default;

const CameraModel& ForestSimulator::camera() const { return w_->cam; }

Eigen::Isometry3d ForestSimulator::pose(int k) const {
  require(k >= 0 && k < w_->frames, "forest: frame " + std::to_string(k) + " out of range");
  return w_->pose(k);
}

ForestFrame ForestSimulator::frame(int k) const {
  const World& w = *w_;
  require(k >= 0 && k < w.frames, "forest: frame " + std::to_string(k) + " out of range");
  ForestFrame f;
  f.T_world_lidar = w.pose(k);
  const Eigen::Matrix3d Rwl = f.T_world_lidar.linear();
  const Eigen::Vector3d ol = f.T_world_lidar.translation();
  std::mt19937 rng(w.p.seed * 1000003u + unsigned(k));
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);

  // LIDAR.
  std::vector<Eigen::Vector3d> dirs;
  if (w.p.lidar == ForestParams::Lidar::kSpinning64) {
    for (int b = 0; b < 64; ++b) {
      const double el = (2.0 - 26.8 * b / 63.0) * kPi / 180.0;
      for (int a = 0; a < w.p.azimuth_steps; ++a) {
        const double az = 2 * kPi * a / w.p.azimuth_steps;
        dirs.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      }
    }
  } else {
    for (int s = 0; s < 64; ++s) {
      const double theta = (-30.0 + 40.0 * s / 63.0) * kPi / 180.0;
      for (int a = 0; a <= 180; ++a) {
        const double sigma = (-45.0 + 0.5 * a) * kPi / 180.0;
        const Eigen::Vector3d m = tiltStagePoint(1.0, sigma, theta);  // eq. (1): y forward, x right
        dirs.emplace_back(m.y(), -m.x(), m.z());
      }
    }
  }
  f.scan.points.reserve(dirs.size());
  f.labels.reserve(dirs.size());
  f.scan.has_intensity = true;
  for (const Eigen::Vector3d& dl : dirs) {
    const World::Hit h = w.cast(ol, Rwl * dl, w.p.max_range);
    const bool lost = u01(rng) < w.p.dropout;
    const double nz = noise(rng);
    if (!std::isfinite(h.t) || lost) {
      f.scan.points.push_back({0.f, 0.f, 0.f, 0.f});
      f.labels.push_back(kUnknown);
      continue;
    }
    const double r = std::max(0.05, h.t + w.p.range_noise * nz);
    const Eigen::Vector3d pl = r * dl;
    static const float kRefl[kForestClasses] = {0.f, 0.35f, 0.45f, 0.25f, 0.5f, 0.5f, 0.3f, 0.f, 0.35f, 0.45f};
    const float inten = kRefl[h.label] * float(std::abs(h.n.dot(Rwl * dl)));
    f.scan.points.push_back({float(pl.x()), float(pl.y()), float(pl.z()), inten});
    f.labels.push_back(h.label);
  }

  // Light along the traverse.
  const double s = w.frames > 1 ? double(k) / double(w.frames - 1) : 0.0;
  const double sun_el = (25.0 + 40.0 * std::sin(kPi * s)) * kPi / 180.0, sun_az = (60.0 + 120.0 * s) * kPi / 180.0;
  const Eigen::Vector3d sun(std::cos(sun_el) * std::cos(sun_az), std::cos(sun_el) * std::sin(sun_az), std::sin(sun_el));
  const double strength = 0.7 + 0.5 * std::sin(2 * kPi * s + 0.5);
  const Eigen::Vector3d tint(1.0 + 0.15 * std::sin(2 * kPi * s), 1.0, 1.0 - 0.15 * std::sin(2 * kPi * s));  // R G B

  // Camera.
  const CameraModel& c = w.cam;
  const Eigen::Matrix3d Rwc = Rwl * c.R_cam_lidar.transpose();
  const Eigen::Vector3d oc = ol + Rwl * (-c.R_cam_lidar.transpose() * c.t_cam_lidar);
  f.image.create(c.height, c.width, CV_8UC3);
  f.truth.create(c.height, c.width, CV_8UC1);
  const uint32_t ts = w.p.seed * 31 + 17;
  for (int v = 0; v < c.height; ++v) {
    cv::Vec3b* img = f.image.ptr<cv::Vec3b>(v);
    uint8_t* gt = f.truth.ptr<uint8_t>(v);
    for (int u = 0; u < c.width; ++u) {
      const Eigen::Vector3d d = Rwc * w.pixel_dirs[size_t(v) * size_t(c.width) + size_t(u)];
      const World::Hit h = w.cast(oc, d, 2.0 * w.p.max_range);  // farther: sky
      gt[u] = h.label;
      Eigen::Vector3d rgb;
      if (h.label == kSky) {
        const double up = std::clamp(d.z(), 0.0, 1.0);
        rgb = Eigen::Vector3d(0.75 - 0.35 * up, 0.82 - 0.25 * up, 0.95) * (0.8 + 0.2 * strength);
      } else {
        const Eigen::Vector3d q = oc + h.t * d;
        const double n1 = noise2(q.x() + q.z(), q.y() - q.z(), 0.35, ts), n2 = noise2(q.x(), q.y() + q.z(), 0.08, ts + 1);
        switch (h.label) {
          case kSoil: rgb = Eigen::Vector3d(0.45, 0.34, 0.24) * (0.75 + 0.5 * n1) + Eigen::Vector3d::Constant(0.08 * (n2 - 0.5)); break;
          case kGrass: rgb = Eigen::Vector3d(0.28, 0.52, 0.18) * (0.7 + 0.45 * n2) + Eigen::Vector3d(0.05, 0.05, 0) * n1; break;
          case kTrunk: rgb = Eigen::Vector3d(0.30, 0.22, 0.16) * (0.7 + 0.4 * noise2(q.z(), std::atan2(q.y(), q.x()), 0.05, ts + 2)); break;
          case kCanopy: rgb = Eigen::Vector3d(0.16, 0.38, 0.14) * (0.6 + 0.7 * n2); break;
          case kBush: rgb = Eigen::Vector3d(0.22, 0.36, 0.12) * (0.65 + 0.6 * n2); break;
          case kRock:  // soil-like, a little greyer and speckled
            rgb = Eigen::Vector3d(0.44, 0.35, 0.27) * (0.72 + 0.5 * n1) + Eigen::Vector3d::Constant(0.10 * (n2 - 0.5));
            break;
          case kTallGrass: {  // the ground grass's colour, in vertical blades
            const double nb = noise2(17.0 * q.x() + 23.0 * q.y(), 3.0 * q.z(), 1.0, ts + 9);
            rgb = Eigen::Vector3d(0.28, 0.52, 0.18) * (0.7 + 0.45 * nb) + Eigen::Vector3d(0.05, 0.05, 0) * n1;
            break;
          }
          default: rgb = Eigen::Vector3d(0.40, 0.30, 0.20) * (0.7 + 0.4 * n1); break;  // log
        }
        const double shade = 0.35 + strength * std::max(0.0, h.n.dot(sun));
        const double shadow = noise2(q.x(), q.y(), 3.0, ts + 5) > 0.62 ? 0.45 : 1.0;
        rgb *= shade * shadow;
      }
      rgb = rgb.cwiseProduct(tint);
      const double n0 = 0.02 * noise(rng);  // sensor noise
      img[u] = cv::Vec3b(cv::saturate_cast<uint8_t>(255 * (rgb.z() + n0)), cv::saturate_cast<uint8_t>(255 * (rgb.y() + n0)),
                         cv::saturate_cast<uint8_t>(255 * (rgb.x() + n0)));
    }
  }
  return f;
}

}  // namespace terramap::sim
