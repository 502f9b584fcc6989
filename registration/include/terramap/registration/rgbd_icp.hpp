#pragma once
// pcl::Registration-style RGB-D ICP (Yi, Song & Cho 2014 Algorithm 3) over the PCL-free core
// terramap::alignRgbdPair (lib/mapping). The clouds are organised pcl::PointXYZRGB clouds in the
// camera frame (width x height = the intrinsics' image size, NaN or z <= 0 = no depth), e.g. from
// an RGB-D sensor driver; the depth of a pixel is its point's z. No pcl/registration headers.
//
//   terramap::RgbdIcp icp;
//   icp.setIntrinsics(K);
//   icp.setInputSource(src); icp.setInputTarget(tgt);
//   pcl::PointCloud<pcl::PointXYZRGB> aligned;
//   icp.align(aligned, guess);            // guess: T_target_source, starts the ICP when RANSAC fails
//   if (icp.hasConverged()) T = icp.getFinalTransformation();
#include <Eigen/Core>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "terramap/geometry/pinhole.hpp"
#include "terramap/mapping/rgbd_odometry.hpp"

namespace terramap {

class RgbdIcp {
 public:
  using PointT = pcl::PointXYZRGB;
  using PointCloud = pcl::PointCloud<PointT>;
  using PointCloudConstPtr = PointCloud::ConstPtr;

  void setInputSource(const PointCloudConstPtr& cloud) { source_ = cloud; }
  void setInputTarget(const PointCloudConstPtr& cloud) { target_ = cloud; }
  PointCloudConstPtr getInputSource() const { return source_; }
  PointCloudConstPtr getInputTarget() const { return target_; }
  void setIntrinsics(const PinholeIntrinsics& k) { intrinsics_ = k; }
  const PinholeIntrinsics& getIntrinsics() const { return intrinsics_; }
  void setParams(const RgbdOdometryParams& p) { params_ = p; }
  const RgbdOdometryParams& getParams() const { return params_; }
  /// pcl::Registration names for the common settings (forwarded to the params).
  void setMaximumIterations(int n) { params_.icp_iterations.assign(1, n); }
  void setMaxCorrespondenceDistance(double d) { params_.max_correspondence_m = d; }
  void setRANSACOutlierRejectionThreshold(double d) { params_.ransac_inlier_m = d; }
  void setRANSACIterations(int n) { params_.ransac_iterations = n; }

  /// Aligns source to target. `output` = the source cloud moved by the final transformation.
  /// Throws terramap::Error when an input is missing, unorganised or not of the image size.
  void align(PointCloud& output, const Eigen::Matrix4f& guess = Eigen::Matrix4f::Identity());
  /// align() without the output: only the transformation and the result.
  void estimate(const Eigen::Matrix4f& guess = Eigen::Matrix4f::Identity());
  /// Moves the finite points of `cloud` by the final transformation, in place.
  void transform(PointCloud& cloud) const;

  /// pcl::IterativeClosestPoint's meaning: the alignment ran (status ok), the ICP meeting its
  /// thresholds or using all its iterations (getResult().converged says which); false when the
  /// images did not constrain the motion.
  bool hasConverged() const { return result_.status == Status::kOk; }
  /// T_target_source of the last align() (identity before).
  Eigen::Matrix4f getFinalTransformation() const { return final_; }
  /// Mean squared point-to-plane residual of the final dense correspondences (m^2), as
  /// pcl::Registration::getFitnessScore() gives a mean squared distance; max() before align().
  double getFitnessScore() const;
  /// Every figure of the last run (inliers, iterations, timings, status).
  const RgbdPairResult& getResult() const { return result_; }

 private:
  PointCloudConstPtr source_, target_;
  PinholeIntrinsics intrinsics_;
  RgbdOdometryParams params_;
  RgbdPairResult result_;
  Eigen::Matrix4f final_ = Eigen::Matrix4f::Identity();
};

}  // namespace terramap
