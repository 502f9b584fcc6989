#pragma once
// Trajectories in the TUM RGB-D benchmark format: one pose a line,
// "timestamp tx ty tz qx qy qz qw" (seconds, metres, unit quaternion of the camera's
// orientation in the world); lines starting with '#' are comments.
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace terramap::io {

struct StampedPose {
  double stamp = 0;
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
};

/// Reads a TUM trajectory. Errors (FileError naming the file and line): a line without 8
/// numbers, a non-finite value, a quaternion of norm far from 1 (|n - 1| > 1e-3; it is
/// normalised otherwise), timestamps not increasing, no pose at all.
std::vector<StampedPose> readTumTrajectory(const std::string& path);

/// Writes a TUM trajectory atomically (header comment, 9 significant digits for poses, 6 decimals
/// for stamps).
void writeTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses);

}  // namespace terramap::io
