// Scene building for the viewer: colours, legends, frustums, camera. PCL-free (see scene.hpp).
#include "terramap/viewer/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/io/io.hpp"

namespace terramap::viewer {

namespace {

Rgb hsv(double h, double s, double v) {
  h = (h - std::floor(h)) * 6.0;
  const int i = int(h) % 6;
  const double f = h - std::floor(h);
  const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = 0, g = 0, b = 0;
  switch (i) {
    case 0: r = v, g = t, b = p; break;
    case 1: r = q, g = v, b = p; break;
    case 2: r = p, g = v, b = t; break;
    case 3: r = p, g = q, b = v; break;
    case 4: r = t, g = p, b = v; break;
    default: r = v, g = p, b = q; break;
  }
  auto c = [](double x) { return uint8_t(std::lround(std::clamp(x, 0.0, 1.0) * 255.0)); };
  return Rgb{{c(r), c(g), c(b)}};
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

Vec3 toVec(const Eigen::Vector3d& v) { return Vec3{{float(v.x()), float(v.y()), float(v.z())}}; }

void grow(Vec3& lo, Vec3& hi, const Vec3& p) {
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::min(lo[k], p[k]);
    hi[k] = std::max(hi[k], p[k]);
  }
}

/// Legend entries of a ramp: `n` lines from hi (top) to lo.
std::vector<LegendEntry> rampLegend(double lo, double hi, const char* format, int n = 5) {
  std::vector<LegendEntry> e;
  for (int i = n - 1; i >= 0; --i) {
    const double t = double(i) / double(n - 1);
    e.push_back({fmt(format, lo + t * (hi - lo)), rampColor(t)});
  }
  return e;
}

double rampT(double v, double lo, double hi) { return hi > lo ? (v - lo) / (hi - lo) : 0.5; }

}  // namespace

Rgb labelColor(uint32_t label) {
  switch (label) {
    case kGround: return Rgb{{70, 200, 90}};
    case kNonGround: return Rgb{{235, 110, 60}};
    case kUnclassified: return Rgb{{150, 150, 165}};
    default: return classColor(label);
  }
}

std::string labelName(uint32_t label) {
  switch (label) {
    case kGround: return "ground (1)";
    case kNonGround: return "non-ground (0)";
    case kUnclassified: return "not classified (2)";
    default: return "label " + std::to_string(label);
  }
}

Rgb classColor(uint32_t class_id) {
  if (class_id == 0) return Rgb{{125, 125, 130}};
  // Light enough to read as legend text on the dark background.
  const double h = std::fmod(0.13 + 0.6180339887498949 * double(class_id), 1.0);
  const double s = (class_id % 3 == 0) ? 0.45 : 0.7;
  const double v = (class_id % 2 == 0) ? 1.0 : 0.88;
  return hsv(h, s, v);
}

Rgb rampColor(double t) {
  // Turbo-like stops, dark blue to dark red.
  static const double kStops[][3] = {{48, 18, 59},   {65, 105, 225}, {27, 200, 230}, {40, 230, 120},
                                     {190, 240, 50}, {250, 180, 40}, {230, 70, 20},  {140, 10, 5}};
  constexpr int n = int(sizeof(kStops) / sizeof(kStops[0]));
  if (!(t == t)) t = 0;
  t = std::clamp(t, 0.0, 1.0) * (n - 1);
  const int i = std::min(int(t), n - 2);
  const double f = t - i;
  Rgb c;
  for (int k = 0; k < 3; ++k) c[size_t(k)] = uint8_t(std::lround(kStops[i][k] * (1 - f) + kStops[i + 1][k] * f));
  return c;
}

std::pair<double, double> robustRange(std::vector<float> v, double lo, double hi) {
  v.erase(std::remove_if(v.begin(), v.end(), [](float x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return {0.0, 0.0};
  auto at = [&](double frac) {
    const size_t k = std::min(v.size() - 1, size_t(std::clamp(frac, 0.0, 1.0) * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return double(v[k]);
  };
  const double a = at(lo), b = at(hi);
  return {std::min(a, b), std::max(a, b)};
}

ColorBy parseColorBy(const std::string& s) {
  for (int m = 0; m < kColorModes; ++m)
    if (s == toString(ColorBy(m))) return ColorBy(m);
  throw Error("--color-by must be label, class, height or intensity, got '" + s + "'");
}

ColorBy defaultColorBy(const SceneInputs& in) {
  bool any_labels = false, small = true;
  for (const CloudInput& c : in.clouds) {
    if (c.labels.empty()) continue;
    any_labels = true;
    for (uint32_t l : c.labels)
      if (l > kUnclassified) {
        small = false;
        break;
      }
  }
  if (!any_labels) return ColorBy::kHeight;
  return small ? ColorBy::kLabel : ColorBy::kClass;
}

ViewerScene buildScene(const SceneInputs& in) {
  ViewerScene s;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  if (!in.clouds.empty()) origin = in.clouds.front().scan.origin;
  else if (!in.meshes.empty()) origin = in.meshes.front().mesh.origin;
  s.origin = {origin.x(), origin.y(), origin.z()};
  const float inf = std::numeric_limits<float>::infinity();
  Vec3 lo{{inf, inf, inf}}, hi{{-inf, -inf, -inf}};

  // Points (view frame), per-point label and intensity of the kept points.
  bool any_labels = false, any_intensity = false;
  std::vector<std::vector<uint32_t>> kept_labels(in.clouds.size());
  std::vector<std::vector<float>> kept_intensity(in.clouds.size());
  std::vector<float> all_z, all_i;
  std::map<uint32_t, size_t> label_count, class_count;
  bool some_cloud_unlabelled = false, some_cloud_no_intensity = false;
  for (size_t c = 0; c < in.clouds.size(); ++c) {
    const CloudInput& ci = in.clouds[c];
    if (!ci.labels.empty() && ci.labels.size() != ci.scan.size())
      throw Error(ci.name + ": " + std::to_string(ci.labels.size()) + " labels, cloud has " +
                  std::to_string(ci.scan.size()) + " points");
    PointLayer layer;
    layer.name = ci.name;
    const Eigen::Vector3d shift = ci.scan.origin - origin;
    layer.xyz.reserve(ci.scan.size());
    for (size_t i = 0; i < ci.scan.size(); ++i) {
      const Point& p = ci.scan.points[i];
      if (isInvalid(p)) continue;
      const Vec3 v{{float(p.x + shift.x()), float(p.y + shift.y()), float(p.z + shift.z())}};
      layer.xyz.push_back(v);
      all_z.push_back(v[2]);
      if (!ci.labels.empty()) {
        kept_labels[c].push_back(ci.labels[i]);
        ++label_count[ci.labels[i]];
        ++class_count[io::labelClass(ci.labels[i])];
      }
      if (ci.scan.has_intensity) {
        kept_intensity[c].push_back(p.intensity);
        all_i.push_back(p.intensity);
      }
    }
    any_labels |= !ci.labels.empty();
    some_cloud_unlabelled |= ci.labels.empty();
    any_intensity |= ci.scan.has_intensity;
    some_cloud_no_intensity |= !ci.scan.has_intensity;
    s.clouds.push_back(std::move(layer));
  }
  s.available[int(ColorBy::kLabel)] = s.available[int(ColorBy::kClass)] = any_labels;
  s.available[int(ColorBy::kHeight)] = !in.clouds.empty();
  s.available[int(ColorBy::kIntensity)] = any_intensity;

  const auto zr = robustRange(all_z);
  const auto ir = robustRange(all_i);
  for (size_t c = 0; c < s.clouds.size(); ++c) {
    PointLayer& L = s.clouds[c];
    const size_t n = L.xyz.size();
    for (const Vec3& v : L.xyz) grow(lo, hi, v);
    if (any_labels) {
      auto& lc = L.colors[int(ColorBy::kLabel)];
      auto& cc = L.colors[int(ColorBy::kClass)];
      lc.resize(n, noDataColor());
      cc.resize(n, noDataColor());
      if (!kept_labels[c].empty())
        for (size_t i = 0; i < n; ++i) {
          lc[i] = labelColor(kept_labels[c][i]);
          cc[i] = classColor(io::labelClass(kept_labels[c][i]));
        }
    }
    auto& hc = L.colors[int(ColorBy::kHeight)];
    hc.resize(n);
    for (size_t i = 0; i < n; ++i) hc[i] = rampColor(rampT(L.xyz[i][2], zr.first, zr.second));
    if (any_intensity) {
      auto& ic = L.colors[int(ColorBy::kIntensity)];
      ic.resize(n, noDataColor());
      if (!kept_intensity[c].empty())
        for (size_t i = 0; i < n; ++i) ic[i] = rampColor(rampT(kept_intensity[c][i], ir.first, ir.second));
    }
  }

  // Legends.
  s.legend_titles = {"colour: label (1..4 switch, h help)", "colour: class id (low 16 bits)",
                     "colour: height z (m)", "colour: intensity"};
  if (any_labels) {
    auto& e = s.legends[int(ColorBy::kLabel)];
    std::vector<uint32_t> order;
    for (uint32_t v : {uint32_t(kGround), uint32_t(kNonGround), uint32_t(kUnclassified)})
      if (label_count.count(v)) order.push_back(v);
    for (const auto& kv : label_count)
      if (kv.first > kUnclassified) order.push_back(kv.first);
    for (size_t i = 0; i < order.size() && i < kMaxLegendEntries; ++i)
      e.push_back({labelName(order[i]), labelColor(order[i])});
    if (order.size() > kMaxLegendEntries)
      e.push_back({"+ " + std::to_string(order.size() - kMaxLegendEntries) + " more labels", Rgb{{200, 200, 200}}});
    if (some_cloud_unlabelled) e.push_back({"no labels", noDataColor()});

    auto& ce = s.legends[int(ColorBy::kClass)];
    std::vector<std::pair<uint32_t, size_t>> cls(class_count.begin(), class_count.end());
    std::stable_sort(cls.begin(), cls.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    size_t total = 0;
    for (const auto& kv : cls) total += kv.second;
    for (size_t i = 0; i < cls.size() && i < kMaxLegendEntries; ++i)
      ce.push_back({"class " + std::to_string(cls[i].first) + fmt("  %.1f %%", 100.0 * double(cls[i].second) / double(total)),
                    classColor(cls[i].first)});
    if (cls.size() > kMaxLegendEntries)
      ce.push_back({"+ " + std::to_string(cls.size() - kMaxLegendEntries) + " more classes", Rgb{{200, 200, 200}}});
    if (some_cloud_unlabelled) ce.push_back({"no labels", noDataColor()});
  }
  if (!in.clouds.empty())
    s.legends[int(ColorBy::kHeight)] = rampLegend(zr.first + origin.z(), zr.second + origin.z(), "z %.2f m");
  if (any_intensity) {
    s.legends[int(ColorBy::kIntensity)] = rampLegend(ir.first, ir.second, "intensity %.3g");
    if (some_cloud_no_intensity) s.legends[int(ColorBy::kIntensity)].push_back({"no intensity", noDataColor()});
  }

  // Meshes.
  for (const MeshInput& mi : in.meshes) {
    MeshLayer m;
    m.name = mi.name;
    const Eigen::Vector3d shift = mi.mesh.origin - origin;
    m.vertices.reserve(mi.mesh.vertices.size());
    for (const Point& p : mi.mesh.vertices) {
      const Vec3 v{{float(p.x + shift.x()), float(p.y + shift.y()), float(p.z + shift.z())}};
      m.vertices.push_back(v);
      grow(lo, hi, v);
    }
    for (const auto& t : mi.mesh.triangles) {
      for (uint32_t k : t)
        if (k >= m.vertices.size()) throw Error(mi.name + ": triangle index " + std::to_string(k) + " out of range");
      m.triangles.push_back(t);
    }
    s.meshes.push_back(std::move(m));
  }

  // Trajectories: path first (bounds), frustums sized from the whole scene.
  static const Rgb kTrajColors[] = {{{255, 210, 0}}, {{0, 200, 255}}, {{255, 80, 200}}, {{255, 255, 255}}};
  for (size_t t = 0; t < in.trajectories.size(); ++t) {
    TrajectoryLayer L;
    L.name = in.trajectories[t].name;
    L.rgb = kTrajColors[t % 4];
    for (const auto& T : in.trajectories[t].poses) {
      const Vec3 v = toVec(T.translation() - origin);
      L.path.push_back(v);
      grow(lo, hi, v);
    }
    s.trajectories.push_back(std::move(L));
  }
  double diag = 0;
  if (lo[0] <= hi[0])
    diag = std::sqrt(double(hi[0] - lo[0]) * (hi[0] - lo[0]) + double(hi[1] - lo[1]) * (hi[1] - lo[1]) +
                     double(hi[2] - lo[2]) * (hi[2] - lo[2]));
  const double depth = std::clamp(0.02 * diag, 0.05, 5.0);
  for (size_t t = 0; t < in.trajectories.size(); ++t) {
    const auto& poses = in.trajectories[t].poses;
    const size_t n = poses.size();
    if (n == 0) continue;
    const size_t stride = n <= kMaxFrustums ? 1 : (n - 1 + kMaxFrustums - 2) / (kMaxFrustums - 1);
    std::vector<size_t> at;
    for (size_t i = 0; i < n; i += stride) at.push_back(i);
    if (at.back() != n - 1) {
      if (at.size() >= kMaxFrustums) at.back() = n - 1;
      else at.push_back(n - 1);
    }
    const double w = depth * 0.55, h = depth * 0.4;  // about 58 x 44 degrees
    Eigen::Vector3d c[4];
    if (in.trajectories[t].convention == PoseConvention::kCamera) {
      c[0] = {-w, -h, depth}, c[1] = {w, -h, depth}, c[2] = {w, h, depth}, c[3] = {-w, h, depth};
    } else {
      c[0] = {depth, w, h}, c[1] = {depth, -w, h}, c[2] = {depth, -w, -h}, c[3] = {depth, w, -h};
    }
    for (size_t i : at) {
      const Eigen::Isometry3d& T = poses[i];
      Frustum f;
      f.apex = toVec(T.translation() - origin);
      for (int k = 0; k < 4; ++k) {
        f.corners[size_t(k)] = toVec(T * c[k] - origin);
        grow(lo, hi, f.corners[size_t(k)]);
      }
      s.trajectories[t].frustums.push_back(f);
    }
  }
  s.bbox_min = lo;
  s.bbox_max = hi;
  return s;
}

CameraPose fitCamera(const ViewerScene& s, double aspect) {
  CameraPose cam;
  cam.fovy_deg = 30.0;
  const float inf = std::numeric_limits<float>::infinity();
  Vec3 lo{{inf, inf, inf}}, hi{{-inf, -inf, -inf}};
  std::vector<float> ax[3];
  for (const PointLayer& L : s.clouds)
    for (const Vec3& v : L.xyz)
      for (int k = 0; k < 3; ++k) ax[k].push_back(v[size_t(k)]);
  if (!ax[0].empty())
    for (int k = 0; k < 3; ++k) {
      const auto r = robustRange(std::move(ax[k]), 0.02, 0.98);
      lo[size_t(k)] = float(r.first);
      hi[size_t(k)] = float(r.second);
    }
  // Meshes and trajectories count when there is no cloud, or when they reach beyond the points'
  // robust bounds by little (a TIN's far hull vertices would otherwise shrink the cloud).
  Vec3 mlo{{inf, inf, inf}}, mhi{{-inf, -inf, -inf}};
  for (const MeshLayer& m : s.meshes)
    for (const Vec3& v : m.vertices) grow(mlo, mhi, v);
  for (const TrajectoryLayer& t : s.trajectories)
    for (const Vec3& v : t.path) grow(mlo, mhi, v);
  if (mlo[0] <= mhi[0]) {
    if (!(lo[0] <= hi[0])) {
      lo = mlo, hi = mhi;
    } else {
      for (int k = 0; k < 3; ++k) {
        const float pad = 0.25f * (hi[size_t(k)] - lo[size_t(k)]);
        lo[size_t(k)] = std::min(lo[size_t(k)], std::max(mlo[size_t(k)], lo[size_t(k)] - pad));
        hi[size_t(k)] = std::max(hi[size_t(k)], std::min(mhi[size_t(k)], hi[size_t(k)] + pad));
      }
    }
  }
  if (!(lo[0] <= hi[0])) {  // empty scene
    cam.eye = {{-10, -10, 10}};
    cam.at = {{0, 0, 0}};
    cam.up = {{0, 0, 1}};
    return cam;
  }
  const Eigen::Vector3d l(lo[0], lo[1], lo[2]), h(hi[0], hi[1], hi[2]);
  const Eigen::Vector3d c = 0.5 * (l + h), e = h - l;
  const double radius = std::max(0.5 * e.norm(), 0.5);
  const double az = 215.0 * M_PI / 180.0, el = 35.0 * M_PI / 180.0;
  const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const double half = cam.fovy_deg * M_PI / 360.0;
  // The bounding sphere fits the vertical field of view (and the horizontal one when narrower).
  const double fit = std::tan(half) * std::min(1.0, std::max(aspect, 0.1));
  const double dist = 0.9 * radius / fit;
  cam.at = toVec(c);
  cam.eye = toVec(c + dist * dir);
  cam.up = {{0, 0, 1}};
  return cam;
}

namespace {

std::vector<double> numbers(const std::string& part, size_t n, const std::string& what) {
  std::vector<double> v;
  size_t start = 0;
  while (true) {
    const size_t e = part.find(',', start);
    const std::string tok = part.substr(start, e == std::string::npos ? std::string::npos : e - start);
    double x = 0;
    if (!parseDouble(tok, x)) throw Error("--camera: bad number " + describeBadNumber(tok) + " in " + what);
    v.push_back(x);
    if (e == std::string::npos) break;
    start = e + 1;
  }
  if (v.size() != n)
    throw Error("--camera: " + what + " needs " + std::to_string(n) + " numbers, got " + std::to_string(v.size()));
  return v;
}

/// Refuses a window / render of more than kMaxRenderPixels.
void checkRenderPixels(const std::string& what, int64_t w, int64_t h) {
  if (w * h > kMaxRenderPixels) {
    char mpx[32];
    std::snprintf(mpx, sizeof mpx, "%.1f", double(w * h) / 1e6);
    throw Error(what + " is " + std::to_string(w) + "x" + std::to_string(h) + " = " + mpx + " Mpx, more than the limit of " +
                std::to_string(kMaxRenderPixels / 1000000) + " Mpx");
  }
}

}  // namespace

CameraPose parseCamera(const std::string& spec_in, int* win_w, int* win_h) {
  std::string spec = spec_in;
  if (spec.size() > 4 && spec.compare(spec.size() - 4, 4, ".cam") == 0) {
    const std::string text = io::readTextFile(spec_in);
    spec = text.substr(0, text.find('\n'));
    while (!spec.empty() && (spec.back() == '\r' || spec.back() == ' ')) spec.pop_back();
  }
  CameraPose cam;
  auto check = [&] {
    const Eigen::Vector3f eye(cam.eye[0], cam.eye[1], cam.eye[2]), at(cam.at[0], cam.at[1], cam.at[2]),
        up(cam.up[0], cam.up[1], cam.up[2]);
    if ((eye - at).norm() <= 0) throw Error("--camera: the eye and the look-at point coincide");
    if (up.norm() <= 0 || up.cross(at - eye).norm() <= 1e-6f * up.norm() * (at - eye).norm())
      throw Error("--camera: the up vector is zero or parallel to the view direction");
  };
  if (spec.find('/') == std::string::npos) {
    const auto v = numbers(spec, 9, "eye_x,eye_y,eye_z,at_x,at_y,at_z,up_x,up_y,up_z");
    cam.eye = {{float(v[0]), float(v[1]), float(v[2])}};
    cam.at = {{float(v[3]), float(v[4]), float(v[5])}};
    cam.up = {{float(v[6]), float(v[7]), float(v[8])}};
    check();
    return cam;
  }
  const std::vector<std::string> parts = splitOn(spec, '/');
  if (parts.size() < 4 || parts.size() > 7)
    throw Error("--camera: PCL syntax is near,far/focal/pos/up[/fovy[/w,h[/x,y]]], got " +
                std::to_string(parts.size()) + " '/'-separated parts");
  const auto clip = numbers(parts[0], 2, "near,far");
  const auto focal = numbers(parts[1], 3, "focal point");
  const auto pos = numbers(parts[2], 3, "position");
  const auto up = numbers(parts[3], 3, "view up");
  if (!(clip[0] > 0 && clip[1] > clip[0])) throw Error("--camera: clipping range needs 0 < near < far");
  cam.clip_near = clip[0];
  cam.clip_far = clip[1];
  cam.at = {{float(focal[0]), float(focal[1]), float(focal[2])}};
  cam.eye = {{float(pos[0]), float(pos[1]), float(pos[2])}};
  cam.up = {{float(up[0]), float(up[1]), float(up[2])}};
  if (parts.size() >= 5) {
    const double fovy = numbers(parts[4], 1, "fovy (radians)")[0];
    if (!(fovy > 0 && fovy < M_PI)) throw Error("--camera: fovy must be in (0, pi) radians");
    cam.fovy_deg = fovy * 180.0 / M_PI;
  }
  if (parts.size() >= 6) {
    const auto wh = numbers(parts[5], 2, "window size");
    if (!(wh[0] >= 16 && wh[0] <= 16384 && wh[1] >= 16 && wh[1] <= 16384))
      throw Error("--camera: window size must be 16..16384 pixels");
    checkRenderPixels("--camera: window size", int64_t(wh[0]), int64_t(wh[1]));
    if (win_w) *win_w = int(wh[0]);
    if (win_h) *win_h = int(wh[1]);
  }
  if (parts.size() == 7) numbers(parts[6], 2, "window position");  // checked, unused
  check();
  return cam;
}

void parseSize(const std::string& s, int& w, int& h) {
  const size_t x = s.find('x');
  int64_t a = 0, b = 0;
  if (x == std::string::npos || !parseInt64(std::string_view(s).substr(0, x), a, 16, 16384) ||
      !parseInt64(std::string_view(s).substr(x + 1), b, 16, 16384))
    throw Error("--size must be WxH with 16 <= W, H <= 16384, got '" + s + "'");
  checkRenderPixels("--size " + s, a, b);
  w = int(a);
  h = int(b);
}

std::string keyHelp() {
  return "terramap view keys:\n"
         "  1 / 2 / 3 / 4   colour by label / class / height / intensity\n"
         "  t               TIN (meshes) on / off\n"
         "  w               meshes as wireframe / surface\n"
         "  p               trajectories and frustums on / off\n"
         "  l               legend on / off\n"
         "  + / -           point size up / down\n"
         "  h               this help\n"
         "  r               reset the camera (the starting view)\n"
         "  c               print the camera as --camera (both syntaxes)\n"
         "  j               save a PNG snapshot\n"
         "  g / u / o       scale grid / lookup table / parallel projection (PCL)\n"
         "  q / e           quit\n"
         "  mouse           left rotate, middle (shift+left) pan, wheel / right zoom\n";
}

}  // namespace terramap::viewer
