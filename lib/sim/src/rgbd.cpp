#include "terramap/sim/rgbd.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "terramap/core/error.hpp"
#include "raycast.hpp"

namespace terramap::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
constexpr int kW = 640, kH = 480;
constexpr double kF = 525.0, kCx = 319.5, kCy = 239.5;

struct Box {
  Eigen::Vector3d lo, hi;
  Eigen::Vector3d colour;  // RGB in [0, 1]
  uint8_t terrain;         // truth id when seen
  int kind;                // 0 sidewalk slab, 1 wall, 2 obstacle
};
struct Pole {
  double x, y, r, h;
};

bool hitBox(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& t, Eigen::Vector3d& n) {
  return detail::rayBox(o, d, b.lo, b.hi, t, t, n);
}

using detail::hash01;

}  // namespace

void RgbdParams::validate() const { checkSettings(rgbdSettings(), *this, "rgbd"); }

struct RgbdSimulator::World {
  RgbdParams p;
  int frames = 0;
  std::vector<Box> boxes;
  std::vector<Pole> poles;
  std::vector<Eigen::Vector3d> dirs;  // optical-frame pixel rays (z = 1)

  struct Hit {
    double t = kInf;
    Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
    Eigen::Vector3d colour = Eigen::Vector3d(0.7, 0.8, 0.95);
    uint8_t terrain = 0;
  };

  Hit cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    Hit h;
    // Road plane z = 0 (only |y| < 3.5 is visible road; the slabs cover the rest).
    if (d.z() < -1e-9) {
      const double t = -o.z() / d.z();
      const Eigen::Vector3d q = o + t * d;
      if (t > 0 && std::abs(q.y()) < 3.5) {
        h.t = t;
        h.n = Eigen::Vector3d::UnitZ();
        h.terrain = 2;
        const double grain = hash01(int64_t(std::floor(q.x() * 40)), int64_t(std::floor(q.y() * 40)), p.seed);
        const bool marking = std::abs(q.y()) < 0.08 && std::fmod(std::abs(q.x()), 6.0) < 3.0;
        h.colour = marking ? Eigen::Vector3d(0.9, 0.9, 0.85) : Eigen::Vector3d::Constant(0.28 + 0.1 * grain);
      }
    }
    for (const Box& b : boxes) {
      double t = h.t;
      Eigen::Vector3d n;
      if (!hitBox(b, o, d, t, n)) continue;
      h.t = t;
      h.n = n;
      h.terrain = b.terrain;
      const Eigen::Vector3d q = o + t * d;
      if (b.kind == 0 && n.z() > 0.5) {  // sidewalk top: tiles
        const double gx = std::fmod(std::abs(q.x()), 0.5), gy = std::fmod(std::abs(q.y()), 0.5);
        const bool joint = gx < 0.02 || gy < 0.02;
        const double g = hash01(int64_t(std::floor(q.x() * 2)), int64_t(std::floor(q.y() * 2)), p.seed + 1);
        h.colour = joint ? Eigen::Vector3d::Constant(0.35) : Eigen::Vector3d::Constant(0.55 + 0.12 * g);
      } else if (b.kind == 0) {
        h.colour = Eigen::Vector3d::Constant(0.5);  // kerb face
        h.terrain = 0;
      } else if (b.kind == 1) {  // wall: bricks
        const double row = std::floor(q.z() / 0.08);
        const double bx = std::floor((q.x() + 0.11 * std::fmod(row, 2.0)) / 0.22);
        const bool mortar = std::fmod(q.z(), 0.08) < 0.012;
        const double g = hash01(int64_t(bx), int64_t(row), p.seed + 2);
        h.colour = mortar ? Eigen::Vector3d(0.7, 0.68, 0.62) : Eigen::Vector3d(0.55 + 0.15 * g, 0.28 + 0.08 * g, 0.2);
      } else {
        h.colour = b.colour;
      }
    }
    for (const Pole& c : poles) {
      if (detail::rayCylinder(o, d, c.x, c.y, c.r, 0.15, c.h, h.t, h.t, h.n)) {
        h.colour = Eigen::Vector3d(0.25, 0.27, 0.3);
        h.terrain = 0;
      }
    }
    return h;
  }

  Eigen::Isometry3d pose(int k) const {
    const double s = k / p.rate;
    const double x = p.speed * s;
    const double y = 0.6 * std::sin(2 * kPi * s / 12.0) - 1.5;
    const double yaw = 0.05 * std::cos(2 * kPi * s / 12.0);
    Eigen::Matrix3d base;  // optical frame: x right, y down, z forward, for a camera looking along +x
    base << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * base *
                              Eigen::AngleAxisd(10.0 * kPi / 180.0, Eigen::Vector3d::UnitX()).toRotationMatrix().transpose();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = Eigen::Vector3d(x, y, 1.2);
    return T;
  }
};

