// Tests of terramap::Tin (Zhou et al. 2012 eq. 13-15) and the eq. 16 three-way label.
#include "terramap/geometry/tin.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include "terramap/core/error.hpp"

namespace terramap {
namespace {

double plane(double x, double y) { return 0.1 * x - 0.2 * y + 3.0; }

/// Vertices on the plane over [0, 10]^2: the four corners, then jittered interior points.
std::vector<Point> planeVertices(size_t n_interior, uint32_t seed) {
  std::vector<Point> v;
  for (float x : {0.f, 10.f})
    for (float y : {0.f, 10.f}) v.push_back({x, y, float(plane(x, y)), 0.f});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.05f, 9.95f);
  for (size_t k = 0; k < n_interior; ++k) {
    const float x = u(rng), y = u(rng);
    v.push_back({x, y, float(plane(x, y)), 0.f});
  }
  return v;
}

struct Query {
  float x, y, z, h;
};

std::vector<Query> queriesInside(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.01f, 9.99f), h(-2.f, 2.f);
  std::vector<Query> q;
  for (size_t k = 0; k < n; ++k) {
    const float x = u(rng), y = u(rng), hh = h(rng);
    q.push_back({x, y, float(plane(x, y) + hh), hh});
  }
  return q;
}

TEST(Tin, HeightAbovePlaneInsideHull) {
  const auto verts = planeVertices(300, 1);
  Tin tin;
  tin.build(verts);
  EXPECT_EQ(tin.numVertices(), verts.size());
  // 2n - 2 - h triangles for n points with h on the hull (the 4 corners).
  EXPECT_EQ(tin.numTriangles(), 2 * verts.size() - 2 - 4);
  for (const Query& q : queriesInside(2000, 2)) {
    const TinHeight h = tin.height(q.x, q.y, q.z);
    ASSERT_TRUE(h.inside) << q.x << " " << q.y;
    // z is stored in float: compare against the float z minus the exact plane.
    EXPECT_NEAR(h.height, double(q.z) - plane(q.x, q.y), 1e-4) << q.x << " " << q.y;
    EXPECT_NEAR(h.height, q.h, 1e-4);
    EXPECT_EQ(h.hull_dist, 0.f);
  }
  // On a vertex and on the hull boundary: inside, height = z - plane.
  const TinHeight hv = tin.height(verts[7].x, verts[7].y, verts[7].z + 1.f);
  EXPECT_TRUE(hv.inside);
  EXPECT_NEAR(hv.height, 1.f, 1e-4);
  const TinHeight hb = tin.height(5.f, 0.f, float(plane(5, 0)) - 0.5f);
  EXPECT_TRUE(hb.inside);
  EXPECT_NEAR(hb.height, -0.5f, 1e-4);
}

TEST(Tin, FastPathEqualsLocateInRandomAndSortedOrder) {
  const auto verts = planeVertices(500, 3);
  Tin tin;
  tin.build(verts);
  auto q = queriesInside(10000, 4);
  // Some queries outside the hull too.
  for (size_t k = 0; k < q.size(); k += 37) q[k].x += 12.f;
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1)
      std::sort(q.begin(), q.end(), [](const Query& a, const Query& b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
    Tin ref;
    ref.build(verts);
    // One cache slot per 1 m cell, like the pipeline's per-column cache; and one shared slot.
    std::vector<int32_t> slots(400, -1);
    int32_t shared = -1;
    size_t inside = 0;
    for (const Query& p : q) {
      const TinHeight a = ref.height(p.x, p.y, p.z);
      const int cell = std::clamp(int(p.x), 0, 19) + 20 * std::clamp(int(p.y), 0, 19);
      const TinHeight b = tin.height(p.x, p.y, p.z, slots[size_t(cell)]);
      const TinHeight c = tin.height(p.x, p.y, p.z, shared);
      // The fast path evaluates the same plane as pa x + pb y + pc, the locate path as
      // (D - A x - B y) / C: a handful of the 40000 heights differ in the last float bit.
      for (const TinHeight& f : {b, c}) {
        ASSERT_EQ(f.inside, a.inside) << "pass " << pass << " at " << p.x << " " << p.y;
        EXPECT_FLOAT_EQ(f.height, a.height) << "pass " << pass << " at " << p.x << " " << p.y;
        EXPECT_FLOAT_EQ(f.hull_dist, a.hull_dist);
      }
      inside += a.inside;
    }
    EXPECT_GT(inside, 9000u);
    EXPECT_LT(inside, 10000u);
  }
}

