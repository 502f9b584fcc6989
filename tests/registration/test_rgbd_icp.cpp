// RgbdIcp: the pcl::Registration-style wrapper over alignRgbdPair, on organised clouds.
#include <gtest/gtest.h>

#include <limits>

#include "organised_cloud.hpp"
#include "rgbd_synth.hpp"
#include "terramap/core/error.hpp"
#include "terramap/registration/rgbd_icp.hpp"

namespace terramap {
namespace {

using testing::organisedCloud;

TEST(RgbdIcp, AlignsTwoViews) {
  const PinholeIntrinsics K;
  Eigen::Isometry3d T1 = Eigen::Isometry3d::Identity();
  T1.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d(0.3, 1, 0.1).normalized()).toRotationMatrix();
  T1.translation() = Eigen::Vector3d(0.02, 0.01, -0.03);
  cv::Mat c0, d0, c1, d1;
  testing::renderSynthRgbd(K, Eigen::Isometry3d::Identity(), c0, d0);
  testing::renderSynthRgbd(K, T1, c1, d1);
  auto tgt = organisedCloud(c0, d0, K);
  auto src = organisedCloud(c1, d1, K);
  src->at(5, 5).z = std::numeric_limits<float>::quiet_NaN();  // a hole in the source
  src->at(5, 5).x = src->at(5, 5).y = std::numeric_limits<float>::quiet_NaN();

  RgbdIcp icp;
  EXPECT_EQ(icp.getFitnessScore(), std::numeric_limits<double>::max());
  EXPECT_FALSE(icp.hasConverged());
  icp.setIntrinsics(K);
  icp.setInputSource(src);
  icp.setInputTarget(tgt);
  RgbdIcp::PointCloud out;
  icp.align(out);
  ASSERT_TRUE(icp.hasConverged()) << icp.getResult().message;
  const Eigen::Matrix4f T = icp.getFinalTransformation();
  const RgbdPairResult& res = icp.getResult();
  SCOPED_TRACE(::testing::Message() << "inliers " << res.ransac_inliers << " of " << res.matches << ", iterations "
                                    << res.icp_iterations << ", dense " << res.dense_points << " rms " << res.dense_rms_m
                                    << " m, feature rms " << res.feature_rms_m << " m");
  EXPECT_LT((T.topRightCorner<3, 1>().cast<double>() - T1.translation()).norm(), 1e-3);
  EXPECT_LT((T.topLeftCorner<3, 3>().cast<double>() - T1.linear()).norm(), 1e-3);
  EXPECT_LT(icp.getFitnessScore(), 1e-5);  // mean squared point-to-plane residual (m^2)
  EXPECT_GT(icp.getResult().ransac_inliers, 20);
  // The output is the source moved into the target frame.
  ASSERT_EQ(out.size(), src->size());
  EXPECT_TRUE(out.isOrganized());
  const Eigen::Vector3f p = src->at(320, 240).getVector3fMap();
  EXPECT_LT((out.at(320, 240).getVector3fMap() - (T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>())).norm(), 1e-5);
}

TEST(RgbdIcp, RejectsMissingAndUnorganisedClouds) {
  RgbdIcp icp;
  RgbdIcp::PointCloud out;
  EXPECT_THROW(icp.align(out), Error);
  auto flat = std::make_shared<RgbdIcp::PointCloud>();
  flat->resize(640 * 480);  // width 307200, height 1: not organised
  icp.setInputSource(flat);
  icp.setInputTarget(flat);
  try {
    icp.align(out);
    FAIL() << "no throw";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("organised"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace terramap
