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
constexpr double kPi = 3.14159265358979323846;

using detail::hash01;

struct Agent {
  int id, cls;
  double t0;                     // entry time (s)
  Eigen::Vector2d p0, v;         // entry point and velocity (m, m/s)
  double cross_x = kInf;         // pedestrians: x where they turn to cross (kInf = never)
  double size_x = 0, size_y = 0, size_z = 0;  // vehicle box / person build (size_x) and height (size_z)
  Eigen::Vector3d c1 = Eigen::Vector3d::Zero(), c2 = Eigen::Vector3d::Zero();  // colours (RGB): person shirt, trousers; vehicle body, glass
  // Pedestrians' looks and gait (drawn from a generator of their own: see StreetSimulator).
  Eigen::Vector3d skin = Eigen::Vector3d::Zero(), hair = Eigen::Vector3d::Zero(), shoes = Eigen::Vector3d::Zero();
  bool short_sleeves = false, long_hair = false;
  double cadence = 1.9;          // steps per second (a gait cycle is two steps)
  double phase0 = 0;             // gait phase at t0 (rad)
};

/// One primitive of a compound object. Colour rules: kPlain c_a; kAxis c_a below `split` of the
/// axis (from a to b), c_b beyond; kHead: ellipsoid, hair (c_b) on the top and back, skin (c_a)
/// in front; kBand: box, c_b above `split` of its height (a vehicle's windows), c_a below.
struct Part {
  enum Kind : uint8_t { kCapsule, kEllipsoid, kBox } kind;
  enum Rule : uint8_t { kPlain, kAxis, kHead, kBand } rule;
  Eigen::Vector3d a, b;          // capsule axis; ellipsoid centre, semi-axes; box lo, hi
  double r = 0;                  // capsule radius
  double split = 0;              // kAxis: axis share of c_a; kHead: > 0 long hair; kBand: height share of c_a
  double ch = 1, sh = 0;         // ellipsoid yaw
  Eigen::Vector3d ca, cb;
};

struct Shape {  // one object at one time: its parts and their bound
  int id, cls;
  Eigen::Vector3d lo, hi;        // axis-aligned bound of all parts (the truth's 3D bounding box)
  std::vector<Part> parts;
  cv::Rect2d image;              // image bound of the corners of [lo, hi] in front of the camera
  bool all_in_front = true;      // every corner is in front (image bounds the whole shape)
};

/// Mix of two colours.
Eigen::Vector3d mix(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) { return a + s * (b - a); }

/// Nearest part of a shape along a ray before t (index, -1 none); updates t and n.
int hitParts(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& t, Eigen::Vector3d& n) {
  int best = -1;
  for (size_t i = 0; i < s.parts.size(); ++i) {
    const Part& p = s.parts[i];
    bool hit = false;
    switch (p.kind) {
      case Part::kCapsule: hit = detail::rayCapsule(o, d, p.a, p.b, p.r, t, t, n); break;
      case Part::kEllipsoid: hit = detail::rayEllipsoid(o, d, p.a, p.ch, p.sh, p.b, t, t, n); break;
      case Part::kBox: hit = detail::rayBox(o, d, p.a, p.b, t, t, n); break;
    }
    if (hit) best = int(i);
  }
  return best;
}

/// Surface colour of a part at the world point q with normal n.
Eigen::Vector3d partColour(const Part& p, const Eigen::Vector3d& q, const Eigen::Vector3d& n) {
  switch (p.rule) {
    case Part::kPlain: return p.ca;
    case Part::kAxis: {
      const Eigen::Vector3d ba = p.b - p.a;
      return (q - p.a).dot(ba) / ba.squaredNorm() < p.split ? p.ca : p.cb;
    }
    case Part::kHead: {  // local coordinates on the unit sphere: x' forward, z' up
      const Eigen::Vector3d w = q - p.a;
      const double x = (p.ch * w.x() + p.sh * w.y()) / p.b.x(), z = w.z() / p.b.z();
      const bool hair = z > 0.35 || (x < -0.25 && z > (p.split > 0 ? -0.9 : -0.3)) || (x < 0.3 && z > 0.1);
      return hair ? p.cb : p.ca;
    }
    case Part::kBand: return (q.z() - p.a.z()) / (p.b.z() - p.a.z()) < p.split ? p.ca : p.cb;
  }
  return p.ca;
}

