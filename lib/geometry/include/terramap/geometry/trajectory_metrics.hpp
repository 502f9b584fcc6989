#pragma once
// Trajectory error metrics (Sturm et al. 2012, the TUM RGB-D benchmark): absolute trajectory error
// after a least-squares rigid alignment (Horn 1987 / Umeyama 1991) and relative pose error.
// Eigen only.
#include <Eigen/Geometry>
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap {

struct TrajectoryPose {
  double stamp = 0;   ///< s, or frame index
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
};

struct TrajectoryMatchParams {
  double max_dt = 0.02;   ///< association of estimate and reference by stamp: largest |dt| (s), >= 0
  /// The description of each setting (flags, params.yaml, Python keyword arguments).
  static const Settings<TrajectoryMatchParams>& settings();
  void validate() const;
};

struct AteResult {
  int pairs = 0;
  double rmse_m = 0, mean_m = 0, median_m = 0, max_m = 0;
  Eigen::Isometry3d T_ref_est = Eigen::Isometry3d::Identity();  ///< the alignment (rigid, no scale)
  double path_length_m = 0;  ///< of the estimate, over the matched poses
};

struct RpeResult {
  int pairs = 0;
  double delta = 1;                 ///< frames (or s when by time) between the poses compared
  double trans_rmse_m = 0, trans_mean_m = 0;
  double rot_rmse_deg = 0, rot_mean_deg = 0;
};

/// Pairs of (estimate index, reference index) matched by nearest stamp within max_dt, in order.
std::vector<std::pair<int, int>> matchByStamp(const std::vector<TrajectoryPose>& est,
                                              const std::vector<TrajectoryPose>& ref,
                                              const TrajectoryMatchParams& params = {});

/// ATE over the matched pairs (Horn / Umeyama alignment of the positions). Throws Error when
/// fewer than 3 pairs.
AteResult computeAte(const std::vector<TrajectoryPose>& est, const std::vector<TrajectoryPose>& ref,
                     const std::vector<std::pair<int, int>>& pairs);

/// RPE over the matched pairs, comparing relative motions `delta` pairs apart (delta >= 1; Error
/// otherwise). With delta or fewer pairs the result has pairs = 0 and zero errors.
RpeResult computeRpe(const std::vector<TrajectoryPose>& est, const std::vector<TrajectoryPose>& ref,
                     const std::vector<std::pair<int, int>>& pairs, int delta = 1);

}  // namespace terramap
