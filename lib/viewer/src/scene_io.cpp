// Reading the viewer's inputs (clouds, labels, meshes, trajectories). PCL-free.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/mesh.hpp"
#include "terramap/io/trajectory.hpp"
#include "terramap/viewer/scene.hpp"

namespace terramap::viewer {

namespace {

std::string lowerExt(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot);
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

[[noreturn]] void cannotOpen(const std::string& path) {
  const int e = errno;
  throw FileError(path, e == ENOENT ? std::string("cannot open: no such file")
                                    : std::string("cannot open: ") + std::strerror(e));
}

std::string baseName(const std::string& path) {
  const size_t s = path.find_last_of('/');
  return s == std::string::npos ? path : path.substr(s + 1);
}

}  // namespace

InputKind classifyInput(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a folder, not a file");
  const std::string ext = lowerExt(path);
  if (ext == ".bin" || ext == ".pcd") return InputKind::kCloud;
  if (ext == ".ply") {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) cannotOpen(path);
    return io::plyHasFaces(path) ? InputKind::kMesh : InputKind::kCloud;
  }
  if (ext == ".txt") {
    std::ifstream in(path);
    if (!in) cannotOpen(path);
    std::string line;
    for (int n = 0; n < 1000 && std::getline(in, line); ++n) {
      const auto t = splitBlanks(line);
      if (t.empty() || t[0][0] == '#') continue;
      if (t.size() == 8) return InputKind::kTumTrajectory;
      if (t.size() == 12) return InputKind::kKittiPoses;
      throw FileError(path, "line " + std::to_string(n + 1) + ": " + std::to_string(t.size()) +
                                " values; a trajectory has 8 a line (TUM) or 12 (KITTI poses)");
    }
    throw FileError(path, "no pose in the trajectory");
  }
  throw FileError(path, "unknown file type '" + ext +
                            "' (clouds .bin .pcd .ply, meshes .ply, trajectories .txt; labels go with --labels)");
}

std::vector<Eigen::Isometry3d> readKittiPoses(const std::string& path) {
  const std::string text = io::readTextFile(path);
  if (!text.empty() && text.back() != '\n') throw FileError(path, "the file does not end with a newline (truncated?)");
  std::istringstream in(text);
  std::string line;
  std::vector<Eigen::Isometry3d> out;
  size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto t = splitBlanks(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string where = "line " + std::to_string(n) + ": ";
    if (t.size() != 12) throw FileError(path, where + "expected 12 numbers (3x4 [R|t], row-major), got " + std::to_string(t.size()));
    double v[12];
    for (int k = 0; k < 12; ++k)
      if (!parseDouble(t[size_t(k)], v[k])) throw FileError(path, where + "bad number " + describeBadNumber(t[size_t(k)]));
    Eigen::Matrix3d R;
    R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-3 || R.determinant() < 0)
      throw FileError(path, where + "the 3x3 part is not a rotation");
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = Eigen::Vector3d(v[3], v[7], v[11]);
    out.push_back(T);
  }
  if (out.empty()) throw FileError(path, "no pose in the trajectory");
  return out;
}

SceneInputs loadInputs(const std::vector<std::string>& files, const std::vector<std::string>& labels) {
  SceneInputs in;
  size_t clouds = 0;
  for (const std::string& f : files)
    if (classifyInput(f) == InputKind::kCloud) ++clouds;
  if (labels.size() > clouds)
    throw Error(std::to_string(labels.size()) + " --labels files for " + std::to_string(clouds) + " cloud(s)");
  for (const std::string& f : files) {
    switch (classifyInput(f)) {
      case InputKind::kCloud: {
        CloudInput c;
        c.name = baseName(f);
        c.scan = io::readScan(f);
        const size_t i = in.clouds.size();
        if (i < labels.size()) {
          c.labels = io::readLabelFile(labels[i], c.scan.size());
        } else if (lowerExt(f) == ".pcd" || lowerExt(f) == ".ply") {
          try {
            c.labels = io::readScanField(f, "label");
          } catch (const FileError& e) {
            // Absent field: a plain cloud. Anything else is a real error.
            if (std::string(e.what()).find("no field 'label'") == std::string::npos) throw;
          }
          if (!c.labels.empty() && c.labels.size() != c.scan.size())
            throw FileError(f, std::to_string(c.labels.size()) + " labels, scan has " + std::to_string(c.scan.size()));
        }
        in.clouds.push_back(std::move(c));
        break;
      }
      case InputKind::kMesh: {
        MeshInput m;
        m.name = baseName(f);
        m.mesh = io::readMeshPly(f);
        in.meshes.push_back(std::move(m));
        break;
      }
      case InputKind::kTumTrajectory: {
        TrajectoryInput t;
        t.name = baseName(f);
        t.convention = PoseConvention::kCamera;
        for (const auto& p : io::readTumTrajectory(f)) t.poses.push_back(p.T_world_cam);
        in.trajectories.push_back(std::move(t));
        break;
      }
      case InputKind::kKittiPoses: {
        TrajectoryInput t;
        t.name = baseName(f);
        t.convention = PoseConvention::kLidar;
        t.poses = readKittiPoses(f);
        in.trajectories.push_back(std::move(t));
        break;
      }
    }
  }
  return in;
}

}  // namespace terramap::viewer