TEST(Tin, StaleOrOutOfRangeLookingSlotStillCorrect) {
  const auto verts = planeVertices(200, 5);
  Tin tin;
  tin.build(verts);
  // A slot from another TIN (a face id that exists here but is far away).
  int32_t slot = int32_t(tin.numTriangles()) - 1;
  const TinHeight h = tin.height(1.f, 1.f, float(plane(1, 1)) + 0.25f, slot);
  EXPECT_TRUE(h.inside);
  EXPECT_NEAR(h.height, 0.25f, 1e-4);
  EXPECT_GE(slot, 0);
  EXPECT_LT(slot, int32_t(tin.numTriangles()));
}

TEST(Tin, OutsideHullUsesNearestVertex) {
  const auto verts = planeVertices(100, 6);
  Tin tin;
  tin.build(verts);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-20.f, 30.f);
  size_t outside = 0;
  for (int k = 0; k < 500; ++k) {
    const float x = u(rng), y = u(rng), z = u(rng);
    if (x >= 0 && x <= 10 && y >= 0 && y <= 10) continue;
    ++outside;
    double best = std::numeric_limits<double>::infinity();
    float bz = 0;
    for (const Point& v : verts) {
      const double d = std::hypot(double(x) - v.x, double(y) - v.y);
      if (d < best) { best = d; bz = v.z; }
    }
    for (int path = 0; path < 2; ++path) {
      int32_t slot = -1;
      const TinHeight h = path ? tin.height(x, y, z, slot) : tin.height(x, y, z);
      EXPECT_FALSE(h.inside);
      EXPECT_NEAR(h.hull_dist, best, 1e-4) << x << " " << y;
      EXPECT_NEAR(h.height, z - bz, 1e-4);
    }
  }
  EXPECT_GT(outside, 300u);
  // Just outside an edge: the distance is to the nearest vertex, not to the edge.
  const TinHeight h = tin.height(5.f, -1.f, 0.f);
  EXPECT_FALSE(h.inside);
  EXPECT_GT(h.hull_dist, 1.f);
}

TEST(Tin, DegenerateInputsHaveNoTriangles) {
  Tin tin;
  // No vertex at all.
  tin.build({});
  EXPECT_EQ(tin.numVertices(), 0u);
  EXPECT_EQ(tin.numTriangles(), 0u);
  EXPECT_TRUE(tin.triangles().empty());
  TinHeight h = tin.height(1.f, 2.f, 3.f);
  EXPECT_FALSE(h.inside);
  EXPECT_TRUE(std::isnan(h.height));
  EXPECT_TRUE(std::isinf(h.hull_dist));
  int32_t slot = -1;
  h = tin.height(1.f, 2.f, 3.f, slot);
  EXPECT_TRUE(std::isnan(h.height));

  // One and two vertices.
  tin.build({{1.f, 1.f, 2.f, 0.f}});
  EXPECT_EQ(tin.numTriangles(), 0u);
  h = tin.height(4.f, 5.f, 3.f);
  EXPECT_FALSE(h.inside);
  EXPECT_FLOAT_EQ(h.height, 1.f);
  EXPECT_FLOAT_EQ(h.hull_dist, 5.f);

  tin.build({{0.f, 0.f, 1.f, 0.f}, {10.f, 0.f, 5.f, 0.f}});
  EXPECT_EQ(tin.numVertices(), 2u);
  EXPECT_EQ(tin.numTriangles(), 0u);
  EXPECT_TRUE(tin.triangles().empty());
  h = tin.height(7.f, 4.f, 6.f);
  EXPECT_FALSE(h.inside);
  EXPECT_FLOAT_EQ(h.height, 1.f);    // nearest vertex (10, 0, 5)
  EXPECT_FLOAT_EQ(h.hull_dist, 5.f);  // hypot(3, 4)
  slot = -1;
  h = tin.height(7.f, 4.f, 6.f, slot);
  EXPECT_FLOAT_EQ(h.height, 1.f);
  EXPECT_FLOAT_EQ(h.hull_dist, 5.f);

  // Five collinear vertices.
  std::vector<Point> line;
  for (int k = 0; k < 5; ++k) line.push_back({float(k), float(2 * k), float(k) * 0.5f, 0.f});
  tin.build(line);
  EXPECT_EQ(tin.numVertices(), 5u);
  EXPECT_EQ(tin.numTriangles(), 0u);
  EXPECT_TRUE(tin.triangles().empty());
  h = tin.height(3.f, 6.f, 4.f);  // on vertex 3 (z 1.5)
  EXPECT_FALSE(h.inside);
  EXPECT_FLOAT_EQ(h.height, 2.5f);
  EXPECT_FLOAT_EQ(h.hull_dist, 0.f);
  h = tin.height(-3.f, 4.f, 0.f);  // nearest is vertex 1 (1, 2): hypot(4, 2)
  EXPECT_NEAR(h.hull_dist, std::hypot(4.0, 2.0), 1e-5);
  EXPECT_FLOAT_EQ(h.height, -0.5f);
}

