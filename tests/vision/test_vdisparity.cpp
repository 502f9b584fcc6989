// V-disparity ground plane and MaxWins (lib/vision/vdisparity.hpp) on the simulated street
// (exact camera model of lib/sim/src/rgbd.cpp), ICL-NUIM living room 1 and synthetic images.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "terramap/core/error.hpp"
#include "terramap/io/image.hpp"
#include "terramap/sim/rgbd.hpp"
#include "terramap/vision/vdisparity.hpp"
#include "test_util.hpp"

using namespace terramap;

namespace {
constexpr double kPi = 3.14159265358979323846;

cv::Mat metres(const cv::Mat& depth16, double units_per_m) {
  cv::Mat d;
  depth16.convertTo(d, CV_32F, 1.0 / units_per_m);
  return d;
}

/// The road plane z = 0 of the simulator in the camera frame: n = R^T e_z, d = t_z.
void truthPlane(const sim::RgbdFrame& f, Eigen::Vector3d& n, double& d) {
  n = f.T_world_cam.linear().transpose() * Eigen::Vector3d::UnitZ();
  d = f.T_world_cam.translation().z();
}
}  // namespace

TEST(VDisparity, SimulatedStreetHeightAndPitch) {
  // The street of `terramap simulate rgbd --frames 30 --seed 2`: camera 1.2 m above the road,
  // pitched 10 deg down, Kinect noise.
  sim::RgbdParams sp;
  sp.seed = 2;
  const sim::RgbdSimulator sim(sp, 30);
  const PinholeIntrinsics K;  // 525, 319.5, 239.5, 640x480: the simulator's camera
  for (int k : {0, 10, 20, 29}) {
    const sim::RgbdFrame f = sim.frame(k);
    cv::Mat cls;
    const GroundPlaneResult r = estimateGroundPlane(metres(f.depth, sim::RgbdSimulator::kDepthFactor), K, {}, &cls);
    ASSERT_EQ(r.status, Status::kOk) << "frame " << k << ": " << r.message;
    Eigen::Vector3d n;
    double d;
    truthPlane(f, n, d);
    const double truth_pitch = std::atan2(-n.z(), -n.y()) * 180 / kPi;
    EXPECT_NEAR(truth_pitch, 10.0, 1e-9);
    EXPECT_NEAR(d, 1.2, 1e-12);
    EXPECT_NEAR(r.d, 1.2, 0.05) << "frame " << k;
    EXPECT_NEAR(r.pitch_deg, 10.0, 1.0) << "frame " << k;
    EXPECT_LT(std::acos(std::min(1.0, r.normal.dot(n))) * 180 / kPi, 1.0) << "frame " << k;
    EXPECT_NEAR(r.normal.norm(), 1.0, 1e-9);
    EXPECT_LT(r.normal.y(), 0);
    EXPECT_EQ(r.ground_pixels + r.obstacle_pixels + r.no_depth_pixels, 640 * 480);
    std::printf("[ measure  ] sim frame %d: d %.4f m pitch %.3f deg roll %.3f deg, %d inlier blocks, %.2f ms\n", k, r.d,
                r.pitch_deg, r.roll_deg, r.inlier_blocks, r.ms);
  }
}

