#pragma once
// RGB-D ICP (Yi, Song & Cho 2014 sec. 4, Algorithm 3, after Henry et al. 2010): visual features
// (Harris corners with ORB descriptors) lifted to 3D by depth, RANSAC three-point rigid alignment,
// then an ICP loop minimising alpha * feature error + (1 - alpha) * dense point-to-plane error
// from the RANSAC pose; a motion-model fallback when RANSAC finds too few inliers. PCL-free
// (OpenCV + Eigen); registration/ wraps it as a pcl::Registration-style class.
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/types.hpp"
#include "terramap/geometry/pinhole.hpp"
#include "terramap/mapping/rgbd_odometry_params.hpp"

namespace terramap {

struct RgbdOdometryResult {
  /// kMotionModel: RANSAC found too few inliers (the ICP started from the prediction) or nothing
  /// constrained the pose (it is the prediction).
  enum class Tracking { kFirst, kOk, kMotionModel };
  Status status = Status::kNotRun;
  std::string message;          ///< why status is kFailed / what the fallback was
  Tracking tracking = Tracking::kFirst;
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();  ///< this frame's pose (first frame: identity)
  Eigen::Isometry3d T_prev_cur = Eigen::Isometry3d::Identity();   ///< motion from the previous frame
  int features = 0, matches = 0, ransac_inliers = 0;
  int icp_iterations = 0, dense_points = 0;
  double feature_rms_m = 0, dense_rms_m = 0;  ///< final residuals
  double overlap = 0;           ///< fraction of level-0 dense samples with a correspondence
  bool converged = false, keyframe = false;
  /// features_ms: prepare() (depth pyramid, normals, features; on the caller's other thread when
  /// it prepared the frame itself); total_ms: prepare() + registration.
  double features_ms = 0, ransac_ms = 0, icp_ms = 0, total_ms = 0;
};

const char* toString(RgbdOdometryResult::Tracking t);

/// Result of one pairwise alignment (alignRgbdPair).
struct RgbdPairResult {
  Status status = Status::kNotRun;
  std::string message;
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();  ///< maps source points into the target camera
  bool ransac_ok = false;       ///< RANSAC found >= min_inliers (else the guess started the ICP)
  bool converged = false;
  int features_source = 0, features_target = 0, matches = 0, ransac_inliers = 0;
  int icp_iterations = 0, dense_points = 0;
  double feature_rms_m = 0, dense_rms_m = 0, overlap = 0;
  double features_ms = 0, ransac_ms = 0, icp_ms = 0, total_ms = 0;
};

/// Algorithm 3 on one pair of frames: aligns source to target. color CV_8UC3 BGR (or CV_8UC1),
/// depth CV_32FC1 metres (0/NaN = none), both intrinsics.width x intrinsics.height (Error
/// otherwise). `guess` (T_target_source) starts the ICP when RANSAC finds too few inliers.
RgbdPairResult alignRgbdPair(const cv::Mat& source_color, const cv::Mat& source_depth,
                             const cv::Mat& target_color, const cv::Mat& target_depth,
                             const PinholeIntrinsics& intrinsics,
                             const Eigen::Isometry3d& guess = Eigen::Isometry3d::Identity(),
                             const RgbdOdometryParams& params = {});

/// A frame prepared for RgbdOdometry: its depth pyramid with vertex and normal maps and its
/// Harris / ORB features lifted to 3D (Algorithm 3 line (1)). Preparing needs no pose, so a
/// pipeline can prepare frame k + 1 on another thread while step() registers frame k. Its buffers
/// are reused when the object is reused (keep a few and cycle them: fresh buffers every frame
/// cost page faults).
class PreparedRgbdFrame {
 public:
  PreparedRgbdFrame();
  ~PreparedRgbdFrame();
  PreparedRgbdFrame(PreparedRgbdFrame&&) noexcept;
  PreparedRgbdFrame& operator=(PreparedRgbdFrame&&) noexcept;
  int features() const;  ///< 3D features found
  double ms() const;     ///< time prepare() took

 private:
  friend class RgbdOdometry;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Frame-to-keyframe (or frame-to-frame) RGB-D odometry over a sequence.
/// color: CV_8UC3 BGR; depth: CV_32FC1 metres, 0 (or NaN) = no measurement; both
/// intrinsics.width x intrinsics.height (Error otherwise).
class RgbdOdometry {
 public:
  explicit RgbdOdometry(const PinholeIntrinsics& intrinsics, const RgbdOdometryParams& params = {});
  ~RgbdOdometry();
  /// prepare() then step(): one frame.
  RgbdOdometryResult step(const cv::Mat& color, const cv::Mat& depth);
  /// Fills `frame` from one colour + depth pair. Reads only the intrinsics and the parameters:
  /// safe to call on another thread while step() runs (one `frame` per thread).
  void prepare(const cv::Mat& color, const cv::Mat& depth, PreparedRgbdFrame& frame) const;
  /// Registers a prepared frame (lines (2)-(6)). `frame` may come back holding other buffers
  /// (the previous keyframe's) for reuse; its content is then undefined.
  RgbdOdometryResult step(PreparedRgbdFrame& frame);
  void reset();
  const RgbdOdometryParams& params() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace terramap
