// Tests of terramap::CameraModel (Zhou et al. 2012 eq. 1-5): agreement with cv::projectPoints,
// skew, behind-camera rejection, the KITTI P path, tiltStagePoint, validate(), projectScan.
#include "terramap/geometry/camera.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "terramap/core/error.hpp"

namespace terramap {
namespace {

CameraModel distortedCamera() {
  CameraModel c;
  c.width = 1920;
  c.height = 1200;
  c.fx = 2813.643275;
  c.fy = 2808.326079;
  c.cx = 969.285772;
  c.cy = 624.049972;
  c.k1 = -0.134313;
  c.k2 = -0.025905;
  c.p1 = 0.002181;
  c.p2 = 0.00084;
  c.k3 = 0.0123;
  c.R_cam_lidar = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, -1.0, 0.5).normalized())
                      .toRotationMatrix();
  c.t_cam_lidar = Eigen::Vector3d(0.1, -0.2, 0.3);
  return c;
}

TEST(Camera, MatchesOpenCvProjectPoints) {
  const CameraModel c = distortedCamera();
  cv::Mat R(3, 3, CV_64F), rvec, tvec(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) R.at<double>(i, j) = c.R_cam_lidar(i, j);
    tvec.at<double>(i) = c.t_cam_lidar(i);
  }
  cv::Rodrigues(R, rvec);
  const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
  const std::vector<double> dist = {c.k1, c.k2, c.p1, c.p2, c.k3};

  // Random points in front of the camera, normalised coordinates within +-0.6.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.6, 0.6), zd(0.5, 60.0);
  std::vector<cv::Point3d> obj;
  std::vector<Eigen::Vector3d> lidar;
  for (int i = 0; i < 500; ++i) {
    const double z = zd(rng);
    const Eigen::Vector3d pc(u(rng) * z, u(rng) * z, z);
    const Eigen::Vector3d pl = c.R_cam_lidar.transpose() * (pc - c.t_cam_lidar);
    lidar.push_back(pl);
    obj.emplace_back(pl.x(), pl.y(), pl.z());
  }
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, rvec, tvec, K, dist, img);
  double worst = 0;
  for (size_t i = 0; i < lidar.size(); ++i) {
    Eigen::Vector2d px;
    double depth = 0;
    ASSERT_TRUE(c.project(lidar[i], px, depth));
    EXPECT_NEAR(depth, (c.R_cam_lidar * lidar[i] + c.t_cam_lidar).z(), 1e-9);
    worst = std::max({worst, std::abs(px.x() - img[i].x), std::abs(px.y() - img[i].y)});
  }
  EXPECT_LT(worst, 1e-6) << "max |terramap - cv::projectPoints| in pixels";
}

TEST(Camera, SkewFollowsEq5) {
  CameraModel c;
  c.width = 640;
  c.height = 480;
  c.fx = 500;
  c.fy = 400;
  c.cx = 320;
  c.cy = 240;
  c.skew = 3.5;
  c.k1 = 0.1;
  c.p1 = 0.01;
  c.p2 = -0.02;
  const Eigen::Vector3d p(1.0, -0.5, 4.0);  // identity pose: camera frame = LIDAR frame
  // Hand computation: x = 0.25, y = -0.125, r^2 = 0.078125, radial = 1.0078125.
  const double x = 0.25, y = -0.125, r2 = 0.078125, rad = 1.0078125;
  const double xd = x * rad + 2 * 0.01 * x * y + (-0.02) * (r2 + 2 * x * x);
  const double yd = y * rad + 0.01 * (r2 + 2 * y * y) + 2 * (-0.02) * x * y;
  EXPECT_DOUBLE_EQ(xd, 0.25195312500000 - 0.000625 - 0.0040625);
  Eigen::Vector2d px;
  double depth = 0;
  ASSERT_TRUE(c.project(p, px, depth));
  EXPECT_DOUBLE_EQ(depth, 4.0);
  EXPECT_NEAR(px.x(), 500 * xd + 3.5 * yd + 320, 1e-9);
  EXPECT_NEAR(px.y(), 400 * yd + 240, 1e-9);
  // Skew moves u by gamma * yd only.
  CameraModel c0 = c;
  c0.skew = 0;
  Eigen::Vector2d px0;
  ASSERT_TRUE(c0.project(p, px0, depth));
  EXPECT_NEAR(px.x() - px0.x(), 3.5 * yd, 1e-9);
  EXPECT_DOUBLE_EQ(px.y(), px0.y());
}

