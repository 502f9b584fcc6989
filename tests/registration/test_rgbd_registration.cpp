// RgbdRegistration: RgbdIcp as a pcl::Registration, used through the PCL base class.
#include <gtest/gtest.h>

#include <limits>
#include <memory>

#include "organised_cloud.hpp"
#include "rgbd_synth.hpp"
#include "terramap/registration/rgbd_registration.hpp"

namespace terramap {
namespace {

using P = pcl::PointXYZRGB;
using Cloud = pcl::PointCloud<P>;

using testing::organisedCloud;

struct Views {
  PinholeIntrinsics K;
  Eigen::Isometry3d T1 = Eigen::Isometry3d::Identity();
  Cloud::Ptr src, tgt;
  Views() {
    T1.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d(0.3, 1, 0.1).normalized()).toRotationMatrix();
    T1.translation() = Eigen::Vector3d(0.02, 0.01, -0.03);
    cv::Mat c0, d0, c1, d1;
    testing::renderSynthRgbd(K, Eigen::Isometry3d::Identity(), c0, d0);
    testing::renderSynthRgbd(K, T1, c1, d1);
    tgt = organisedCloud(c0, d0, K);
    src = organisedCloud(c1, d1, K);
    // Holes, as a depth camera leaves them: NaN points of the organised clouds.
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int u = 0; u < 40; ++u) src->at(u, 7).x = src->at(u, 7).y = src->at(u, 7).z = nan;
    for (int u = 100; u < 140; ++u) tgt->at(u, 300).x = tgt->at(u, 300).y = tgt->at(u, 300).z = nan;
  }
};

/// Written for any pcl::Registration, as PCL code is (e.g. a pairwise loop over a sequence).
Eigen::Matrix4f alignPair(pcl::Registration<P, P>& reg, const Cloud::Ptr& src, const Cloud::Ptr& tgt, Cloud& out,
                          bool& converged) {
  reg.setInputSource(src);
  reg.setInputTarget(tgt);
  reg.align(out);
  converged = reg.hasConverged();
  return reg.getFinalTransformation();
}

TEST(RgbdRegistration, AlignsThroughThePclBaseAsRgbdIcpDoes) {
  const Views v;
  auto reg = std::make_shared<RgbdRegistration>(v.K);
  pcl::Registration<P, P>::Ptr base = reg;  // a pcl::Registration<PointXYZRGB, PointXYZRGB>::Ptr
  EXPECT_EQ(base->getClassName(), "RgbdRegistration");
  Cloud out;
  bool converged = false;
  const Eigen::Matrix4f T = alignPair(*base, v.src, v.tgt, out, converged);
  ASSERT_TRUE(converged) << reg->getResult().message;
  EXPECT_LT((T.topRightCorner<3, 1>().cast<double>() - v.T1.translation()).norm(), 1e-3);
  EXPECT_LT((T.topLeftCorner<3, 3>().cast<double>() - v.T1.linear()).norm(), 1e-3);
  EXPECT_EQ(base->getFinalTransformation(), base->getLastIncrementalTransformation());
  EXPECT_EQ(base->getMaximumIterations(), 6);  // the finest level's of RgbdOdometryParams
  // The same answer as the light facade, bit for bit.
  RgbdIcp icp;
  icp.setIntrinsics(v.K);
  icp.setInputSource(v.src);
  icp.setInputTarget(v.tgt);
  Cloud out2;
  icp.align(out2);
  EXPECT_EQ(icp.getFinalTransformation(), T);
  // The output is the source moved into the target frame, organised as the source.
  ASSERT_EQ(out.size(), v.src->size());
  EXPECT_EQ(out.width, v.src->width);
  const Eigen::Vector3f p = v.src->at(320, 240).getVector3fMap();
  EXPECT_LT((out.at(320, 240).getVector3fMap() - (T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>())).norm(), 1e-5);
}

TEST(RgbdRegistration, FitnessScoreIsPclsAndBuildsItsTreeOnlyWhenAsked) {
  const Views v;
  RgbdRegistration reg(v.K);
  pcl::Registration<P, P>& base = reg;
  Cloud out;
  bool converged = false;
  alignPair(base, v.src, v.tgt, out, converged);
  ASSERT_TRUE(converged);
  const auto tree = std::dynamic_pointer_cast<detail::LazyKdTree<P>>(base.getSearchMethodTarget());
  ASSERT_NE(tree, nullptr);
  EXPECT_FALSE(tree->built());  // align() did not pay for a kd-tree of 307 200 points
  // PCL's mean squared nearest-neighbour distance over the moved source (its holes find no
  // neighbour, where KdTreeFLANN would assert): near zero for views 2 cm apart aligned to 1 mm.
  const double fitness = base.getFitnessScore(0.05 * 0.05);
  EXPECT_TRUE(tree->built());
  EXPECT_GE(fitness, 0.0);
  EXPECT_LT(fitness, 1e-4);
}

TEST(RgbdRegistration, PclSettersReachTheOdometryParams) {
  RgbdRegistration reg;
  pcl::Registration<P, P>& base = reg;
  EXPECT_EQ(reg.getParams().icp_iterations, (std::vector<int>{6, 6, 8}));  // untouched: the per-level list
  base.setMaximumIterations(3);
  base.setMaxCorrespondenceDistance(0.05);
  base.setRANSACOutlierRejectionThreshold(0.02);
  base.setRANSACIterations(50);
  const RgbdOdometryParams p = reg.getParams();
  EXPECT_EQ(p.icp_iterations, (std::vector<int>{3}));
  EXPECT_DOUBLE_EQ(p.max_correspondence_m, 0.05);
  EXPECT_DOUBLE_EQ(p.ransac_inlier_m, 0.02);
  EXPECT_EQ(p.ransac_iterations, 50);
}

TEST(RgbdRegistration, WrongCloudsDoNotConvergeAndDoNotThrow) {
  const Views v;
  RgbdRegistration reg(v.K);
  pcl::Registration<P, P>& base = reg;
  Cloud out;
  bool converged = true;
  auto flat = std::make_shared<Cloud>();
  flat->resize(size_t(v.K.width) * size_t(v.K.height));  // width 307200, height 1: not organised
  EXPECT_NO_THROW(alignPair(base, flat, v.tgt, out, converged));
  EXPECT_FALSE(converged);
  // A subset of the source: the RGB-D alignment needs the whole organised image.
  base.setIndices(std::make_shared<pcl::Indices>(pcl::Indices{0, 1, 2}));
  EXPECT_NO_THROW(alignPair(base, v.src, v.tgt, out, converged));
  EXPECT_FALSE(converged);
}

}  // namespace
}  // namespace terramap
