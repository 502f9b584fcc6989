// The semantic voxel map (lib/mapping/semantic_map.hpp) and its picture (map_render.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/mapping/map_render.hpp"
#include "terramap/mapping/semantic_map.hpp"

using namespace terramap;

namespace {
/// A wall facing the camera at z (m): every pixel has depth z.
cv::Mat wall(float z) { return cv::Mat(480, 640, CV_32F, cv::Scalar(z)); }
cv::Mat colour(uint8_t b, uint8_t g, uint8_t r) { return cv::Mat(480, 640, CV_8UC3, cv::Scalar(b, g, r)); }
cv::Mat labels(uint8_t l) { return cv::Mat(480, 640, CV_8UC1, cv::Scalar(l)); }
}  // namespace

TEST(SemanticMap, VoxelCountOfAKnownPlane) {
  SemanticMapParams p;
  p.voxel_m = 0.1;
  p.pixel_stride = 1;
  SemanticVoxelMap map(p);
  const PinholeIntrinsics K;
  // The plane z = 2 m: x = 2 (u - 319.5) / 525 in [-1.217, 1.217] -> voxels -13 .. 12 (26);
  // y in [-0.912, 0.912] -> -10 .. 9 (20); one layer z = 20.
  map.integrate(colour(0, 0, 0), wall(2.0f), cv::Mat(), K, Eigen::Isometry3d::Identity());
  EXPECT_EQ(map.voxels(), 26u * 20u);
  const auto pts = map.points();
  ASSERT_EQ(pts.size(), 26u * 20u);
  uint64_t obs = 0;
  for (const auto& q : pts) {
    obs += q.observations;
    EXPECT_FLOAT_EQ(q.z, 2.0f);
    EXPECT_EQ(q.label, kMapUnknown);  // no labels given
  }
  EXPECT_EQ(obs, 640u * 480u);
  // The same plane seen again from 100 m along x: same voxel count, centroids moved.
  SemanticVoxelMap moved(p);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(100, 0, 0);
  moved.integrate(colour(0, 0, 0), wall(2.0f), cv::Mat(), K, T);
  EXPECT_EQ(moved.voxels(), 26u * 20u);
  // Stride 2 and a depth limit: points beyond max_depth_m are not fused.
  SemanticMapParams p2 = p;
  p2.pixel_stride = 2;
  p2.max_depth_m = 1.5;
  SemanticVoxelMap limited(p2);
  limited.integrate(colour(0, 0, 0), wall(2.0f), cv::Mat(), K, Eigen::Isometry3d::Identity());
  EXPECT_EQ(limited.voxels(), 0u);
  // NaN and 0 depths are skipped.
  cv::Mat d = wall(2.0f);
  d.rowRange(0, 240).setTo(0.f);
  d.at<float>(300, 300) = std::nanf("");
  SemanticVoxelMap half(p);
  half.integrate(colour(0, 0, 0), d, cv::Mat(), K, Eigen::Isometry3d::Identity());
  EXPECT_EQ(half.voxels(), 26u * 10u);
}