TEST(VDisparity, SimulatedObstaclesAgainstTruth) {
  // A street crowded with cars, bins and poles; truth from the exact pose and the measured depth:
  // a pixel whose surface is > 0.4 m above the road must be an obstacle; road pixels ground.
  sim::RgbdParams sp;
  sp.seed = 3;
  sp.obstacle_density = 0.6;
  const sim::RgbdSimulator sim(sp, 30);
  const PinholeIntrinsics K;
  long high = 0, high_obstacle = 0, road = 0, road_ground = 0, sidewalk = 0, sidewalk_ground = 0;
  long mw_sidewalk = 0, mw_sidewalk_ok = 0, mw_road = 0, mw_road_ok = 0;
  for (int k = 0; k < 30; k += 7) {
    const sim::RgbdFrame f = sim.frame(k);
    const cv::Mat depth = metres(f.depth, sim::RgbdSimulator::kDepthFactor);
    cv::Mat cls;
    const GroundPlaneResult r = estimateGroundPlane(depth, K, {}, &cls);
    ASSERT_EQ(r.status, Status::kOk) << r.message;
    ASSERT_EQ(cls.type(), CV_8UC1);
    ASSERT_EQ(cls.size(), depth.size());
    // MaxWins with the truth terrain as the votes: road and sidewalk (0.15 m up, behind a kerb)
    // are separate regions, so each keeps its class.
    const cv::Mat mw = maxWinsTerrain(cls, f.terrain);
    for (int v = 0; v < depth.rows; ++v)
      for (int u = 0; u < depth.cols; ++u) {
        if (cls.at<uint8_t>(v, u) != kPixelGround) continue;
        const uint8_t terrain = f.terrain.at<uint8_t>(v, u);
        if (terrain == 1) ++mw_sidewalk, mw_sidewalk_ok += mw.at<uint8_t>(v, u) == 1;
        if (terrain == 2) ++mw_road, mw_road_ok += mw.at<uint8_t>(v, u) == 2;
      }
    const Eigen::Matrix3d R = f.T_world_cam.linear();
    const Eigen::Vector3d t = f.T_world_cam.translation();
    for (int v = 0; v < depth.rows; ++v)
      for (int u = 0; u < depth.cols; ++u) {
        const float z = depth.at<float>(v, u);
        const uint8_t c = cls.at<uint8_t>(v, u);
        if (z <= 0) {
          EXPECT_EQ(c, kPixelNoDepth);
          continue;
        }
        const double h = (R * Eigen::Vector3d(z * (u - K.cx) / K.fx, z * (v - K.cy) / K.fy, z) + t).z();
        const uint8_t terrain = f.terrain.at<uint8_t>(v, u);
        if (h > 0.4) ++high, high_obstacle += c == kPixelObstacle;
        if (terrain == 2) ++road, road_ground += c == kPixelGround;
        if (terrain == 1) ++sidewalk, sidewalk_ground += c == kPixelGround;
      }
  }
  ASSERT_GT(high, 20000);  // the scene has obstacles in view
  ASSERT_GT(sidewalk, 20000);
  const double obstacle_recall = double(high_obstacle) / high, road_ground_share = double(road_ground) / road;
  const double sidewalk_ground_share = double(sidewalk_ground) / sidewalk;
  std::printf("[ measure  ] obstacles (> 0.4 m) as obstacle %.4f of %ld; road as ground %.4f of %ld; sidewalk as ground %.4f\n",
              obstacle_recall, high, road_ground_share, road, sidewalk_ground_share);
  EXPECT_GT(obstacle_recall, 0.98);
  EXPECT_GT(road_ground_share, 0.97);
  EXPECT_GT(sidewalk_ground_share, 0.7);  // 0.15 m up: ground, but its kerb is an obstacle (sec. 5.3)
  std::printf("[ measure  ] MaxWins with truth votes: sidewalk kept %.4f of %ld, road kept %.4f of %ld\n",
              double(mw_sidewalk_ok) / mw_sidewalk, mw_sidewalk, double(mw_road_ok) / mw_road, mw_road);
  EXPECT_GT(double(mw_sidewalk_ok) / mw_sidewalk, 0.95);
  EXPECT_GT(double(mw_road_ok) / mw_road, 0.99);
}

TEST(VDisparity, NoGroundFails) {
  const PinholeIntrinsics K;
  // A wall facing the camera: a vertical line of the V-disparity map, no plausible ground.
  const cv::Mat wall(480, 640, CV_32F, cv::Scalar(2.0f));
  cv::Mat cls;
  GroundPlaneResult r = estimateGroundPlane(wall, K, {}, &cls);
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(r.message.find('\n'), std::string::npos);
  EXPECT_EQ(cv::countNonZero(cls == kPixelGround), 0);
  EXPECT_EQ(r.obstacle_pixels, 640 * 480);
  // No depth at all.
  r = estimateGroundPlane(cv::Mat(480, 640, CV_32F, cv::Scalar(0.f)), K, {}, &cls);
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_NE(r.message.find("depth blocks"), std::string::npos) << r.message;
  EXPECT_EQ(r.no_depth_pixels, 640 * 480);
  // A level plane 3.5 m below the camera (max_camera_height_m 3) is no ground either.
  cv::Mat far(480, 640, CV_32F, cv::Scalar(0.f));
  for (int v = 260; v < 480; ++v) far.row(v).setTo(float(3.5 * 525.0 / (v - 239.5)));
  r = estimateGroundPlane(far, K);
  EXPECT_EQ(r.status, Status::kFailed) << r.d;
  // ... while at 1.5 m below it is.
  cv::Mat floor(480, 640, CV_32F, cv::Scalar(0.f));
  for (int v = 260; v < 480; ++v) floor.row(v).setTo(float(1.5 * 525.0 / (v - 239.5)));
  r = estimateGroundPlane(floor, K);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_NEAR(r.d, 1.5, 1e-3);
  EXPECT_NEAR(r.normal.y(), -1.0, 1e-4);
}

