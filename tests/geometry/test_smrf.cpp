// Simple Morphological Filter raster stage (Pingel et al. 2013): openings, objects, slopes,
// empty cells, the padded border.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "terramap/core/error.hpp"
#include "terramap/geometry/smrf.hpp"

using namespace terramap;

namespace {

constexpr int kN = 60;  // rasters of 60 x 60 one-metre cells

// z = f(x, y) at the cell centres of a kN x kN raster of 1 m cells.
template <class F>
std::vector<float> raster(F f, int n = kN) {
  std::vector<float> z;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) z.push_back(float(f(float(x) + 0.5f, float(y) + 0.5f)));
  return z;
}

size_t at(int x, int y) { return size_t(x + y * kN); }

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
  const auto z = raster([](float x, float y) { return (x > 20 && x < 32 && y > 20 && y < 32) ? 8.0 : 0.0; });
  std::vector<uint8_t> g;
  SmrfParams p;  // Pingel's single setting: 18 m window, slope 0.15
  const SmrfResult r = smrfRaster(z, kN, kN, p, g);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.nx, kN);
  EXPECT_EQ(r.ny, kN);
  for (size_t c = 0; c < z.size(); ++c) EXPECT_EQ(g[c], z[c] > 1 ? 0 : 1) << c;
  EXPECT_EQ(r.objects, 144u);
  EXPECT_EQ(r.ground, 3600u - 144u);
}

TEST(Smrf, WindowSmallerThanTheBuildingKeepsItsRoof) {
  // An opening removes only what its disk does not fit in: with a 3 m window the 12 m roof
  // survives every opening and stays "ground" (why airborne scans need a large window).
  const auto z = raster([](float x, float y) { return (x > 20 && x < 32 && y > 20 && y < 32) ? 8.0 : 0.0; });
  std::vector<uint8_t> g;
  SmrfParams p;
  p.window = 3;
  const SmrfResult r = smrfRaster(z, kN, kN, p, g);
  EXPECT_LT(r.objects, 30u);   // only the roof's corners, where a disk cannot fit
  EXPECT_EQ(g[at(26, 26)], 1);  // roof centre
  EXPECT_EQ(g[at(26, 20)], 1);  // middle of a roof edge
  p.window = 7;                 // a 15 m disk covers the roof: all of it is object
  EXPECT_EQ(smrfRaster(z, kN, kN, p, g).objects, 144u);
}

TEST(Smrf, HillTopIsCutOnlyUnderASmallSlopeThreshold) {
  // An opening leaves a plane as it is but cuts into a convex hill top. A cone of slope 0.1 is
  // all ground under the slope threshold 0.15; under 0.02 its top is an object.
  const auto z = raster([](float x, float y) { return 10.0 - 0.1 * std::hypot(x - 30.0, y - 30.0); });
  std::vector<uint8_t> g;
  SmrfParams p;
  smrfRaster(z, kN, kN, p, g);
  EXPECT_EQ(countGround(g), z.size());
  p.slope = 0.02;
  smrfRaster(z, kN, kN, p, g);
  EXPECT_LT(countGround(g), z.size());
  EXPECT_EQ(g[at(30, 30)], 0);  // the top
  EXPECT_EQ(g[at(0, 0)], 1);    // a foot corner
  // A tilted plane is ground even under the small threshold, up to its upper edge (the padded
  // border props the openings up there).
  const auto plane = raster([](float x, float) { return 0.1 * x; });
  smrfRaster(plane, kN, kN, p, g);
  EXPECT_EQ(countGround(g), plane.size());
}

TEST(Smrf, PitDoesNotTurnItsNeighboursIntoObjects) {
  // A 20 m deep single-cell pit left in the surface: openings only lower it further, so the flat
  // ground around it stays ground (the pipeline leaves low outliers out before the filter).
  auto z = raster([](float, float) { return 0.0; });
  z[at(30, 30)] = -20.f;
  std::vector<uint8_t> g;
  smrfRaster(z, kN, kN, SmrfParams{}, g);
  EXPECT_EQ(countGround(g), z.size());
}

TEST(Smrf, EmptyCellsAreInpaintedNotGround) {
  // A 10 m gap (water, no returns) in flat ground: its cells are not ground, the ground around
  // it stays ground; an all-empty raster fails.
  auto z = raster([](float, float) { return 2.0; });
  size_t empty = 0;
  for (int y = 0; y < kN; ++y)
    for (int x = 25; x < 35; ++x, ++empty) z[at(x, y)] = NAN;
  std::vector<uint8_t> g;
  const SmrfResult r = smrfRaster(z, kN, kN, SmrfParams{}, g);
  EXPECT_EQ(r.occupied, z.size() - empty);
  EXPECT_EQ(countGround(g), z.size() - empty);
  for (int y = 0; y < kN; ++y) EXPECT_EQ(g[at(30, y)], 0);
  const std::vector<float> none(16, NAN);
  EXPECT_EQ(smrfRaster(none, 4, 4, SmrfParams{}, g).status, Status::kFailed);
}

TEST(Smrf, ParamsAndSizesValidated) {
  std::vector<uint8_t> g;
  EXPECT_THROW(smrfRaster(std::vector<float>(10, 0.f), 4, 4, SmrfParams{}, g), Error);
  SmrfParams bad;
  bad.slope = 0;
  EXPECT_THROW(bad.validate(), Error);
  bad = SmrfParams{};
  bad.window = 0.5;  // below the cell
  EXPECT_THROW(bad.validate(), Error);
  bad = SmrfParams{};
  bad.cell = 0;
  EXPECT_THROW(bad.validate(), Error);
}
