// Tests of computeGroundFeatures (Zhou et al. 2012 eq. 6-12, f7 pyramid, f8 ray tracing) on
// hand-computed toy clouds, feature switching, and the PCL-style GroundFeatureEstimation.
#include "terramap/geometry/ground_features.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <pcl/conversions.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/features/ground_feature_estimation.hpp"
#include "terramap/geometry/column_grid.hpp"

namespace terramap {
namespace {

enum F { f1 = 0, f2, f3, f4, f5, f6, f7, f8 };

struct Computed {
  Scan scan;
  ColumnGrid grid;
  GroundFeatureMatrix m;
  /// Feature row of the column holding point `k` (which must be that column's minimum).
  std::vector<float> rowOfPoint(int32_t k) const {
    const auto& mins = grid.minima();
    for (size_t r = 0; r < mins.size(); ++r)
      if (mins[r] == k) return std::vector<float>(m.row(r), m.row(r) + m.dims);
    ADD_FAILURE() << "point " << k << " is not a column minimum";
    return std::vector<float>(size_t(m.dims), std::numeric_limits<float>::quiet_NaN());
  }
};

Computed compute(const std::vector<Point>& pts, const GroundFeatureParams& fp, double cell = 0.5) {
  Computed c;
  c.scan.points = pts;
  ColumnGridParams gp;
  gp.cell_size = cell;
  c.grid.build(c.scan, gp);
  computeGroundFeatures(c.scan, c.grid, fp, c.m);
  EXPECT_EQ(c.m.dims, fp.numEnabled());
  EXPECT_EQ(c.m.rows(), c.grid.numColumns());
  return c;
}

/// One point at the centre of each column of a 3x3 grid of 0.5 m columns (x, y in
/// {0.25, 0.75, 1.25}); index = i + 3 j; z from zf(i, j).
template <typename Z>
std::vector<Point> grid3x3(Z zf) {
  std::vector<Point> v;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) v.push_back({0.25f + 0.5f * i, 0.25f + 0.5f * j, zf(i, j), 0.f});
  return v;
}

GroundFeatureParams highSensor() {
  GroundFeatureParams p;
  p.voxel_size = 0.5;
  p.sensor_origin = Eigen::Vector3f(0.75f, 0.75f, 10.f);  // rays come steeply from far above
  return p;
}

/// Reference f5 / f6: PCA of the points with Eigen's iterative solver.
void pcaReference(const std::vector<Eigen::Vector3d>& pts, double& f5, double& f6) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= double(pts.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) C += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  f5 = std::abs(es.eigenvectors().col(0).z());
  // Mean squared orthogonal residual to the best plane (eq. 12), computed explicitly.
  const Eigen::Vector3d n = es.eigenvectors().col(0);
  double rss = 0;
  for (const auto& p : pts) rss += std::pow((p - mean).dot(n), 2);
  f6 = rss / double(pts.size());
}

// ---- f1..f6 on exact fixtures -------------------------------------------------------------

TEST(GroundFeatures, PlanarThreeByThreeExact) {
  // z = 0.5 x: columns i = 0, 1, 2 have z 0.125, 0.375, 0.625 (exact in float).
  const auto pts = grid3x3([](int i, int) { return 0.125f + 0.25f * i; });
  const Computed c = compute(pts, highSensor());
  ASSERT_EQ(c.grid.numColumns(), 9u);
  const float n_z = float(2.0 / std::sqrt(5.0));  // |n_z| of z = 0.5x: n ~ (-0.5, 0, 1)

  // Centre column (1,1), point 4 (0.75, 0.75, 0.375):
  //  f1 = 8 occupied neighbours; f2 = min(0.125, ...) - 0.375 = -0.25; f3 = 0.375;
  //  f4 = (3*0.125 + 3*0.375 + 3*0.625) / 9 = 0.375; f5 = 2/sqrt(5); f6 = 0 (coplanar);
  //  f7: its voxel z index is floor(0.375/0.5) = 0 and no minimum has a lower one -> 0;
  //  f8: every ray comes from z = 10 and stays far above every voxel -> 0.
  {
    const auto r = c.rowOfPoint(4);
    EXPECT_EQ(r[f1], 8.f);
    EXPECT_FLOAT_EQ(r[f2], -0.25f);
    EXPECT_FLOAT_EQ(r[f3], 0.375f);
    EXPECT_FLOAT_EQ(r[f4], 0.375f);
    EXPECT_NEAR(r[f5], n_z, 1e-6);
    EXPECT_NEAR(r[f6], 0.f, 1e-7);
    EXPECT_EQ(r[f7], 0.f);
    EXPECT_EQ(r[f8], 0.f);
  }
  // Corner column (0,0), point 0 (0.25, 0.25, 0.125): neighbours (1,0) .375, (0,1) .125,
  // (1,1) .375 -> f1 = 3, f2 = 0.125 - 0.125 = 0, f4 = (0.125*2 + 0.375*2)/4 = 0.25.
  {
    const auto r = c.rowOfPoint(0);
    EXPECT_EQ(r[f1], 3.f);
    EXPECT_FLOAT_EQ(r[f2], 0.f);
    EXPECT_FLOAT_EQ(r[f3], 0.125f);
    EXPECT_FLOAT_EQ(r[f4], 0.25f);
    EXPECT_NEAR(r[f5], n_z, 1e-6);
    EXPECT_NEAR(r[f6], 0.f, 1e-7);
    EXPECT_EQ(r[f7], 0.f);
    EXPECT_EQ(r[f8], 0.f);
  }
  // Edge column (2,1), point 5 (1.25, 0.75, 0.625): neighbours (1,0) (1,1) (1,2) at .375 and
  // (2,0) (2,2) at .625 -> f1 = 5, f2 = -0.25, f4 = (3*.625 + 3*.375)/6 = 0.5.
  // f7: its voxel is (2,1,1); the three minima of column i = 1 are in voxels (1, j, 0):
  // one level down at Chebyshev distance 1 -> counted; column i = 0 is at distance 2 -> 3.
  {
    const auto r = c.rowOfPoint(5);
    EXPECT_EQ(r[f1], 5.f);
    EXPECT_FLOAT_EQ(r[f2], -0.25f);
    EXPECT_FLOAT_EQ(r[f3], 0.625f);
    EXPECT_FLOAT_EQ(r[f4], 0.5f);
    EXPECT_NEAR(r[f5], n_z, 1e-6);
    EXPECT_NEAR(r[f6], 0.f, 1e-7);
    EXPECT_EQ(r[f7], 3.f);
    EXPECT_EQ(r[f8], 0.f);
  }
  // Corner (2,2), point 8, voxel (2,2,1): (1,1,0) and (1,2,0) are within distance 1 -> 2.
  EXPECT_EQ(c.rowOfPoint(8)[f7], 2.f);
  EXPECT_EQ(c.rowOfPoint(6)[f1], 3.f);  // corner (0,2)
  EXPECT_EQ(c.rowOfPoint(1)[f1], 5.f);  // edge (1,0)
}

