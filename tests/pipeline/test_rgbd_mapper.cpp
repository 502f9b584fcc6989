// RgbdMapper (terramap/pipeline/rgbd_mapper.hpp), the library class of `terramap rgbd-map`: the
// synthetic room at known poses, the same map and trajectory whether a frame is stepped or
// prepared ahead on another thread, the every-n-th rules, and its order checks.
#include "terramap/pipeline/rgbd_mapper.hpp"
#include "terramap/mapping/semantic_map_settings.hpp"
#include "terramap/pipeline/rgbd_mapper_settings.hpp"
#include "settings_check.hpp"

#include <gtest/gtest.h>

#include <future>
#include <vector>

#include "../registration/rgbd_synth.hpp"
#include "terramap/core/error.hpp"

namespace terramap {
namespace {

Eigen::Isometry3d along(double x) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, 0.0, 0.5 * x);
  return T;
}

struct Frames {
  std::vector<cv::Mat> color, depth;
  std::vector<Eigen::Isometry3d> truth;
};

const Frames& room() {
  static const Frames f = [] {
    Frames f;
    const PinholeIntrinsics K;
    for (int k = 0; k < 6; ++k) {
      cv::Mat c, d;
      f.truth.push_back(along(0.01 * k));
      testing::renderSynthRgbd(K, f.truth.back(), c, d);
      f.color.push_back(c);
      f.depth.push_back(d);
    }
    return f;
  }();
  return f;
}

TEST(RgbdMapperParams, SettingsTableHasTheStructsDefaultsAndReachesEachField) {
  testing::expectBoundToTheirFields(rgbdMapperSettings(), rgbdMapperSettingInfo(), RgbdMapperParams{});
  testing::expectBoundToTheirFields(semanticMapSettings(), semanticMapSettingInfo(), SemanticMapParams{});
}

TEST(RgbdMapper, StepTracksTheRoomAndFusesEveryFrame) {
  const Frames& f = room();
  RgbdMapper m(PinholeIntrinsics{});
  for (size_t k = 0; k < f.color.size(); ++k) {
    const RgbdMapperFrame r = m.step(f.color[k], f.depth[k], double(k));
    ASSERT_EQ(r.odometry.status, Status::kOk) << r.odometry.message;
    EXPECT_EQ(r.index, k);
    EXPECT_TRUE(r.fused);
    EXPECT_TRUE(r.labelled);
    EXPECT_TRUE(r.usable_depth);
    EXPECT_LT((r.odometry.T_world_cam.translation() - f.truth[k].translation()).norm(), 2e-3) << k;
  }
  ASSERT_EQ(m.trajectory().size(), f.color.size());
  EXPECT_EQ(m.trajectory()[3].stamp, 3.0);
  EXPECT_GT(m.map().voxels(), 1000u);
  EXPECT_FALSE(m.hasTerrain());
}

TEST(RgbdMapper, PreparedAheadOnAThreadGivesTheSameMapAndPoses) {
  const Frames& f = room();
  RgbdMapper a(PinholeIntrinsics{}), b(PinholeIntrinsics{});
  for (size_t k = 0; k < f.color.size(); ++k) a.step(f.color[k], f.depth[k], double(k));
  // b: frame k + 1 prepared on a worker while frame k is committed (what rgbd-map does).
  std::future<RgbdMapperPrepared> next = std::async(std::launch::async, [&] { return b.prepare(f.color[0], f.depth[0], 0.0); });
  for (size_t k = 0; k < f.color.size(); ++k) {
    RgbdMapperPrepared p = next.get();
    if (k + 1 < f.color.size())
      next = std::async(std::launch::async, [&, k] { return b.prepare(f.color[k + 1], f.depth[k + 1], double(k + 1)); });
    b.commit(std::move(p));
  }
  ASSERT_EQ(a.trajectory().size(), b.trajectory().size());
  for (size_t k = 0; k < a.trajectory().size(); ++k)
    EXPECT_TRUE(a.trajectory()[k].T_world_cam.isApprox(b.trajectory()[k].T_world_cam, 1e-12)) << k;
  const auto pa = a.map().points(), pb = b.map().points();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].x, pb[i].x);
    EXPECT_EQ(pa[i].label, pb[i].label);
  }
}

TEST(RgbdMapper, EveryNthFrameRulesAndOrderChecks) {
  const Frames& f = room();
  RgbdMapperParams p;
  p.map_every = 2;
  p.label_every = 2;  // of the fused frames: frames 0 and 4
  RgbdMapper m(PinholeIntrinsics{}, p);
  std::vector<int> fused, labelled;
  for (size_t k = 0; k < f.color.size(); ++k) {
    const RgbdMapperFrame r = m.step(f.color[k], f.depth[k], double(k));
    if (r.fused) fused.push_back(int(k));
    if (r.labelled) labelled.push_back(int(k));
  }
  EXPECT_EQ(fused, (std::vector<int>{0, 2, 4}));
  EXPECT_EQ(labelled, (std::vector<int>{0, 4}));
  EXPECT_EQ(m.trajectory().size(), f.color.size());  // the odometry sees every frame
  // Out of order: a frame committed twice, two frames prepared ahead.
  RgbdMapper o(PinholeIntrinsics{});
  RgbdMapperPrepared p0 = o.prepare(f.color[0], f.depth[0], 0);
  RgbdMapperPrepared p1 = o.prepare(f.color[1], f.depth[1], 1);
  EXPECT_THROW(o.prepare(f.color[2], f.depth[2], 2), Error);
  EXPECT_THROW(o.commit(std::move(p1)), Error);
  RgbdMapperPrepared again = p0;  // the same frame, to commit twice
  o.commit(std::move(p0));
  EXPECT_THROW(o.commit(std::move(again)), Error);
  // Bad input is named, not processed.
  RgbdMapper e(PinholeIntrinsics{});
  EXPECT_THROW(e.step(cv::Mat(10, 10, CV_8UC3), f.depth[0], 0), Error);
  RgbdMapperParams bad;
  bad.map_every = 0;
  EXPECT_THROW(RgbdMapper(PinholeIntrinsics{}, bad), Error);
}

}  // namespace
}  // namespace terramap