RgbdSimulator::RgbdSimulator(const RgbdParams& params, int frames) : w_(std::make_unique<World>()) {
  params.validate();
  require(frames >= 1, "rgbd: frames must be >= 1");
  World& w = *w_;
  w.p = params;
  w.frames = frames;
  const double length = params.speed * frames / params.rate + 20.0;
  for (int side : {-1, 1}) {
    w.boxes.push_back({Eigen::Vector3d(-5, side > 0 ? 3.5 : -6.0, -0.5), Eigen::Vector3d(length + 10, side > 0 ? 6.0 : -3.5, 0.15),
                       Eigen::Vector3d::Zero(), 1, 0});
    w.boxes.push_back({Eigen::Vector3d(-5, side > 0 ? 8.0 : -8.5, -0.5), Eigen::Vector3d(length + 10, side > 0 ? 8.5 : -8.0, 6.0),
                       Eigen::Vector3d::Zero(), 0, 1});
    // Ground between sidewalk and wall (background strip).
    w.boxes.push_back({Eigen::Vector3d(-5, side > 0 ? 6.0 : -8.0, -0.5), Eigen::Vector3d(length + 10, side > 0 ? 8.0 : -6.0, 0.05),
                       Eigen::Vector3d(0.3, 0.45, 0.2), 0, 2});
  }
  std::mt19937 rng(params.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const int n = std::poisson_distribution<int>(params.obstacle_density * length)(rng);
  for (int i = 0; i < n; ++i) {
    const double x = 3.0 + (length - 3.0) * u01(rng);
    const double kind = u01(rng), side = u01(rng) < 0.5 ? -1.0 : 1.0;
    if (kind < 0.4) {  // parked car on the road edge
      const double y0 = side > 0 ? 1.6 : -3.4;
      w.boxes.push_back({Eigen::Vector3d(x, y0, 0), Eigen::Vector3d(x + 4.2, y0 + 1.8, 1.5),
                         Eigen::Vector3d(0.2 + 0.6 * u01(rng), 0.2 + 0.6 * u01(rng), 0.2 + 0.6 * u01(rng)), 0, 2});
    } else if (kind < 0.7) {  // bin on the sidewalk
      const double y0 = side * (4.5 + 1.0 * u01(rng));
      w.boxes.push_back({Eigen::Vector3d(x, y0 - 0.3, 0.15), Eigen::Vector3d(x + 0.6, y0 + 0.3, 1.1),
                         Eigen::Vector3d(0.1, 0.35, 0.15), 0, 2});
    } else {  // pole
      w.poles.push_back({x, side * (3.8 + 1.8 * u01(rng)), 0.05 + 0.05 * u01(rng), 3.0 + 2.0 * u01(rng)});
    }
  }
  w.dirs.resize(size_t(kW) * kH);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) w.dirs[size_t(v) * kW + size_t(u)] = Eigen::Vector3d((u - kCx) / kF, (v - kCy) / kF, 1.0);
}

RgbdSimulator::~RgbdSimulator() = default;

RgbdFrame RgbdSimulator::frame(int k) const {
  const World& w = *w_;
  require(k >= 0 && k < w.frames, "rgbd: frame " + std::to_string(k) + " out of range");
  RgbdFrame f;
  f.stamp = 1000.0 + k / w.p.rate;
  f.T_world_cam = w.pose(k);
  const Eigen::Matrix3d R = f.T_world_cam.linear();
  const Eigen::Vector3d o = f.T_world_cam.translation();
  std::mt19937 rng(w.p.seed * 7919u + unsigned(k));
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Eigen::Vector3d sun = Eigen::Vector3d(0.4, -0.5, 0.75).normalized();
  cv::Mat z(kH, kW, CV_64F);
  f.rgb.create(kH, kW, CV_8UC3);
  f.terrain.create(kH, kW, CV_8UC1);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const Eigen::Vector3d dc = w.dirs[size_t(v) * kW + size_t(u)];
      const Eigen::Vector3d d = R * dc.normalized();
      const World::Hit h = w.cast(o, d);
      f.terrain.at<uint8_t>(v, u) = h.terrain;
      z.at<double>(v, u) = std::isfinite(h.t) ? h.t * d.dot(R.col(2)) : kInf;  // camera z
      Eigen::Vector3d c = h.colour;
      if (std::isfinite(h.t)) {
        const Eigen::Vector3d q = o + h.t * d;
        // Shadows of the buildings: the sun is low on the -y side.
        const double shade = (q.y() > 5.0 - 0.8 * q.z() && h.n.z() > 0.5) ? 0.55 : 0.45 + 0.55 * std::max(0.0, h.n.dot(sun));
        c *= shade;
      }
      const double nn = 0.015 * g(rng);
      f.rgb.at<cv::Vec3b>(v, u) = cv::Vec3b(cv::saturate_cast<uint8_t>(255 * (c.z() + nn)), cv::saturate_cast<uint8_t>(255 * (c.y() + nn)),
                                            cv::saturate_cast<uint8_t>(255 * (c.x() + nn)));
    }
  f.depth.create(kH, kW, CV_16UC1);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const double zz = z.at<double>(v, u);
      bool hole = !std::isfinite(zz) || zz > 8.0 || zz < 0.5 || u01(rng) < w.p.holes;
      // Discontinuities: a neighbour more than 10 % nearer or farther.
      if (!hole)
        for (const auto& dv : {cv::Point(1, 0), cv::Point(0, 1), cv::Point(-1, 0), cv::Point(0, -1)}) {
          const int uu = u + dv.x, vv = v + dv.y;
          if (uu < 0 || vv < 0 || uu >= kW || vv >= kH) continue;
          if (std::abs(z.at<double>(vv, uu) - zz) > 0.1 * zz) hole = true;
        }
      double m = hole ? 0.0 : zz + (0.0012 + 0.0019 * (zz - 0.4) * (zz - 0.4)) * g(rng);
      f.depth.at<uint16_t>(v, u) = hole ? 0 : cv::saturate_cast<uint16_t>(std::lround(m * kDepthFactor));
    }
  return f;
}

}  // namespace terramap::sim
