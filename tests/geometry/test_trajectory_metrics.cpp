// Trajectory metrics (TUM RGB-D benchmark ATE / RPE) on trajectories with known answers.
#include "terramap/geometry/trajectory_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "terramap/core/error.hpp"

namespace terramap {
namespace {

Eigen::Isometry3d pose(double yaw, double pitch, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  T.translation() = t;
  return T;
}

/// A curved, non-planar reference: n poses, stamps 0, 0.1, ...
std::vector<TrajectoryPose> curve(int n) {
  std::vector<TrajectoryPose> v(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    v[size_t(k)].stamp = 0.1 * k;
    v[size_t(k)].T_world_cam = pose(0.05 * k, 0.02 * std::sin(0.3 * k),
                                    Eigen::Vector3d(std::cos(0.1 * k) * 3, std::sin(0.1 * k) * 2, 0.05 * k * k / n));
  }
  return v;
}

std::vector<std::pair<int, int>> identityPairs(int n) {
  std::vector<std::pair<int, int>> p;
  for (int k = 0; k < n; ++k) p.emplace_back(k, k);
  return p;
}

TEST(TrajectoryMetrics, RigidlyMovedCopyHasZeroError) {
  const std::vector<TrajectoryPose> ref = curve(30);
  const Eigen::Isometry3d G = pose(1.1, -0.4, Eigen::Vector3d(5, -2, 0.7));
  std::vector<TrajectoryPose> est = ref;
  for (auto& p : est) p.T_world_cam = G * p.T_world_cam;
  const auto pairs = matchByStamp(est, ref);
  ASSERT_EQ(pairs.size(), 30u);
  const AteResult a = computeAte(est, ref, pairs);
  EXPECT_EQ(a.pairs, 30);
  EXPECT_LT(a.rmse_m, 1e-9);
  EXPECT_LT(a.max_m, 1e-9);
  // The alignment recovers G^-1 (est -> ref).
  EXPECT_TRUE(a.T_ref_est.isApprox(G.inverse(), 1e-9)) << a.T_ref_est.matrix();
  // RPE is invariant to a world change: zero.
  const RpeResult r = computeRpe(est, ref, pairs, 1);
  EXPECT_EQ(r.pairs, 29);
  EXPECT_LT(r.trans_rmse_m, 1e-9);
  EXPECT_LT(r.rot_rmse_deg, 1e-6);
  // Path length: the sum of the steps of the estimate.
  double len = 0;
  for (size_t k = 1; k < ref.size(); ++k)
    len += (ref[k].T_world_cam.translation() - ref[k - 1].T_world_cam.translation()).norm();
  EXPECT_NEAR(a.path_length_m, len, 1e-9);
}

TEST(TrajectoryMetrics, KnownOffsetsGiveKnownAte) {
  // Every reference position twice, its two copies in the estimate displaced by +d and -d along
  // z: the offsets have zero mean and no correlation with the positions, so the best rigid
  // alignment is the identity and every error is d.
  const double d = 0.03;
  std::vector<TrajectoryPose> ref(40), est(40);
  for (int k = 0; k < 40; ++k) {
    ref[size_t(k)].stamp = est[size_t(k)].stamp = k;
    ref[size_t(k)].T_world_cam.translation() = Eigen::Vector3d(0.1 * (k / 2), std::sin(0.2 * (k / 2)), 0.01 * (k / 2));
    est[size_t(k)].T_world_cam.translation() = ref[size_t(k)].T_world_cam.translation() + Eigen::Vector3d(0, 0, k % 2 ? d : -d);
  }
  const AteResult a = computeAte(est, ref, identityPairs(40));
  EXPECT_NEAR(a.rmse_m, d, 1e-12);
  EXPECT_NEAR(a.mean_m, d, 1e-12);
  EXPECT_NEAR(a.median_m, d, 1e-12);
  EXPECT_NEAR(a.max_m, d, 1e-12);
  EXPECT_TRUE(a.T_ref_est.isApprox(Eigen::Isometry3d::Identity(), 1e-12)) << a.T_ref_est.matrix();
  // Random offsets of a known RMS on a big non-planar trajectory: the alignment absorbs little
  // (6 degrees of freedom of 3 x 400), so the ATE is the offsets' RMS within a few percent.
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0, 0.01);
  const std::vector<TrajectoryPose> ref2 = curve(400);
  std::vector<TrajectoryPose> est2 = ref2;
  double s2 = 0;
  for (auto& p : est2) {
    const Eigen::Vector3d e(g(rng), g(rng), g(rng));
    s2 += e.squaredNorm();
    p.T_world_cam.translation() += e;
  }
  const double rms = std::sqrt(s2 / 400);
  const AteResult a2 = computeAte(est2, ref2, identityPairs(400));
  EXPECT_LE(a2.rmse_m, rms + 1e-12);  // the alignment can only lower it
  EXPECT_GT(a2.rmse_m, 0.97 * rms);
}

TEST(TrajectoryMetrics, RpeOfAKnownDrift) {
  // The estimate drifts by a constant extra motion D each step: E_i = D for delta 1, so the RPE
  // is |t_D| and angle(D) exactly; for delta 2 E = (Q^-1 Q') ^-1 ... depends on the motion, but
  // with a pure translation drift and a reference of pure translations it is 2 |t_D|.
  const int n = 20;
  std::vector<TrajectoryPose> ref(n), est(n);
  const Eigen::Isometry3d step = pose(0, 0, Eigen::Vector3d(0.5, 0, 0));
  const Eigen::Isometry3d D = pose(0.01, 0, Eigen::Vector3d(0, 0.002, 0));
  for (int k = 0; k < n; ++k) {
    ref[size_t(k)].stamp = est[size_t(k)].stamp = k;
    if (k == 0) continue;
    ref[size_t(k)].T_world_cam = ref[size_t(k - 1)].T_world_cam * step;
    est[size_t(k)].T_world_cam = est[size_t(k - 1)].T_world_cam * step * D;
  }
  const RpeResult r = computeRpe(est, ref, identityPairs(n), 1);
  EXPECT_EQ(r.pairs, n - 1);
  EXPECT_EQ(r.delta, 1);
  // E = step^-1 * step * D = D
  EXPECT_NEAR(r.trans_rmse_m, 0.002, 1e-12);
  EXPECT_NEAR(r.trans_mean_m, 0.002, 1e-12);
  EXPECT_NEAR(r.rot_rmse_deg, 0.01 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(r.rot_mean_deg, 0.01 * 180 / M_PI, 1e-9);
  // Translation-only drift, delta 3: E = 3 t_D.
  for (int k = 1; k < n; ++k)
    est[size_t(k)].T_world_cam = est[size_t(k - 1)].T_world_cam * step * pose(0, 0, Eigen::Vector3d(0, 0.002, 0));
  const RpeResult r3 = computeRpe(est, ref, identityPairs(n), 3);
  EXPECT_EQ(r3.pairs, n - 3);
  EXPECT_NEAR(r3.trans_rmse_m, 0.006, 1e-12);
  EXPECT_NEAR(r3.rot_rmse_deg, 0, 1e-9);
  // Too few pairs: zero pairs, no error; bad delta: Error.
  EXPECT_EQ(computeRpe(est, ref, identityPairs(3), 3).pairs, 0);
  EXPECT_THROW(computeRpe(est, ref, identityPairs(n), 0), Error);
}

TEST(TrajectoryMetrics, MatchByStampIsNearestAndOneToOne) {
  std::vector<TrajectoryPose> est(4), ref(5);
  const double es[] = {1.0, 2.0, 2.011, 5.0};
  const double rs[] = {0.0, 1.015, 2.01, 3.0, 4.99};
  for (int k = 0; k < 4; ++k) est[size_t(k)].stamp = es[k];
  for (int k = 0; k < 5; ++k) ref[size_t(k)].stamp = rs[k];
  const auto p = matchByStamp(est, ref);
  // 2.011 takes 2.01 (closer than 2.0's 0.01), 2.0 has nothing else within 0.02.
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0], std::make_pair(0, 1));
  EXPECT_EQ(p[1], std::make_pair(2, 2));
  EXPECT_EQ(p[2], std::make_pair(3, 4));
  TrajectoryMatchParams mp;
  mp.max_dt = 0.005;
  EXPECT_EQ(matchByStamp(est, ref, mp).size(), 1u);  // only 2.011 / 2.01
  mp.max_dt = -1;
  EXPECT_THROW(matchByStamp(est, ref, mp), Error);
  // Exact frame indices with max_dt 0.
  mp.max_dt = 0;
  std::vector<TrajectoryPose> a(3), b(3);
  for (int k = 0; k < 3; ++k) a[size_t(k)].stamp = k, b[size_t(k)].stamp = k + 1;
  EXPECT_EQ(matchByStamp(a, b, mp).size(), 2u);
}

TEST(TrajectoryMetrics, AteNeedsThreePairs) {
  const std::vector<TrajectoryPose> t = curve(5);
  EXPECT_THROW(computeAte(t, t, identityPairs(2)), Error);
  EXPECT_THROW(computeAte(t, t, {{0, 0}, {1, 1}, {2, 9}}), Error);  // out of range
  EXPECT_NO_THROW(computeAte(t, t, identityPairs(3)));
}

}  // namespace
}  // namespace terramap
