// Tests of terramap::ColumnGrid (tiny exact fixtures, validation) and of the PCL plugin
// terramap::ColumnMinFilter against pcl::GridMinimum (random cloud and a real KITTI scan).
#include "terramap/geometry/column_grid.hpp"

#include <gtest/gtest.h>
#include <pcl/filters/grid_minimum.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/filters/column_min_filter.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

Scan makeScan(const std::vector<Point>& pts) {
  Scan s;
  s.points = pts;
  return s;
}

ColumnGridParams cells(double s) {
  ColumnGridParams p;
  p.cell_size = s;
  return p;
}

// ---- ColumnGrid: exact fixtures ------------------------------------------------------------

TEST(ColumnGrid, FivePointsKnownMinima) {
  // Cell 0.5 m: i = floor(2x), j = floor(2y).
  //   p0 ( 0.1,  0.1, 1.0) -> (0, 0)
  //   p1 ( 0.2,  0.3, 0.5) -> (0, 0)   lowest of (0, 0)
  //   p2 (-0.1,  0.2, 2.0) -> (-1, 0)
  //   p3 ( 0.6, -0.4,-1.0) -> (1, -1)
  //   p4 ( 0.4,  0.4, 0.7) -> (0, 0)
  // i0 = -1, j0 = -1, nx = 3 (i -1..1), ny = 2 (j -1..0).
  // Local cells: p0,p1,p4 -> (1,1) = 4; p2 -> (0,1) = 3; p3 -> (2,0) = 2.
  const Scan s = makeScan({{0.1f, 0.1f, 1.0f, 0.f},
                           {0.2f, 0.3f, 0.5f, 0.f},
                           {-0.1f, 0.2f, 2.0f, 0.f},
                           {0.6f, -0.4f, -1.0f, 0.f},
                           {0.4f, 0.4f, 0.7f, 0.f}});
  ColumnGrid g;
  g.build(s, cells(0.5));
  EXPECT_EQ(g.nx(), 3);
  EXPECT_EQ(g.ny(), 2);
  EXPECT_EQ(g.i0(), -1);
  EXPECT_EQ(g.j0(), -1);
  EXPECT_DOUBLE_EQ(g.cellSize(), 0.5);
  EXPECT_EQ(g.numColumns(), 3u);
  EXPECT_EQ(g.numValidPoints(), 5u);
  // Row-major cell order: cells 2, 3, 4.
  EXPECT_EQ(g.minima(), (std::vector<int32_t>{3, 2, 1}));
  EXPECT_EQ(g.minimaCells(), (std::vector<int64_t>{2, 3, 4}));
  EXPECT_EQ(g.cellOfPoint(), (std::vector<int32_t>{4, 4, 3, 2, 4}));
  EXPECT_EQ(g.minOf(4), 1);
  EXPECT_EQ(g.minOf(0), -1);
  EXPECT_EQ(g.minAt(1, 1), 1);
  EXPECT_EQ(g.minAt(0, 1), 2);
  EXPECT_EQ(g.minAt(2, 0), 3);
  EXPECT_EQ(g.minAt(0, 0), -1);
  EXPECT_EQ(g.minAt(-1, 0), -1);
  EXPECT_EQ(g.minAt(3, 0), -1);
  EXPECT_EQ(g.minAt(0, 2), -1);
  EXPECT_EQ(g.cellOf(0.25f, 0.25f), 4);
  EXPECT_EQ(g.cellOf(-0.25f, -0.25f), 0);
  EXPECT_EQ(g.cellOf(5.f, 0.f), -1);
  EXPECT_EQ(g.cellOf(-0.6f, 0.f), -1);
  EXPECT_EQ(g.cellX(-0.1f), 0);
  EXPECT_EQ(g.cellX(0.6f), 2);
  EXPECT_EQ(g.cellY(-0.4f), 0);
}

