#include "terramap/sim/street.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "terramap/core/error.hpp"
#include "raycast.hpp"

namespace terramap::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kW = 768, kH = 576;
constexpr double kF = 620.0;
constexpr double kX0 = -60, kX1 = 60;  // street extent along x

using detail::hash01;

struct Agent {
  int id, cls;
  double t0;                     // entry time (s)
  Eigen::Vector2d p0, v;         // entry point and velocity (m, m/s)
  double cross_x = kInf;         // pedestrians: x where they turn to cross (kInf = never)
  double size_x = 0, size_y = 0, size_z = 0;  // vehicle box / person radius (size_x) and height (size_z)
  Eigen::Vector3d c1, c2;        // colours (RGB)
};

struct Shape {  // one object at one time: a box (vehicle) or a vertical cylinder (person)
  int id, cls;
  Eigen::Vector3d lo, hi;        // box; for a cylinder: centre (lo.xy), radius lo.z, height hi.z
  Eigen::Vector3d c1, c2;
};

}  // namespace

void StreetParams::validate() const {
  require(fps > 0 && fps <= 60, "street: fps must be in (0, 60]");
  require(people_rate >= 0 && people_rate <= 5, "street: people_rate must be in [0, 5]");
  require(vehicle_rate >= 0 && vehicle_rate <= 2, "street: vehicle_rate must be in [0, 2]");
  require(crossing_share >= 0 && crossing_share <= 1, "street: crossing_share must be in [0, 1]");
  require(noise >= 0 && noise <= 0.2, "street: noise must be in [0, 0.2]");
}

struct StreetSimulator::World {
  StreetParams p;
  int frames = 0;
  std::vector<Agent> agents;
  std::vector<Eigen::Vector4d> trees;  // x, y, canopy radius, trunk height
  Eigen::Matrix3d R;                   // world -> camera
  Eigen::Vector3d C;                   // camera centre
  Eigen::Vector3d sun = Eigen::Vector3d(-0.5, 0.45, 0.55).normalized();

  /// Position of a pedestrian at time t: along the sidewalk; a crossing pedestrian turns at
  /// cross_x, crosses to the mirror position on the other sidewalk and walks on.
  bool personAt(const Agent& a, double t, Eigen::Vector2d& q) const {
    const double dt = t - a.t0;
    if (dt < 0) return false;
    if (!std::isfinite(a.cross_x)) {
      q = a.p0 + dt * a.v;
    } else {
      const double speed = std::abs(a.v.x());
      const double t_turn = (a.cross_x - a.p0.x()) / a.v.x();
      const double t_cross = 2.0 * std::abs(a.p0.y()) / speed;
      if (dt <= t_turn) q = a.p0 + dt * a.v;
      else if (dt <= t_turn + t_cross)
        q = Eigen::Vector2d(a.cross_x, a.p0.y() - (a.p0.y() > 0 ? 1.0 : -1.0) * speed * (dt - t_turn));
      else q = Eigen::Vector2d(a.cross_x + (dt - t_turn - t_cross) * a.v.x(), -a.p0.y());
    }
    return q.x() > kX0 && q.x() < kX1;
  }

  std::vector<Shape> shapesAt(double t) const {
    std::vector<Shape> s;
    for (const Agent& a : agents) {
      if (a.cls == 1) {
        const double dt = t - a.t0;
        if (dt < 0) continue;
        const Eigen::Vector2d q = a.p0 + dt * a.v;
        if (q.x() < kX0 || q.x() > kX1) continue;
        s.push_back({a.id, 1, Eigen::Vector3d(q.x() - a.size_x / 2, q.y() - a.size_y / 2, 0.0),
                     Eigen::Vector3d(q.x() + a.size_x / 2, q.y() + a.size_y / 2, a.size_z), a.c1, a.c2});
      } else {
        Eigen::Vector2d q;
        if (!personAt(a, t, q)) continue;
        s.push_back({a.id, 0, Eigen::Vector3d(q.x(), q.y(), a.size_x), Eigen::Vector3d(0, 0, a.size_z), a.c1, a.c2});
      }
    }
    return s;
  }

