// Tests of the forest simulator's dense undergrowth (issue 21 part 5): its share of the image
// below the horizon, the robot's path kept drivable (LIDAR labels and pixel truth), determinism,
// and the default scene unchanged (against the params without the field set, and a checksum of
// a default frame computed with the simulator before the undergrowth existed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "terramap/core/timer.hpp"
#include "terramap/io/image.hpp"
#include "terramap/sim/forest.hpp"

namespace terramap {
namespace {

using sim::ForestFrame;
using sim::ForestParams;
using sim::ForestSimulator;

ForestParams smallParams(unsigned seed, bool dense) {
  ForestParams p;
  p.seed = seed;
  p.image_width = 320;
  p.image_height = 240;
  p.fx = p.fy = 210;
  p.azimuth_steps = 512;
  if (dense) p.undergrowth = ForestParams::Undergrowth::kDense;
  return p;
}

/// FNV-1a 64 over the frame's image, truth, scan (x, y, z, intensity) and labels.
uint64_t checksum(const ForestFrame& f) {
  uint64_t h = 1469598103934665603ULL;
  auto add = [&h](const void* data, size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ULL;
  };
  for (int v = 0; v < f.image.rows; ++v) add(f.image.ptr(v), size_t(f.image.cols) * 3);
  for (int v = 0; v < f.truth.rows; ++v) add(f.truth.ptr(v), size_t(f.truth.cols));
  for (const Point& p : f.scan.points) {
    const float q[4] = {p.x, p.y, p.z, p.intensity};
    add(q, sizeof q);
  }
  add(f.labels.data(), f.labels.size() * sizeof(uint32_t));
  return h;
}

bool undergrowthClass(int id) {
  return id == sim::kBush || id == sim::kLog || id == sim::kRock || id == sim::kTallGrass;
}

struct Coverage {
  double undergrowth = 0;  ///< bush, log, rock, tall grass pixels / pixels below the horizon
  double obstacles = 0;    ///< every obstacle class / pixels below the horizon
  size_t below = 0;        ///< pixels below the horizon
};

/// Below the horizon: pixels whose ray points below the horizontal plane of the world (the
/// camera's rays undistorted as the simulator casts them: eq. (4) inverted by fixed-point
/// iteration). CV_8UC1, 1 below.
cv::Mat belowHorizon(const ForestSimulator& s, const ForestFrame& f) {
  const CameraModel& c = s.camera();
  const Eigen::Matrix3d Rwc = f.T_world_lidar.linear() * c.R_cam_lidar.transpose();
  cv::Mat below(c.height, c.width, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const double xd = (u - c.cx) / c.fx, yd = (v - c.cy) / c.fy;
      double x = xd, y = yd;
      for (int it = 0; it < 30; ++it) {
        const double r2 = x * x + y * y, g = 1 + c.k1 * r2 + c.k2 * r2 * r2;
        x = xd / g;
        y = yd / g;
      }
      below.at<uint8_t>(v, u) = (Rwc * Eigen::Vector3d(x, y, 1)).z() < 0 ? 1 : 0;
    }
  return below;
}

Coverage coverage(const ForestSimulator& s, const ForestFrame& f) {
  const cv::Mat mask = belowHorizon(s, f);
  size_t below = 0, under = 0, obst = 0;
  for (int v = 0; v < mask.rows; ++v)
    for (int u = 0; u < mask.cols; ++u) {
      if (!mask.at<uint8_t>(v, u)) continue;
      ++below;
      const int id = f.truth.at<uint8_t>(v, u);
      under += undergrowthClass(id);
      obst += sim::isForestObstacle(uint32_t(id));
    }
  Coverage r;
  r.below = below;
  r.undergrowth = below ? double(under) / double(below) : 0.0;
  r.obstacles = below ? double(obst) / double(below) : 0.0;
  return r;
}

/// The robot's path on the ground: each frame's LIDAR origin down its body z axis.
std::vector<Eigen::Vector3d> pathPoints(const ForestSimulator& s, int frames) {
  std::vector<Eigen::Vector3d> path;
  for (int k = 0; k < frames; ++k) {
    const Eigen::Isometry3d T = s.pose(k);
    path.push_back(T.translation() - 1.6 * T.linear().col(2));
  }
  return path;
}

TEST(ForestUndergrowth, ClassIdsAndHelpers) {
  // Ids are never renumbered; the new ones come after sky.
  EXPECT_EQ(int(sim::kSky), 7);
  EXPECT_EQ(int(sim::kRock), 8);
  EXPECT_EQ(int(sim::kTallGrass), 9);
  EXPECT_EQ(sim::kForestClasses, 10);
  std::set<int> ground, obstacles;
  for (int id = 0; id < sim::kForestClasses; ++id) {
    if (sim::isForestGround(uint32_t(id))) ground.insert(id);
    if (sim::isForestObstacle(uint32_t(id))) obstacles.insert(id);
  }
  EXPECT_EQ(ground, (std::set<int>{1, 2}));
  EXPECT_EQ(obstacles, (std::set<int>{3, 4, 5, 6, 8, 9}));
}

TEST(ForestUndergrowth, DefaultSceneUnchanged) {
  // The field left alone, and set to kNone: the same frames.
  ForestParams none = smallParams(3, false);
  none.undergrowth = ForestParams::Undergrowth::kNone;
  const ForestSimulator a(smallParams(3, false), 3), b(none, 3);
  const ForestFrame fa = a.frame(1), fb = b.frame(1);
  EXPECT_EQ(checksum(fa), checksum(fb));
  EXPECT_EQ(cv::countNonZero(fa.truth != fb.truth), 0);
  EXPECT_EQ(cv::norm(fa.image, fb.image, cv::NORM_INF), 0.0);
  // Byte for byte as the simulator before the undergrowth (commit 80b7691, x86-64-v2 Release build):
  // a regression guard; a compiler or flag change that moves a rounding may change it too.
  EXPECT_EQ(checksum(fa), 0xf34fd6e87c4b0f9fULL);
  ForestParams t = smallParams(3, false);
  t.lidar = ForestParams::Lidar::kTilting2D;
  EXPECT_EQ(checksum(ForestSimulator(t, 3).frame(2)), 0x9ce85d55550372ffULL);
  // No undergrowth class anywhere in the default scene.
  for (int k = 0; k < 3; ++k) {
    const ForestFrame f = a.frame(k);
    for (uint32_t l : f.labels) EXPECT_TRUE(l <= sim::kSky) << l;
    double lo = 0, hi = 0;
    cv::minMaxLoc(f.truth, &lo, &hi);
    EXPECT_LE(hi, double(sim::kSky));
  }
}

TEST(ForestUndergrowth, DenseDeterministicAndOnlyAdds) {
  const ForestSimulator d1(smallParams(4, true), 4), d2(smallParams(4, true), 4), n(smallParams(4, false), 4);
  const ForestFrame a = d1.frame(3), b = d2.frame(3), c = n.frame(3);
  EXPECT_EQ(checksum(a), checksum(b));
  EXPECT_NE(checksum(a), checksum(c));
  EXPECT_EQ(a.T_world_lidar.matrix(), c.T_world_lidar.matrix());  // same terrain, same path
  EXPECT_EQ(d1.pose(3).matrix(), a.T_world_lidar.matrix());
  // The undergrowth only occludes: a pixel the default scene shows as trunk or canopy is trunk,
  // canopy or undergrowth in the dense one, never ground or sky.
  size_t moved = 0;
  for (int v = 0; v < a.truth.rows; ++v)
    for (int u = 0; u < a.truth.cols; ++u) {
      const int was = c.truth.at<uint8_t>(v, u), now = a.truth.at<uint8_t>(v, u);
      if (was == sim::kTrunk || was == sim::kCanopy)
        moved += !(now == was || undergrowthClass(now) || now == sim::kTrunk || now == sim::kCanopy);
    }
  EXPECT_EQ(moved, 0u);
  std::set<uint32_t> seen(a.labels.begin(), a.labels.end());
  for (uint32_t id : {sim::kRock, sim::kTallGrass, sim::kBush, sim::kLog}) EXPECT_TRUE(seen.count(id)) << "class " << id;
}

TEST(ForestUndergrowth, DenseCoversAQuarterBelowTheHorizon) {
  for (unsigned seed : {1u, 2u}) {
    const int frames = 40;
    const ForestSimulator s(smallParams(seed, true), frames);
    for (int k : {0, 13, 26, 39}) {
      const ForestFrame f = s.frame(k);
      const Coverage c = coverage(s, f);
      std::printf("seed %u frame %d: undergrowth %.3f, all obstacles %.3f of %zu pixels below the horizon\n", seed, k,
                  c.undergrowth, c.obstacles, c.below);
      ASSERT_GT(c.below, size_t(320 * 240 / 10));
      EXPECT_GE(c.undergrowth, 0.25) << "seed " << seed << " frame " << k;
      // The LIDAR still sees ground to train on.
      size_t ground = 0;
      for (uint32_t l : f.labels) ground += sim::isForestGround(l);
      EXPECT_GT(ground, f.labels.size() / 10) << "seed " << seed << " frame " << k;
    }
  }
}

TEST(ForestUndergrowth, PathStaysDrivable) {
  for (unsigned seed : {1u, 5u}) {
    const int frames = 40;
    const ForestSimulator s(smallParams(seed, true), frames);
    const std::vector<Eigen::Vector3d> path = pathPoints(s, frames);
    const CameraModel& cam = s.camera();
    size_t near_path = 0, checked_pixels = 0;
    for (int k = 0; k < frames; k += 3) {
      const ForestFrame f = s.frame(k);
      // LIDAR: every return within 0.8 m (xy) of the path, up to 1 m above its ground, is ground.
      for (size_t i = 0; i < f.scan.size(); ++i) {
        if (f.labels[i] == sim::kUnknown) continue;
        const Point& p = f.scan.points[i];
        const Eigen::Vector3d q = f.T_world_lidar * Eigen::Vector3d(p.x, p.y, p.z);
        double best = 1e9;
        size_t at = 0;
        // Distance to the polyline in xy (the path's x grows about 1 m a frame: the segments near q).
        const int j0 = std::clamp(int(std::floor(q.x() - path[0].x())) - 3, 0, int(path.size()) - 2);
        for (size_t j = size_t(j0); j + 1 < path.size() && j < size_t(j0) + 7; ++j) {
          const Eigen::Vector2d a = path[j].head<2>(), b = path[j + 1].head<2>(), x = q.head<2>();
          const double t = std::clamp((x - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
          const double dd = (x - (a + t * (b - a))).norm();
          if (dd < best) best = dd, at = j;
        }
        if (best > 0.8 || q.z() > path[at].z() + 1.0) continue;
        ++near_path;
        EXPECT_TRUE(sim::isForestGround(f.labels[i])) << "seed " << seed << " frame " << k << ": class "
                                                      << f.labels[i] << " on the path at " << q.transpose();
      }
      // Camera: the path's ground points 3-15 frames ahead are ground in the truth.
      const Eigen::Isometry3d lidar_world = f.T_world_lidar.inverse();
      for (int j = k + 3; j < std::min(frames, k + 16); ++j) {
        Eigen::Vector2d px;
        double depth = 0;
        if (!cam.project(lidar_world * path[size_t(j)], px, depth)) continue;
        const int u = int(std::lround(px.x())), v = int(std::lround(px.y()));
        if (u < 0 || v < 0 || u >= cam.width || v >= cam.height) continue;
        ++checked_pixels;
        const int id = f.truth.at<uint8_t>(v, u);
        EXPECT_TRUE(sim::isForestGround(uint32_t(id))) << "seed " << seed << " frame " << k << ": path point of frame "
                                                       << j << " is class " << id;
      }
    }
    EXPECT_GT(near_path, 1000u);
    EXPECT_GT(checked_pixels, 50u);
  }
}

/// Best-row oracle of one frame: "every pixel at or below row r is ground", r chosen with the
/// truth; its mIoU = mean of the ground IoU and the non-ground IoU (unknown and sky left out).
double bestRowMiou(const cv::Mat& truth) {
  std::vector<size_t> g(size_t(truth.rows), 0), o(size_t(truth.rows), 0);
  size_t G = 0, O = 0;
  for (int v = 0; v < truth.rows; ++v)
    for (int u = 0; u < truth.cols; ++u) {
      const uint32_t id = truth.at<uint8_t>(v, u);
      if (sim::isForestGround(id)) ++g[size_t(v)], ++G;
      else if (sim::isForestObstacle(id)) ++o[size_t(v)], ++O;
    }
  double best = 0;
  size_t gb = 0, ob = 0;  // ground / obstacle pixels at or below row r
  for (int r = truth.rows; r >= 0; --r) {
    if (r < truth.rows) gb += g[size_t(r)], ob += o[size_t(r)];
    const double iou_g = G + ob ? double(gb) / double(G + ob) : 1.0;                 // tp / (tp + fp + fn)
    const double iou_o = O + gb ? double(O - ob) / double(O + (G - gb)) : 1.0;
    best = std::max(best, 0.5 * (iou_g + iou_o));
  }
  return best;
}

/// Colour-only separability below the horizon: the accuracy of the best rule that looks at a
/// pixel's colour alone (a 32-level-a-channel histogram of ground and obstacle pixels, each bin
/// given to its majority; fitted on the very pixels it scores, so an upper bound).
struct ColourHistogram {
  std::vector<size_t> ground = std::vector<size_t>(32 * 32 * 32, 0), obstacle = std::vector<size_t>(32 * 32 * 32, 0);
  void add(const ForestSimulator& s, const ForestFrame& f) {
    const cv::Mat below = belowHorizon(s, f);
    for (int v = 0; v < below.rows; ++v)
      for (int u = 0; u < below.cols; ++u) {
        if (!below.at<uint8_t>(v, u)) continue;
        const uint32_t id = f.truth.at<uint8_t>(v, u);
        const cv::Vec3b p = f.image.at<cv::Vec3b>(v, u);
        const size_t bin = size_t(p[0] >> 3) * 1024 + size_t(p[1] >> 3) * 32 + size_t(p[2] >> 3);
        if (sim::isForestGround(id)) ++ground[bin];
        else if (sim::isForestObstacle(id)) ++obstacle[bin];
      }
  }
  double bestAccuracy() const {
    size_t right = 0, n = 0;
    for (size_t b = 0; b < ground.size(); ++b) right += std::max(ground[b], obstacle[b]), n += ground[b] + obstacle[b];
    return n ? double(right) / double(n) : 0.0;
  }
};

double medianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

// The figures of the issue: min / median coverage over 120-frame traverses, seeds 1-8, at the
// full 640x480, the time per frame, the best-row oracle's mIoU and the colour-only bound, for the
// dense and the default scene. Slow (about 15 min):
//   build/bin/test_sim --gtest_also_run_disabled_tests --gtest_filter='*DISABLED_TraverseFigures'
TEST(ForestUndergrowth, DISABLED_TraverseFigures) {
  const int frames = 120;
  for (bool dense : {true, false}) {
    std::vector<double> all;
    for (unsigned seed = 1; seed <= 8; ++seed) {
      ForestParams p;
      p.seed = seed;
      if (dense) p.undergrowth = ForestParams::Undergrowth::kDense;
      Timer t;
      const ForestSimulator s(p, frames);
      const double world_ms = t.lap();
      std::vector<double> cov, obst, rows;
      ColourHistogram hist;
      double frame_ms = 0;
      for (int k = 0; k < frames; ++k) {
        t.reset();
        const ForestFrame f = s.frame(k);
        frame_ms += t.ms();
        const Coverage c = coverage(s, f);
        cov.push_back(c.undergrowth);
        obst.push_back(c.obstacles);
        rows.push_back(bestRowMiou(f.truth));
        if (k % 4 == 0) hist.add(s, f);
      }
      all.insert(all.end(), cov.begin(), cov.end());
      std::printf("%s seed %u: undergrowth below the horizon min %.3f median %.3f max %.3f; all obstacles min %.3f median "
                  "%.3f; best-row mIoU median %.3f; colour-only accuracy bound %.4f; world %.0f ms, %.0f ms a frame\n",
                  dense ? "dense" : "default", seed, *std::min_element(cov.begin(), cov.end()), medianOf(cov),
                  *std::max_element(cov.begin(), cov.end()), *std::min_element(obst.begin(), obst.end()), medianOf(obst),
                  medianOf(rows), hist.bestAccuracy(), world_ms, frame_ms / frames);
    }
    std::printf("%s seeds 1-8, %zu frames: undergrowth min %.3f median %.3f\n", dense ? "dense" : "default", all.size(),
                *std::min_element(all.begin(), all.end()), medianOf(all));
  }
}

// docs/results/forest_dense_frame.png: a dense frame (seed 11, frame 60 of the 120-frame traverse
// `terramap simulate forest --frames 120 --seed 11 --undergrowth dense` writes) beside its truth.
//   build/bin/test_sim --gtest_also_run_disabled_tests --gtest_filter='*DISABLED_WriteDenseFramePicture'
TEST(ForestUndergrowth, DISABLED_WriteDenseFramePicture) {
  ForestParams p;
  p.seed = 11;
  p.undergrowth = ForestParams::Undergrowth::kDense;
  const ForestSimulator s(p, 120);
  const ForestFrame f = s.frame(60);
  // BGR a class: ground muted, obstacles bright.
  const cv::Vec3b colour[sim::kForestClasses] = {
      {0, 0, 0},       {60, 100, 150}, {70, 160, 70}, {40, 40, 200},  {0, 90, 0},
      {0, 165, 255},   {160, 40, 160}, {235, 205, 150}, {150, 150, 150}, {0, 255, 255}};
  const char* names[sim::kForestClasses] = {"unknown", "soil", "grass", "trunk", "canopy", "bush", "log", "sky", "rock",
                                            "tall grass"};
  cv::Mat truth(f.truth.size(), CV_8UC3);
  for (int v = 0; v < f.truth.rows; ++v)
    for (int u = 0; u < f.truth.cols; ++u) truth.at<cv::Vec3b>(v, u) = colour[f.truth.at<uint8_t>(v, u)];
  cv::Mat both;
  cv::hconcat(f.image, truth, both);
  cv::Mat legend(36, both.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  int x = 8;
  for (int id = 1; id < sim::kForestClasses; ++id) {
    cv::rectangle(legend, cv::Rect(x, 10, 16, 16), cv::Scalar(colour[id][0], colour[id][1], colour[id][2]), cv::FILLED);
    cv::rectangle(legend, cv::Rect(x, 10, 16, 16), cv::Scalar(0, 0, 0), 1);
    x += 22;
    cv::putText(legend, std::to_string(id) + " " + names[id], cv::Point(x, 24), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    x += 14 + 9 * int(std::strlen(names[id])) + 18;
  }
  cv::Mat out;
  cv::vconcat(both, legend, out);
  io::writeImage(std::string(TERRAMAP_SOURCE_DIR) + "/docs/results/forest_dense_frame.png", out);
  const Coverage c = coverage(s, f);
  std::printf("seed 11 frame 60: undergrowth %.3f of the %zu pixels below the horizon\n", c.undergrowth, c.below);
}

}  // namespace
}  // namespace terramap