TEST(Tin, TrianglesAreValidAndTileTheHull) {
  const auto verts = planeVertices(250, 8);
  Tin tin;
  tin.build(verts);
  const auto tris = tin.triangles();
  ASSERT_EQ(tris.size(), tin.numTriangles());
  ASSERT_EQ(tin.vertices().size(), verts.size());
  std::set<uint32_t> used;
  double area = 0;
  for (const auto& t : tris) {
    for (uint32_t i : t) {
      ASSERT_LT(i, verts.size());
      used.insert(i);
    }
    EXPECT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    const Point &a = verts[t[0]], &b = verts[t[1]], &c = verts[t[2]];
    const double cross = (double(b.x) - a.x) * (double(c.y) - a.y) - (double(b.y) - a.y) * (double(c.x) - a.x);
    EXPECT_GT(cross, 0.0) << "triangles are counter-clockwise and non-degenerate";
    area += 0.5 * cross;
  }
  EXPECT_EQ(used.size(), verts.size());
  EXPECT_NEAR(area, 100.0, 1e-6);
  // Every vertex's own height above the TIN is 0.
  for (const Point& v : verts) EXPECT_NEAR(tin.height(v.x, v.y, v.z).height, 0.f, 1e-5);
}

TEST(Tin, DuplicateXYKeepsTheFirst) {
  // Vertices 0..3: the unit square corners; vertex 4 duplicates vertex 0 in x-y at another z.
  const std::vector<Point> verts{{0.f, 0.f, 1.f, 0.f}, {4.f, 0.f, 1.f, 0.f}, {0.f, 4.f, 1.f, 0.f},
                                 {4.f, 4.f, 1.f, 0.f}, {0.f, 0.f, 9.f, 0.f}, {2.f, 2.f, 1.f, 0.f}};
  Tin tin;
  tin.build(verts);
  EXPECT_EQ(tin.numVertices(), 5u);
  EXPECT_NEAR(tin.height(0.f, 0.f, 1.f).height, 0.f, 1e-6);  // the first (z 1) is kept
  for (const auto& t : tin.triangles())
    for (uint32_t i : t) EXPECT_NE(i, 4u) << "triangles reference the dropped duplicate";
}

TEST(Tin, MoveKeepsTheTriangulation) {
  Tin a;
  a.build(planeVertices(50, 9));
  const size_t nt = a.numTriangles();
  Tin b(std::move(a));
  EXPECT_EQ(b.numTriangles(), nt);
  EXPECT_NEAR(b.height(5.f, 5.f, float(plane(5, 5)) + 1.f).height, 1.f, 1e-4);
  Tin c;
  c = std::move(b);
  EXPECT_EQ(c.numTriangles(), nt);
  // Rebuilding replaces everything.
  c.build({{0.f, 0.f, 0.f, 0.f}, {1.f, 0.f, 0.f, 0.f}, {0.f, 1.f, 0.f, 0.f}});
  EXPECT_EQ(c.numTriangles(), 1u);
  EXPECT_EQ(c.vertices().size(), 3u);
}

// ---- eq. 16 ------------------------------------------------------------------------------

TEST(TinThreeWay, Eq16Thresholds) {
  TinLabelParams p;  // T1 = 1.0, T2 = 0.01
  EXPECT_DOUBLE_EQ(p.t1, 1.0);
  EXPECT_DOUBLE_EQ(p.t2, 0.01);
  EXPECT_EQ(tinThreeWay(-5.f, p), 1);
  EXPECT_EQ(tinThreeWay(0.f, p), 1);
  // Exactly at T2: ground (float(0.01) is just below 0.01; at or below T2 is ground).
  EXPECT_EQ(tinThreeWay(0.01f, p), 1);
  EXPECT_EQ(tinThreeWay(0.0100001f, p), 0);
  EXPECT_EQ(tinThreeWay(0.5f, p), 0);
  EXPECT_EQ(tinThreeWay(std::nextafter(1.f, 0.f), p), 0);
  // Exactly at T1: non-ground.
  EXPECT_EQ(tinThreeWay(1.f, p), -1);
  EXPECT_EQ(tinThreeWay(7.f, p), -1);
  // Thresholds exact in float: both boundaries exact.
  TinLabelParams q{0.5, 0.25};
  EXPECT_EQ(tinThreeWay(0.25f, q), 1);
  EXPECT_EQ(tinThreeWay(std::nextafter(0.25f, 1.f), q), 0);
  EXPECT_EQ(tinThreeWay(std::nextafter(0.5f, 0.f), q), 0);
  EXPECT_EQ(tinThreeWay(0.5f, q), -1);
}

