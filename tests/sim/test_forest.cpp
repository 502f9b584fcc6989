// Tests of the forest simulator: determinism, LIDAR / camera truth agreement through the written
// calibration, the terrain slope bound, and the scanner layouts.
#include "terramap/sim/forest.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "terramap/core/error.hpp"
#include "terramap/io/calibration.hpp"
#include "terramap/sim/rgbd.hpp"
#include "terramap/sim/sim_settings.hpp"
#include "terramap/sim/street.hpp"
#include "settings_check.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

using sim::ForestFrame;
using sim::ForestParams;
using sim::ForestSimulator;

ForestParams smallParams(unsigned seed) {
  ForestParams p;
  p.seed = seed;
  p.image_width = 320;
  p.image_height = 240;
  p.fx = p.fy = 210;
  p.azimuth_steps = 512;
  return p;
}

bool sameFrame(const ForestFrame& a, const ForestFrame& b) {
  return a.scan.size() == b.scan.size() &&
         std::memcmp(a.scan.points.data(), b.scan.points.data(), a.scan.size() * sizeof(Point)) == 0 &&
         a.labels == b.labels && cv::countNonZero(a.truth != b.truth) == 0 &&
         cv::norm(a.image, b.image, cv::NORM_INF) == 0 && a.T_world_lidar.matrix() == b.T_world_lidar.matrix();
}

TEST(SimulateSettings, EachSceneBindsItsSettingsToItsFields) {
  // simulate's flags come from one description; each scene binds the settings it takes.
  // Each scene's table holds every setting of its Params; the ones `simulate` takes as flags are
  // described as simulateSettingInfo() describes them.
  const auto described = [](const auto& table) {
    std::vector<SettingInfo> d;
    for (const auto& s : table) {
      const auto i = std::find_if(sim::simulateSettingInfo().begin(), sim::simulateSettingInfo().end(),
                                  [&](const SettingInfo& x) { return x.key == s.key; });
      d.push_back(i != sim::simulateSettingInfo().end() ? *i : SettingInfo(s));
    }
    return d;
  };
  for (const SettingInfo& flag : sim::simulateSettingInfo())
    EXPECT_NE(findSetting(sim::forestSettings(), flag.key), nullptr) << flag.key;
  EXPECT_EQ(sim::forestSettings().size(), 20u);  // seed, lidar, undergrowth and the scene's 17 others
  EXPECT_EQ(sim::streetSettings().size(), 6u);
  EXPECT_EQ(sim::rgbdSettings().size(), 5u);
  testing::expectBoundToTheirFields(sim::forestSettings(), described(sim::forestSettings()), sim::ForestParams{});
  testing::expectBoundToTheirFields(sim::streetSettings(), described(sim::streetSettings()), sim::StreetParams{});
  testing::expectBoundToTheirFields(sim::rgbdSettings(), described(sim::rgbdSettings()), sim::RgbdParams{});
  sim::ForestParams p;
  findSetting(sim::forestSettings(), "lidar")->set(p, parseSettingFlag(*findSetting(sim::forestSettings(), "lidar"), "tilting"));
  EXPECT_EQ(p.lidar, sim::ForestParams::Lidar::kTilting2D);
}

TEST(ForestSim, SameSeedSameFrames) {
  const ForestSimulator s1(smallParams(5), 3), s2(smallParams(5), 3), s3(smallParams(6), 3);
  EXPECT_TRUE(sameFrame(s1.frame(2), s2.frame(2)));
  EXPECT_FALSE(sameFrame(s1.frame(2), s3.frame(2)));
  EXPECT_FALSE(sameFrame(s1.frame(1), s1.frame(2)));
  EXPECT_THROW(s1.frame(3), Error);
  EXPECT_THROW(ForestSimulator(smallParams(1), 0), Error);
  ForestParams bad = smallParams(1);
  bad.max_slope_deg = 45;
  EXPECT_THROW(bad.validate(), Error);
}

