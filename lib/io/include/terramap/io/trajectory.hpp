#pragma once
// Trajectories in the TUM RGB-D benchmark format: one pose a line,
// "timestamp tx ty tz qx qy qz qw" (seconds, metres, unit quaternion of the camera's
// orientation in the world); lines starting with '#' are comments. Also the Redwood / Open3D
// `.log` format (Choi et al. 2015): per pose a line "i j k" (frame ids) and the 4x4
// camera-to-world matrix on 4 lines.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "terramap/geometry/trajectory_metrics.hpp"

namespace terramap::io {

/// One pose struct for the whole project: the one of the trajectory metrics.
using StampedPose = terramap::TrajectoryPose;

/// Largest |coordinate| of a position read (m): 1e9 m is far beyond any trajectory in metres (the
/// Earth's radius is 6.4e6 m), and squares and sums of squares of positions within it cannot
/// overflow (the ATE and RPE stay finite).
constexpr double kMaxTrajectoryCoordinate = 1e9;

/// Reads a TUM trajectory. Errors (FileError naming the file and line): a line without 8
/// numbers, a value that is not a strict decimal (terramap/core/parse.hpp: no hex, no inf or
/// nan, no overflow), a quaternion of norm far from 1 (|n - 1| > 1e-3; it is normalised
/// otherwise), a position coordinate beyond kMaxTrajectoryCoordinate, timestamps not increasing, no pose at all, no newline at the end of the file
/// (a file cut inside its last number).
std::vector<StampedPose> readTumTrajectory(const std::string& path);

/// Writes a TUM trajectory atomically (header comment "# TITLE", 9 significant digits for poses,
/// 6 decimals for stamps). `title` says what the poses are: "ground truth trajectory" (a
/// simulator's truth) or e.g. "estimated trajectory" (an odometry's output).
void writeTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses,
                        const std::string& title = "trajectory");

/// Reads a Redwood `.log` trajectory: blocks of a header line of 3 integers ("i j k"; the stamp
/// is the first, the frame index) and 4 lines of 4 numbers, the camera-to-world matrix. Errors
/// (FileError naming the file and line): a header that is not 3 integers, a matrix row that is
/// not 4 strict decimals, a last row other than 0 0 0 1, a rotation block that is not a rotation
/// (|R^T R - I| > 1e-4 or det < 0; re-orthonormalised otherwise), a translation coordinate beyond
/// kMaxTrajectoryCoordinate, frame ids not increasing, a
/// block cut short by the end of the file, no pose at all. Blank lines and CRLF are fine.
std::vector<StampedPose> readRedwoodLog(const std::string& path);

/// Writes a Redwood `.log` atomically: "i i i+1" with i the stamp (which must be a whole number
/// >= 0: a frame index; Error otherwise), then the matrix rows (17 significant digits).
void writeRedwoodLog(const std::string& path, const std::vector<StampedPose>& poses);

enum class TrajectoryFormat { kTum, kRedwood };
const char* toString(TrajectoryFormat f);  ///< "tum", "redwood"

/// The format of a trajectory file: kRedwood for a `.log` name (any case) or, whatever the name,
/// a first line (not blank, not '#') of 3 whole numbers; kTum otherwise. Reads the file
/// (FileError when unreadable).
TrajectoryFormat trajectoryFormat(const std::string& path);

/// Reads a TUM or a Redwood trajectory, chosen by trajectoryFormat().
std::vector<StampedPose> readTrajectory(const std::string& path);

}  // namespace terramap::io