  /// Nearest dynamic object along a ray (index into shapes, -1 none), updates t.
  static int hitShapes(const std::vector<Shape>& shapes, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& t,
                       Eigen::Vector3d& n, double& zhit) {
    int best = -1;
    for (size_t i = 0; i < shapes.size(); ++i) {
      const Shape& s = shapes[i];
      const bool hit = s.cls == 1 ? detail::rayBox(o, d, s.lo, s.hi, t, t, n)
                                  : detail::rayCylinder(o, d, s.lo.x(), s.lo.y(), s.lo.z(), 0.0, s.hi.z(), t, t, n);
      if (!hit) continue;
      zhit = (o + t * d).z() / std::max(1e-9, s.hi.z());
      best = int(i);
    }
    return best;
  }

  /// Static scene: ground (label, colour), trees, wall. Returns t (kInf = sky).
  double hitStatic(const Eigen::Vector3d& o, const Eigen::Vector3d& d, uint8_t& terrain, Eigen::Vector3d& colour,
                   Eigen::Vector3d& n, bool& is_ground) const {
    double t = kInf;
    is_ground = false;
    terrain = 0;
    colour = Eigen::Vector3d(0.72, 0.8, 0.92);
    n = Eigen::Vector3d::UnitZ();
    if (d.z() < -1e-9) {
      const double tg = -o.z() / d.z();
      const Eigen::Vector3d q = o + tg * d;
      t = tg;
      is_ground = true;
      const double ay = std::abs(q.y());
      const double grain = hash01(int64_t(std::floor(q.x() * 30)), int64_t(std::floor(q.y() * 30)), p.seed);
      if (ay < 3.5) {
        terrain = 2;
        const bool zebra = std::abs(q.x()) < 2.0 && std::fmod(std::abs(q.y()), 1.0) < 0.5;
        const bool line = ay < 0.07 && std::fmod(std::abs(q.x()) + 100.0, 6.0) < 3.0;
        colour = (zebra || line) ? Eigen::Vector3d(0.85, 0.85, 0.82) : Eigen::Vector3d(Eigen::Vector3d::Constant(0.3 + 0.08 * grain));
      } else if (ay < 5.5) {
        terrain = 1;
        const bool joint = std::fmod(std::abs(q.x()), 0.6) < 0.03 || std::fmod(ay, 0.6) < 0.03;
        colour = joint ? Eigen::Vector3d(Eigen::Vector3d::Constant(0.42)) : Eigen::Vector3d(Eigen::Vector3d(0.62, 0.58, 0.52) * (0.9 + 0.2 * grain));
      } else {
        colour = Eigen::Vector3d(0.25, 0.45, 0.18) * (0.75 + 0.5 * grain);
      }
    }
    // Wall at y = 14 (facing -y), 4 m high.
    if (d.y() > 1e-9) {
      const double tw = (14.0 - o.y()) / d.y();
      const Eigen::Vector3d q = o + tw * d;
      if (tw > 0 && tw < t && q.z() >= 0 && q.z() <= 4.0) {
        t = tw;
        is_ground = false;
        terrain = 0;
        n = -Eigen::Vector3d::UnitY();
        colour = Eigen::Vector3d(0.62, 0.55, 0.48) * (0.9 + 0.15 * hash01(int64_t(q.x() * 3), int64_t(q.z() * 3), p.seed + 1));
      }
    }
    for (const Eigen::Vector4d& tr : trees) {  // canopy sphere on a trunk
      const Eigen::Vector3d c(tr.x(), tr.y(), tr.w());
      const Eigen::Vector3d oc = o - c;
      const double b = oc.dot(d), cc = oc.squaredNorm() - tr.z() * tr.z(), disc = b * b - cc;
      if (disc >= 0) {
        const double th = -b - std::sqrt(disc);
        if (th > 1e-6 && th < t) {
          t = th;
          is_ground = false;
          terrain = 0;
          n = (o + th * d - c).normalized();
          colour = Eigen::Vector3d(0.15, 0.35, 0.12);
        }
      }
      if (detail::rayCylinder(o, d, tr.x(), tr.y(), 0.2, 0.0, tr.w(), t, t, n)) {
        is_ground = false;
        terrain = 0;
        colour = Eigen::Vector3d(0.3, 0.22, 0.15);
      }
    }
    return t;
  }