TEST(GroundFeatures, RaisedCentrePointExactPca) {
  // Eight minima on z = 0, the centre one raised to h = 0.9. Mean = (0.75, 0.75, h/9);
  // scatter: xx = yy = 6 points * 0.5^2 = 1.5, xy = xz = yz = 0 (symmetry),
  // zz = (8h/9)^2 + 8 (h/9)^2 = 8h^2/9 = 0.72 < 1.5. Smallest eigenvalue 0.72 along z:
  // f5 = 1, f6 = 0.72 / 9 = 0.08.
  const auto pts = grid3x3([](int i, int j) { return (i == 1 && j == 1) ? 0.9f : 0.f; });
  const Computed c = compute(pts, highSensor());
  const auto r = c.rowOfPoint(4);
  EXPECT_EQ(r[f1], 8.f);
  EXPECT_FLOAT_EQ(r[f2], -0.9f);
  EXPECT_FLOAT_EQ(r[f3], 0.9f);
  EXPECT_FLOAT_EQ(r[f4], 0.1f);
  EXPECT_NEAR(r[f5], 1.0f, 1e-6);
  EXPECT_NEAR(r[f6], 0.08f, 1e-6);
  // f7: its voxel (1,1,1); the eight others are in voxels (i,j,0), all within distance 1.
  EXPECT_EQ(r[f7], 8.f);
  // The other columns: f5 / f6 against an independent PCA of their neighbourhoods.
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      std::vector<Eigen::Vector3d> nb;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const int a = i + di, b = j + dj;
          if (a < 0 || b < 0 || a > 2 || b > 2) continue;
          const Point& q = pts[size_t(a + 3 * b)];
          nb.emplace_back(q.x, q.y, q.z);
        }
      double e5, e6;
      pcaReference(nb, e5, e6);
      const auto row = c.rowOfPoint(i + 3 * j);
      EXPECT_NEAR(row[f5], e5, 1e-5) << "column " << i << "," << j;
      EXPECT_NEAR(row[f6], e6, 1e-6) << "column " << i << "," << j;
      EXPECT_EQ(row[f1], float(nb.size() - 1));
    }
}

TEST(GroundFeatures, PcaMatchesEigenOnIrregularColumns) {
  // Several points per column at random heights: only the minima enter the neighbourhood.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.02f, 0.48f), z(-0.7f, 0.9f);
  std::vector<Point> pts;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 4; ++k) pts.push_back({0.5f * i + u(rng), -1.f + 0.5f * j + u(rng), z(rng), 0.f});
  const Computed c = compute(pts, highSensor());
  ASSERT_EQ(c.grid.numColumns(), 16u);
  for (size_t r = 0; r < c.m.rows(); ++r) {
    const int ix = int(c.grid.minimaCells()[r] % c.grid.nx()), iy = int(c.grid.minimaCells()[r] / c.grid.nx());
    std::vector<Eigen::Vector3d> nb;
    float zmin_nb = std::numeric_limits<float>::infinity(), zsum = 0;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int32_t m = c.grid.minAt(ix + dx, iy + dy);
        if (m < 0) continue;
        const Point& q = pts[size_t(m)];
        nb.emplace_back(q.x, q.y, q.z);
        zsum += q.z;
        if (dx || dy) zmin_nb = std::min(zmin_nb, q.z);
      }
    const Point& p = pts[size_t(c.grid.minima()[r])];
    double e5, e6;
    pcaReference(nb, e5, e6);
    const float* row = c.m.row(r);
    EXPECT_EQ(row[f1], float(nb.size() - 1));
    EXPECT_FLOAT_EQ(row[f2], zmin_nb - p.z);
    EXPECT_EQ(row[f3], p.z);
    EXPECT_NEAR(row[f4], zsum / float(nb.size()), 1e-6);
    EXPECT_NEAR(row[f5], e5, 1e-5);
    EXPECT_NEAR(row[f6], e6, 1e-6);
  }
}