TEST(Camera, RejectsPointsBehindTheCamera) {
  const CameraModel c = distortedCamera();
  const auto toLidar = [&](const Eigen::Vector3d& pc) {
    return Eigen::Vector3d(c.R_cam_lidar.transpose() * (pc - c.t_cam_lidar));
  };
  Eigen::Vector2d px(-7, -7);
  double depth = 0;
  EXPECT_FALSE(c.project(toLidar({0.1, 0.1, -2.0}), px, depth));
  EXPECT_FALSE(c.project(toLidar({0.0, 0.0, 0.0}), px, depth));
  EXPECT_FALSE(c.project(toLidar({1.0, 0.0, 1e-7}), px, depth));
  EXPECT_FALSE(c.project(Eigen::Vector3d(std::nan(""), 0, 0), px, depth));
  EXPECT_TRUE(c.project(toLidar({0.0, 0.0, 1e-3}), px, depth));

  CameraModel k;
  k.width = 100;
  k.height = 100;
  k.fx = k.fy = 1;
  Eigen::Matrix<double, 3, 4> P;
  P << 100, 0, 50, 0, 0, 100, 50, 0, 0, 0, 1, 0;
  k.P = P;
  EXPECT_FALSE(k.project({0, 0, -1}, px, depth));
  ASSERT_TRUE(k.project({0.1, -0.2, 2}, px, depth));
  EXPECT_DOUBLE_EQ(depth, 2);
  EXPECT_DOUBLE_EQ(px.x(), 55);
  EXPECT_DOUBLE_EQ(px.y(), 40);
}

TEST(Camera, TiltStagePointEq1) {
  const double pi = std::acos(-1.0);
  EXPECT_TRUE(tiltStagePoint(2.0, 0.0, 0.0).isApprox(Eigen::Vector3d(0, 2, 0)));
  EXPECT_TRUE(tiltStagePoint(2.0, pi / 2, 0.3).isApprox(Eigen::Vector3d(2, 0, 0), 1e-12));
  EXPECT_NEAR(tiltStagePoint(2.0, pi / 2, 0.3).y(), 0.0, 1e-12);
  EXPECT_LT((tiltStagePoint(4.0, 0.0, pi / 2) - Eigen::Vector3d(0, 0, 4)).norm(), 1e-12);
  // sigma = 30 deg, theta = 60 deg, d = 10: [5, 10 cos30 cos60, 10 cos30 sin60] = [5, 4.330, 7.5].
  const Eigen::Vector3d p = tiltStagePoint(10.0, pi / 6, pi / 3);
  EXPECT_NEAR(p.x(), 5.0, 1e-12);
  EXPECT_NEAR(p.y(), 2.5 * std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(p.z(), 7.5, 1e-12);
  EXPECT_NEAR(p.norm(), 10.0, 1e-12);
}

TEST(Camera, ValidateRejectsBadModels) {
  EXPECT_NO_THROW(distortedCamera().validate());
  const auto bad = [](auto mutate) {
    CameraModel c = distortedCamera();
    mutate(c);
    EXPECT_THROW(c.validate(), Error);
  };
  bad([](CameraModel& c) { c.width = 0; });
  bad([](CameraModel& c) { c.height = -3; });
  bad([](CameraModel& c) { c.fx = 0; });
  bad([](CameraModel& c) { c.fy = -1; });
  bad([](CameraModel& c) { c.cx = std::numeric_limits<double>::infinity(); });
  bad([](CameraModel& c) { c.k2 = std::nan(""); });
  bad([](CameraModel& c) { c.t_cam_lidar.y() = std::nan(""); });
  bad([](CameraModel& c) { c.R_cam_lidar(0, 1) += 1e-4; });
  bad([](CameraModel& c) { c.R_cam_lidar *= 1.001; });
  bad([](CameraModel& c) { c.R_cam_lidar.col(0) *= -1; });  // reflection
  bad([](CameraModel& c) {
    Eigen::Matrix<double, 3, 4> P = Eigen::Matrix<double, 3, 4>::Zero();
    P(0, 0) = std::nan("");
    c.P = P;
  });
  try {
    CameraModel c = distortedCamera();
    c.R_cam_lidar(2, 2) = 0.5;
    c.validate();
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("orthonormal"), std::string::npos) << e.what();
  }
}