TEST(ColumnGrid, NegativeCoordinatesFloorNotTruncate) {
  // -0.2 must go to column -1 (floor), not 0 (truncation).
  const Scan s = makeScan({{-0.2f, -0.2f, 1.f, 0.f}, {0.2f, 0.2f, 2.f, 0.f}, {-3.7f, -1.1f, 0.f, 0.f}});
  ColumnGrid g;
  g.build(s, cells(0.5));
  // i: floor(-0.4) = -1, floor(0.4) = 0, floor(-7.4) = -8 -> i0 = -8, nx = 9.
  // j: floor(-0.4) = -1, floor(0.4) = 0, floor(-2.2) = -3 -> j0 = -3, ny = 4.
  EXPECT_EQ(g.i0(), -8);
  EXPECT_EQ(g.j0(), -3);
  EXPECT_EQ(g.nx(), 9);
  EXPECT_EQ(g.ny(), 4);
  EXPECT_EQ(g.numColumns(), 3u);
  EXPECT_EQ(g.cellOfPoint()[0], 7 + 2 * 9);
  EXPECT_EQ(g.cellOfPoint()[1], 8 + 3 * 9);
  EXPECT_EQ(g.cellOfPoint()[2], 0);
}

TEST(ColumnGrid, PointsExactlyOnCellBoundaries) {
  // A boundary belongs to the column above it: floor(2 * 0.5) = 1, floor(2 * -0.5) = -1.
  const Scan s = makeScan({{0.5f, 0.25f, 3.f, 0.f},        // i = 1
                           {0.49999f, 0.25f, 2.f, 0.f},    // i = 0
                           {-0.5f, 0.25f, 1.f, 0.f},       // i = -1
                           {-0.50001f, 0.25f, 0.f, 0.f},   // i = -2
                           {1.0f, 1.0f, 5.f, 0.f}});       // i = 2, j = 2
  ColumnGrid g;
  g.build(s, cells(0.5));
  EXPECT_EQ(g.i0(), -2);
  EXPECT_EQ(g.j0(), 0);
  EXPECT_EQ(g.nx(), 5);
  EXPECT_EQ(g.ny(), 3);
  EXPECT_EQ(g.numColumns(), 5u);
  EXPECT_EQ(g.cellOfPoint(), (std::vector<int32_t>{3, 2, 1, 0, 4 + 2 * 5}));
  EXPECT_EQ(g.cellX(0.5f), 3);
  EXPECT_EQ(g.cellX(-0.5f), 1);
  EXPECT_EQ(g.cellY(1.0f), 2);
}

TEST(ColumnGrid, NaNInfAndNoReturnSkipped) {
  const float inf = std::numeric_limits<float>::infinity();
  // The (0,0,0) no-return is the lowest point of its column but must not be its minimum.
  const Scan s = makeScan({{0.1f, 0.1f, 1.f, 0.f},
                           {0.f, 0.f, 0.f, 0.f},
                           {kNaN, 0.1f, -5.f, 0.f},
                           {0.2f, kNaN, -5.f, 0.f},
                           {0.2f, 0.2f, kNaN, 0.f},
                           {0.3f, 0.3f, -inf, 0.f},
                           {inf, 0.3f, 1.f, 0.f},
                           {0.3f, 0.1f, 0.5f, 0.f},
                           {-0.f, 0.f, -0.f, 0.f}});
  ColumnGrid g;
  g.build(s, cells(0.5));
  EXPECT_EQ(g.numValidPoints(), 2u);
  EXPECT_EQ(g.nx(), 1);
  EXPECT_EQ(g.ny(), 1);
  EXPECT_EQ(g.numColumns(), 1u);
  EXPECT_EQ(g.minima(), (std::vector<int32_t>{7}));
  EXPECT_EQ(g.cellOfPoint(), (std::vector<int32_t>{0, -1, -1, -1, -1, -1, -1, 0, -1}));
}

TEST(ColumnGrid, EmptyAndAllInvalidInputGiveNoColumns) {
  ColumnGrid g;
  g.build(nullptr, 0, cells(0.5));
  EXPECT_EQ(g.numColumns(), 0u);
  EXPECT_EQ(g.numValidPoints(), 0u);
  EXPECT_TRUE(g.minima().empty());
  EXPECT_TRUE(g.cellOfPoint().empty());

  // A rebuild over invalid points resets an earlier non-empty grid.
  g.build(makeScan({{1.f, 1.f, 1.f, 0.f}, {2.f, 2.f, 2.f, 0.f}}), cells(0.5));
  ASSERT_EQ(g.numColumns(), 2u);
  g.build(makeScan({{kNaN, kNaN, kNaN, 0.f}, {0.f, 0.f, 0.f, 0.f}}), cells(0.5));
  EXPECT_EQ(g.numColumns(), 0u);
  EXPECT_EQ(g.numValidPoints(), 0u);
  EXPECT_EQ(g.nx() * g.ny(), 0);
  EXPECT_TRUE(g.minimaCells().empty());
  EXPECT_EQ(g.cellOfPoint(), (std::vector<int32_t>{-1, -1}));
  EXPECT_EQ(g.cellOf(1.f, 1.f), -1);
}