TEST(GroundFeatures, FewerThanThreePointsGiveZeroPlaneFeatures) {
  {
    // Two adjacent columns: N = 2 in each neighbourhood.
    const Computed c = compute({{0.25f, 0.25f, 1.f, 0.f}, {0.75f, 0.25f, 2.f, 0.f}}, highSensor());
    const auto a = c.rowOfPoint(0), b = c.rowOfPoint(1);
    EXPECT_EQ(a[f1], 1.f);
    EXPECT_EQ(a[f2], 1.f);
    EXPECT_EQ(b[f2], -1.f);
    EXPECT_EQ(a[f4], 1.5f);
    EXPECT_EQ(b[f4], 1.5f);
    for (const auto& r : {a, b}) {
      EXPECT_EQ(r[f5], 0.f);
      EXPECT_EQ(r[f6], 0.f);
    }
  }
  {
    // A single column: no neighbour, f2 = 0, f4 = its own z.
    const Computed c = compute({{3.1f, -2.2f, 0.7f, 0.f}, {3.2f, -2.1f, 1.7f, 0.f}}, highSensor());
    ASSERT_EQ(c.grid.numColumns(), 1u);
    const auto r = c.rowOfPoint(0);
    EXPECT_EQ(r, (std::vector<float>{0.f, 0.f, 0.7f, 0.7f, 0.f, 0.f, 0.f, 0.f}));
  }
}

TEST(GroundFeatures, EmptyGridGivesNoRows) {
  Scan s;
  ColumnGrid g;
  g.build(s, ColumnGridParams{});
  GroundFeatureMatrix m;
  m.values.assign(5, 1.f);
  computeGroundFeatures(s, g, GroundFeatureParams{}, m);
  EXPECT_EQ(m.rows(), 0u);
  EXPECT_TRUE(m.values.empty());
  EXPECT_EQ(m.dims, 8);
}

// ---- f7: pyramid filter -----------------------------------------------------------------

/// One row of columns along x (y = 0.25), point k at x = 0.25 + 0.5 k.
std::vector<Point> rowOfColumns(const std::vector<float>& z) {
  std::vector<Point> v;
  for (size_t k = 0; k < z.size(); ++k) v.push_back({0.25f + 0.5f * float(k), 0.25f, z[k], 0.f});
  return v;
}

TEST(GroundFeatures, PyramidStaircase) {
  // 45-degree staircase: column k at z = 2.25 - 0.5 k, voxel (k, 0, 4 - k). For column a,
  // column b > a is (b - a) levels down at distance b - a: inside the pyramid while
  // b - a <= pyramid_levels. Columns up the stairs are above: never counted.
  const auto pts = rowOfColumns({2.25f, 1.75f, 1.25f, 0.75f, 0.25f, -0.25f, -0.75f});
  GroundFeatureParams p = highSensor();
  p.setEnabled({"f7"});
  {
    const Computed c = compute(pts, p);
    ASSERT_EQ(c.m.dims, 1);
    const std::vector<float> want{4, 4, 4, 3, 2, 1, 0};
    for (int k = 0; k < 7; ++k) EXPECT_EQ(c.rowOfPoint(k)[0], want[size_t(k)]) << "column " << k;
  }
  p.pyramid_levels = 2;
  {
    const Computed c = compute(pts, p);
    const std::vector<float> want{2, 2, 2, 2, 2, 1, 0};
    for (int k = 0; k < 7; ++k) EXPECT_EQ(c.rowOfPoint(k)[0], want[size_t(k)]) << "column " << k;
  }
  // A staircase of half the slope (one voxel down every two columns): outside every pyramid.
  p.pyramid_levels = 4;
  {
    const Computed c = compute(rowOfColumns({2.25f, 2.25f, 1.75f, 1.75f, 1.25f, 1.25f, 0.75f, 0.75f}), p);
    // Column 1 (voxel x 1, z 4) sees column 2 (x 2, z 3): one level, distance 1 -> 1; column 0
    // sees nothing at distance <= level (column 2 is 1 level down at distance 2).
    const std::vector<float> want{0, 1, 0, 1, 0, 1, 0, 0};
    for (int k = 0; k < 8; ++k) EXPECT_EQ(c.rowOfPoint(k)[0], want[size_t(k)]) << "column " << k;
  }
}

TEST(GroundFeatures, PyramidChebyshevDistanceInXY) {
  // p voxel (2,2,4). Others (voxel): q1 (0,0,2) lvl 2 d 2 yes; q2 (0,2,3) lvl 1 d 2 no;
  // q3 (2,0,3) lvl 1 d 2 no; q4 (1,2,3) lvl 1 d 1 yes; q5 (4,4,0) lvl 4 d 2 yes;
  // q6 (6,2,4) lvl 0 no; q7 (9,2,0) lvl 4 d 7 no; q8 (2,4,-1) lvl 5 (> 4) no.
  const std::vector<Point> pts{{1.25f, 1.25f, 2.25f, 0.f}, {0.25f, 0.25f, 1.25f, 0.f},
                               {0.25f, 1.25f, 1.75f, 0.f}, {1.25f, 0.25f, 1.75f, 0.f},
                               {0.75f, 1.25f, 1.75f, 0.f}, {2.25f, 2.25f, 0.25f, 0.f},
                               {3.25f, 1.25f, 2.0f, 0.f},  {4.75f, 1.25f, 0.25f, 0.f},
                               {1.25f, 2.25f, -0.25f, 0.f}};
  GroundFeatureParams p = highSensor();
  p.setEnabled({"f7"});
  EXPECT_EQ(compute(pts, p).rowOfPoint(0)[0], 3.f);
  p.pyramid_levels = 5;  // q8 joins
  EXPECT_EQ(compute(pts, p).rowOfPoint(0)[0], 4.f);
  p.pyramid_levels = 1;  // only q4
  EXPECT_EQ(compute(pts, p).rowOfPoint(0)[0], 1.f);
}