TEST(SemanticMap, VotesAndColours) {
  SemanticMapParams p;
  p.voxel_m = 0.1;
  SemanticVoxelMap map(p);
  const PinholeIntrinsics K;
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  // Frame 1: all road, colour (b, g, r) = (10, 20, 30); frames 2 and 3: the left half obstacle,
  // colour (30, 40, 51).
  map.integrate(colour(10, 20, 30), wall(2.0f), labels(kMapRoad), K, I);
  cv::Mat l = labels(kMapRoad);
  l.colRange(0, 320).setTo(kMapObstacle);
  map.integrate(colour(30, 40, 51), wall(2.0f), l, K, I);
  map.integrate(colour(30, 40, 51), wall(2.0f), l, K, I);
  // Frame 4: unknown labels do not vote.
  map.integrate(colour(30, 40, 51), wall(2.0f), labels(kMapUnknown), K, I);
  size_t left = 0, right = 0;
  for (const auto& q : map.points()) {
    if (q.x < -0.01f) {  // voxels fully left of the image centre column
      EXPECT_EQ(q.label, kMapObstacle) << q.x;
      ++left;
    } else if (q.x > 0.01f) {
      EXPECT_EQ(q.label, kMapRoad) << q.x;
      ++right;
    }
    // Mean colour of 1 part (10, 20, 30) and 3 parts (30, 40, 51), rounded.
    EXPECT_EQ(q.b, 25);
    EXPECT_EQ(q.g, 35);
    EXPECT_EQ(q.r, 46);  // (30 + 3 * 51) / 4 = 45.75
  }
  EXPECT_GT(left, 100u);
  EXPECT_GT(right, 100u);
  // Class colours of the paper (BGR): road blue, sidewalk green, obstacle red.
  const auto road = mapClassColorBgr(kMapRoad), side = mapClassColorBgr(kMapSidewalk), obst = mapClassColorBgr(kMapObstacle);
  EXPECT_GT(road[0], 200);
  EXPECT_LT(road[1] + road[2], 100);
  EXPECT_GT(side[1], 150);
  EXPECT_LT(side[0] + side[2], 100);
  EXPECT_GT(obst[2], 200);
  EXPECT_LT(obst[0] + obst[1], 100);
  EXPECT_STREQ(mapClassName(kMapRoad), "road");
  EXPECT_STREQ(mapClassName(kMapSidewalk), "sidewalk");
  EXPECT_STREQ(mapClassName(kMapObstacle), "obstacle");
  EXPECT_STREQ(mapClassName(kMapUnknown), "unknown");
  map.clear();
  EXPECT_EQ(map.voxels(), 0u);
}

TEST(SemanticMap, DeterministicSortedOutput) {
  const PinholeIntrinsics K;
  auto build = [&](bool reverse) {
    SemanticVoxelMap map;
    std::vector<Eigen::Isometry3d> poses;
    for (int k = 0; k < 4; ++k) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitY()).toRotationMatrix();
      T.translation() = Eigen::Vector3d(0.3 * k, 0, -0.2 * k);
      poses.push_back(T);
    }
    cv::Mat d(480, 640, CV_32F);
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u) d.at<float>(v, u) = 1.5f + 0.002f * u + 0.001f * v;
    for (int k = 0; k < 4; ++k) {
      const int i = reverse ? 3 - k : k;
      map.integrate(colour(uint8_t(50 * i), 80, 90), d, labels(uint8_t(i % 3)), K, poses[i]);
    }
    return map.points();
  };
  const auto a = build(false), b = build(false), c = build(true);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 1000u);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(MapPoint)), 0);
  // Another integration order: the same voxels in the same order (the means may differ in the last bit).
  ASSERT_EQ(a.size(), c.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].x, c[i].x, 1e-5);
    EXPECT_EQ(a[i].observations, c[i].observations);
  }
  // Sorted by voxel index, x first: the centroids' x never falls back by a voxel.
  for (size_t i = 1; i < a.size(); ++i) EXPECT_LE(a[i - 1].x, a[i].x + 0.02f + 1e-4f);
}

