#include "terramap/io/trajectory.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"

namespace terramap::io {

std::vector<StampedPose> readTumTrajectory(const std::string& path) {
  std::istringstream in(readTextFile(path));
  std::vector<StampedPose> out;
  std::string line;
  size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    double v[8];
    for (double& x : v)
      if (!(ls >> x)) throw FileError(path, "line " + std::to_string(n) + ": expected 'timestamp tx ty tz qx qy qz qw'");
    std::string extra;
    if (ls >> extra) throw FileError(path, "line " + std::to_string(n) + ": more than 8 values");
    for (double x : v)
      if (!std::isfinite(x)) throw FileError(path, "line " + std::to_string(n) + ": value is not finite");
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3)
      throw FileError(path, "line " + std::to_string(n) + ": quaternion norm " + std::to_string(q.norm()) + " is not 1");
    q.normalize();
    if (!out.empty() && !(v[0] > out.back().stamp))
      throw FileError(path, "line " + std::to_string(n) + ": timestamps must increase");
    StampedPose p;
    p.stamp = v[0];
    p.T_world_cam.linear() = q.toRotationMatrix();
    p.T_world_cam.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    out.push_back(p);
  }
  if (out.empty()) throw FileError(path, "no pose in the trajectory");
  return out;
}

void writeTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses) {
  std::string s = "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
  char b[256];
  for (const StampedPose& p : poses) {
    const Eigen::Quaterniond q(p.T_world_cam.linear());
    const Eigen::Vector3d t = p.T_world_cam.translation();
    std::snprintf(b, sizeof b, "%.6f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", p.stamp, t.x(), t.y(), t.z(), q.x(), q.y(),
                  q.z(), q.w());
    s += b;
  }
  writeTextFile(path, s);
}

}  // namespace terramap::io