TEST(GroundFeatures, PyramidWithVoxelsLargerThanColumns) {
  // 0.5 m columns, 1 m voxels, 4 levels. p (0.1, 0.1, 4.5): voxel (0,0,4), column 0.
  // q (4.9, 0.1, 0.5): voxel (4,0,0), 4 levels down at Chebyshev distance 4 -> inside the
  // pyramid, f7(p) = 1. q lies in column 9.
  GroundFeatureParams p = highSensor();
  p.voxel_size = 1.0;
  p.setEnabled({"f7"});
  // Control: q at x = 4.4 (voxel 4, column 8).
  EXPECT_EQ(compute({{0.1f, 0.1f, 4.5f, 0.f}, {4.4f, 0.1f, 0.5f, 0.f}}, p).rowOfPoint(0)[0], 1.f);
  // Regression (fixed): ground_features.cpp searches only ceil(L * voxel / column) = 8 columns around p, but
  // a voxel 4 steps away can reach column 9 when voxels are larger than columns; q is missed
  // and f7 comes out 0.
  EXPECT_EQ(compute({{0.1f, 0.1f, 4.5f, 0.f}, {4.9f, 0.1f, 0.5f, 0.f}}, p).rowOfPoint(0)[0], 1.f);
}

TEST(GroundFeatures, PyramidMatchesBruteForceOnRandomScenes) {
  // Voxels no larger than columns (see PyramidWithVoxelsLargerThanColumns for the other case).
  const std::vector<Point> pts = [] {
    std::mt19937 rng(31);
    std::uniform_real_distribution<float> xy(-5.f, 5.f), z(-0.3f, 0.3f), h(0.f, 3.f), u(0.f, 1.f);
    std::vector<Point> v;
    for (int k = 0; k < 4000; ++k) {
      const float x = xy(rng), y = xy(rng);
      // A valley with 50-degree sides (steeper than the pyramid's 45 degrees), some lifted points.
      v.push_back({x, y, 1.2f * std::abs(x) + z(rng) + (u(rng) < 0.1f ? h(rng) : 0.f), 0.f});
    }
    return v;
  }();
  struct Case {
    double cell, vox;
    int levels;
  };
  for (const Case& k : {Case{0.5, 0.5, 4}, Case{0.5, 0.25, 4}, Case{1.0, 0.5, 3}, Case{0.5, 0.5, 1}}) {
    GroundFeatureParams p = highSensor();
    p.voxel_size = k.vox;
    p.pyramid_levels = k.levels;
    p.setEnabled({"f7"});
    const Computed c = compute(pts, p, k.cell);
    auto vox = [&](const Point& q) {
      return std::array<int64_t, 3>{int64_t(std::floor(double(q.x) / k.vox)), int64_t(std::floor(double(q.y) / k.vox)),
                                    int64_t(std::floor(double(q.z) / k.vox))};
    };
    size_t nonzero = 0;
    for (size_t r = 0; r < c.m.rows(); ++r) {
      const auto pv = vox(c.scan.points[size_t(c.grid.minima()[r])]);
      int want = 0;
      for (int32_t m : c.grid.minima()) {
        const auto qv = vox(c.scan.points[size_t(m)]);
        const int64_t lvl = pv[2] - qv[2], d = std::max(std::abs(qv[0] - pv[0]), std::abs(qv[1] - pv[1]));
        want += lvl >= 1 && lvl <= k.levels && d <= lvl;
      }
      nonzero += want > 0;
      ASSERT_EQ(c.m.row(r)[0], float(want)) << "cell " << k.cell << " voxel " << k.vox << " row " << r;
    }
    EXPECT_GT(nonzero, c.m.rows() / 4) << "cell " << k.cell << " voxel " << k.vox;
  }
}

// ---- f8: ray tracing ----------------------------------------------------------------------

GroundFeatureParams raySensor(float x, float y, float z) {
  GroundFeatureParams p;
  p.voxel_size = 0.5;
  p.sensor_origin = Eigen::Vector3f(x, y, z);
  p.setEnabled({"f8"});
  return p;
}

std::vector<float> f8Row(const Computed& c, int n) {
  std::vector<float> v;
  for (int k = 0; k < n; ++k) v.push_back(c.rowOfPoint(k)[0]);
  return v;
}

TEST(GroundFeatures, RayTracingCountsRaysEntirelyBelowTheVoxel) {
  // Seven columns along x (y = 0.25), minima at z = 0.1 except column 3 (x in [1.5, 2)).
  // Sensor at (0, 0.25, 1). The ray to column k target (x_k, 0.1) has z = 1 - 0.9 x / x_k.
  // Inside column 3 (x 1.5 .. 2.0) its highest z is at x = 1.5:
  //   to column 4 (x 2.25): 1 - 0.9*1.5/2.25 = 0.400
  //   to column 5 (x 2.75): 1 - 0.9*1.5/2.75 = 0.509
  //   to column 6 (x 3.25): 1 - 0.9*1.5/3.25 = 0.585
  // Column 3 minimum at 0.75: voxel bottom 0.5 -> only the ray to column 4 is entirely below.
  // The z = 0.1 minima have voxel bottom 0, and every ray is above 0.1 before its target.
  std::vector<float> z{0.1f, 0.1f, 0.1f, 0.75f, 0.1f, 0.1f, 0.1f};
  EXPECT_EQ(f8Row(compute(rowOfColumns(z), raySensor(0.f, 0.25f, 1.f)), 7),
            (std::vector<float>{0, 0, 0, 1, 0, 0, 0}));
  // Column 3 minimum at 1.6: voxel bottom 1.5 -> the rays to columns 4, 5, 6 all count.
  z[3] = 1.6f;
  EXPECT_EQ(f8Row(compute(rowOfColumns(z), raySensor(0.f, 0.25f, 1.f)), 7),
            (std::vector<float>{0, 0, 0, 3, 0, 0, 0}));
  // Vertical rays: f8 is 0 everywhere.
  GroundFeatureParams v = raySensor(0.f, 0.25f, 1.f);
  v.ray_model = GroundFeatureParams::RayModel::kVertical;
  EXPECT_EQ(f8Row(compute(rowOfColumns(z), v), 7), (std::vector<float>(7, 0.f)));
}