/// Grows [lo, hi] by the bound of a part.
void growBound(const Part& p, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  Eigen::Vector3d l = p.a, h = p.a;
  switch (p.kind) {
    case Part::kCapsule:
      l = p.a.cwiseMin(p.b).array() - p.r;
      h = p.a.cwiseMax(p.b).array() + p.r;
      break;
    case Part::kEllipsoid: {
      const Eigen::Vector3d e(std::hypot(p.ch * p.b.x(), p.sh * p.b.y()), std::hypot(p.sh * p.b.x(), p.ch * p.b.y()), p.b.z());
      l = p.a - e;
      h = p.a + e;
      break;
    }
    case Part::kBox:
      l = p.a;
      h = p.b;
      break;
  }
  lo = lo.cwiseMin(l);
  hi = hi.cwiseMax(h);
}

}  // namespace

void StreetParams::validate() const { checkSettings(streetSettings(), *this, "street"); }

struct StreetSimulator::World {
  StreetParams p;
  int frames = 0;
  std::vector<Agent> agents;
  std::vector<Eigen::Vector4d> trees;  // x, y, canopy radius, trunk height
  Eigen::Matrix3d R;                   // world -> camera
  Eigen::Vector3d C;                   // camera centre
  Eigen::Vector3d sun = Eigen::Vector3d(-0.5, 0.45, 0.55).normalized();

  /// Position of a pedestrian at time t (also before its entry and after its exit): along the
  /// sidewalk; a crossing pedestrian turns at cross_x, crosses to the mirror position on the other
  /// sidewalk and walks on.
  static Eigen::Vector2d personPosition(const Agent& a, double t) {
    const double dt = t - a.t0;
    if (!std::isfinite(a.cross_x)) return a.p0 + dt * a.v;
    const double speed = std::abs(a.v.x());
    const double t_turn = (a.cross_x - a.p0.x()) / a.v.x();
    const double t_cross = 2.0 * std::abs(a.p0.y()) / speed;
    if (dt <= t_turn) return a.p0 + dt * a.v;
    if (dt <= t_turn + t_cross)
      return Eigen::Vector2d(a.cross_x, a.p0.y() - (a.p0.y() > 0 ? 1.0 : -1.0) * speed * (dt - t_turn));
    return Eigen::Vector2d(a.cross_x + (dt - t_turn - t_cross) * a.v.x(), -a.p0.y());
  }

  /// A pedestrian's position at time t while in the street.
  static bool personAt(const Agent& a, double t, Eigen::Vector2d& q) {
    if (t < a.t0) return false;
    q = personPosition(a, t);
    return q.x() > kX0 && q.x() < kX1;
  }

