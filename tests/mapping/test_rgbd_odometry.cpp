// RGB-D odometry (Algorithm 3): a synthetic room rendered at known poses, fallbacks, params, and
// ICL-NUIM living room 1 frames 0-4 against their true poses.
#include <gtest/gtest.h>

#include <cmath>

#include "../registration/rgbd_synth.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/rgbd_frames.hpp"
#include "terramap/io/trajectory.hpp"
#include "terramap/mapping/rgbd_odometry.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

using Tracking = RgbdOdometryResult::Tracking;

Eigen::Isometry3d pose(double tx, double ty, double tz, double rx_deg, double ry_deg) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(ry_deg * M_PI / 180, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rx_deg * M_PI / 180, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(tx, ty, tz);
  return T;
}

double rotDeg(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B) {
  return Eigen::AngleAxisd(A.linear().transpose() * B.linear()).angle() * 180 / M_PI;
}

TEST(RgbdOdometry, FirstFrameIsIdentity) {
  const PinholeIntrinsics K;
  cv::Mat c, d;
  testing::renderSynthRgbd(K, Eigen::Isometry3d::Identity(), c, d);
  RgbdOdometry odo(K);
  const RgbdOdometryResult r = odo.step(c, d);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.tracking, Tracking::kFirst);
  EXPECT_TRUE(r.keyframe);
  EXPECT_TRUE(r.T_world_cam.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_GT(r.features, 50);  // the painted room has corners with depth
}

TEST(RgbdOdometry, RecoversKnownMotion) {
  const PinholeIntrinsics K;
  const Eigen::Isometry3d T1 = pose(0.03, -0.01, 0.04, 1.0, -1.5);
  cv::Mat c0, d0, c1, d1;
  testing::renderSynthRgbd(K, Eigen::Isometry3d::Identity(), c0, d0);
  testing::renderSynthRgbd(K, T1, c1, d1);
  RgbdOdometry odo(K);
  odo.step(c0, d0);
  const RgbdOdometryResult r = odo.step(c1, d1);
  EXPECT_EQ(r.status, Status::kOk);
  EXPECT_EQ(r.tracking, Tracking::kOk) << r.message;
  EXPECT_GE(r.ransac_inliers, 20);
  EXPECT_GT(r.dense_points, 10000);
  EXPECT_TRUE(r.converged);
  EXPECT_LT((r.T_world_cam.translation() - T1.translation()).norm(), 1e-3);
  EXPECT_LT(rotDeg(r.T_world_cam, T1), 0.1);
  EXPECT_TRUE(r.T_prev_cur.isApprox(r.T_world_cam, 1e-9));  // previous frame = the first (identity)
  EXPECT_GT(r.total_ms, 0);
}

TEST(RgbdOdometry, PairFunctionMatchesAndGuessStartsWithoutFeatures) {
  const PinholeIntrinsics K;
  const Eigen::Isometry3d T1 = pose(-0.02, 0.0, 0.03, -0.5, 1.0);
  cv::Mat c0, d0, c1, d1;
  testing::renderSynthRgbd(K, Eigen::Isometry3d::Identity(), c0, d0);
  testing::renderSynthRgbd(K, T1, c1, d1);
  // source = frame 1, target = frame 0: T_target_source = T_world_cam1.
  const RgbdPairResult r = alignRgbdPair(c1, d1, c0, d0, K);
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_TRUE(r.ransac_ok);
  EXPECT_LT((r.T_target_source.translation() - T1.translation()).norm(), 1e-3);
  // Grey images: no corners, so RANSAC fails and the guess starts the dense ICP.
  const cv::Mat g0(c0.size(), CV_8UC3, cv::Scalar(128, 128, 128));
  RgbdOdometryParams p;
  const RgbdPairResult q = alignRgbdPair(g0, d1, g0, d0, K, T1 * pose(0.005, 0, 0, 0, 0), p);
  EXPECT_EQ(q.status, Status::kOk);
  EXPECT_FALSE(q.ransac_ok);
  EXPECT_LT((q.T_target_source.translation() - T1.translation()).norm(), 3e-3);
}