TEST(Camera, ProjectScanKeepsValidInImagePointsInOrder) {
  CameraModel c;
  c.width = 100;
  c.height = 50;
  c.fx = c.fy = 100;
  c.cx = 50;
  c.cy = 25;
  // LIDAR x forward, y left, z up -> camera x right, y down, z forward.
  c.R_cam_lidar << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  Scan s;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  s.points = {{10, 0, 0, 0},      // centre -> (50, 25)
              {0, 0, 0, 0},       // no return
              {-10, 0, 0, 0},     // behind
              {10, 0, nan, 0},    // NaN
              {10, -4.9f, 0, 0},  // u = 50 + 49 = 99 -> in
              {10, -5.1f, 0, 0},  // u = 101 -> out
              {10, 5.0f, 0, 0},   // u = 0 -> in (closed lower bound)
              {10, 0, -2.5f, 0},  // v = 50 -> out (open upper bound)
              {5, 0, 1, 0}};      // v = 25 - 20 = 5 -> in
  const ProjectionResult r = projectScan(s, c);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r.point_index, (std::vector<int32_t>{0, 4, 6, 8}));
  EXPECT_NEAR(r.pixel[0].x(), 50, 1e-4);
  EXPECT_NEAR(r.pixel[0].y(), 25, 1e-4);
  EXPECT_NEAR(r.pixel[3].y(), 5, 1e-4);
  EXPECT_FLOAT_EQ(r.depth[0], 10);
  EXPECT_FLOAT_EQ(r.depth[3], 5);
  // The origin is added back: the LIDAR frame is local + origin.
  s.origin = Eigen::Vector3d(0, 0, 1);
  EXPECT_EQ(projectScan(s, c).point_index, (std::vector<int32_t>{0, 4, 6, 7}));
  c.fx = -1;
  EXPECT_THROW(projectScan(s, c), Error);
}

TEST(Camera, HorizonIsWhereFarPlanePointsProject) {
  // Far points on a plane (normal n, through the camera's neighbourhood) project onto the
  // horizon: |a u + b v + c| shrinks like 1 / distance.
  for (bool kitti : {false, true}) {
    CameraModel c = distortedCamera();
    c.k1 = c.k2 = c.k3 = c.p1 = c.p2 = 0;  // the horizon ignores distortion
    c.R_cam_lidar << 0, -1, 0, 0, 0, -1, 1, 0, 0;  // x forward, z up
    c.R_cam_lidar = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()).toRotationMatrix() * c.R_cam_lidar;
    if (kitti) {
      Eigen::Matrix<double, 3, 4> Rt;
      Rt << c.R_cam_lidar, c.t_cam_lidar;
      Eigen::Matrix3d A;
      A << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
      c.P = A * Rt;
    }
    const Eigen::Vector3d n = Eigen::Vector3d(0.05, -0.03, 1.0).normalized();
    Eigen::Vector3d line;
    ASSERT_TRUE(horizonLine(c, n, line));
    EXPECT_NEAR(line.head<2>().norm(), 1.0, 1e-12);
    const Eigen::Vector3d u1 = n.cross(Eigen::Vector3d::UnitY()).normalized();  // in the plane
    double last = 1e300;
    for (double dist : {20.0, 200.0, 2000.0, 2e5}) {
      const Eigen::Vector3d p = Eigen::Vector3d(0, 0, -1.7) + dist * (u1.x() > 0 ? u1 : -u1) +
                                0.3 * dist * n.cross(u1).normalized();
      Eigen::Vector2d px;
      double depth = 0;
      ASSERT_TRUE(c.project(p, px, depth));
      const double off = std::abs(line.x() * px.x() + line.y() * px.y() + line.z());
      EXPECT_LT(off, last);
      last = off;
    }
    EXPECT_LT(last, 0.05);
    Eigen::Vector3d none;
    EXPECT_FALSE(horizonLine(c, Eigen::Vector3d::Zero(), none));
  }
}

}  // namespace
}  // namespace terramap
