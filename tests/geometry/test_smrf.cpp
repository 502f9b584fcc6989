// Simple Morphological Filter raster stage (Pingel et al. 2013): openings, objects, slopes,
// low outliers, empty cells.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "terramap/core/error.hpp"
#include "terramap/geometry/smrf.hpp"

using namespace terramap;

namespace {

// One point per 1 m cell of a 60 x 60 m square, z = f(x, y); cell centres.
template <class F>
std::vector<Point> raster(F f, int n = 60) {
  std::vector<Point> pts;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const float px = float(x) + 0.5f, py = float(y) + 0.5f;
      pts.push_back({px, py, float(f(px, py)), 0.f});
    }
  return pts;
}

size_t countGround(const std::vector<uint8_t>& g) {
  size_t n = 0;
  for (uint8_t v : g) n += v;
  return n;
}

}  // namespace

TEST(Smrf, MorphDiskMatchesBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-5.f, 5.f);
  const int nx = 23, ny = 17;
  std::vector<float> in(size_t(nx * ny));
  for (float& v : in) v = u(rng);
  for (int r : {0, 1, 2, 5, 9}) {
    for (bool dilate : {false, true}) {
      std::vector<float> out;
      morphDisk(in, nx, ny, r, dilate, out);
      for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
          float e = dilate ? -INFINITY : INFINITY;
          for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx) {
              if (dx * dx + dy * dy > r * r) continue;
              const int xx = x + dx, yy = y + dy;
              if (xx < 0 || yy < 0 || xx >= nx || yy >= ny) continue;
              const float v = in[size_t(xx + yy * nx)];
              e = dilate ? std::max(e, v) : std::min(e, v);
            }
          ASSERT_EQ(out[size_t(x + y * nx)], e) << "r " << r << " dilate " << dilate << " at " << x << "," << y;
        }
    }
  }
}

TEST(Smrf, BuildingIsObjectFlatGroundIsGround) {
  // A 12 x 12 m, 8 m high building on flat ground: every roof cell is an object, the rest ground.
  auto pts = raster([](float x, float y) { return (x > 20 && x < 32 && y > 20 && y < 32) ? 8.0 : 0.0; });
  std::vector<uint8_t> g;
  SmrfParams p;  // Pingel's single setting: 18 m window, slope 0.15
  const SmrfResult r = smrfGround(pts, p, g);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.nx, 60);
  EXPECT_EQ(r.ny, 60);
  for (size_t k = 0; k < pts.size(); ++k) {
    const bool roof = pts[k].z > 1;
    EXPECT_EQ(g[k], roof ? 0 : 1) << pts[k].x << "," << pts[k].y;
  }
  EXPECT_EQ(r.objects, 144u);
  EXPECT_EQ(r.ground, 3600u - 144u);
}

TEST(Smrf, WindowSmallerThanTheBuildingKeepsItsRoof) {
  // An opening removes only what its disk does not fit in: with a 3 m window the 12 m roof
  // survives every opening and stays "ground" (why airborne scans need a large window).
  auto pts = raster([](float x, float y) { return (x > 20 && x < 32 && y > 20 && y < 32) ? 8.0 : 0.0; });
  std::vector<uint8_t> g;
  SmrfParams p;
  p.window = 3;
  const SmrfResult r = smrfGround(pts, p, g);
  EXPECT_LT(r.objects, 30u);              // only the roof's corners, where a disk cannot fit
  EXPECT_EQ(g[size_t(26 + 26 * 60)], 1);  // roof centre
  EXPECT_EQ(g[size_t(26 + 20 * 60)], 1);  // middle of a roof edge
  p.window = 7;                             // a 15 m disk covers the roof: all of it is object
  EXPECT_EQ(smrfGround(pts, p, g).objects, 144u);
}

TEST(Smrf, HillTopIsCutOnlyUnderASmallSlopeThreshold) {
  // An opening leaves a plane as it is but cuts into a convex hill top. A cone of slope 0.1 is
  // all ground under the slope threshold 0.15; under 0.02 its top is an object.
  auto pts = raster([](float x, float y) { return 10.0 - 0.1 * std::hypot(x - 30.0, y - 30.0); });
  std::vector<uint8_t> g;
  SmrfParams p;
  smrfGround(pts, p, g);
  EXPECT_EQ(countGround(g), pts.size());
  p.slope = 0.02;
  smrfGround(pts, p, g);
  EXPECT_LT(countGround(g), pts.size());
  EXPECT_EQ(g[size_t(30 + 30 * 60)], 0);  // the top
  EXPECT_EQ(g[0], 1);                     // a foot corner
  // A tilted plane is ground even under the small threshold, up to its upper edge (the padded
  // border props the openings up there).
  auto plane = raster([](float x, float) { return 0.1 * x; });
  smrfGround(plane, p, g);
  EXPECT_EQ(countGround(g), plane.size());
}

TEST(Smrf, LowOutlierIsNotGroundAndDoesNotPullItsNeighbours) {
  auto pts = raster([](float, float) { return 0.0; });
  pts[size_t(30 + 30 * 60)].z = -20.f;
  std::vector<uint8_t> g;
  SmrfParams p;
  p.low_radius = 3;
  const SmrfResult r = smrfGround(pts, p, g);
  EXPECT_EQ(r.low_outliers, 1u);
  EXPECT_EQ(g[size_t(30 + 30 * 60)], 0);
  EXPECT_EQ(countGround(g), pts.size() - 1);
  // Without the low-outlier check the pit is kept and flat ground next to it is still ground.
  p.low_radius = 0;
  smrfGround(pts, p, g);
  EXPECT_EQ(countGround(g), pts.size());
}

TEST(Smrf, EmptyCellsAreInpaintedNotGround) {
  // A 10 m gap (water, no returns) in flat ground: the gap holds no point and no output; the
  // ground around it stays ground.
  auto all = raster([](float, float) { return 2.0; });
  std::vector<Point> pts;
  for (const Point& q : all)
    if (!(q.x > 25 && q.x < 35)) pts.push_back(q);
  std::vector<uint8_t> g;
  SmrfParams p;
  const SmrfResult r = smrfGround(pts, p, g);
  EXPECT_EQ(r.occupied, pts.size());
  EXPECT_EQ(countGround(g), pts.size());
}

TEST(Smrf, InvalidPointsIgnoredAndParamsValidated) {
  auto pts = raster([](float, float) { return 1.0; }, 10);
  pts.push_back({NAN, 0.f, 0.f, 0.f});
  std::vector<uint8_t> g;
  SmrfParams p;
  p.window = 5;
  smrfGround(pts, p, g);
  EXPECT_EQ(g.back(), 0);
  EXPECT_EQ(countGround(g), pts.size() - 1);
  std::vector<Point> none{{NAN, NAN, NAN, 0.f}};
  EXPECT_EQ(smrfGround(none, p, g).status, Status::kFailed);
  SmrfParams bad;
  bad.slope = 0;
  EXPECT_THROW(bad.validate(), Error);
  bad = SmrfParams{};
  bad.window = 0.5;  // below the cell
  EXPECT_THROW(bad.validate(), Error);
  bad = SmrfParams{};
  bad.low_depth = 0;
  EXPECT_THROW(bad.validate(), Error);
}
