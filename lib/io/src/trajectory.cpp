#include "terramap/io/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/io/io.hpp"

namespace terramap::io {

std::vector<StampedPose> readTumTrajectory(const std::string& path) {
  const std::string text = readTextFile(path);
  // A file cut inside its last number ("0.39" of "0.3986") would be read with a changed value.
  if (!text.empty() && text.back() != '\n') throw FileError(path, "the file does not end with a newline (truncated?)");
  std::istringstream in(text);
  std::vector<StampedPose> out;
  std::string line;
  size_t n = 0;
  std::vector<std::string> tok;
  while (std::getline(in, line)) {
    ++n;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = "line " + std::to_string(n) + ": ";
    tok.clear();
    for (size_t i = first; i < line.size();) {
      const size_t end = std::min(line.find_first_of(" \t\r", i), line.size());
      tok.push_back(line.substr(i, end - i));
      i = line.find_first_not_of(" \t\r", end);
      if (i == std::string::npos) break;
    }
    if (tok.size() < 8) throw FileError(path, where + "expected 'timestamp tx ty tz qx qy qz qw'");
    if (tok.size() > 8) throw FileError(path, where + "more than 8 values");
    double v[8];
    for (size_t k = 0; k < 8; ++k)
      if (!parseDouble(tok[k], v[k])) throw FileError(path, where + "bad number " + cleanText(describeBadNumber(tok[k])));
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3)
      throw FileError(path, where + "quaternion norm " + std::to_string(q.norm()) + " is not 1");
    q.normalize();
    if (!out.empty() && !(v[0] > out.back().stamp)) throw FileError(path, where + "timestamps must increase");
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