  Eigen::Vector3d ray(int u, int v) const {
    return (R.transpose() * Eigen::Vector3d((u - (kW - 1) / 2.0) / kF, (v - (kH - 1) / 2.0) / kF, 1.0)).normalized();
  }

  bool project(const Eigen::Vector3d& X, Eigen::Vector2d& px) const {
    const Eigen::Vector3d c = R * (X - C);
    if (c.z() <= 1e-6) return false;
    px = Eigen::Vector2d(kF * c.x() / c.z() + (kW - 1) / 2.0, kF * c.y() / c.z() + (kH - 1) / 2.0);
    return true;
  }
};

StreetSimulator::StreetSimulator(const StreetParams& params, int frames) : w_(std::make_unique<World>()) {
  params.validate();
  require(frames >= 1, "street: frames must be >= 1");
  World& w = *w_;
  w.p = params;
  w.frames = frames;
  std::mt19937 rng(params.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  // Camera.
  w.C = Eigen::Vector3d(-14, -16, 9);
  const Eigen::Vector3d z = (Eigen::Vector3d(2, 0, 0) - w.C).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();  // right
  const Eigen::Vector3d y = z.cross(x);                                      // down
  w.R.row(0) = x.transpose();
  w.R.row(1) = y.transpose();
  w.R.row(2) = z.transpose();
  for (int i = 0; i < 14; ++i) {
    const double tx = kX0 + (kX1 - kX0) * u01(rng), ty = 7.0 + 5.0 * u01(rng);
    w.trees.emplace_back(tx, ty, 1.5 + 1.5 * u01(rng), 3.5 + 3.0 * u01(rng));
  }
  // Agents over the whole sequence (and some already inside at t = 0).
  const double T = frames / params.fps;
  int id = 1;
  auto colour = [&]() { return Eigen::Vector3d(0.1 + 0.8 * u01(rng), 0.1 + 0.8 * u01(rng), 0.1 + 0.8 * u01(rng)); };
  for (double t = -60.0; t < T;) {
    if (params.people_rate <= 0) break;
    t += std::exponential_distribution<double>(params.people_rate)(rng);
    Agent a;
    a.id = id++;
    a.cls = 0;
    a.t0 = t;
    const bool east = u01(rng) < 0.5;
    const double side = u01(rng) < 0.5 ? -1.0 : 1.0;
    const double speed = 1.0 + 0.6 * u01(rng);
    a.p0 = Eigen::Vector2d(east ? kX0 : kX1, side * (3.9 + 1.2 * u01(rng)));
    a.v = Eigen::Vector2d(east ? speed : -speed, 0);
    if (u01(rng) < params.crossing_share) a.cross_x = -1.5 + 3.0 * u01(rng);
    a.size_x = 0.22 + 0.06 * u01(rng);
    a.size_z = 1.6 + 0.3 * u01(rng);
    a.c1 = colour();
    a.c2 = colour() * 0.6;
    w.agents.push_back(a);
  }
  for (double t = -15.0; t < T;) {
    if (params.vehicle_rate <= 0) break;
    t += std::exponential_distribution<double>(params.vehicle_rate)(rng);
    Agent a;
    a.id = id++;
    a.cls = 1;
    a.t0 = t;
    const bool east = u01(rng) < 0.5;
    const double speed = 5.0 + 7.0 * u01(rng);
    a.p0 = Eigen::Vector2d(east ? kX0 : kX1, east ? -1.75 : 1.75);
    a.v = Eigen::Vector2d(east ? speed : -speed, 0);
    a.size_x = 3.8 + 1.0 * u01(rng);
    a.size_y = 1.7 + 0.2 * u01(rng);
    a.size_z = 1.4 + 0.2 * u01(rng);
    a.c1 = colour();
    a.c2 = Eigen::Vector3d(0.15, 0.18, 0.22);
    w.agents.push_back(a);
  }
}

StreetSimulator::~StreetSimulator() = default;
int StreetSimulator::width() const { return kW; }
int StreetSimulator::height() const { return kH; }

cv::Mat StreetSimulator::terrainTruth() const {
  const World& w = *w_;
  cv::Mat t(kH, kW, CV_8UC1);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      uint8_t terrain;
      Eigen::Vector3d colour, n;
      bool ground;
      w.hitStatic(w.C, w.ray(u, v), terrain, colour, n, ground);
      t.at<uint8_t>(v, u) = terrain;
    }
  return t;
}