TEST(GroundFeatures, RayTracingSensorOutsideTheGrid) {
  // Sensor at (-1, 0.25, 1), left of the grid (the ray is clipped at x = 0). Ray to column
  // k: z = 1 - 0.9 (x + 1) / (x_k + 1); at x = 1.5: to column 4: 1 - 2.25/3.25 = 0.308,
  // column 5: 1 - 2.25/3.75 = 0.400, column 6: 1 - 2.25/4.25 = 0.471: all below 0.5.
  const std::vector<float> z{0.1f, 0.1f, 0.1f, 0.75f, 0.1f, 0.1f, 0.1f};
  EXPECT_EQ(f8Row(compute(rowOfColumns(z), raySensor(-1.f, 0.25f, 1.f)), 7),
            (std::vector<float>{0, 0, 0, 3, 0, 0, 0}));
  // The same scene traced from the right end (sensor at x = 4, beyond column 6): the rays
  // to columns 0..2 cross column 3 from the other side. To column k (x_k): z = 1 - 0.9 *
  // (4 - x) / (4 - x_k); at x = 2.0 (column 3's right edge, its highest point on the ray):
  // column 2 (x 1.25): 1 - 1.8/2.75 = 0.345; column 1: 1 - 1.8/3.25 = 0.446;
  // column 0: 1 - 1.8/3.75 = 0.520 (not entirely below 0.5) -> 2.
  EXPECT_EQ(f8Row(compute(rowOfColumns(z), raySensor(4.f, 0.25f, 1.f)), 7),
            (std::vector<float>{0, 0, 0, 2, 0, 0, 0}));
}

TEST(GroundFeatures, RayTracingToAllPoints) {
  // As above (sensor (0, 0.25, 1), column 3 minimum at 0.75) plus a second point in column 4
  // at z = 0.2: its ray has z = 1 - 0.8 x / 2.25 = 0.467 at x = 1.5 -> below 0.5. With
  // rays to every point column 3 gets 2; with rays to minima only, 1.
  std::vector<Point> pts = rowOfColumns({0.1f, 0.1f, 0.1f, 0.75f, 0.1f, 0.1f, 0.1f});
  pts.push_back({2.25f, 0.25f, 0.2f, 0.f});
  pts.push_back({std::numeric_limits<float>::quiet_NaN(), 0.25f, 0.2f, 0.f});  // skipped
  GroundFeatureParams p = raySensor(0.f, 0.25f, 1.f);
  EXPECT_EQ(f8Row(compute(pts, p), 7), (std::vector<float>{0, 0, 0, 1, 0, 0, 0}));
  p.rays_to_all_points = true;
  EXPECT_EQ(f8Row(compute(pts, p), 7), (std::vector<float>{0, 0, 0, 2, 0, 0, 0}));
}

/// Reference f8 by brute force: for every ray (sensor -> column minimum) and every occupied
/// column other than the target's, the parameter interval of the segment inside that column
/// (cell units, as the grid) and the highest z on it.
std::vector<float> bruteForceF8(const Scan& scan, const ColumnGrid& g, const GroundFeatureParams& p) {
  const double s = g.cellSize(), vox = p.voxel_size;
  const Eigen::Vector3f& o = p.sensor_origin;
  const double ox = double(o.x()) / s - double(g.i0()), oy = double(o.y()) / s - double(g.j0());
  std::vector<float> score(size_t(g.nx()) * size_t(g.ny()), 0.f);
  for (int32_t m : g.minima()) {
    const Point& t = scan.points[size_t(m)];
    const double dx = double(t.x) / s - double(g.i0()) - ox, dy = double(t.y) / s - double(g.j0()) - oy;
    const double dz = double(t.z) - double(o.z());
    const int64_t tc = g.cellOfPoint()[size_t(m)];
    for (size_t r = 0; r < g.minima().size(); ++r) {
      const int64_t c = g.minimaCells()[r];
      if (c == tc) continue;
      const int ix = int(c % g.nx()), iy = int(c / g.nx());
      double t0 = 0, t1 = 1;
      auto clip = [&](double p0, double d, double lo, double hi) {
        if (d == 0) return p0 >= lo && p0 < hi;
        double a = (lo - p0) / d, b = (hi - p0) / d;
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
        return t0 < t1;
      };
      if (!clip(ox, dx, ix, ix + 1) || !clip(oy, dy, iy, iy + 1)) continue;
      const double zmax = double(o.z()) + std::max(t0 * dz, t1 * dz);
      const Point& q = scan.points[size_t(g.minima()[r])];
      const double bottom = float(std::floor(double(q.z) / vox) * vox);
      if (zmax < bottom) score[size_t(c)] += 1.f;
    }
  }
  return score;
}

TEST(GroundFeatures, RayTracingMatchesBruteForceOnRandomScenes) {
  for (uint32_t seed : {21u, 22u, 23u}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> xy(-6.f, 6.f), z(-0.2f, 0.2f), h(1.5f, 4.f);
    std::vector<Point> pts;
    for (int k = 0; k < 3000; ++k) {
      const float x = xy(rng), y = xy(rng);
      // Ground 1.7 m below the sensor; a fifth of the columns lifted (canopy-like minima).
      const bool lifted = std::sin(3.f * x) * std::cos(2.f * y) > 0.6f;
      pts.push_back({x, y, -1.7f + z(rng) + (lifted ? h(rng) : 0.f), 0.f});
    }
    GroundFeatureParams p;
    p.sensor_origin = Eigen::Vector3f(0.37f, -0.21f, 0.f);
    p.setEnabled({"f8"});
    const Computed c = compute(pts, p);
    const std::vector<float> ref = bruteForceF8(c.scan, c.grid, p);
    size_t nonzero = 0;
    for (size_t r = 0; r < c.m.rows(); ++r) {
      const float want = ref[size_t(c.grid.minimaCells()[r])];
      nonzero += want > 0;
      EXPECT_EQ(c.m.row(r)[0], want) << "seed " << seed << " column " << c.grid.minimaCells()[r];
    }
    EXPECT_GT(nonzero, 10u) << "seed " << seed;  // 18-23 columns with rays beneath
  }
}

