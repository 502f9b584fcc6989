#pragma once
// LIDAR-to-camera projection (Zhou et al. 2012 §4, eq. 1-5). Eigen only: no PCL, no OpenCV.
//
// A LIDAR point M_L (sensor frame) maps to the camera frame by the rigid transform of eq. (2),
// M_C = R M_L + t; the pinhole normalisation of eq. (3), x = X_C / Z_C, y = Y_C / Z_C; the lens
// distortion of eq. (4) (radial k1 k2 k3 and, beyond the paper, tangential p1 p2 in OpenCV's
// plumb-bob convention); and the intrinsic matrix A of eq. (5) with skew gamma.
// KITTI-style rectified calibrations give instead one 3x4 matrix P (P2 * R0_rect * Tr_velo_to_cam):
// when `P` is set, pixel = dehomogenised P [M_L; 1] and the intrinsics/distortion/pose are unused.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "terramap/core/types.hpp"

namespace terramap {

/// A calibrated camera and its pose relative to the LIDAR.
struct CameraModel {
  int width = 0, height = 0;  ///< image size (pixels)
  /// Eq. (5): A = [[fx skew cx], [0 fy cy], [0 0 1]] (alpha = fx, beta = fy, gamma = skew,
  /// (u0, v0) = (cx, cy)). Pixel centres are at integer coordinates (OpenCV convention).
  double fx = 0, fy = 0, cx = 0, cy = 0, skew = 0;
  /// Eq. (4) radial terms and the tangential terms p1 p2 (OpenCV plumb-bob order k1 k2 p1 p2 k3).
  double k1 = 0, k2 = 0, k3 = 0, p1 = 0, p2 = 0;
  /// Eq. (2): M_C = R_cam_lidar M_L + t_cam_lidar (maps LIDAR points into the camera frame).
  Eigen::Matrix3d R_cam_lidar = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_cam_lidar = Eigen::Vector3d::Zero();
  /// KITTI rectified projection (P2 * R0_rect * Tr_velo_to_cam). When set, project() uses only
  /// this matrix (and width/height); fx..p2 and the pose are informative.
  std::optional<Eigen::Matrix<double, 3, 4>> P;

  /// Throws terramap::Error unless: width, height > 0; fx, fy > 0; every value finite;
  /// R_cam_lidar orthonormal with determinant +1 (within 1e-6); the principal point (cx, cy)
  /// inside the image, [0, width] x [0, height] (a calibration made for another image size
  /// fails here, not later as "no LIDAR point in view"); P, when set, finite with a
  /// non-singular left 3x3 (smallest singular value > 1e-9 x the largest).
  void validate() const;

  /// Projects one LIDAR-frame point. Returns false when the point is behind the camera
  /// (depth <= 1e-6) or not finite; otherwise sets pixel (u = column, v = row) and depth
  /// (Z_C, or the third homogeneous coordinate with P). The image bounds are not checked.
  bool project(const Eigen::Vector3d& p_lidar, Eigen::Vector2d& pixel, double& depth) const;
};

/// Eq. (1): the point measured by a tilt-stage 2D LIDAR at range d, scan angle sigma and stage
/// pitch theta (radians): M_L = [sin(sigma), cos(sigma) cos(theta), cos(sigma) sin(theta)]^T d.
Eigen::Vector3d tiltStagePoint(double d, double sigma, double theta);

/// The horizon of the planes with normal `normal` (LIDAR frame) in the image: the image of their
/// line at infinity, l = M^-T n, with M the left 3x3 of P (KITTI) or A R_cam_lidar; lens
/// distortion is ignored. `line` = (a, b, c) scaled so that a u + b v + c is the signed distance
/// in pixels from the horizon. Returns false when there is no finite horizon (the plane is
/// parallel to the image plane) or on a zero normal.
bool horizonLine(const CameraModel& camera, const Eigen::Vector3d& normal, Eigen::Vector3d& line);

/// The points of a scan that fall in the image, in scan order.
struct ProjectionResult {
  std::vector<int32_t> point_index;     ///< index into Scan::points
  std::vector<Eigen::Vector2f> pixel;   ///< (u, v) in [0, width) x [0, height)
  std::vector<float> depth;             ///< camera depth (m)
  size_t size() const { return point_index.size(); }
};

/// Projects every valid point (terramap::isInvalid false) of a scan; keeps those in front of the
/// camera whose pixel lies in [0, width) x [0, height). Points are taken in the LIDAR frame as
/// local + scan.origin. Calls camera.validate() first.
ProjectionResult projectScan(const Scan& scan, const CameraModel& camera);

}  // namespace terramap