StreetFrame StreetSimulator::frame(int k) const {
  const World& w = *w_;
  require(k >= 0 && k < w.frames, "street: frame " + std::to_string(k) + " out of range");
  const double time = k / w.p.fps;
  const std::vector<Shape> shapes = w.shapesAt(time);
  std::mt19937 rng(w.p.seed * 104729u + unsigned(k));
  std::normal_distribution<double> g(0.0, 1.0);
  StreetFrame f;
  f.image.create(kH, kW, CV_8UC3);
  std::vector<int> visible(shapes.size(), 0);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const Eigen::Vector3d d = w.ray(u, v);
      uint8_t terrain;
      Eigen::Vector3d colour, n;
      bool ground;
      double t = w.hitStatic(w.C, d, terrain, colour, n, ground);
      Eigen::Vector3d nd;
      double zrel = 0;
      const int hit = World::hitShapes(shapes, w.C, d, t, nd, zrel);
      if (hit >= 0) {
        ++visible[size_t(hit)];
        n = nd;
        const Shape& s = shapes[size_t(hit)];
        colour = s.cls == 1 ? (zrel > 0.62 ? s.c2 : s.c1) : (zrel > 0.52 ? s.c1 : s.c2);
        if (s.cls == 0 && zrel > 0.88) colour = Eigen::Vector3d(0.75, 0.58, 0.45);  // head
      }
      if (std::isfinite(t)) {
        const Eigen::Vector3d q = w.C + t * d;
        double shade = 0.4 + 0.6 * std::max(0.0, n.dot(w.sun));
        // Shadow ray towards the sun (objects and trees).
        double ts = kInf;
        Eigen::Vector3d ns;
        double zs = 0;
        const Eigen::Vector3d qo = q + 1e-4 * n;
        if (World::hitShapes(shapes, qo, w.sun, ts, ns, zs) >= 0) shade *= 0.45;
        else {
          uint8_t tt;
          Eigen::Vector3d cc, nn;
          bool gg;
          const double tstat = w.hitStatic(qo, w.sun, tt, cc, nn, gg);
          if (std::isfinite(tstat) && !gg) shade *= 0.45;
        }
        colour *= shade;
      }
      const double nz = w.p.noise * g(rng);
      f.image.at<cv::Vec3b>(v, u) = cv::Vec3b(cv::saturate_cast<uint8_t>(255 * (colour.z() + nz)),
                                              cv::saturate_cast<uint8_t>(255 * (colour.y() + nz)),
                                              cv::saturate_cast<uint8_t>(255 * (colour.x() + nz)));
    }
  const cv::Rect image(0, 0, kW, kH);
  for (size_t i = 0; i < shapes.size(); ++i) {
    if (visible[i] == 0) continue;
    const Shape& s = shapes[i];
    Eigen::Vector3d lo = s.lo, hi = s.hi;
    if (s.cls == 0) {
      lo = Eigen::Vector3d(s.lo.x() - s.lo.z(), s.lo.y() - s.lo.z(), 0);
      hi = Eigen::Vector3d(s.lo.x() + s.lo.z(), s.lo.y() + s.lo.z(), s.hi.z());
    }
    double u0 = kInf, v0 = kInf, u1 = -kInf, v1 = -kInf;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d X((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
      Eigen::Vector2d px;
      if (!w.project(X, px)) continue;
      u0 = std::min(u0, px.x());
      v0 = std::min(v0, px.y());
      u1 = std::max(u1, px.x());
      v1 = std::max(v1, px.y());
    }
    const cv::Rect box = cv::Rect(cv::Point(int(std::floor(u0)), int(std::floor(v0))),
                                  cv::Point(int(std::ceil(u1)) + 1, int(std::ceil(v1)) + 1)) & image;
    f.objects.push_back({s.id, s.cls, box, visible[i]});
  }
  std::sort(f.objects.begin(), f.objects.end(), [](const StreetObject& a, const StreetObject& b) { return a.id < b.id; });
  return f;
}

}  // namespace terramap::sim