// ---- f8 ray-length cap: a cloud merged from scans far apart --------------------------------

/// A random scene on a 1/1024 m lattice (so shifting it by a whole number of metres is exact
/// in float and keeps every column boundary), a fifth of the columns lifted.
std::vector<Point> latticeScene(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> xy(-6.f, 6.f), z(-0.2f, 0.2f), h(1.5f, 4.f);
  auto q = [](float v) { return std::round(v * 1024.f) / 1024.f; };
  std::vector<Point> pts;
  for (int k = 0; k < 3000; ++k) {
    const float x = q(xy(rng)), y = q(xy(rng));
    const bool lifted = std::sin(3.f * x) * std::cos(2.f * y) > 0.6f;
    pts.push_back({x, y, q(-1.7f + z(rng) + (lifted ? h(rng) : 0.f)), 0.f});
  }
  return pts;
}

/// Feature rows by the column minimum's (x, y, z), for comparing grids of different extent.
std::map<std::array<float, 3>, std::vector<float>> rowsByMinimum(const Computed& c, float dx = 0.f) {
  std::map<std::array<float, 3>, std::vector<float>> m;
  for (size_t r = 0; r < c.m.rows(); ++r) {
    const Point& p = c.scan.points[size_t(c.grid.minima()[r])];
    m[{p.x - dx, p.y, p.z}] = std::vector<float>(c.m.row(r), c.m.row(r) + c.m.dims);
  }
  return m;
}

TEST(GroundFeatures, RayCapMakesMergedScansMatchEachScanAlone) {
  // Two copies of a 12 m scene 64 m apart in one cloud, one sensor origin. With rays capped at
  // 20 m, the copy around the sensor gets exactly its own scan's rows (f1..f8) and the other
  // copy casts no ray; with the sensor moved to the other copy, the reverse.
  const auto a = latticeScene(41);
  std::vector<Point> merged = a;
  for (Point p : a) {
    p.x += 64.f;
    merged.push_back(p);
  }
  GroundFeatureParams p;
  p.sensor_origin = Eigen::Vector3f(0.375f, -0.25f, 0.f);
  p.ray_max_length = 20.0;
  const auto alone = rowsByMinimum(compute(a, p));
  size_t rays = 0;
  for (const auto& kv : alone) rays += kv.second[f8] > 0;
  EXPECT_GT(rays, 10u);
  for (const float shift : {0.f, 64.f}) {
    GroundFeatureParams pm = p;
    pm.sensor_origin.x() += shift;
    const Computed c = compute(merged, pm);
    ASSERT_EQ(c.m.rows(), 2 * alone.size());
    const auto near = rowsByMinimum(c, shift), far = rowsByMinimum(c, 64.f - shift);
    size_t same = 0;
    for (const auto& kv : alone) {
      ASSERT_TRUE(near.count(kv.first));
      EXPECT_EQ(near.at(kv.first), kv.second) << "sensor at +" << shift;
      same += near.at(kv.first) == kv.second;
      ASSERT_TRUE(far.count(kv.first));
      EXPECT_EQ(far.at(kv.first)[f8], 0.f) << "the far copy casts no ray";
      std::vector<float> f17 = far.at(kv.first), want = kv.second;
      f17.pop_back();
      want.pop_back();
      EXPECT_EQ(f17, want) << "f1..f7 are local";
    }
    EXPECT_EQ(same, alone.size());
  }
  // Without the cap, the rays to the far copy pass under lifted columns of the near one.
  p.ray_max_length = 0;
  const auto uncapped = rowsByMinimum(compute(merged, p));
  size_t changed = 0;
  for (const auto& kv : rowsByMinimum(compute(a, p))) changed += uncapped.at(kv.first)[f8] != kv.second[f8];
  EXPECT_GT(changed, 0u);
}

TEST(GroundFeatures, RayCapCountsOnlyTargetsWithinIt) {
  // Targets at x = 2.25, 3.25, 4.25 m (2.46, 3.40, 4.37 m from the sensor at (0, 0.25, 1)):
  // a lifted column at x = 1.25 m (voxel bottom 1.5) lies above every ray to them; the cap
  // leaves out the targets beyond it (3D distance).
  std::vector<Point> pts;
  pts.push_back({1.25f, 0.25f, 1.6f, 0.f});
  for (float x : {2.25f, 3.25f, 4.25f}) pts.push_back({x, 0.25f, 0.f, 0.f});
  GroundFeatureParams p = raySensor(0.f, 0.25f, 1.f);
  p.ray_max_length = 0;
  EXPECT_EQ(compute(pts, p).rowOfPoint(0)[0], 3.f);
  p.ray_max_length = 3.5;
  EXPECT_EQ(compute(pts, p).rowOfPoint(0)[0], 2.f);
  p.ray_max_length = 3.0;
  EXPECT_EQ(compute(pts, p).rowOfPoint(0)[0], 1.f);
  p.ray_max_length = 1.0;
  EXPECT_EQ(compute(pts, p).rowOfPoint(0)[0], 0.f);
}