TEST(ForestSim, LidarLabelsAgreeWithPixelTruthThroughCalibYaml) {
  const ForestSimulator s(smallParams(3), 4);
  testing::TempDir dir("forest_calib");
  io::writeCalibrationYaml(dir / "calib.yaml", s.camera());
  const CameraModel cam = io::readCalibrationYaml(dir / "calib.yaml");
  size_t in_view = 0, agree = 0;
  std::set<uint32_t> seen;
  for (int k = 0; k < 4; ++k) {
    const ForestFrame f = s.frame(k);
    ASSERT_EQ(f.labels.size(), f.scan.size());
    ASSERT_EQ(f.truth.size(), cv::Size(320, 240));
    for (size_t i = 0; i < f.scan.size(); ++i) {
      const Point& p = f.scan.points[i];
      if (f.labels[i] == sim::kUnknown) {
        EXPECT_TRUE(p.x == 0 && p.y == 0 && p.z == 0);
        continue;
      }
      seen.insert(f.labels[i]);
      Eigen::Vector2d px;
      double depth = 0;
      if (!cam.project(Eigen::Vector3d(p.x, p.y, p.z), px, depth)) continue;
      const int u = int(std::lround(px.x())), v = int(std::lround(px.y()));
      if (u < 0 || v < 0 || u >= cam.width || v >= cam.height) continue;
      ++in_view;
      agree += f.truth.at<uint8_t>(v, u) == f.labels[i];
    }
  }
  ASSERT_GT(in_view, 5000u);
  const double share = double(agree) / double(in_view);
  std::printf("forest: %zu LIDAR points in view, label = pixel truth for %.4f\n", in_view, share);
  EXPECT_GE(share, 0.97);
  for (uint32_t c : {sim::kSoil, sim::kGrass, sim::kTrunk, sim::kBush}) EXPECT_TRUE(seen.count(c)) << "class " << c;
}

TEST(ForestSim, SlopeBoundAndScanners) {
  ForestParams p = smallParams(2);
  const ForestSimulator spin(p, 30);
  for (int k = 0; k < 30; k += 3) {
    const Eigen::Vector3d z = spin.frame(k).T_world_lidar.linear().col(2);
    EXPECT_LE(std::acos(std::min(1.0, z.z())) * 180.0 / M_PI, 15.0) << "frame " << k;
  }
  EXPECT_EQ(spin.frame(0).scan.size(), 64u * 512u);
  // The robot moves about 1 m a frame (the LIDAR sits 1.6 m up the tilting body axis).
  const double step = (spin.frame(1).T_world_lidar.translation() - spin.frame(0).T_world_lidar.translation()).head<2>().norm();
  EXPECT_GT(step, 0.7);
  EXPECT_LT(step, 1.4);
  p.lidar = ForestParams::Lidar::kTilting2D;
  const ForestSimulator tilt(p, 1);
  const ForestFrame f = tilt.frame(0);
  EXPECT_EQ(f.scan.size(), 64u * 181u);
  size_t ground = 0;
  for (uint32_t l : f.labels) ground += l == sim::kSoil || l == sim::kGrass;
  EXPECT_GT(ground, f.labels.size() / 4);
}

}  // namespace
}  // namespace terramap

#include "terramap/sim/rgbd.hpp"

