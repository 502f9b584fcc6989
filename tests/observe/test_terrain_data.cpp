// Terrain data from observed paths (Yi, Song & Cho 2014 §3.4, eq. 5-7): a synthetic scene of four
// textured regions (grass, sidewalk, road, bricks) with hand-drawn path lines, checked region by
// region; determinism, one path class, no usable path, the fallback, bad input; and a simulated
// street against its terrain truth (background purity, then the terrain classifier's error).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <set>
#include <random>
#include <string>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/observe/terrain_data.hpp"
#include "terramap/sim/street.hpp"
#include "terramap/vision/terrain_classifier.hpp"

namespace terramap {
namespace {

// 320x240, bands by row: grass [0, 60), sidewalk [60, 110), road [110, 190), bricks [190, 240).
constexpr int kW = 320, kH = 240;
constexpr int kSidewalkTop = 60, kRoadTop = 110, kBricksTop = 190;
constexpr int kSidewalkLine = 85, kRoadLine = 150;

enum Region { kGrass, kSidewalkBand, kRoadBand, kBricks };
Region regionOfRow(int y) {
  return y < kSidewalkTop ? kGrass : y < kRoadTop ? kSidewalkBand : y < kBricksTop ? kRoadBand : kBricks;
}

cv::Mat makeScene(unsigned seed, bool uniform = false) {
  cv::Mat img(kH, kW, CV_8UC3);
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, 6.f);
  std::uniform_int_distribution<int> blade(0, 5);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      float b, g, r;
      const Region reg = uniform ? kSidewalkBand : regionOfRow(y);
      if (uniform) {
        b = g = r = 170;
      } else if (reg == kGrass) {  // green, speckled blades
        const float s = blade(rng) == 0 ? 45.f : 0.f;
        b = 40 + s; g = 130 + s; r = 50 + s;
      } else if (reg == kSidewalkBand) {  // light slabs with dark joints
        const bool joint = (y % 10 == 0) || (x % 16 == 0);
        b = g = r = joint ? 120.f : 185.f;
      } else if (reg == kRoadBand) {  // dark grey asphalt
        b = 78; g = 76; r = 74;
      } else {  // red bricks, light mortar, courses offset by half a brick
        const int course = (y - kBricksTop) / 6;
        const bool mortar = ((y - kBricksTop) % 6 == 0) || ((x + (course % 2) * 8) % 16 == 0);
        if (mortar) { b = 170; g = 180; r = 190; } else { b = 40; g = 50; r = 160; }
      }
      const float n = noise(rng);
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(b + n), cv::saturate_cast<uint8_t>(g + n),
                                          cv::saturate_cast<uint8_t>(r + n));
    }
  return img;
}

/// Pixel counts and spans (bounding-box diagonal / image diagonal) of hand-drawn maps.
void finishMaps(PathMaps& m) {
  auto stats = [](const cv::Mat& map, size_t& pixels, double& span) {
    pixels = 0;
    span = 0;
    if (map.empty()) return;
    pixels = size_t(cv::countNonZero(map));
    if (pixels == 0) return;
    std::vector<cv::Point> pts;
    cv::findNonZero(map, pts);
    const cv::Rect b = cv::boundingRect(pts);
    span = std::hypot(double(b.width - 1), double(b.height - 1)) / std::hypot(double(map.cols), double(map.rows));
  };
  stats(m.sidewalk, m.sidewalk_pixels, m.sidewalk_span);
  stats(m.road, m.road_pixels, m.road_span);
}

PathMaps makeMaps(bool sidewalk = true, bool road = true) {
  PathMaps m;
  m.sidewalk = cv::Mat::zeros(kH, kW, CV_8UC1);
  m.road = cv::Mat::zeros(kH, kW, CV_8UC1);
  if (sidewalk) cv::line(m.sidewalk, {0, kSidewalkLine}, {kW - 1, kSidewalkLine}, 255, 1);
  if (road) cv::line(m.road, {0, kRoadLine}, {kW - 1, kRoadLine}, 255, 1);
  finishMaps(m);
  return m;
}

