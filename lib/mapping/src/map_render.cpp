// A picture of the semantic map: z-buffered splats from an oblique perspective (map_render.hpp).
#include "terramap/mapping/map_render.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"

namespace terramap {

namespace {
constexpr double kPi = 3.14159265358979323846;

bool isGroundClass(uint8_t l) {
  return l == kMapRoad || l == kMapSidewalk || l == kMapGround || l == kMapBackground;
}

/// The q-quantile of v (v is reordered).
double quantile(std::vector<double>& v, double q) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, size_t(std::floor(q * double(v.size() - 1) + 0.5)));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}
}  // namespace

const Settings<MapRenderParams>& MapRenderParams::settings() {
  using P = MapRenderParams;
  using setting::number;
  static const Settings<P> t = {
      number<P>("width", [](auto& p) -> auto& { return p.width; }, "px", range::closed(16, 16384),
                "image width"),
      number<P>("height", [](auto& p) -> auto& { return p.height; }, "px", range::closed(16, 16384),
                "image height"),
      setting::boolean<P>("true_color", [](auto& p) -> auto& { return p.true_color; }, "the mean colours, else the class colours"),
      setting::custom<P>({"up", SettingType::kReals, "", range::any(), {}, 3, "the world's up direction (non-zero)"},
                         [](const P& p) -> SettingValue { return std::vector<double>{p.up.x(), p.up.y(), p.up.z()}; },
                         [](P& p, const SettingValue& v) {
                           const auto& u = std::get<std::vector<double>>(v);
                           require(u.size() == 3, "'up' needs 3 values");
                           p.up = Eigen::Vector3d(u[0], u[1], u[2]);
                         }),
      setting::boolean<P>("auto_up", [](auto& p) -> auto& { return p.auto_up; }, "the ground-labelled points' normal replaces up when there are 100 of them"),
      number<P>("elevation_deg", [](auto& p) -> auto& { return p.elevation_deg; }, "degrees", range::closed(5, 90),
                "view direction below the horizon (90 = straight down)"),
      number<P>("azimuth_deg", [](auto& p) -> auto& { return p.azimuth_deg; }, "degrees", range::closed(-360, 360),
                "view azimuth about up (0 looks along the world's +z)"),
      number<P>("distance_factor", [](auto& p) -> auto& { return p.distance_factor; }, "", range::closed(1.2, 100),
                "viewer distance / map radius (larger is flatter)"),
      number<P>("margin", [](auto& p) -> auto& { return p.margin; }, "", range::closed(0, 0.4),
                "free border, share of the image size"),
      number<P>("clip_share", [](auto& p) -> auto& { return p.clip_share; }, "", range::closed(0, 0.2),
                "fit the view to the [clip, 1 - clip] quantiles of the points"),
      number<P>("point_size_m", [](auto& p) -> auto& { return p.point_size_m; }, "m", range::above(0),
                "splat edge in the world (the voxel size)"),
      number<P>("min_splat_px", [](auto& p) -> auto& { return p.min_splat_px; }, "px", range::closed(1, 64),
                "splat edge at least"),
      number<P>("max_splat_px", [](auto& p) -> auto& { return p.max_splat_px; }, "px", range::closed(1, 64),
                "splat edge at most (at least min_splat_px)"),
      number<P>("depth_shading", [](auto& p) -> auto& { return p.depth_shading; }, "", range::closed(0, 1),
                "darkening of the farthest points"),
      number<P>("edge_shading", [](auto& p) -> auto& { return p.edge_shading; }, "", range::closed(0, 10),
                "eye-dome lighting strength (0 = off)"),
      setting::integers<P>(setting::info("background_bgr", SettingType::kReals, "", range::closed(0, 255), "background colour (B, G, R)", ""),
                           [](auto& p) -> auto& { return p.background_bgr; }),
      setting::integers<P>(setting::info("path_bgr", SettingType::kReals, "", range::closed(0, 255), "camera path colour (B, G, R)", ""),
                           [](auto& p) -> auto& { return p.path_bgr; }),
      number<P>("path_thickness_px", [](auto& p) -> auto& { return p.path_thickness_px; }, "px", range::closed(0, 20),
                "camera path thickness (0 = no path)"),
      setting::boolean<P>("legend", [](auto& p) -> auto& { return p.legend; }, "class names, colours and point counts (class colours only)"),
  };
  return t;
}

void MapRenderParams::validate() const {
  checkSettings(settings(), *this, "map render");
  // What one setting's range cannot say.
  require(up.norm() > 1e-9, "map render: up must be a non-zero vector");
  require(min_splat_px <= max_splat_px, "map render: need min_splat_px <= max_splat_px");
}

