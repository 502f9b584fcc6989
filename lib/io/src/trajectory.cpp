#include "terramap/io/trajectory.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <vector>

#include <Eigen/Dense>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/io/io.hpp"

namespace terramap::io {

namespace {

/// A position beyond kMaxTrajectoryCoordinate m is refused ("line L: position ..."): the error
/// metrics square coordinates, and 1e200 would make them infinite (an "inf" in a JSON file).
void checkPosition(const std::string& path, const std::string& where, const Eigen::Vector3d& t) {
  if (t.cwiseAbs().maxCoeff() <= kMaxTrajectoryCoordinate) return;
  char b[160];
  std::snprintf(b, sizeof b, "position (%.6g, %.6g, %.6g) is beyond %.0e m in a coordinate (not a trajectory in metres)",
                t.x(), t.y(), t.z(), kMaxTrajectoryCoordinate);
  throw FileError(path, where + b);
}

}  // namespace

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
    checkPosition(path, where, Eigen::Vector3d(v[1], v[2], v[3]));
    StampedPose p;
    p.stamp = v[0];
    p.T_world_cam.linear() = q.toRotationMatrix();
    p.T_world_cam.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    out.push_back(p);
  }
  if (out.empty()) throw FileError(path, "no pose in the trajectory");
  return out;
}

void writeTumTrajectory(const std::string& path, const std::vector<StampedPose>& poses, const std::string& title) {
  std::string s = "# " + cleanText(title) + "\n# timestamp tx ty tz qx qy qz qw\n";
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

namespace {

bool isHeaderOf3Ints(const std::vector<std::string>& tok) {
  if (tok.size() != 3) return false;
  int64_t v;
  for (const auto& t : tok)
    if (!parseInt64(t, v)) return false;
  return true;
}

}  // namespace

std::vector<StampedPose> readRedwoodLog(const std::string& path) {
  const std::string text = readTextFile(path);
  std::istringstream in(text);
  std::vector<StampedPose> out;
  std::string line;
  size_t n = 0;
  // State: 0 = expecting a header, 1..4 = expecting matrix row r-1.
  int row = 0;
  int64_t id = 0;
  size_t header_line = 0;
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  while (std::getline(in, line)) {
    ++n;
    const std::vector<std::string> tok = splitBlanks(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string where = "line " + std::to_string(n) + ": ";
    if (row == 0) {
      if (tok.size() != 3) throw FileError(path, where + "expected a header 'i j k' (3 frame ids), got " + std::to_string(tok.size()) + " values");
      int64_t v[3];
      for (size_t k = 0; k < 3; ++k)
        if (!parseInt64(tok[k], v[k], 0, int64_t(1) << 52))
          throw FileError(path, where + "bad frame id " + cleanText(describeBadNumber(tok[k])) + " (a whole number >= 0)");
      if (!out.empty() && !(double(v[0]) > out.back().stamp))
        throw FileError(path, where + "frame ids must increase (" + std::to_string(v[0]) + " after " +
                                  std::to_string(int64_t(out.back().stamp)) + ")");
      id = v[0];
      header_line = n;
      row = 1;
      continue;
    }
    if (tok.size() != 4) throw FileError(path, where + "expected 4 numbers of the 4x4 pose matrix, got " + std::to_string(tok.size()));
    for (size_t k = 0; k < 4; ++k) {
      double v;
      if (!parseDouble(tok[k], v)) throw FileError(path, where + "bad number " + cleanText(describeBadNumber(tok[k])));
      M(row - 1, int(k)) = v;
    }
    if (++row <= 4) continue;
    row = 0;
    const std::string at = "line " + std::to_string(header_line) + ": pose of frame " + std::to_string(id) + ": ";
    if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
      throw FileError(path, at + "the last matrix row is not 0 0 0 1");
    const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (ortho > 1e-4 || R.determinant() < 0)
      throw FileError(path, at + "the 3x3 block is not a rotation (|R^T R - I| = " + std::to_string(ortho) + ")");
    checkPosition(path, at, M.topRightCorner<3, 1>());
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
    StampedPose p;
    p.stamp = double(id);
    p.T_world_cam.linear() = svd.matrixU() * svd.matrixV().transpose();
    p.T_world_cam.translation() = M.topRightCorner<3, 1>();
    out.push_back(p);
  }
  if (row != 0)
    throw FileError(path, "the file ends inside the pose of frame " + std::to_string(id) + " (line " +
                              std::to_string(header_line) + "; truncated?)");
  if (out.empty()) throw FileError(path, "no pose in the trajectory");
  return out;
}

void writeRedwoodLog(const std::string& path, const std::vector<StampedPose>& poses) {
  std::string s;
  char b[512];
  for (const StampedPose& p : poses) {
    if (!(p.stamp >= 0 && p.stamp == std::floor(p.stamp) && p.stamp < 4.5e15))
      throw FileError(path, "a Redwood .log needs frame indices as stamps, got " + std::to_string(p.stamp));
    const long long i = static_cast<long long>(p.stamp);
    std::snprintf(b, sizeof b, "%lld %lld %lld\n", i, i, i + 1);
    s += b;
    const Eigen::Matrix4d M = p.T_world_cam.matrix();
    for (int r = 0; r < 4; ++r) {
      std::snprintf(b, sizeof b, "%.17g %.17g %.17g %.17g\n", M(r, 0), M(r, 1), M(r, 2), M(r, 3));
      s += b;
    }
  }
  writeTextFile(path, s);
}

const char* toString(TrajectoryFormat f) { return f == TrajectoryFormat::kRedwood ? "redwood" : "tum"; }

TrajectoryFormat trajectoryFormat(const std::string& path) {
  std::string ext;
  const size_t dot = path.find_last_of("./");
  if (dot != std::string::npos && path[dot] == '.') ext = path.substr(dot);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  const std::string text = readTextFile(path);
  if (ext == ".log") return TrajectoryFormat::kRedwood;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const std::vector<std::string> tok = splitBlanks(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    return isHeaderOf3Ints(tok) ? TrajectoryFormat::kRedwood : TrajectoryFormat::kTum;
  }
  return TrajectoryFormat::kTum;
}

std::vector<StampedPose> readTrajectory(const std::string& path) {
  return trajectoryFormat(path) == TrajectoryFormat::kRedwood ? readRedwoodLog(path) : readTumTrajectory(path);
}

}  // namespace terramap::io