TEST(SemanticMap, IntegrateSpeedAndBadInput) {
  SemanticVoxelMap map;  // 2 cm voxels, stride 2
  const PinholeIntrinsics K;
  cv::Mat d(480, 640, CV_32F);
  for (int v = 0; v < 480; ++v)
    for (int u = 0; u < 640; ++u) d.at<float>(v, u) = 1.0f + 0.004f * u;
  std::vector<double> ms;
  for (int k = 0; k < 9; ++k) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation().x() = 0.05 * k;
    Timer t;
    map.integrate(colour(1, 2, 3), d, labels(kMapGround), K, T);
    ms.push_back(t.ms());
  }
  std::sort(ms.begin(), ms.end());
  std::printf("[ measure  ] integrate 640x480 stride 2, new voxels: median %.2f ms, %zu voxels\n", ms[4], map.voxels());
  ms.clear();
  for (int k = 0; k < 9; ++k) {  // the same view again: every voxel exists
    Timer t;
    map.integrate(colour(1, 2, 3), d, labels(kMapGround), K, Eigen::Isometry3d::Identity());
    ms.push_back(t.ms());
  }
  std::sort(ms.begin(), ms.end());
  std::printf("[ measure  ] integrate 640x480 stride 2, known voxels: median %.2f ms\n", ms[4]);
  EXPECT_GT(map.voxels(), 10000u);
  EXPECT_THROW(map.integrate(colour(1, 2, 3), cv::Mat(480, 640, CV_16UC1), cv::Mat(), K, Eigen::Isometry3d::Identity()), Error);
  EXPECT_THROW(map.integrate(colour(1, 2, 3).colRange(0, 320), d, cv::Mat(), K, Eigen::Isometry3d::Identity()), Error);
  EXPECT_THROW(map.integrate(colour(1, 2, 3), d, cv::Mat(480, 640, CV_32F), K, Eigen::Isometry3d::Identity()), Error);
  SemanticMapParams p;
  p.voxel_m = 0;
  EXPECT_THROW(SemanticVoxelMap bad(p), Error);
}

TEST(MapRender, PictureOfAGroundAndABox) {
  // Road on the plane y = 1 (y down: the ground 1 m below the first camera), a red box on it.
  std::vector<MapPoint> pts;
  for (int i = -100; i <= 100; ++i)
    for (int k = 0; k <= 300; ++k) {
      MapPoint q;
      q.x = 0.02f * i, q.y = 1.0f, q.z = 0.02f * k;
      q.label = kMapRoad;
      q.b = 100, q.g = 110, q.r = 120;
      pts.push_back(q);
    }
  for (int i = -10; i <= 10; ++i)
    for (int j = 0; j <= 25; ++j) {
      MapPoint q;
      q.x = 0.02f * i, q.y = 1.0f - 0.02f * j, q.z = 3.0f;
      q.label = kMapObstacle;
      pts.push_back(q);
    }
  MapRenderParams p;
  p.width = 640;
  p.height = 480;
  std::vector<Eigen::Vector3d> path = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 5)};
  const cv::Mat img = renderMap(pts, path, p);
  ASSERT_EQ(img.type(), CV_8UC3);
  ASSERT_EQ(img.size(), cv::Size(640, 480));
  int blue = 0, red = 0, yellow = 0;
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u) {
      const cv::Vec3b c = img.at<cv::Vec3b>(v, u);
      if (c[0] > 150 && c[1] < 60 && c[2] < 60) ++blue;
      if (c[2] > 150 && c[0] < 60 && c[1] < 60) ++red;
      if (c[1] > 150 && c[2] > 150 && c[0] < 80) ++yellow;
    }
  EXPECT_GT(blue, 0.3 * 640 * 480);  // the road fills much of the fitted view
  EXPECT_GT(red, 500);               // the box stands out
  EXPECT_GT(yellow, 100);            // the path
  EXPECT_EQ(img.at<cv::Vec3b>(479, 639), cv::Vec3b(32, 32, 32));  // background outside the map
  // Deterministic; true colours on request.
  EXPECT_EQ(cv::norm(img, renderMap(pts, path, p), cv::NORM_INF), 0);
  p.true_color = true;
  const cv::Mat tc = renderMap(pts, p);
  int grey = 0;
  for (int v = 0; v < tc.rows; ++v)
    for (int u = 0; u < tc.cols; ++u) {
      const cv::Vec3b c = tc.at<cv::Vec3b>(v, u);
      grey += c[2] > c[0] && c[0] > 50 && c[2] - c[0] <= 20;
    }
  EXPECT_GT(grey, 0.3 * 640 * 480);
  // An empty map is the background with a note; bad parameters throw.
  const cv::Mat empty = renderMap({}, p);
  EXPECT_EQ(empty.size(), cv::Size(640, 480));
  p.elevation_deg = 1;
  EXPECT_THROW(renderMap(pts, p), Error);
}
