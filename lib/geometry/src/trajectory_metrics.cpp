// ATE and RPE of the TUM RGB-D benchmark (Sturm et al. 2012, §VI): evaluate_ate.py aligns the
// estimated positions to the reference by the closed-form least-squares rigid transform (Horn
// 1987; here Umeyama 1991 without scale, the same minimiser) and reports the residual position
// errors; evaluate_rpe.py compares relative motions E_i = (Q_i^-1 Q_{i+d})^-1 (P_i^-1 P_{i+d}).
#include "terramap/geometry/trajectory_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

#include <Eigen/Dense>

#include "terramap/core/error.hpp"

namespace terramap {

const Settings<TrajectoryMatchParams>& TrajectoryMatchParams::settings() {
  using P = TrajectoryMatchParams;
  static const Settings<P> t = {setting::number<P>(
      "max_dt", [](auto& p) -> auto& { return p.max_dt; }, "s", range::atLeast(0),
      "largest stamp difference of a matched pair (frame indices match exactly)")};
  return t;
}

void TrajectoryMatchParams::validate() const {
  checkSettings(settings(), *this);
}

std::vector<std::pair<int, int>> matchByStamp(const std::vector<TrajectoryPose>& est,
                                              const std::vector<TrajectoryPose>& ref,
                                              const TrajectoryMatchParams& params) {
  params.validate();
  // As the benchmark's associate.py: every pair within max_dt, the closest first, each pose
  // used once; then in estimate order.
  std::vector<int> order(ref.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return ref[size_t(a)].stamp < ref[size_t(b)].stamp; });
  std::vector<double> stamps(ref.size());
  for (size_t k = 0; k < order.size(); ++k) stamps[k] = ref[size_t(order[k])].stamp;
  std::vector<std::tuple<double, int, int>> cand;
  for (size_t i = 0; i < est.size(); ++i) {
    const double t = est[i].stamp;
    if (!std::isfinite(t)) continue;
    auto it = std::lower_bound(stamps.begin(), stamps.end(), t - params.max_dt);
    for (; it != stamps.end() && *it <= t + params.max_dt; ++it) {
      const size_t k = size_t(it - stamps.begin());
      cand.emplace_back(std::abs(*it - t), int(i), order[k]);
    }
  }
  std::sort(cand.begin(), cand.end());
  std::vector<char> est_used(est.size(), 0), ref_used(ref.size(), 0);
  std::vector<std::pair<int, int>> pairs;
  for (const auto& [dt, i, j] : cand) {
    (void)dt;
    if (est_used[size_t(i)] || ref_used[size_t(j)]) continue;
    est_used[size_t(i)] = ref_used[size_t(j)] = 1;
    pairs.emplace_back(i, j);
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

namespace {
void checkPairs(const std::vector<TrajectoryPose>& est, const std::vector<TrajectoryPose>& ref,
                const std::vector<std::pair<int, int>>& pairs) {
  for (const auto& [i, j] : pairs)
    require(i >= 0 && size_t(i) < est.size() && j >= 0 && size_t(j) < ref.size(),
            "trajectory pair (" + std::to_string(i) + ", " + std::to_string(j) + ") out of range");
}
}  // namespace

AteResult computeAte(const std::vector<TrajectoryPose>& est, const std::vector<TrajectoryPose>& ref,
                     const std::vector<std::pair<int, int>>& pairs) {
  checkPairs(est, ref, pairs);
  if (pairs.size() < 3)
    throw Error("ATE needs at least 3 matched poses, got " + std::to_string(pairs.size()));
  const Eigen::Index n = Eigen::Index(pairs.size());
  Eigen::Matrix3Xd P(3, n), Q(3, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    P.col(k) = est[size_t(pairs[size_t(k)].first)].T_world_cam.translation();
    Q.col(k) = ref[size_t(pairs[size_t(k)].second)].T_world_cam.translation();
  }
  require(P.allFinite() && Q.allFinite(), "ATE: a position is not finite");
  AteResult r;
  r.pairs = int(n);
  // Umeyama (1991) eq. 34-42 without scale: the rotation and translation minimising
  // sum |Q_k - (R P_k + t)|^2 (Horn 1987's minimiser), reflection excluded.
  const Eigen::Matrix4d T = Eigen::umeyama(P, Q, false);
  r.T_ref_est.matrix() = T;
  std::vector<double> e(static_cast<size_t>(n));
  double s2 = 0, s1 = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double d = (r.T_ref_est * Eigen::Vector3d(P.col(k)) - Q.col(k)).norm();
    e[size_t(k)] = d;
    s2 += d * d;
    s1 += d;
    r.max_m = std::max(r.max_m, d);
  }
  r.rmse_m = std::sqrt(s2 / double(n));
  r.mean_m = s1 / double(n);
  std::vector<double> sorted = e;
  std::sort(sorted.begin(), sorted.end());
  r.median_m = n % 2 ? sorted[size_t(n / 2)] : 0.5 * (sorted[size_t(n / 2 - 1)] + sorted[size_t(n / 2)]);
  for (Eigen::Index k = 1; k < n; ++k) r.path_length_m += (P.col(k) - P.col(k - 1)).norm();
  return r;
}

RpeResult computeRpe(const std::vector<TrajectoryPose>& est, const std::vector<TrajectoryPose>& ref,
                     const std::vector<std::pair<int, int>>& pairs, int delta) {
  require(delta >= 1, "RPE delta must be >= 1, got " + std::to_string(delta));
  checkPairs(est, ref, pairs);
  RpeResult r;
  r.delta = delta;
  double t2 = 0, t1 = 0, a2 = 0, a1 = 0;
  for (size_t i = 0; i + size_t(delta) < pairs.size(); ++i) {
    const size_t j = i + size_t(delta);
    const Eigen::Isometry3d& Pi = est[size_t(pairs[i].first)].T_world_cam;
    const Eigen::Isometry3d& Pj = est[size_t(pairs[j].first)].T_world_cam;
    const Eigen::Isometry3d& Qi = ref[size_t(pairs[i].second)].T_world_cam;
    const Eigen::Isometry3d& Qj = ref[size_t(pairs[j].second)].T_world_cam;
    const Eigen::Isometry3d E = (Qi.inverse() * Qj).inverse() * (Pi.inverse() * Pj);
    const double dt = E.translation().norm();
    // Rotation angle: evaluate_rpe.py's acos((trace - 1) / 2), as atan2(sin, cos) so that small
    // angles keep their precision (acos near 1 loses half the digits).
    const Eigen::Matrix3d& R = E.linear();
    const double sn = 0.5 * Eigen::Vector3d(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1)).norm();
    const double cs = 0.5 * (R.trace() - 1.0);
    const double da = std::atan2(sn, cs) * 180.0 / M_PI;
    t2 += dt * dt;
    t1 += dt;
    a2 += da * da;
    a1 += da;
    ++r.pairs;
  }
  if (r.pairs > 0) {
    r.trans_rmse_m = std::sqrt(t2 / r.pairs);
    r.trans_mean_m = t1 / r.pairs;
    r.rot_rmse_deg = std::sqrt(a2 / r.pairs);
    r.rot_mean_deg = a1 / r.pairs;
  }
  return r;
}

}  // namespace terramap