cv::Mat renderMap(const std::vector<MapPoint>& points, const std::vector<Eigen::Vector3d>& path,
                  const MapRenderParams& p) {
  p.validate();
  const cv::Scalar bg(p.background_bgr[0], p.background_bgr[1], p.background_bgr[2]);
  cv::Mat img(p.height, p.width, CV_8UC3, bg);
  std::vector<size_t> use;
  use.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i)
    if (std::isfinite(points[i].x) && std::isfinite(points[i].y) && std::isfinite(points[i].z)) use.push_back(i);
  if (use.empty()) {
    cv::putText(img, "empty map", cv::Point(p.width / 2 - 80, p.height / 2), cv::FONT_HERSHEY_SIMPLEX, 1.0,
                cv::Scalar(200, 200, 200), 2, cv::LINE_AA);
    return img;
  }
  auto P = [&](size_t i) { return Eigen::Vector3d(points[i].x, points[i].y, points[i].z); };

  // Up: the least-squares normal of the ground-labelled points, when there are enough.
  Eigen::Vector3d up = p.up.normalized();
  if (p.auto_up) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    size_t n = 0;
    for (size_t i : use)
      if (isGroundClass(points[i].label)) mean += P(i), ++n;
    if (n >= 100) {
      mean /= double(n);
      Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
      for (size_t i : use)
        if (isGroundClass(points[i].label)) C += (P(i) - mean) * (P(i) - mean).transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
      Eigen::Vector3d nrm = es.eigenvectors().col(0);
      if (nrm.allFinite() && es.eigenvalues()(1) > 1e-12) up = nrm.dot(up) < 0 ? Eigen::Vector3d(-nrm) : nrm;
    }
  }
  // Horizontal forward: world +z on the ground plane, turned by the azimuth about up.
  Eigen::Vector3d h = Eigen::Vector3d::UnitZ() - up.z() * up;
  if (h.norm() < 1e-6) h = Eigen::Vector3d::UnitX() - up.x() * up;
  h.normalize();
  const double az = p.azimuth_deg * kPi / 180.0, el = p.elevation_deg * kPi / 180.0;
  h = (std::cos(az) * h + std::sin(az) * up.cross(h)).normalized();
  const Eigen::Vector3d f = std::cos(el) * h - std::sin(el) * up;      // view z
  const Eigen::Vector3d yv = -(std::sin(el) * h + std::cos(el) * up);  // view y (image down)
  const Eigen::Vector3d xv = yv.cross(f);                              // view x (image right)
  Eigen::Matrix3d R;
  R.row(0) = xv.transpose();
  R.row(1) = yv.transpose();
  R.row(2) = f.transpose();

  // Centre and radius from quantiles (a few stray points do not shrink the picture).
  std::vector<double> a(use.size());
  Eigen::Vector3d c;
  for (int k = 0; k < 3; ++k) {
    for (size_t i = 0; i < use.size(); ++i) a[i] = P(use[i])[k];
    c[k] = 0.5 * (quantile(a, p.clip_share) + quantile(a, 1 - p.clip_share));
  }
  for (size_t i = 0; i < use.size(); ++i) a[i] = (P(use[i]) - c).norm();
  const double radius = std::max(quantile(a, 1 - p.clip_share), 1e-3);
  const Eigen::Vector3d eye = c - p.distance_factor * radius * f;
  const double znear = 0.05 * p.distance_factor * radius;

  // Fit the normalised projections into the image.
  std::vector<double> xs, ys;
  xs.reserve(use.size());
  ys.reserve(use.size());
  for (size_t i : use) {
    const Eigen::Vector3d q = R * (P(i) - eye);
    if (q.z() < znear) continue;
    xs.push_back(q.x() / q.z());
    ys.push_back(q.y() / q.z());
  }
  if (xs.empty()) return img;
  double x0 = quantile(xs, p.clip_share), x1 = quantile(xs, 1 - p.clip_share);
  double y0 = quantile(ys, p.clip_share), y1 = quantile(ys, 1 - p.clip_share);
  for (const Eigen::Vector3d& w : path) {  // the whole camera path stays in the picture
    const Eigen::Vector3d q = R * (w - eye);
    if (!w.allFinite() || q.z() < znear) continue;
    x0 = std::min(x0, q.x() / q.z()), x1 = std::max(x1, q.x() / q.z());
    y0 = std::min(y0, q.y() / q.z()), y1 = std::max(y1, q.y() / q.z());
  }
  const double fw = p.width * (1 - 2 * p.margin) / std::max(x1 - x0, 1e-9);
  const double fh = p.height * (1 - 2 * p.margin) / std::max(y1 - y0, 1e-9);
  const double fpx = std::min(fw, fh);
  const double cu = p.width / 2.0 - fpx * 0.5 * (x0 + x1), cv0 = p.height / 2.0 - fpx * 0.5 * (y0 + y1);

  // Depth range for the shading.
  std::vector<double> zs;
  zs.reserve(use.size());
  for (size_t i : use) zs.push_back((R * (P(i) - eye)).z());
  const double zlo = quantile(zs, 0.01), zhi = std::max(quantile(zs, 0.99), zlo + 1e-6);

  std::vector<float> zbuf(size_t(p.width) * p.height, std::numeric_limits<float>::infinity());
  size_t count[256] = {};
  for (size_t i : use) {
    const MapPoint& m = points[i];
    ++count[m.label];
    const Eigen::Vector3d q = R * (P(i) - eye);
    if (q.z() < znear) continue;
    const double u = fpx * q.x() / q.z() + cu, v = fpx * q.y() / q.z() + cv0;
    // 1.5 voxels: neighbouring splats overlap, no holes between them.
    const int s = std::clamp(int(std::ceil(1.5 * fpx * p.point_size_m / q.z())), p.min_splat_px, p.max_splat_px);
    const int u0 = int(std::floor(u - s / 2.0 + 0.5)), v0 = int(std::floor(v - s / 2.0 + 0.5));
    if (u0 + s <= 0 || v0 + s <= 0 || u0 >= p.width || v0 >= p.height) continue;
    std::array<uint8_t, 3> bgr = p.true_color ? std::array<uint8_t, 3>{m.b, m.g, m.r} : mapClassColorBgr(m.label);
    const double shade = 1.0 - p.depth_shading * std::clamp((q.z() - zlo) / (zhi - zlo), 0.0, 1.0);
    const cv::Vec3b col(uint8_t(bgr[0] * shade + 0.5), uint8_t(bgr[1] * shade + 0.5), uint8_t(bgr[2] * shade + 0.5));
    const float z = float(q.z());
    for (int y = std::max(v0, 0); y < std::min(v0 + s, p.height); ++y) {
      cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
      float* zr = zbuf.data() + size_t(y) * p.width;
      for (int x = std::max(u0, 0); x < std::min(u0 + s, p.width); ++x)
        if (z < zr[x]) {
          zr[x] = z;
          row[x] = col;
        }
    }
  }

  // Eye-dome lighting (Boucheny 2009): a pixel darkens by how much nearer its neighbours are
  // (log depth, 8 neighbours at 2 pixels, beyond 1.5 %): outlines of flat-coloured surfaces.
  if (p.edge_shading > 0) {
    std::vector<float> lz(zbuf.size());
    for (size_t i = 0; i < zbuf.size(); ++i) lz[i] = std::isfinite(zbuf[i]) ? std::log(zbuf[i]) : 0.f;
    const int du[8] = {2, -2, 0, 0, 1, -1, 1, -1}, dv[8] = {0, 0, 2, -2, 1, 1, -1, -1};
    for (int y = 0; y < p.height; ++y) {
      cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
      for (int x = 0; x < p.width; ++x) {
        const size_t i = size_t(y) * p.width + x;
        if (!std::isfinite(zbuf[i])) continue;
        float resp = 0;
        for (int k = 0; k < 8; ++k) {
          const int xx = x + du[k], yy = y + dv[k];
          if (xx < 0 || yy < 0 || xx >= p.width || yy >= p.height) continue;
          const size_t j = size_t(yy) * p.width + xx;
          // Steps below 1.5 % are the splats' own terracing, not the scene's.
          resp += std::isfinite(zbuf[j]) ? std::max(0.f, lz[i] - lz[j] - 0.015f) : 0.f;
        }
        const float shade = std::exp(-12.f * float(p.edge_shading) * resp);
        for (int c = 0; c < 3; ++c) row[x][c] = uint8_t(row[x][c] * shade + 0.5f);
      }
    }
  }

  if (p.path_thickness_px > 0 && path.size() >= 2) {
    std::vector<cv::Point> pts;
    for (const Eigen::Vector3d& w : path) {
      if (!w.allFinite()) continue;
      const Eigen::Vector3d q = R * (w - eye);
      if (q.z() < znear) continue;
      pts.emplace_back(int(std::lround((fpx * q.x() / q.z() + cu) * 16)), int(std::lround((fpx * q.y() / q.z() + cv0) * 16)));
    }
    if (pts.size() >= 2)
      cv::polylines(img, pts, false, cv::Scalar(p.path_bgr[0], p.path_bgr[1], p.path_bgr[2]), p.path_thickness_px,
                    cv::LINE_AA, 4);
  }

  if (p.legend && !p.true_color) {
    const double scale = std::clamp(p.height / 1200.0, 0.4, 2.0);
    const int line = int(34 * scale), box = int(20 * scale);
    int y = int(16 * scale);
    for (uint8_t cls : {uint8_t(kMapRoad), uint8_t(kMapSidewalk), uint8_t(kMapObstacle), uint8_t(kMapGround),
                        uint8_t(kMapBackground), uint8_t(kMapUnknown)}) {
      if (count[cls] == 0) continue;
      const auto bgr = mapClassColorBgr(cls);
      cv::rectangle(img, cv::Rect(int(16 * scale), y, box, box), cv::Scalar(bgr[0], bgr[1], bgr[2]), cv::FILLED);
      const std::string text = std::string(mapClassName(cls)) + "  " + std::to_string(count[cls]);
      cv::putText(img, text, cv::Point(int(16 * scale) + box + int(10 * scale), y + box - int(3 * scale)),
                  cv::FONT_HERSHEY_SIMPLEX, 0.8 * scale, cv::Scalar(235, 235, 235), std::max(1, int(std::lround(2 * scale))),
                  cv::LINE_AA);
      y += line;
    }
  }
  return img;
}

}  // namespace terramap