TEST(VDisparity, IclLivingRoomFloorAndNoFloor) {
  TERRAMAP_REQUIRE_SHARED(seq, "icl_livingroom1/sequence");
  const PinholeIntrinsics K;  // fx = fy = 525, cx 319.5, cy 239.5
  for (int k : {10, 60, 110}) {
    char name[32];
    std::snprintf(name, sizeof name, "/depth/%05d.png", k);
    const cv::Mat depth = metres(io::readDepthImage(seq + name), 1000.0);
    cv::Mat cls;
    const GroundPlaneResult r = estimateGroundPlane(depth, K, {}, &cls);
    ASSERT_EQ(r.status, Status::kOk) << "frame " << k << ": " << r.message;
    EXPECT_GT(r.d, 0.25);
    EXPECT_LT(r.d, 1.5);
    EXPECT_LT(std::acos(-r.normal.y()) * 180 / kPi, 20.0);
    EXPECT_GT(r.ground_pixels, 20000);
    EXPECT_LT(r.below_share, 0.005);
    // The floor fills the bottom rows: they are ground.
    EXPECT_GT(cv::countNonZero(cls.rowRange(460, 480) == kPixelGround), 0.5 * 20 * 640) << "frame " << k;
    // The same view without its floor (the rows from 8 above the first floor row cleared):
    // failed, with a reason, rather than a plane made up from the furniture.
    int first = 480;
    for (int v = 0; v < 480 && first == 480; ++v)
      if (cv::countNonZero(cls.row(v) == kPixelGround) > 32) first = v;
    cv::Mat cropped = depth.clone();
    cropped.rowRange(std::max(first - 8, 0), 480).setTo(0.f);
    const GroundPlaneResult none = estimateGroundPlane(cropped, K);
    EXPECT_EQ(none.status, Status::kFailed) << "frame " << k << " without floor: plane d " << none.d;
    EXPECT_FALSE(none.message.empty());
    std::printf("[ measure  ] ICL frame %d: d %.3f m pitch %.2f deg, %.2f ms; without floor: %s\n", k, r.d, r.pitch_deg,
                r.ms, none.message.c_str());
  }
}

TEST(VDisparity, MaxWinsSynthetic) {
  // Two ground regions split by an obstacle column, one region without votes, obstacle pixels.
  cv::Mat cls(10, 12, CV_8UC1, cv::Scalar(kPixelGround));
  cls.col(5).setTo(kPixelObstacle);
  cls.colRange(10, 12).setTo(kPixelNoDepth);
  cls.at<uint8_t>(0, 11) = kPixelGround;  // an isolated ground pixel: no votes there
  cv::Mat terrain(10, 12, CV_8UC1, cv::Scalar(255));
  terrain.colRange(0, 5).setTo(2);               // left: road ...
  terrain(cv::Rect(0, 0, 2, 3)).setTo(1);         // ... with a sidewalk-looking patch (6 of 50)
  terrain.colRange(6, 10).setTo(1);              // right: sidewalk ...
  terrain(cv::Rect(6, 0, 4, 4)).setTo(0);         // ... 16 background votes of 40
  terrain.col(5).setTo(0);                       // the obstacle column's votes do not count
  const cv::Mat out = maxWinsTerrain(cls, terrain);
  ASSERT_EQ(out.type(), CV_8UC1);
  ASSERT_EQ(out.size(), cls.size());
  for (int v = 0; v < 10; ++v) {
    for (int u = 0; u < 5; ++u) EXPECT_EQ(out.at<uint8_t>(v, u), 2) << v << "," << u;
    EXPECT_EQ(out.at<uint8_t>(v, 5), 255);
    for (int u = 6; u < 10; ++u) EXPECT_EQ(out.at<uint8_t>(v, u), 1) << v << "," << u;
    if (v > 0) {
      EXPECT_EQ(out.at<uint8_t>(v, 11), 255);
    }
  }
  EXPECT_EQ(out.at<uint8_t>(0, 11), 255);  // ground, but no vote
  // A tie goes to the lower class id.
  cv::Mat tie_cls(1, 4, CV_8UC1, cv::Scalar(kPixelGround));
  cv::Mat tie_t = (cv::Mat_<uint8_t>(1, 4) << 2, 1, 2, 1);
  EXPECT_EQ(cv::countNonZero(maxWinsTerrain(tie_cls, tie_t) == 1), 4);
  // Sizes and types are checked.
  EXPECT_THROW(maxWinsTerrain(cls, terrain.colRange(0, 5)), Error);
}

TEST(VDisparity, BadInput) {
  const PinholeIntrinsics K;
  EXPECT_THROW(estimateGroundPlane(cv::Mat(480, 640, CV_16UC1, cv::Scalar(0)), K), Error);
  EXPECT_THROW(estimateGroundPlane(cv::Mat(240, 320, CV_32FC1, cv::Scalar(1)), K), Error);
  VDisparityParams p;
  p.subsample = 0;
  EXPECT_THROW(p.validate(), Error);
  p = {};
  p.max_tilt_deg = 90;
  EXPECT_THROW(p.validate(), Error);
  p = {};
  p.min_camera_height_m = 3.5;
  EXPECT_THROW(p.validate(), Error);
  EXPECT_NO_THROW(VDisparityParams().validate());
  // The V-disparity map: one row per block row, the votes are the valid blocks.
  cv::Mat floor(480, 640, CV_32F, cv::Scalar(0.f));
  for (int v = 320; v < 480; ++v) floor.row(v).setTo(float(1.5 * 525.0 / (v - 239.5)));
  const cv::Mat vd = computeVDisparity(floor, K);
  EXPECT_EQ(vd.rows, 480 / VDisparityParams().subsample);
  EXPECT_EQ(vd.type(), CV_32SC1);
  EXPECT_EQ(cv::sum(vd)[0], (480 - 320) / 4 * 160);  // every block of the floor votes once
}