  /// The figure of a pedestrian at q, time t, in its local frame (x' walking direction, y' left,
  /// z up): head, neck, shoulders, torso, pelvis, two legs (thigh, shin, foot) swinging with the
  /// gait phase and two arms (upper arm, forearm with hand) swinging against the legs. The
  /// heading follows the path, smoothed over +-0.25 s (the turns onto and off the crossing).
  static void personParts(const Agent& a, double t, const Eigen::Vector2d& q, Shape& s) {
    Eigen::Vector2d hd = personPosition(a, t + 0.25) - personPosition(a, t - 0.25);
    hd = hd.norm() > 1e-9 ? Eigen::Vector2d(hd.normalized()) : Eigen::Vector2d(a.v.normalized());
    const double ch = hd.x(), sh = hd.y();
    const double H = a.size_z, w = a.size_x;  // height (m), build (1 = average)
    const double speed = a.v.norm();
    // Gait (one cycle = two steps): phase of the left leg, thigh swing amplitude (rad).
    const double phi = a.phase0 + kPi * a.cadence * (t - a.t0);
    const double amp = 0.32 + 0.14 * std::clamp((speed - 1.0) / 0.6, 0.0, 1.0);
    const double hip_z = 0.50 * H, thigh = 0.245 * H, r_thigh = 0.068 * w, r_shin = 0.05 * w;
    const double shin = hip_z - thigh - r_shin;
    struct Leg {
      double ph, th, sh;  // phase, thigh and shin angle from the vertical (+ forward)
      Eigen::Vector2d knee, ankle;  // (forward, up) from the hip
    } legs[2];
    double lowest = 0;
    for (int k = 0; k < 2; ++k) {
      Leg& l = legs[k];
      l.ph = phi + (k == 0 ? 0.0 : kPi);
      l.th = 0.04 + amp * std::sin(l.ph);
      const double swing = std::max(0.0, std::cos(l.ph - 0.1));
      l.sh = l.th - (0.08 + 0.8 * swing * swing);  // the knee flexes in the swing phase
      l.knee = Eigen::Vector2d(thigh * std::sin(l.th), -thigh * std::cos(l.th));
      l.ankle = l.knee + Eigen::Vector2d(shin * std::sin(l.sh), -shin * std::cos(l.sh));
      lowest = std::min(lowest, l.ankle.y());
    }
    // The body bobs: the lower foot rests on the ground.
    const double dz = r_shin - (hip_z + lowest);
    auto W = [&](double x, double y, double z) {
      return Eigen::Vector3d(q.x() + ch * x - sh * y, q.y() + sh * x + ch * y, z + dz);
    };
    auto capsule = [&](const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, double r, const Eigen::Vector3d& ca,
                       const Eigen::Vector3d& cb, double split) {
      Part p{Part::kCapsule, split > 1.5 ? Part::kPlain : Part::kAxis, p0, p1, r, split, 1, 0, ca, cb};
      s.parts.push_back(p);
    };
    auto ellipsoid = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& axes, Part::Rule rule, const Eigen::Vector3d& ca,
                         const Eigen::Vector3d& cb, double split) {
      s.parts.push_back(Part{Part::kEllipsoid, rule, c, axes, 0, split, ch, sh, ca, cb});
    };
    const Eigen::Vector3d& shirt = a.c1;
    const Eigen::Vector3d& trousers = a.c2;
    // Head, neck, shoulders, torso, pelvis.
    const double head = 0.066 * H;
    ellipsoid(W(0.012, 0, H - head), Eigen::Vector3d(0.098 * w, 0.082 * w, head), Part::kHead, a.skin, a.hair,
              a.long_hair ? 1.0 : 0.0);
    capsule(W(0, 0, 0.80 * H), W(0.012, 0, H - 1.6 * head), 0.048 * w, a.skin, a.skin, 2.0);
    capsule(W(0, -0.145 * w, 0.80 * H), W(0, 0.145 * w, 0.80 * H), 0.068 * w, shirt, shirt, 2.0);
    ellipsoid(W(0, 0, 0.675 * H), Eigen::Vector3d(0.11 * w, 0.17 * w, 0.16 * H), Part::kPlain, shirt, shirt, 0);
    ellipsoid(W(0, 0, 0.53 * H), Eigen::Vector3d(0.102 * w, 0.158 * w, 0.07 * H), Part::kPlain, trousers, trousers, 0);
    for (int k = 0; k < 2; ++k) {
      const Leg& l = legs[k];
      const double side = k == 0 ? 1.0 : -1.0;
      const Eigen::Vector3d hip = W(0, side * 0.085 * w, hip_z);
      const Eigen::Vector3d knee = W(l.knee.x(), side * 0.088 * w, hip_z + l.knee.y());
      const Eigen::Vector3d ankle = W(l.ankle.x(), side * 0.09 * w, hip_z + l.ankle.y());
      capsule(hip, knee, r_thigh, trousers, trousers, 2.0);
      capsule(knee, ankle, r_shin, trousers, a.shoes, 0.9);
      // Foot: along the walking direction, pitched with the shin's swing.
      const double pitch = std::clamp(0.6 * (l.sh + 0.1), -0.5, 0.5);
      const Eigen::Vector3d toe = W(l.ankle.x() + 0.15 * w * std::cos(pitch), side * 0.09 * w,
                                    hip_z + l.ankle.y() - 0.15 * w * std::sin(pitch));
      capsule(ankle, toe, 0.042 * w, a.shoes, a.shoes, 2.0);
      // The arm of this side swings with the other leg.
      const double alpha = -0.75 * amp * std::sin(l.ph), elbow = alpha + 0.22 + 0.45 * std::max(0.0, alpha);
      const double upper = 0.175 * H, fore = 0.2 * H, out = 0.07;
      const Eigen::Vector3d shoulder = W(0, side * 0.19 * w, 0.795 * H);
      const Eigen::Vector3d el = W(upper * std::sin(alpha), side * (0.19 * w + upper * std::sin(out)),
                                   0.795 * H - upper * std::cos(alpha));
      const Eigen::Vector3d hand = W(upper * std::sin(alpha) + fore * std::sin(elbow),
                                     side * (0.19 * w + (upper + fore) * std::sin(out)),
                                     0.795 * H - upper * std::cos(alpha) - fore * std::cos(elbow));
      capsule(shoulder, el, 0.047 * w, shirt, a.skin, a.short_sleeves ? 0.45 : 2.0);
      capsule(el, hand, 0.04 * w, shirt, a.skin, a.short_sleeves ? -1.0 : 0.72);
    }
  }

  /// A vehicle at q: the size_x x size_y x size_z box, its upper 38 % dark (windows). (A body, a
  /// narrower cabin, wheels, lights and a number plate were tried in issue 9 part 8: the object
  /// classifier trained on real rear-view crops then rated the simulated vehicles, seen from the
  /// side, person or other far more often than this box.)
  static void vehicleParts(const Agent& a, const Eigen::Vector2d& q, Shape& s) {
    s.parts.push_back(Part{Part::kBox, Part::kBand, Eigen::Vector3d(q.x() - a.size_x / 2, q.y() - a.size_y / 2, 0.0),
                           Eigen::Vector3d(q.x() + a.size_x / 2, q.y() + a.size_y / 2, a.size_z), 0, 0.62, 1, 0, a.c1, a.c2});
  }

  std::vector<Shape> shapesAt(double t) const {
    std::vector<Shape> shapes;
    for (const Agent& a : agents) {
      Shape s{a.id, a.cls, Eigen::Vector3d::Constant(kInf), Eigen::Vector3d::Constant(-kInf), {}, {}, true};
      if (a.cls == 1) {
        const double dt = t - a.t0;
        if (dt < 0) continue;
        const Eigen::Vector2d q = a.p0 + dt * a.v;
        if (q.x() < kX0 || q.x() > kX1) continue;
        vehicleParts(a, q, s);
        s.lo = Eigen::Vector3d(q.x() - a.size_x / 2, q.y() - a.size_y / 2, 0.0);
        s.hi = Eigen::Vector3d(q.x() + a.size_x / 2, q.y() + a.size_y / 2, a.size_z);
      } else {
        Eigen::Vector2d q;
        if (!personAt(a, t, q)) continue;
        personParts(a, t, q, s);
        for (const Part& p : s.parts) growBound(p, s.lo, s.hi);
      }
      // Image bound of the corners of the 3D bound in front of the camera (the truth box); the
      // primary rays skip the shape outside it when every corner is in front.
      double u0 = kInf, v0 = kInf, u1 = -kInf, v1 = -kInf;
      s.all_in_front = true;
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d X((c & 1) ? s.hi.x() : s.lo.x(), (c & 2) ? s.hi.y() : s.lo.y(), (c & 4) ? s.hi.z() : s.lo.z());
        Eigen::Vector2d px;
        if (!project(X, px)) {
          s.all_in_front = false;
          continue;
        }
        u0 = std::min(u0, px.x());
        v0 = std::min(v0, px.y());
        u1 = std::max(u1, px.x());
        v1 = std::max(v1, px.y());
      }
      s.image = cv::Rect2d(u0, v0, u1 - u0, v1 - v0);
      shapes.push_back(std::move(s));
    }
    return shapes;
  }

  /// Nearest dynamic object along a ray before t (index into shapes, -1 none): updates t, n and
  /// the part's index. px: the pixel of a primary ray (shapes whose image bound misses it are
  /// skipped), or null.
  static int hitShapes(const std::vector<Shape>& shapes, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& t,
                       Eigen::Vector3d& n, int& part, const Eigen::Vector2d* px) {
    int best = -1;
    for (size_t i = 0; i < shapes.size(); ++i) {
      const Shape& s = shapes[i];
      if (px && s.all_in_front && (px->x() < s.image.x - 1 || px->x() > s.image.x + s.image.width + 1 || px->y() < s.image.y - 1 ||
                 px->y() > s.image.y + s.image.height + 1))
        continue;
      if (!detail::segmentMeetsBox(o, d, s.lo, s.hi, t)) continue;
      const int p = hitParts(s, o, d, t, n);
      if (p < 0) continue;
      part = p;
      best = int(i);
    }
    return best;
  }

  /// Does a ray meet any dynamic object (shadows)?
  static bool anyShape(const std::vector<Shape>& shapes, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
    for (const Shape& s : shapes) {
      if (!detail::segmentMeetsBox(o, d, s.lo, s.hi, kInf)) continue;
      double t = kInf;
      Eigen::Vector3d n;
      if (hitParts(s, o, d, t, n) >= 0) return true;
    }
    return false;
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
    a.size_x = 0.22 + 0.06 * u01(rng);  // (the cylinders' radius once; drawn to keep the sequence)
    a.size_z = 1.6 + 0.3 * u01(rng);
    a.c1 = colour();
    a.c2 = colour() * 0.6;
    // Looks and gait from a generator of the pedestrian's own (the scene's sequence above stays).
    std::mt19937 own(params.seed * 7919u + unsigned(a.id) * 104723u + 17u);
    const double build = (a.size_x - 0.22) / 0.06;
    a.size_x = 0.92 + 0.16 * build;  // build: width scale
    const double tone = u01(own);
    a.skin = mix(Eigen::Vector3d(0.95, 0.78, 0.66), Eigen::Vector3d(0.34, 0.22, 0.15), tone * tone);
    const Eigen::Vector3d hairs[5] = {{0.08, 0.06, 0.05}, {0.25, 0.16, 0.09}, {0.45, 0.3, 0.17}, {0.75, 0.62, 0.38}, {0.5, 0.5, 0.5}};
    a.hair = hairs[std::min(4, int(5 * u01(own)))];
    a.shoes = Eigen::Vector3d::Constant(0.06 + 0.25 * u01(own) * u01(own));
    a.short_sleeves = u01(own) < 0.4;
    a.long_hair = u01(own) < 0.3;
    if (u01(own) < 0.35) a.c2 = Eigen::Vector3d(0.16, 0.22, 0.38) * (0.7 + 0.5 * u01(own));  // jeans
    a.cadence = 1.8 + 0.2 * u01(own) + 0.1 * (speed - 1.3);
    a.phase0 = 2 * kPi * u01(own);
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
  f.ids = cv::Mat::zeros(kH, kW, CV_32SC1);
  std::vector<int> visible(shapes.size(), 0);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const Eigen::Vector3d d = w.ray(u, v);
      uint8_t terrain;
      Eigen::Vector3d colour, n;
      bool ground;
      double t = w.hitStatic(w.C, d, terrain, colour, n, ground);
      Eigen::Vector3d nd;
      int part = -1;
      const Eigen::Vector2d px(u, v);
      const int hit = World::hitShapes(shapes, w.C, d, t, nd, part, &px);
      if (hit >= 0) {
        ++visible[size_t(hit)];
        f.ids.at<int>(v, u) = shapes[size_t(hit)].id;
        n = nd;
        colour = partColour(shapes[size_t(hit)].parts[size_t(part)], w.C + t * d, n);
      }
      if (std::isfinite(t)) {
        const Eigen::Vector3d q = w.C + t * d;
        double shade = 0.4 + 0.6 * std::max(0.0, n.dot(w.sun));
        // Shadow ray towards the sun (objects and trees).
        const Eigen::Vector3d qo = q + 1e-4 * n;
        if (World::anyShape(shapes, qo, w.sun)) shade *= 0.45;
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
    // The image box of the 3D bounding box (s.image: its corners' projections).
    const cv::Rect box = cv::Rect(cv::Point(int(std::floor(s.image.x)), int(std::floor(s.image.y))),
                                  cv::Point(int(std::ceil(s.image.x + s.image.width)) + 1,
                                            int(std::ceil(s.image.y + s.image.height)) + 1)) & image;
    f.objects.push_back({s.id, s.cls, box, visible[i]});
  }
  std::sort(f.objects.begin(), f.objects.end(), [](const StreetObject& a, const StreetObject& b) { return a.id < b.id; });
  return f;
}

}  // namespace terramap::sim