TEST(RgbdOdometry, FeaturelessAndDepthlessFramesFallBackToTheMotionModel) {
  const PinholeIntrinsics K;
  cv::Mat c0, d0, c1, d1;
  testing::renderSynthRgbd(K, Eigen::Isometry3d::Identity(), c0, d0);
  testing::renderSynthRgbd(K, pose(0.02, 0, 0, 0, 0), c1, d1);
  RgbdOdometry odo(K);
  odo.step(c0, d0);
  const RgbdOdometryResult moved = odo.step(c1, d1);
  ASSERT_EQ(moved.tracking, Tracking::kOk);
  // A featureless frame (uniform colour) with depth: dense ICP from the motion model.
  const cv::Mat grey(c0.size(), CV_8UC3, cv::Scalar(90, 90, 90));
  cv::Mat c2, d2;
  testing::renderSynthRgbd(K, pose(0.04, 0, 0, 0, 0), c2, d2);
  const RgbdOdometryResult flat = odo.step(grey, d2);
  EXPECT_EQ(flat.status, Status::kOk);
  EXPECT_EQ(flat.tracking, Tracking::kMotionModel);
  EXPECT_EQ(flat.ransac_inliers, 0);
  EXPECT_FALSE(flat.message.empty());
  EXPECT_LT((flat.T_world_cam.translation() - Eigen::Vector3d(0.04, 0, 0)).norm(), 3e-3);
  // No depth at all: the pose is the constant-velocity prediction, no crash.
  const cv::Mat none(d0.size(), CV_32F, cv::Scalar(0));
  const RgbdOdometryResult blind = odo.step(c2, none);
  EXPECT_EQ(blind.tracking, Tracking::kMotionModel);
  EXPECT_FALSE(blind.converged);
  EXPECT_NE(blind.message.find("motion model"), std::string::npos) << blind.message;
  EXPECT_TRUE(blind.T_world_cam.matrix().allFinite());
  EXPECT_TRUE(blind.T_prev_cur.isApprox(flat.T_prev_cur, 1e-9));
  // NaN depth is "no measurement" as well.
  const cv::Mat nan(d0.size(), CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  EXPECT_EQ(odo.step(c2, nan).tracking, Tracking::kMotionModel);
  odo.reset();
  EXPECT_EQ(odo.step(c0, d0).tracking, Tracking::kFirst);
}

TEST(RgbdOdometry, RejectsWrongInputs) {
  const PinholeIntrinsics K;
  RgbdOdometry odo(K);
  const cv::Mat c(480, 640, CV_8UC3, cv::Scalar(0)), d(480, 640, CV_32F, cv::Scalar(1));
  EXPECT_THROW(odo.step(c(cv::Rect(0, 0, 320, 240)), d), Error);
  EXPECT_THROW(odo.step(c, cv::Mat(480, 640, CV_16U, cv::Scalar(1000))), Error);
  EXPECT_THROW(odo.step(cv::Mat(), d), Error);
  try {
    odo.step(c, d(cv::Rect(0, 0, 320, 240)));
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("320x240"), std::string::npos) << e.what();
  }
}

TEST(RgbdOdometryParams, Validate) {
  EXPECT_NO_THROW(RgbdOdometryParams{}.validate());
  auto bad = [](auto mutate) {
    RgbdOdometryParams p;
    mutate(p);
    return p;
  };
  EXPECT_THROW(bad([](auto& p) { p.alpha = 1.5; }).validate(), Error);
  EXPECT_THROW(bad([](auto& p) { p.alpha = std::nan(""); }).validate(), Error);
  EXPECT_THROW(bad([](auto& p) { p.icp_iterations.clear(); }).validate(), Error);
  EXPECT_THROW(bad([](auto& p) { p.icp_iterations = {5, -1}; }).validate(), Error);
  EXPECT_THROW(bad([](auto& p) { p.min_inliers = 2; }).validate(), Error);
  EXPECT_THROW(bad([](auto& p) { p.harris_block = 4; }).validate(), Error);
  EXPECT_THROW(bad([](auto& p) { p.pyramid_levels = 0; }).validate(), Error);
  EXPECT_THROW(bad([](auto& p) { p.min_depth_m = 5; p.max_depth_m = 4; }).validate(), Error);
  EXPECT_THROW(bad([](auto& p) { p.keyframe_min_overlap = 1.2; }).validate(), Error);
  try {
    bad([](auto& p) { p.ransac_inlier_m = 0; }).validate();
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ransac_inlier_m"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RgbdOdometry(PinholeIntrinsics{}, bad([](auto& p) { p.dense_stride = 0; })), Error);
  PinholeIntrinsics k;
  k.fx = -1;
  EXPECT_THROW(RgbdOdometry{k}, Error);
}

TEST(RgbdOdometry, IclLivingRoomFramesZeroToFour) {
  TERRAMAP_REQUIRE_SHARED(seq, "icl_livingroom1/sequence/image/00000.jpg");
  TERRAMAP_REQUIRE_SHARED(log, "icl_livingroom1/rgbd5/trajectory.log");
  const std::string dir = testing::sharedData("icl_livingroom1/sequence");
  const std::vector<io::StampedPose> log_poses = io::readRedwoodLog(log);
  ASSERT_EQ(log_poses.size(), 5u);
  std::vector<Eigen::Isometry3d> truth;
  for (const auto& p : log_poses) truth.push_back(p.T_world_cam);
  const io::RgbdSequence sequence = io::openRgbdSequence(dir);
  const PinholeIntrinsics K;  // fx = fy = 525, cx = 319.5, cy = 239.5 (data README)
  RgbdOdometry odo(K);
  for (int i = 0; i < 5; ++i) {
    const io::RgbdImages im = io::readRgbdFrame(sequence, size_t(i));  // depth in mm -> metres
    const RgbdOdometryResult r = odo.step(im.color, im.depth);
    ASSERT_EQ(r.status, Status::kOk) << "frame " << i << ": " << r.message;
    EXPECT_EQ(r.tracking, i == 0 ? Tracking::kFirst : Tracking::kOk) << "frame " << i;
    const Eigen::Isometry3d ref = truth[0].inverse() * truth[i];  // first pose the identity
    // Measured 0.005-0.01 cm; 1 mm and 0.05 degrees leave room for other CPUs / OpenCV builds.
    EXPECT_LT((r.T_world_cam.translation() - ref.translation()).norm(), 1e-3) << "frame " << i;
    EXPECT_LT(rotDeg(r.T_world_cam, ref), 0.05) << "frame " << i;
  }
}

}  // namespace
}  // namespace terramap