TEST(GroundFeatures, RayMaxLengthValidated) {
  GroundFeatureParams p;
  EXPECT_EQ(p.ray_max_length, 120.0);
  for (double ok : {0.0, 1.0, 120.0, 1e5}) {
    p.ray_max_length = ok;
    EXPECT_NO_THROW(p.validate()) << ok;
  }
  for (double bad : {-1.0, 0.5, 1e5 + 1, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity()}) {
    p.ray_max_length = bad;
    EXPECT_THROW(p.validate(), Error) << bad;
  }
  p.ray_max_length = 0.5;
  try {
    p.validate();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ray_max_length"), std::string::npos) << e.what();
  }
}

// ---- feature switching and the PCL-style estimator --------------------------------------

std::vector<Point> randomScene(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> xy(-6.f, 6.f), z(-0.3f, 0.3f), h(0.f, 2.f), u(0.f, 1.f);
  std::vector<Point> v;
  for (size_t k = 0; k < n; ++k) {
    const float x = xy(rng), y = xy(rng);
    v.push_back({x, y, 0.1f * x + z(rng) + (u(rng) < 0.2f ? h(rng) : 0.f), u(rng)});
  }
  v[10].z = std::numeric_limits<float>::quiet_NaN();
  v[20] = Point{};
  return v;
}

GroundFeatureParams sceneParams() {
  GroundFeatureParams p;
  p.sensor_origin = Eigen::Vector3f(0.3f, -0.2f, 1.7f);
  return p;
}

TEST(GroundFeatures, EnabledSubsetEqualsColumnsOfFullRows) {
  const auto pts = randomScene(3000, 9);
  const Computed full = compute(pts, sceneParams());
  ASSERT_EQ(full.m.dims, 8);
  ASSERT_GT(full.m.rows(), 200u);
  for (const std::vector<std::string>& names :
       {std::vector<std::string>{"f1", "f3"}, {"f3", "f1"}, {"f8"}, {"f2", "f5", "f6", "f7"}}) {
    GroundFeatureParams p = sceneParams();
    p.setEnabled(names);
    const Computed sub = compute(pts, p);
    std::vector<int> cols;
    for (const auto& n : p.enabledNames()) cols.push_back(n[1] - '1');
    ASSERT_EQ(sub.m.dims, int(cols.size()));
    ASSERT_EQ(sub.m.rows(), full.m.rows());
    for (size_t r = 0; r < full.m.rows(); ++r)
      for (size_t k = 0; k < cols.size(); ++k)
        ASSERT_EQ(sub.m.row(r)[k], full.m.row(r)[cols[k]]) << "row " << r << " feature f" << cols[k] + 1;
  }
  GroundFeatureParams p;
  p.setEnabled({"f3", "f1"});
  EXPECT_EQ(p.enabledNames(), (std::vector<std::string>{"f1", "f3"}));
  EXPECT_EQ(p.numEnabled(), 2);
}

TEST(GroundFeatures, UnknownNameAndInvalidParamsThrow) {
  GroundFeatureParams p;
  EXPECT_THROW(p.setEnabled({"f1", "f9"}), Error);
  EXPECT_THROW(p.setEnabled({"F1"}), Error);
  EXPECT_THROW(p.setEnabled({""}), Error);
  try {
    p.setEnabled({"height"});
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("height"), std::string::npos) << e.what();
  }
  const auto pts = randomScene(200, 1);
  Scan s;
  s.points = pts;
  ColumnGrid g;
  g.build(s, ColumnGridParams{});
  GroundFeatureMatrix m;
  GroundFeatureParams none;
  none.setEnabled({});
  EXPECT_THROW(computeGroundFeatures(s, g, none, m), Error);
  for (auto mut : std::vector<void (*)(GroundFeatureParams&)>{
           [](GroundFeatureParams& q) { q.voxel_size = 0.0; },
           [](GroundFeatureParams& q) { q.voxel_size = 101.0; },
           [](GroundFeatureParams& q) { q.pyramid_levels = 0; },
           [](GroundFeatureParams& q) { q.pyramid_levels = 51; },
           [](GroundFeatureParams& q) { q.sensor_origin.x() = std::numeric_limits<float>::quiet_NaN(); }}) {
    GroundFeatureParams q;
    mut(q);
    EXPECT_THROW(q.validate(), Error);
    EXPECT_THROW(computeGroundFeatures(s, g, q, m), Error);
  }
}

TEST(GroundFeatures, WorkspaceReuseGivesSameRows) {
  const auto a = randomScene(2000, 2), b = randomScene(1500, 3);
  GroundFeatureWorkspace ws;
  for (const auto* pts : {&a, &b, &a}) {
    const Computed ref = compute(*pts, sceneParams());
    GroundFeatureMatrix m;
    computeGroundFeatures(ref.scan, ref.grid, sceneParams(), m, &ws);
    EXPECT_EQ(m.values, ref.m.values);
  }
}

template <typename PointT>
typename pcl::PointCloud<PointT>::Ptr toPcl(const std::vector<Point>& pts) {
  auto cloud = std::make_shared<pcl::PointCloud<PointT>>();
  for (const Point& p : pts) {
    PointT q;
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    if constexpr (pcl::traits::has_intensity_v<PointT>) q.intensity = p.intensity;
    cloud->push_back(q);
  }
  return cloud;
}