/// The region a patch lies wholly in, or -1 when it straddles two.
int patchRegion(const TerrainPatch& p, int P = 12) {
  const Region a = regionOfRow(p.y), b = regionOfRow(p.y + P - 1);
  return a == b ? int(a) : -1;
}

bool coversRow(const TerrainPatch& p, int row, int P = 12) { return p.y <= row && row < p.y + P; }

TEST(TerrainData, PatchesComeFromTheirRegions) {
  const cv::Mat scene = makeScene(1);
  const PathMaps maps = makeMaps();
  TerrainDataParams p;
  // Eq. (5-7) with the gap unweighted (w = 1): on this clean scene no cluster of the path bands
  // passes. (The default w = 2, below, lets some through.)
  p.gap_weight = 1.0;
  TerrainDataResult r;
  const std::vector<TerrainPatch> patches = sampleTerrainData(scene, maps, PathParams{}, p, &r);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_TRUE(r.used[1] && r.used[2]);
  EXPECT_FALSE(r.fallback) << r.message;
  EXPECT_EQ(r.patches[1], 200u);
  EXPECT_EQ(r.patches[2], 200u);
  EXPECT_EQ(r.patches[0], 400u);
  EXPECT_EQ(patches.size(), 800u);
  EXPECT_EQ(r.candidates, 1500u);
  EXPECT_GE(r.clusters, 3u);
  EXPECT_GE(r.background_clusters, 1u);
  EXPECT_EQ(r.gaps.size(), r.clusters);
  EXPECT_GT(r.dist[1], 0.0);
  EXPECT_GT(r.dist[2], 0.0);
  size_t count[3] = {}, bg_in_path_band = 0, bg_in_bg_band = 0, bg_rows_in_bg = 0;
  std::set<std::pair<int, int>> positions[3];
  for (const TerrainPatch& t : patches) {
    ASSERT_LE(t.cls, 2);
    ++count[t.cls];
    EXPECT_TRUE(positions[t.cls].insert({t.x, t.y}).second) << "repeated position";
    EXPECT_GE(t.x, 0);
    EXPECT_GE(t.y, 0);
    EXPECT_LE(t.x + 12, kW);
    EXPECT_LE(t.y + 12, kH);
    const int reg = patchRegion(t);
    if (t.cls == kTerrainSidewalk) {
      EXPECT_EQ(reg, kSidewalkBand) << t.x << "," << t.y;
      EXPECT_TRUE(coversRow(t, kSidewalkLine));  // centred on the path
    } else if (t.cls == kTerrainRoad) {
      EXPECT_EQ(reg, kRoadBand) << t.x << "," << t.y;
      EXPECT_TRUE(coversRow(t, kRoadLine));
    } else {
      EXPECT_FALSE(coversRow(t, kSidewalkLine) || coversRow(t, kRoadLine)) << "candidate covers a path";
      bg_in_path_band += reg == kSidewalkBand || reg == kRoadBand;
      const Region centre = regionOfRow(t.y + 6);
      bg_in_bg_band += centre == kGrass || centre == kBricks;
      for (int y = t.y; y < t.y + 12; ++y) bg_rows_in_bg += regionOfRow(y) == kGrass || regionOfRow(y) == kBricks;
    }
  }
  EXPECT_EQ(count[0], 400u);
  EXPECT_EQ(bg_in_path_band, 0u) << "background patches wholly inside the sidewalk or road";
  // The others straddle a band edge (grass / sidewalk, road / bricks): mixed patches are far from
  // both path classes too. Most of the background patches' area is grass or bricks.
  const double area = double(bg_rows_in_bg) / (12.0 * 400);
  EXPECT_GE(double(bg_in_bg_band), 0.8 * 400) << "background patches centred in grass or bricks";
  EXPECT_GE(area, 0.8) << "share of the background patches' area in grass or bricks";
  std::printf("synthetic: %zu candidates, %zu clusters, %zu background clusters (%zu candidates), Dist S %.2f R %.2f, "
              "%zu of 400 background centred in grass/bricks (area share %.3f), %.1f ms (mean shift %.1f ms)\n",
              r.candidates, r.clusters, r.background_clusters, r.selected_candidates, r.dist[1], r.dist[2],
              bg_in_bg_band, area, r.ms, r.mean_shift_ms);
  // The default w = 2 (the paper's weight): more clusters pass, most still grass or bricks.
  TerrainDataResult r2;
  const std::vector<TerrainPatch> v2 = sampleTerrainData(scene, maps, PathParams{}, TerrainDataParams{}, &r2);
  ASSERT_EQ(r2.status, Status::kOk) << r2.message;
  EXPECT_GT(r2.background_clusters, r.background_clusters);
  size_t in_band = 0;
  for (const TerrainPatch& t : v2)
    if (t.cls == kTerrainBackground) in_band += patchRegion(t) == kSidewalkBand || patchRegion(t) == kRoadBand;
  EXPECT_EQ(r2.patches[0], 400u);
  EXPECT_LE(double(in_band), 0.2 * 400) << "w = 2: background patches wholly inside the sidewalk or road";
}

