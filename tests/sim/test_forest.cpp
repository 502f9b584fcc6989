// Tests of the forest simulator: determinism, LIDAR / camera truth agreement through the written
// calibration, the terrain slope bound, and the scanner layouts.
#include "terramap/sim/forest.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>

#include "terramap/core/error.hpp"
#include "terramap/io/calibration.hpp"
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
