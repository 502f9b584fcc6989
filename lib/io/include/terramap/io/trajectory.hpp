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
/// numbers, a value that is not a strict decimal (terramap/core/parse.hpp: no hex, no inf or
/// nan, no overflow), a quaternion of norm far from 1 (|n - 1| > 1e-3; it is normalised
/// otherwise), timestamps not increasing, no pose at all, no newline at the end of the file
/// (a file cut inside its last number).
std::vector<StampedPose> readTumTrajectory(const std::string& path);

/// Writes a TUM trajectory atomically (header comment, 9 significant digits for poses, 6 decimals
/// for stamps).
void writeTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses);

}  // namespace terramap::io