TEST(TerrainData, DeterministicPerSeed) {
  const cv::Mat scene = makeScene(2);
  const PathMaps maps = makeMaps();
  TerrainDataParams p;
  p.seed = 7;
  auto key = [](const std::vector<TerrainPatch>& v) {
    std::vector<std::array<int, 3>> k;
    for (const TerrainPatch& t : v) k.push_back({t.x, t.y, t.cls});
    return k;
  };
  const auto a = key(sampleTerrainData(scene, maps, PathParams{}, p));
  const auto b = key(sampleTerrainData(scene, maps, PathParams{}, p));
  EXPECT_EQ(a, b);
  p.seed = 8;
  const auto c = key(sampleTerrainData(scene, maps, PathParams{}, p));
  EXPECT_EQ(c.size(), a.size());
  EXPECT_NE(a, c);
}

TEST(TerrainData, OnePathClassUsesThatClassAlone) {
  const cv::Mat scene = makeScene(3);
  TerrainDataParams p;
  p.gap_weight = 1.0;  // eq. (5-7) unweighted, as PatchesComeFromTheirRegions
  {
    const PathMaps maps = makeMaps(true, false);
    TerrainDataResult r;
    const std::vector<TerrainPatch> v = sampleTerrainData(scene, maps, PathParams{}, p, &r);
    ASSERT_EQ(r.status, Status::kOk);
    EXPECT_TRUE(r.used[1]);
    EXPECT_FALSE(r.used[2]);
    EXPECT_EQ(r.patches[1], 200u);
    EXPECT_EQ(r.patches[2], 0u);
    EXPECT_EQ(r.patches[0], 400u);
    EXPECT_EQ(r.dist[2], 0.0);
    for (const auto& g : r.gaps) EXPECT_EQ(g[2], -1.0);
    size_t in_sidewalk = 0, in_road = 0;
    for (const TerrainPatch& t : v) {
      EXPECT_NE(t.cls, kTerrainRoad);
      if (t.cls != kTerrainBackground) continue;
      in_sidewalk += patchRegion(t) == kSidewalkBand;
      in_road += patchRegion(t) == kRoadBand;
    }
    EXPECT_EQ(in_sidewalk, 0u);
    EXPECT_GT(in_road, 0u) << "with no road path the road is as much background as the grass";
  }
  {
    const PathMaps maps = makeMaps(false, true);
    TerrainDataResult r;
    const std::vector<TerrainPatch> v = sampleTerrainData(scene, maps, PathParams{}, p, &r);
    ASSERT_EQ(r.status, Status::kOk);
    EXPECT_FALSE(r.used[1]);
    EXPECT_TRUE(r.used[2]);
    EXPECT_EQ(r.patches[1], 0u);
    EXPECT_EQ(r.patches[2], 200u);
    for (const TerrainPatch& t : v) {
      if (t.cls == kTerrainBackground) {
        EXPECT_NE(patchRegion(t), kRoadBand);
      }
    }
  }
}