namespace terramap {
namespace {

TEST(RgbdSim, DeterministicDepthMatchesGeometry) {
  sim::RgbdParams p;
  p.seed = 3;
  const sim::RgbdSimulator a(p, 3), b(p, 3);
  const sim::RgbdFrame f = a.frame(2), g = b.frame(2);
  EXPECT_EQ(cv::norm(f.rgb, g.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(f.depth, g.depth, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::countNonZero(f.terrain != g.terrain), 0);
  EXPECT_EQ(f.rgb.size(), cv::Size(640, 480));
  EXPECT_EQ(f.depth.type(), CV_16UC1);
  EXPECT_NEAR(f.stamp - a.frame(1).stamp, 1.0 / 30.0, 1e-9);
  // Road pixels: the measured depth is the camera z of the ray's hit on the plane z = 0, within
  // the noise model; holes are 0.
  const Eigen::Matrix3d R = f.T_world_cam.linear();
  const Eigen::Vector3d o = f.T_world_cam.translation();
  size_t road = 0, checked = 0, holes = 0;
  for (int v = 240; v < 480; v += 7)
    for (int u = 0; u < 640; u += 11) {
      if (f.terrain.at<uint8_t>(v, u) != 2) continue;
      ++road;
      const uint16_t raw = f.depth.at<uint16_t>(v, u);
      if (raw == 0) { ++holes; continue; }
      const Eigen::Vector3d d = R * Eigen::Vector3d((u - 319.5) / 525.0, (v - 239.5) / 525.0, 1.0);
      const double t = -o.z() / d.z();  // d's camera z is 1, so t is the camera depth
      const double sigma = 0.0012 + 0.0019 * (t - 0.4) * (t - 0.4);
      EXPECT_NEAR(raw / sim::RgbdSimulator::kDepthFactor, t, 5 * sigma + 1e-3) << u << "," << v;
      ++checked;
    }
  EXPECT_GT(road, 300u);
  EXPECT_GT(checked, road / 2);
  std::set<int> ids;
  for (int v = 0; v < 480; v += 4)
    for (int u = 0; u < 640; u += 4) ids.insert(f.terrain.at<uint8_t>(v, u));
  EXPECT_EQ(ids, (std::set<int>{0, 1, 2}));
  EXPECT_THROW(sim::RgbdSimulator(p, 0), Error);
}

}  // namespace
}  // namespace terramap

#include "terramap/sim/street.hpp"

namespace terramap {
namespace {

TEST(StreetSim, DeterministicBoxesOnTheirTerrain) {
  sim::StreetParams p;
  p.seed = 4;
  const sim::StreetSimulator a(p, 12), b(p, 12);
  const cv::Mat terrain = a.terrainTruth();
  std::set<int> ids;
  for (int v = 0; v < terrain.rows; v += 3)
    for (int u = 0; u < terrain.cols; u += 3) ids.insert(terrain.at<uint8_t>(v, u));
  EXPECT_EQ(ids, (std::set<int>{0, 1, 2}));
  const sim::StreetFrame f = a.frame(11), g = b.frame(11);
  EXPECT_EQ(cv::norm(f.image, g.image, cv::NORM_INF), 0.0);
  ASSERT_EQ(f.objects.size(), g.objects.size());
  size_t people = 0, vehicles = 0, people_ok = 0, vehicles_ok = 0;
  for (int k = 0; k < 12; k += 3) {
    for (const sim::StreetObject& o : a.frame(k).objects) {
      ASSERT_GT(o.box.area(), 0);
      EXPECT_TRUE((o.box & cv::Rect(0, 0, a.width(), a.height())) == o.box);
      EXPECT_LE(o.visible_pixels, o.box.area());
      EXPECT_GT(o.visible_pixels, 0);
      if (o.box.y + o.box.height >= a.height() - 1 || o.box.x == 0 || o.box.x + o.box.width >= a.width()) continue;  // cut
      // The box's bottom centre lies near the object's foot: sidewalk or road for people, road for vehicles.
      const int t = terrain.at<uint8_t>(o.box.y + o.box.height - 2, o.box.x + o.box.width / 2);
      if (o.cls == 0) { ++people; people_ok += t == 1 || t == 2; }
      else { ++vehicles; vehicles_ok += t == 2; }
    }
  }
  ASSERT_GT(people, 10u);
  EXPECT_GE(double(people_ok) / double(people), 0.9);
  if (vehicles > 0) {
    EXPECT_GE(double(vehicles_ok) / double(vehicles), 0.8);
  }
  EXPECT_THROW(sim::StreetSimulator(p, 0), Error);
}

}  // namespace
}  // namespace terramap
