#pragma once
// Ground-mask refinement by the morphological operation of Zhou et al. 2012 §7.1.1 (Fig. 10):
// the drivable ground is assumed simply connected in the image, so the largest connected ground
// region is kept as ground, the holes inside it (non-ground regions it encloses) are filled, and
// every other region becomes non-ground. The paper uses it to judge a classification; here it
// can also clean the final mask. Beyond the paper: the decision values may first be averaged
// over a box (spatial smoothing of the classifier's confidence), and holes larger than
// max_hole_fraction of the image are kept as obstacles (the paper notes that filling erodes
// small obstacles).
#include <array>
#include <cstddef>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"

namespace terramap {

struct MaskRefineParams {
  /// Box filter of the decision values before thresholding (pixels, odd, [1, 1023]; 1 = none).
  int decision_smoothing = 1;
  /// Keep only the largest 4-connected ground region (paper §7.1.1).
  bool largest_region = true;
  /// Fill enclosed non-ground holes up to this fraction of the image area ([0, 1]; 1 = every
  /// hole, as the paper; 0 = none).
  double max_hole_fraction = 1.0;
  /// Also keep every other ground region holding at least min_support of the `support` pixels
  /// (LIDAR ground training pixels: the scan confirms the region is ground); 0 = the largest only.
  size_t min_support = 0;
  /// Horizon constraint (beyond the paper): with use_horizon, pixels farther than
  /// horizon_margin px on the far side of the ground plane's horizon (horizonLine, oriented so
  /// that a u + b v + c > 0 on the ground side) are non-ground before the regions are formed.
  bool use_horizon = false;
  std::array<double, 3> horizon{{0, 0, 0}};
  double horizon_margin = 0;  ///< px, >= 0
  /// Each setting described once (key, unit, range, help; the horizon line is an input, not a
  /// setting); validate() checks their ranges.
  static const Settings<MaskRefineParams>& settings();
  void validate() const;
};

/// Odd box of about width / 32 pixels (61 for 1920, 39 for 1242, 21 for 640).
int scaledDecisionSmoothing(int width);

struct MaskRefineResult {
  Status status = Status::kNotRun;
  size_t ground_before = 0, ground_after = 0;  ///< ground pixels of the plain and refined masks
  size_t regions = 0;        ///< ground regions before keeping the largest
  size_t holes_filled = 0;   ///< holes filled
  size_t regions_kept = 0;   ///< ground regions kept (the largest plus supported ones)
  size_t above_horizon = 0;  ///< pixels made non-ground by the horizon constraint
  double ms = 0;
};

/// Refines the decision map (CV_32F, > 0 ground) into `mask` (CV_8UC1, 255 ground, 0 not).
/// `support`: ground training pixels (for min_support; may be empty). Throws terramap::Error
/// on an empty / non-CV_32F decision map or invalid params.
MaskRefineResult refineGroundMask(const cv::Mat& decision, const MaskRefineParams& params,
                                  cv::Mat& mask, const std::vector<cv::Point>& support = {});

}  // namespace terramap