TEST(TerrainData, NoUsablePathFails) {
  const cv::Mat scene = makeScene(4);
  PathMaps maps = makeMaps(false, false);
  cv::line(maps.sidewalk, {10, kSidewalkLine}, {60, kSidewalkLine}, 255, 1);  // 50 px: span 0.13 < 0.4
  finishMaps(maps);
  TerrainDataResult r;
  const std::vector<TerrainPatch> v = sampleTerrainData(scene, maps, PathParams{}, TerrainDataParams{}, &r);
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_NE(r.message.find("not enough paths observed"), std::string::npos) << r.message;
  EXPECT_TRUE(v.empty());
  EXPECT_EQ(r.patches[0] + r.patches[1] + r.patches[2], 0u);
  // The same short line counts once min_span allows it.
  PathParams lenient;
  lenient.min_span = 0.1;
  const std::vector<TerrainPatch> w = sampleTerrainData(scene, maps, lenient, TerrainDataParams{}, &r);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.patches[1], 51u);  // 51 pixels, distinct corners
  // No maps at all.
  PathMaps none;
  sampleTerrainData(scene, none, PathParams{}, TerrainDataParams{}, &r);
  EXPECT_EQ(r.status, Status::kFailed);
}

TEST(TerrainData, FallbackWhenNoClusterPasses) {
  // One texture everywhere (grey and noise): a wide kernel makes the candidates one cluster at
  // the sidewalk class's mean (small stray clusters of rare edge blocks dropped by min_cluster).
  const cv::Mat scene = makeScene(5, true);
  const PathMaps maps = makeMaps(true, false);
  TerrainDataParams p;
  p.mean_shift.bandwidth = 2.0;
  p.mean_shift.min_cluster = 20;
  TerrainDataResult r;
  const std::vector<TerrainPatch> v = sampleTerrainData(scene, maps, PathParams{}, p, &r);
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_TRUE(r.fallback);
  EXPECT_EQ(r.background_clusters, 0u);
  EXPECT_NE(r.message.find("no cluster"), std::string::npos) << r.message;
  EXPECT_EQ(r.patches[0], 400u);
  EXPECT_EQ(v.size(), 600u);
}

TEST(TerrainData, PatchCountsFollowParams) {
  const cv::Mat scene = makeScene(6);
  const PathMaps maps = makeMaps();
  TerrainDataParams p;
  p.sidewalk = 50;
  p.road = 1000;  // more than the 309 distinct positions of the line
  p.background = 30;
  p.candidates = 600;
  TerrainDataResult r;
  sampleTerrainData(scene, maps, PathParams{}, p, &r);
  EXPECT_EQ(r.patches[1], 50u);
  EXPECT_EQ(r.patches[2], 309u);
  EXPECT_EQ(r.patches[0], 30u);
  EXPECT_EQ(r.candidates, 600u);
}

TEST(TerrainData, BadInputThrows) {
  const cv::Mat scene = makeScene(7);
  const PathMaps maps = makeMaps();
  const TerrainDataParams p;
  EXPECT_THROW(sampleTerrainData(cv::Mat(), maps, PathParams{}, p), Error);
  cv::Mat grey;
  cv::cvtColor(scene, grey, cv::COLOR_BGR2GRAY);
  EXPECT_THROW(sampleTerrainData(grey, maps, PathParams{}, p), Error);
  PathMaps small = maps;
  small.road = cv::Mat::zeros(100, 100, CV_8UC1);
  EXPECT_THROW(sampleTerrainData(scene, small, PathParams{}, p), Error);
  PathMaps wrong_type = maps;
  wrong_type.sidewalk.convertTo(wrong_type.sidewalk, CV_16U);
  EXPECT_THROW(sampleTerrainData(scene, wrong_type, PathParams{}, p), Error);
  const cv::Mat tiny = scene(cv::Rect(0, 0, 8, 8)).clone();
  PathMaps tiny_maps;
  tiny_maps.sidewalk = cv::Mat(8, 8, CV_8UC1, cv::Scalar(255));
  finishMaps(tiny_maps);
  EXPECT_THROW(sampleTerrainData(tiny, tiny_maps, PathParams{}, p), Error);
  TerrainDataParams bad = p;
  bad.candidates = 0;
  EXPECT_THROW(sampleTerrainData(scene, maps, PathParams{}, bad), Error);
  bad = p;
  bad.lambda = 0;
  EXPECT_THROW(sampleTerrainData(scene, maps, PathParams{}, bad), Error);
  bad = p;
  bad.patch = 2;
  EXPECT_THROW(sampleTerrainData(scene, maps, PathParams{}, bad), Error);
  bad = p;
  bad.mean_shift.bandwidth = -1;
  EXPECT_THROW(sampleTerrainData(scene, maps, PathParams{}, bad), Error);
}