TEST(TinThreeWay, ValidateRejectsT1NotAboveT2) {
  EXPECT_NO_THROW(TinLabelParams{}.validate());
  EXPECT_NO_THROW((TinLabelParams{0.02, 0.01}.validate()));
  EXPECT_THROW((TinLabelParams{0.5, 0.5}.validate()), Error);
  EXPECT_THROW((TinLabelParams{0.01, 1.0}.validate()), Error);
  EXPECT_THROW((TinLabelParams{std::numeric_limits<double>::quiet_NaN(), 0.01}.validate()), Error);
  EXPECT_THROW((TinLabelParams{std::numeric_limits<double>::infinity(), 0.01}.validate()), Error);
}

}  // namespace
}  // namespace terramap

// ---- progressive TIN densification ---------------------------------------------------------

namespace terramap {
namespace {

TEST(TinDensify, AcceptsPlanePointsRejectsBumps) {
  // Initial TIN: the 4 corners of a 20 x 20 m plane z = 0.1 x. Candidates: plane points on a
  // 1 m lattice (all must join) and points 3 m above it (none may join: 3 m > max_dist).
  std::vector<Point> initial = {{0, 0, 0, 0}, {20, 0, 2, 0}, {0, 20, 0, 0}, {20, 20, 2, 0}};
  std::vector<Point> cand;
  std::vector<int> is_bump;
  for (int i = 1; i < 20; ++i)
    for (int j = 1; j < 20; ++j) {
      const bool bump = (i % 5 == 0 && j % 5 == 0);
      const float x = float(i) + 0.3f, y = float(j) + 0.2f;
      cand.push_back({x, y, 0.1f * x + (bump ? 3.f : 0.f), 0});
      is_bump.push_back(bump);
    }
  TinDensifyParams p;
  p.max_dist = 1.0;
  p.max_angle = 20.0;
  const std::vector<uint8_t> ok = densifyTin(initial, cand, p);
  ASSERT_EQ(ok.size(), cand.size());
  for (size_t k = 0; k < cand.size(); ++k) EXPECT_EQ(int(ok[k]), is_bump[k] ? 0 : 1) << k;
}

TEST(TinDensify, AngleCriterionStopsASteepStep) {
  // A point 0.5 m above the plane (within max_dist 1 m) but only 1 m from a corner: the angle
  // to that corner is asin(0.5 / 1.118) = 26.6 degrees > 15, so it must not join.
  std::vector<Point> initial = {{0, 0, 0, 0}, {10, 0, 0, 0}, {0, 10, 0, 0}, {10, 10, 0, 0}};
  std::vector<Point> cand = {{1, 0.5f, 0.5f, 0}, {5, 5, 0.05f, 0}};
  TinDensifyParams p;
  p.max_dist = 1.0;
  p.max_angle = 15.0;
  const auto ok = densifyTin(initial, cand, p);
  EXPECT_EQ(ok[0], 0);
  EXPECT_EQ(ok[1], 1);
  p.max_angle = 30.0;  // now the step is allowed
  EXPECT_EQ(densifyTin(initial, cand, p)[0], 1);
}

TEST(TinDensify, InvalidParamsThrowAndDegenerateInitialAcceptsNothing) {
  TinDensifyParams p;
  p.max_angle = 95;
  EXPECT_THROW(densifyTin({}, {}, p), Error);
  p = TinDensifyParams{};
  p.max_dist = 0;
  EXPECT_THROW(densifyTin({}, {}, p), Error);
  const auto ok = densifyTin({{0, 0, 0, 0}, {1, 1, 0, 0}}, {{0.5f, 0.5f, 0, 0}}, TinDensifyParams{});
  EXPECT_EQ(ok[0], 0);  // two initial points make no triangle
}

}  // namespace
}  // namespace terramap