TEST(GroundFeatureEstimation, IsAPclFeatureWithTheRowsOfComputeGroundFeatures) {
  const auto pts = randomScene(4000, 17);
  GroundFeatureParams fp = sceneParams();
  fp.rays_to_all_points = true;
  ColumnGridParams gp;
  gp.cell_size = 0.4;
  Scan s;
  s.points = pts;
  ColumnGrid g;
  g.build(s, gp);
  GroundFeatureMatrix ref;
  computeGroundFeatures(s, g, fp, ref);
  ASSERT_EQ(ref.dims, kNumGroundFeatures);

  const auto cloud = toPcl<pcl::PointXYZI>(pts);
  GroundFeatureEstimation<pcl::PointXYZI> est;
  pcl::Feature<pcl::PointXYZI, GroundFeatureSignature>& base = est;  // usable where PCL wants a Feature
  est.setInputCloud(cloud);
  est.setColumnParams(gp);
  est.setFeatureParams(fp);
  pcl::PointCloud<GroundFeatureSignature> out;
  base.compute(out);
  // One output point per input point; the column minima carry their rows, the rest NaN.
  ASSERT_EQ(out.size(), cloud->size());
  EXPECT_FALSE(out.is_dense);
  EXPECT_EQ(est.getFeatureMatrix().values, ref.values);
  EXPECT_EQ(std::vector<int32_t>(est.getColumnMinima().begin(), est.getColumnMinima().end()), g.minima());
  std::vector<int> row_of(cloud->size(), -1);
  for (size_t r = 0; r < g.minima().size(); ++r) row_of[size_t(g.minima()[r])] = int(r);
  size_t with = 0;
  for (size_t i = 0; i < out.size(); ++i)
    for (int f = 0; f < kNumGroundFeatures; ++f) {
      if (row_of[i] < 0) {
        ASSERT_TRUE(std::isnan(out[i].features[f])) << i;
      } else {
        ASSERT_EQ(out[i].features[f], ref.row(size_t(row_of[i]))[f]) << i;
        ++with;
      }
    }
  EXPECT_EQ(with, g.minima().size() * size_t(kNumGroundFeatures));

  // setIndices(the minima): a dense cloud of their rows, in that order; PointXYZ the same rows
  // (intensity plays no part), read through the same strided view.
  const auto xyz = toPcl<pcl::PointXYZ>(pts);
  GroundFeatureEstimation<pcl::PointXYZ> est2;
  est2.setInputCloud(xyz);
  est2.setColumnParams(gp);
  est2.setFeatureParams(fp);
  est2.setIndices(std::make_shared<pcl::Indices>(g.minima().begin(), g.minima().end()));
  pcl::PointCloud<GroundFeatureSignature> dense;
  est2.compute(dense);
  ASSERT_EQ(dense.size(), g.minima().size());
  EXPECT_TRUE(dense.is_dense);
  for (size_t r = 0; r < dense.size(); ++r)
    for (int f = 0; f < kNumGroundFeatures; ++f) ASSERT_EQ(dense[r].features[f], ref.row(r)[f]);
  // Twice on the same estimator: the same.
  pcl::PointCloud<GroundFeatureSignature> again;
  est2.compute(again);
  ASSERT_EQ(again.size(), dense.size());
  EXPECT_EQ(std::memcmp(again.data(), dense.data(), dense.size() * sizeof(GroundFeatureSignature)), 0);

  // A feature switched off is NaN in its slot; the others keep theirs.
  GroundFeatureParams off = fp;
  off.setEnabled({"f1", "f2", "f3", "f4", "f5", "f6", "f8"});
  est2.setFeatureParams(off);
  est2.compute(again);
  ASSERT_EQ(again.size(), dense.size());
  EXPECT_FALSE(again.is_dense);
  for (size_t r = 0; r < again.size(); ++r) {
    EXPECT_TRUE(std::isnan(again[r].features[6]));
    EXPECT_EQ(again[r].features[0], dense[r].features[0]);
    EXPECT_EQ(again[r].features[7], dense[r].features[7]);
  }
}

TEST(GroundFeatureEstimation, SignatureIsARegisteredPointType) {
  // pcl::io and every field-generic PCL tool see the eight features as one field of 8 floats.
  std::vector<pcl::PCLPointField> fields;
  pcl::for_each_type<typename pcl::traits::fieldList<GroundFeatureSignature>::type>(
      pcl::detail::FieldAdder<GroundFeatureSignature>(fields));
  ASSERT_EQ(fields.size(), 1u);
  EXPECT_EQ(fields[0].name, "ground_features");
  EXPECT_EQ(fields[0].count, uint32_t(kNumGroundFeatures));
  EXPECT_EQ(fields[0].datatype, pcl::PCLPointField::FLOAT32);
  EXPECT_EQ(GroundFeatureSignature::descriptorSize(), kNumGroundFeatures);
}

TEST(GroundFeatureEstimation, BadInputIsAnEmptyOutputAndBadParamsThrow) {
  GroundFeatureEstimation<pcl::PointXYZI> est;
  pcl::PointCloud<GroundFeatureSignature> out;
  out.resize(3);
  est.compute(out);  // no input: pcl::Feature's rule, an empty output
  EXPECT_TRUE(out.empty());
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZI>>();
  est.setInputCloud(cloud);
  est.compute(out);  // an empty input
  EXPECT_TRUE(out.empty());
  pcl::PointXYZI q;
  q.x = 1.f;
  q.y = 1.f;
  q.z = 1.f;
  cloud->push_back(q);
  // A search surface other than the input: the features are the input's own.
  auto other = std::make_shared<pcl::PointCloud<pcl::PointXYZI>>(*cloud);
  est.setSearchSurface(other);
  est.compute(out);
  EXPECT_TRUE(out.empty());
  est.setSearchSurface(nullptr);
  est.compute(out);
  EXPECT_EQ(out.size(), 1u);
  ColumnGridParams gp;
  gp.cell_size = -1;
  est.setColumnParams(gp);
  EXPECT_THROW(est.compute(out), Error);
  est.setColumnParams(ColumnGridParams{});
  GroundFeatureParams fp;
  fp.pyramid_levels = 0;
  est.setFeatureParams(fp);
  EXPECT_THROW(est.compute(out), Error);
}

}  // namespace
}  // namespace terramap