/// Paths drawn by hand from a street's truth, per column over the vertical runs of a class: the
/// middle of every sidewalk run at least a patch tall (people walk along the middle) and, of
/// every road run at least two patches tall, the points a quarter and three quarters across
/// (vehicles keep to their lanes).
PathMaps pathsFromTruth(const cv::Mat& truth) {
  PathMaps m;
  m.sidewalk = cv::Mat::zeros(truth.size(), CV_8UC1);
  m.road = cv::Mat::zeros(truth.size(), CV_8UC1);
  for (int x = 0; x < truth.cols; ++x)
    for (int y = 0; y < truth.rows;) {
      const int c = truth.at<uint8_t>(y, x);
      int e = y;
      while (e < truth.rows && truth.at<uint8_t>(e, x) == c) ++e;
      if (c == 1 && e - y >= 12) m.sidewalk.at<uint8_t>((y + e) / 2, x) = 255;
      if (c == 2 && e - y >= 24) {
        m.road.at<uint8_t>(y + (e - y) / 4, x) = 255;
        m.road.at<uint8_t>(y + 3 * (e - y) / 4, x) = 255;
      }
      y = e;
    }
  finishMaps(m);
  return m;
}

TEST(TerrainData, SimulatedStreetAgainstTruth) {
  // The street of `terramap simulate street --seed S` without movers (the scene MOG2's background
  // image gives) and its terrain truth. The background patches are checked against the truth,
  // then the terrain classifier trained on the patches classifies the scene.
  for (unsigned seed : {3u, 5u, 8u}) {
    sim::StreetParams sp;
    sp.seed = seed;
    sp.people_rate = sp.vehicle_rate = 0;
    const sim::StreetSimulator street(sp, 1);
    const cv::Mat truth = street.terrainTruth(), image = street.frame(0).image;
    const PathMaps maps = pathsFromTruth(truth);
    TerrainDataParams p;
    TerrainDataResult r;
    const std::vector<TerrainPatch> patches = sampleTerrainData(image, maps, PathParams{}, p, &r);
    ASSERT_EQ(r.status, Status::kOk) << r.message;
    EXPECT_FALSE(r.fallback) << r.message;
    size_t n[3] = {}, centre_ok[3] = {};
    for (const TerrainPatch& t : patches) {
      ++n[t.cls];
      centre_ok[t.cls] += truth.at<uint8_t>(t.y + p.patch / 2, t.x + p.patch / 2) == t.cls;
    }
    EXPECT_EQ(n[1], 200u);
    EXPECT_EQ(n[2], 200u);
    EXPECT_EQ(n[0], 400u);
    const double purity = double(centre_ok[0]) / double(std::max<size_t>(n[0], 1));
    EXPECT_GE(purity, 0.88) << "seed " << seed;
    EXPECT_EQ(centre_ok[1], n[1]);
    EXPECT_EQ(centre_ok[2], n[2]);
    TerrainModel model;
    const TerrainTrainResult tr = trainTerrainModel(image, patches, TerrainClassifierParams{}, model);
    ASSERT_EQ(tr.status, Status::kOk) << tr.message;
    const cv::Mat labels = classifyTerrainDense(image, model);
    const double error = double(cv::countNonZero(labels != truth)) / double(truth.total());
    EXPECT_LT(error, 0.08) << "seed " << seed;
    std::printf("street seed %u: %zu candidates, %zu clusters, %zu background clusters (%zu candidates); "
                "background patches in truth background %.3f; terrain error %.4f; sampling %.0f ms (mean shift %.0f ms)\n",
                seed, r.candidates, r.clusters, r.background_clusters, r.selected_candidates, purity, error, r.ms,
                r.mean_shift_ms);
  }
}

}  // namespace
}  // namespace terramap
