// Tests of the street simulator's movers (issue 9 part 8): the ray-casting primitives of the
// figures, same seed same bytes, the truth boxes and visible pixel counts of the figures, human
// proportions and swinging legs, shadows of the figures on the ground, and an exact terrain truth.
#include "terramap/sim/street.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <vector>

#include "../../lib/sim/src/raycast.hpp"  // the simulators' internal ray-casting primitives

namespace terramap {
namespace {

TEST(RayCast, CapsuleEllipsoidAndBoxBound) {
  using Eigen::Vector3d;
  double t = 0;
  Vector3d n;
  const Vector3d a(0, 0, 0), b(0, 0, 2);
  // Side of the capsule, a cap, a ray along the axis off centre (meets the end sphere), a miss,
  // a hit beyond tmax.
  ASSERT_TRUE(sim::detail::rayCapsule(Vector3d(0, -5, 1), Vector3d(0, 1, 0), a, b, 0.5, 100, t, n));
  EXPECT_NEAR(t, 4.5, 1e-9);
  EXPECT_NEAR((n - Vector3d(0, -1, 0)).norm(), 0, 1e-9);
  ASSERT_TRUE(sim::detail::rayCapsule(Vector3d(0, 0, 5), Vector3d(0, 0, -1), a, b, 0.5, 100, t, n));
  EXPECT_NEAR(t, 2.5, 1e-9);
  EXPECT_NEAR((n - Vector3d(0, 0, 1)).norm(), 0, 1e-9);
  ASSERT_TRUE(sim::detail::rayCapsule(Vector3d(0.3, 0, 5), Vector3d(0, 0, -1), a, b, 0.5, 100, t, n));
  EXPECT_NEAR(t, 5 - 2 - 0.4, 1e-9);
  const Vector3d d = Vector3d(1, 1, -0.2).normalized();
  ASSERT_TRUE(sim::detail::rayCapsule(Vector3d(-5, -5, 1.5), d, a, b, 0.5, 100, t, n));
  EXPECT_NEAR((Vector3d(-5, -5, 1.5) + t * d).head<2>().norm(), 0.5, 1e-6);  // on the surface
  EXPECT_FALSE(sim::detail::rayCapsule(Vector3d(1, -5, 1), Vector3d(0, 1, 0), a, b, 0.5, 100, t, n));
  EXPECT_FALSE(sim::detail::rayCapsule(Vector3d(0, -5, 1), Vector3d(0, 1, 0), a, b, 0.5, 4.0, t, n));
  // Ellipsoid at (1, 2, 3), semi-axes (2, 1, 0.5), turned by 90 degrees: x' is world y.
  const Vector3d c(1, 2, 3), axes(2, 1, 0.5);
  ASSERT_TRUE(sim::detail::rayEllipsoid(Vector3d(1, -10, 3), Vector3d(0, 1, 0), c, 0.0, 1.0, axes, 100, t, n));
  EXPECT_NEAR(t, 10, 1e-9);
  EXPECT_NEAR((n - Vector3d(0, -1, 0)).norm(), 0, 1e-9);
  ASSERT_TRUE(sim::detail::rayEllipsoid(Vector3d(-10, 2, 3), Vector3d(1, 0, 0), c, 0.0, 1.0, axes, 100, t, n));
  EXPECT_NEAR(t, 10, 1e-9);
  ASSERT_TRUE(sim::detail::rayEllipsoid(Vector3d(1, 2, 10), Vector3d(0, 0, -1), c, 0.0, 1.0, axes, 100, t, n));
  EXPECT_NEAR(t, 6.5, 1e-9);
  EXPECT_FALSE(sim::detail::rayEllipsoid(Vector3d(-10, 4.5, 3), Vector3d(1, 0, 0), c, 0.0, 1.0, axes, 100, t, n));
  // The bound test accepts an origin inside the box and honours tmax.
  EXPECT_TRUE(sim::detail::segmentMeetsBox(Vector3d(0.5, 0.5, 0.5), Vector3d(1, 0, 0), Vector3d(0, 0, 0), Vector3d(1, 1, 1), 1e9));
  EXPECT_TRUE(sim::detail::segmentMeetsBox(Vector3d(-2, 0.5, 0.5), Vector3d(1, 0, 0), Vector3d(0, 0, 0), Vector3d(1, 1, 1), 2.5));
  EXPECT_FALSE(sim::detail::segmentMeetsBox(Vector3d(-2, 0.5, 0.5), Vector3d(1, 0, 0), Vector3d(0, 0, 0), Vector3d(1, 1, 1), 1.5));
  EXPECT_FALSE(sim::detail::segmentMeetsBox(Vector3d(-2, 1.5, 0.5), Vector3d(1, 0, 0), Vector3d(0, 0, 0), Vector3d(1, 1, 1), 1e9));
}

bool sameBytes(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  for (int r = 0; r < a.rows; ++r)
    if (std::memcmp(a.ptr(r), b.ptr(r), a.cols * a.elemSize()) != 0) return false;
  return true;
}

TEST(StreetSim, SameSeedSameBytesOtherSeedDiffers) {
  sim::StreetParams p;
  p.seed = 7;
  const sim::StreetSimulator a(p, 30), b(p, 30);
  p.seed = 8;
  const sim::StreetSimulator c(p, 30);
  for (int k : {0, 13, 29}) {
    const sim::StreetFrame fa = a.frame(k), fb = b.frame(k), fc = c.frame(k);
    EXPECT_TRUE(sameBytes(fa.image, fb.image)) << "frame " << k;
    EXPECT_TRUE(sameBytes(fa.ids, fb.ids)) << "frame " << k;
    ASSERT_EQ(fa.objects.size(), fb.objects.size());
    for (size_t i = 0; i < fa.objects.size(); ++i) {
      EXPECT_EQ(fa.objects[i].id, fb.objects[i].id);
      EXPECT_EQ(fa.objects[i].box, fb.objects[i].box);
      EXPECT_EQ(fa.objects[i].visible_pixels, fb.objects[i].visible_pixels);
    }
    cv::Mat diff;
    cv::absdiff(fa.image, fc.image, diff);
    EXPECT_GT(cv::countNonZero(diff.reshape(1) > 40), 1000) << "frame " << k;
  }
  EXPECT_TRUE(sameBytes(a.terrainTruth(), b.terrainTruth()));
}

struct Silhouette {
  int cls = 0, pixels = 0;
  cv::Rect box, rect;  // truth box; bounding rect of the object's pixels
};

std::map<int, Silhouette> silhouettes(const sim::StreetFrame& f) {
  std::map<int, Silhouette> s;
  std::map<int, std::vector<cv::Point>> pts;
  for (int v = 0; v < f.ids.rows; ++v)
    for (int u = 0; u < f.ids.cols; ++u)
      if (const int id = f.ids.at<int>(v, u)) pts[id].emplace_back(u, v);
  for (const sim::StreetObject& o : f.objects) {
    Silhouette& q = s[o.id];
    q.cls = o.cls;
    q.box = o.box;
    q.pixels = int(pts[o.id].size());
    if (pts[o.id].empty()) continue;
    cv::Point lo = pts[o.id][0], hi = lo;
    for (const cv::Point& x : pts[o.id]) {
      lo = cv::Point(std::min(lo.x, x.x), std::min(lo.y, x.y));
      hi = cv::Point(std::max(hi.x, x.x), std::max(hi.y, x.y));
    }
    q.rect = cv::Rect(lo, hi + cv::Point(1, 1));
  }
  EXPECT_EQ(s.size(), pts.size());  // every object seen is listed
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

TEST(StreetSim, TruthBoxesHoldTheFiguresAtHumanProportions) {
  sim::StreetParams p;
  p.seed = 3;
  p.vehicle_rate = 0.3;
  const sim::StreetSimulator s(p, 60);
  const cv::Rect image(0, 0, s.width(), s.height());
  std::vector<double> person_fill, person_aspect, vehicle_fill, vehicle_aspect;
  for (int k = 0; k < 60; k += 6) {
    const sim::StreetFrame f = s.frame(k);
    for (const auto& [id, q] : silhouettes(f)) {
      ASSERT_GT(q.pixels, 0) << "object " << id;
      const sim::StreetObject& o = *std::find_if(f.objects.begin(), f.objects.end(), [&](auto& x) { return x.id == id; });
      EXPECT_EQ(o.visible_pixels, q.pixels) << "frame " << k << " object " << id;
      EXPECT_EQ(q.rect & q.box, q.rect) << "frame " << k << " object " << id << ": pixels outside the box";
      EXPECT_EQ(q.box & image, q.box);
      // Unoccluded, uncut objects: the figure spans its box, with human / vehicle proportions.
      if (q.box.x <= 0 || q.box.y <= 0 || q.box.br().x >= image.width || q.box.br().y >= image.height) continue;
      if (q.rect.height < 20) continue;
      if (q.cls == 0 && q.pixels > 0.12 * q.box.area()) {
        person_fill.push_back(double(q.rect.height) / q.box.height);
        person_aspect.push_back(double(q.rect.height) / q.rect.width);
      } else if (q.cls == 1 && q.pixels > 0.3 * q.box.area()) {
        vehicle_fill.push_back(double(q.rect.width) / q.box.width);
        vehicle_aspect.push_back(double(q.rect.width) / q.rect.height);
      }
    }
  }
  ASSERT_GE(person_fill.size(), 20u);
  EXPECT_GE(median(person_fill), 0.75);  // the 3D box is tight around the figure (its depth adds)
  EXPECT_GE(median(person_aspect), 2.0);  // upright: much taller than wide
  EXPECT_LE(median(person_aspect), 5.0);  // not a stick: shoulders, swinging limbs
  ASSERT_GE(vehicle_fill.size(), 2u);
  EXPECT_GE(median(vehicle_fill), 0.75);
  EXPECT_GE(median(vehicle_aspect), 1.2);
}

TEST(StreetSim, LegsSwingWithTheGait) {
  sim::StreetParams p;
  p.seed = 5;
  const sim::StreetSimulator s(p, 20);
  // Width of the lower quarter of each near person's silhouette over two seconds.
  std::map<int, std::vector<int>> widths;
  for (int k = 0; k < 20; ++k) {
    const sim::StreetFrame f = s.frame(k);
    for (const auto& [id, q] : silhouettes(f)) {
      if (q.cls != 0 || q.rect.height < 35 || q.pixels < 0.12 * q.box.area()) continue;
      const int v0 = q.rect.y + q.rect.height * 3 / 4;
      int u0 = q.rect.br().x, u1 = q.rect.x;
      for (int v = v0; v < q.rect.br().y; ++v)
        for (int u = q.rect.x; u < q.rect.br().x; ++u)
          if (f.ids.at<int>(v, u) == id) {
            u0 = std::min(u0, u);
            u1 = std::max(u1, u);
          }
      widths[id].push_back(u1 - u0 + 1);
    }
  }
  int checked = 0;
  for (const auto& [id, w] : widths) {
    if (w.size() < 12) continue;
    const auto [lo, hi] = std::minmax_element(w.begin(), w.end());
    EXPECT_GE(*hi, *lo + 4) << "person " << id << ": legs do not swing";
    ++checked;
  }
  EXPECT_GE(checked, 1);
}

TEST(StreetSim, FiguresCastShadowsAndTheTerrainTruthIsExact) {
  sim::StreetParams p;
  p.seed = 9;
  p.noise = 0;
  p.people_rate = 1.5;
  const sim::StreetSimulator busy(p, 10);
  p.people_rate = 0;
  p.vehicle_rate = 0;
  const sim::StreetSimulator empty(p, 10);  // the same trees and wall, nobody in the street
  EXPECT_TRUE(sameBytes(busy.terrainTruth(), empty.terrainTruth()));
  const cv::Mat terrain = busy.terrainTruth();
  const sim::StreetFrame f = busy.frame(9), g = empty.frame(9);
  EXPECT_TRUE(g.objects.empty());
  EXPECT_EQ(cv::countNonZero(g.ids), 0);
  int shadowed = 0, brighter = 0;
  for (int v = 0; v < terrain.rows; ++v)
    for (int u = 0; u < terrain.cols; ++u) {
      if (f.ids.at<int>(v, u) != 0) continue;
      const cv::Vec3b a = f.image.at<cv::Vec3b>(v, u), b = g.image.at<cv::Vec3b>(v, u);
      const int sa = a[0] + a[1] + a[2], sb = b[0] + b[1] + b[2];
      brighter += sa > sb;
      shadowed += terrain.at<uint8_t>(v, u) == 1 && sa < 0.6 * sb;
    }
  EXPECT_EQ(brighter, 0);  // objects only darken the static scene
  EXPECT_GT(shadowed, 300);  // the figures' shadows on the sidewalks
}

}  // namespace
}  // namespace terramap