TEST(ColumnGrid, TiesKeepTheFirstPoint) {
  const Scan s = makeScan({{0.1f, 0.1f, 1.f, 0.f}, {0.2f, 0.2f, 0.5f, 0.f}, {0.3f, 0.3f, 0.5f, 0.f}});
  ColumnGrid g;
  g.build(s, cells(0.5));
  ASSERT_EQ(g.numColumns(), 1u);
  EXPECT_EQ(g.minima()[0], 1);
}

TEST(ColumnGrid, CellSizeValidation) {
  const Scan s = makeScan({{1.f, 1.f, 1.f, 0.f}});
  ColumnGrid g;
  for (double bad : {0.0, -0.5, 0.01, 0.005, 100.0001, 1e9, double(kNaN),
                     std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(g.build(s, cells(bad)), Error) << "cell_size " << bad;
    EXPECT_THROW(cells(bad).validate(), Error) << "cell_size " << bad;
  }
  for (double ok : {0.0101, 0.5, 100.0}) {
    EXPECT_NO_THROW(g.build(s, cells(ok))) << "cell_size " << ok;
    EXPECT_EQ(g.numColumns(), 1u);
  }
  ColumnGridParams p;
  p.max_cells = 0;
  EXPECT_THROW(p.validate(), Error);
  EXPECT_THROW(g.build(s, p), Error);
}

TEST(ColumnGrid, ExtentAboveMaxCellsThrows) {
  // (0,0) and (100,100) with 0.5 m columns: 201 x 201 = 40401 cells.
  const Scan s = makeScan({{0.1f, 0.1f, 1.f, 0.f}, {100.f, 100.f, 1.f, 0.f}});
  ColumnGridParams p = cells(0.5);
  p.max_cells = 40401;
  ColumnGrid g;
  ASSERT_NO_THROW(g.build(s, p));
  EXPECT_EQ(g.nx(), 201);
  EXPECT_EQ(g.ny(), 201);
  EXPECT_EQ(g.numColumns(), 2u);
  p.max_cells = 40400;
  try {
    g.build(s, p);
    ADD_FAILURE() << "no throw for 40401 cells > max_cells 40400";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("max_cells"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  // A huge extent with the default cap throws rather than allocating.
  const Scan huge = makeScan({{-1e6f, -1e6f, 0.f, 0.f}, {1e6f, 1e6f, 0.f, 0.f}});
  EXPECT_THROW(g.build(huge, cells(0.5)), Error);
}

TEST(ColumnGrid, HugeCoordinatesThrowError) {
  // Corrupt returns with float-max coordinates: the extent is far beyond max_cells, which must
  // be reported as terramap::Error.
  ColumnGrid g;
  for (float big : {3.4e38f, 1e20f, -1e20f, -3.4e38f}) {
    for (int axis = 0; axis < 2; ++axis) {
      Point p{1.f, 1.f, 1.f, 0.f};
      (axis ? p.y : p.x) = big;
      const Scan s = makeScan({{1.f, 1.f, 1.f, 0.f}, p});
      // Regression (fixed): column_grid.cpp fastFloor() casts x / cell beyond the int64 range (undefined
      // behaviour); for a large negative coordinate i0 wraps, nx comes out negative, the
      // max_cells check passes, and std::vector throws std::length_error instead.
      EXPECT_THROW(g.build(s, cells(0.5)), Error) << "coordinate " << big << " on axis " << axis;
    }
  }
}

// ---- ColumnMinFilter vs pcl::GridMinimum --------------------------------------------------

using CloudI = pcl::PointCloud<pcl::PointXYZI>;

bool validXYZ(const pcl::PointXYZI& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
         !(p.x == 0.f && p.y == 0.f && p.z == 0.f);
}

std::pair<int64_t, int64_t> cellKey(const pcl::PointXYZI& p, double res) {
  return {int64_t(std::floor(double(p.x) / res)), int64_t(std::floor(double(p.y) / res))};
}

/// Runs GridMinimum over the valid points of `sel` (GridMinimum does not know no-returns).
pcl::Indices gridMinimum(const CloudI::Ptr& cloud, const pcl::Indices& sel, float res) {
  auto valid = std::make_shared<pcl::Indices>();
  for (auto i : sel)
    if (validXYZ((*cloud)[size_t(i)])) valid->push_back(i);
  pcl::GridMinimum<pcl::PointXYZI> gm(res);
  gm.setInputCloud(cloud);
  gm.setIndices(valid);
  pcl::Indices out;
  gm.filter(out);
  return out;
}

/// Compares kept index sets; cells with a z tie may keep any of the tied points, so those are
/// compared by the z of the kept point.
void expectSameMinima(const CloudI& cloud, const pcl::Indices& ours, const pcl::Indices& ref,
                      double res) {
  ASSERT_EQ(ours.size(), ref.size());
  std::map<std::pair<int64_t, int64_t>, int> a, b;
  for (auto i : ours) EXPECT_TRUE(a.emplace(cellKey(cloud[size_t(i)], res), i).second) << "two minima in a cell";
  for (auto i : ref) b.emplace(cellKey(cloud[size_t(i)], res), i);
  ASSERT_EQ(a.size(), b.size());
  size_t ties = 0;
  for (const auto& [cell, ia] : a) {
    auto it = b.find(cell);
    ASSERT_NE(it, b.end()) << "cell " << cell.first << "," << cell.second << " missing in GridMinimum";
    if (ia != it->second) {
      ++ties;
      EXPECT_EQ(cloud[size_t(ia)].z, cloud[size_t(it->second)].z)
          << "cell " << cell.first << "," << cell.second << ": " << ia << " vs " << it->second;
    }
  }
  EXPECT_LE(ties, ours.size() / 10 + 1);
}

CloudI::Ptr randomCloud(size_t n, uint32_t seed) {
  auto c = std::make_shared<CloudI>();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> xy(-12.3f, 17.7f), z(-2.f, 3.f);
  for (size_t k = 0; k < n; ++k) {
    pcl::PointXYZI p;
    p.x = xy(rng);
    p.y = xy(rng);
    p.z = z(rng);
    p.intensity = float(k);
    c->push_back(p);
  }
  // Invalid points: NaN and no-returns, which ColumnMinFilter skips.
  for (size_t k : {size_t(3), size_t(100), size_t(4000)})
    if (k < n) (*c)[k].x = std::numeric_limits<float>::quiet_NaN();
  for (size_t k : {size_t(7), size_t(2500)})
    if (k < n) (*c)[k].x = (*c)[k].y = (*c)[k].z = 0.f;
  c->is_dense = false;
  return c;
}

pcl::Indices allIndices(size_t n) {
  pcl::Indices v(n);
  for (size_t k = 0; k < n; ++k) v[k] = int(k);
  return v;
}

TEST(ColumnMinFilter, MatchesGridMinimumOnRandomCloud) {
  const auto cloud = randomCloud(5000, 42);
  for (double res : {0.5, 0.25, 1.0}) {
    ColumnMinFilter<pcl::PointXYZI> f;
    f.setInputCloud(cloud);
    f.setColumnSize(res);
    EXPECT_DOUBLE_EQ(f.getColumnSize(), res);
    pcl::Indices ours;
    f.filter(ours);
    const pcl::Indices ref = gridMinimum(cloud, allIndices(cloud->size()), float(res));
    SCOPED_TRACE("resolution " + std::to_string(res));
    EXPECT_GT(ours.size(), 500u);
    expectSameMinima(*cloud, ours, ref, res);
    for (auto i : ours) EXPECT_TRUE(validXYZ((*cloud)[size_t(i)])) << i;
    EXPECT_EQ(f.getGrid().numColumns(), ours.size());
  }
}

TEST(ColumnMinFilter, NegativeIsComplementAndRemovedIndices) {
  const auto cloud = randomCloud(5000, 7);
  ColumnMinFilter<pcl::PointXYZI> pos(true);
  pos.setInputCloud(cloud);
  pcl::Indices kept;
  pos.filter(kept);
  const pcl::Indices removed = *pos.getRemovedIndices();

  ColumnMinFilter<pcl::PointXYZI> neg;
  neg.setInputCloud(cloud);
  neg.setNegative(true);
  pcl::Indices comp;
  neg.filter(comp);

  EXPECT_EQ(kept.size() + comp.size(), cloud->size());
  std::set<int> all(kept.begin(), kept.end());
  for (auto i : comp) EXPECT_TRUE(all.insert(i).second) << "index " << i << " in both";
  EXPECT_EQ(all.size(), cloud->size());
  EXPECT_EQ(removed, comp);
  // The invalid points are never kept, so they are in the complement.
  for (int i : {3, 7, 100, 2500, 4000}) EXPECT_TRUE(std::count(comp.begin(), comp.end(), i)) << i;
}

TEST(ColumnMinFilter, SetIndicesRestrictsToSubset) {
  const auto cloud = randomCloud(5000, 11);
  auto sub = std::make_shared<pcl::Indices>();
  for (size_t k = 0; k < cloud->size(); ++k)
    if (k % 3 != 0) sub->push_back(int(k));
  ColumnMinFilter<pcl::PointXYZI> f;
  f.setInputCloud(cloud);
  f.setIndices(sub);
  pcl::Indices ours;
  f.filter(ours);
  EXPECT_EQ(f.getSubsetIndices(), *sub);
  for (auto i : ours) EXPECT_NE(i % 3, 0) << "index " << i << " outside the subset";
  expectSameMinima(*cloud, ours, gridMinimum(cloud, *sub, 0.5f), 0.5);
  // Grid indices refer to the subset: mapping them through the subset gives the output.
  pcl::Indices mapped;
  for (int32_t m : f.getGrid().minima()) mapped.push_back((*sub)[size_t(m)]);
  std::sort(mapped.begin(), mapped.end());
  pcl::Indices sorted = ours;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(mapped, sorted);

  // Negative with a subset: the complement within the subset only.
  f.setNegative(true);
  pcl::Indices comp;
  f.filter(comp);
  EXPECT_EQ(comp.size() + ours.size(), sub->size());
  for (auto i : comp) EXPECT_NE(i % 3, 0);
}

TEST(ColumnMinFilter, FilterToCloudAndBadColumnSize) {
  const auto cloud = randomCloud(2000, 5);
  ColumnMinFilter<pcl::PointXYZI> f;
  f.setInputCloud(cloud);
  pcl::Indices idx;
  f.filter(idx);
  CloudI out;
  f.filter(out);
  ASSERT_EQ(out.size(), idx.size());
  for (size_t k = 0; k < idx.size(); ++k) EXPECT_EQ(out[k].intensity, (*cloud)[size_t(idx[k])].intensity);

  f.setColumnSize(0.0);
  EXPECT_THROW(f.filter(idx), Error);
}

TEST(ColumnMinFilter, MatchesGridMinimumOnKittiScan) {
  TERRAMAP_REQUIRE_SHARED(path, "kitti_odometry_00/velodyne/000000.bin");
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in.good()) << path;
  auto cloud = std::make_shared<CloudI>();
  float rec[4];
  while (in.read(reinterpret_cast<char*>(rec), sizeof(rec))) {
    pcl::PointXYZI p;
    p.x = rec[0];
    p.y = rec[1];
    p.z = rec[2];
    p.intensity = rec[3];
    cloud->push_back(p);
  }
  ASSERT_GT(cloud->size(), 100000u);
  cloud->is_dense = false;
  ColumnMinFilter<pcl::PointXYZI> f;
  f.setInputCloud(cloud);
  f.setColumnSize(0.5);
  pcl::Indices ours;
  f.filter(ours);
  expectSameMinima(*cloud, ours, gridMinimum(cloud, allIndices(cloud->size()), 0.5f), 0.5);
  EXPECT_GT(ours.size(), 5000u);
}

}  // namespace
}  // namespace terramap
