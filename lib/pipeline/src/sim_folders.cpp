// The simulated recordings written as folders (what `terramap simulate` writes; the Python module
// writes the same): each scene's frames, truth and params.yaml, staged in a temporary folder and
// put in place when complete.
#include "terramap/pipeline/sim_folders.hpp"

#include <cstdio>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <sstream>

#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/calibration.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/params_yaml.hpp"
#include "terramap/io/trajectory.hpp"
#include "terramap/sim/sim_settings.hpp"

namespace terramap {

namespace {

namespace fs = std::filesystem;

void checkFrames(int frames) {
  require(frames >= 1 && frames <= kMaxSimFrames,
          "frames must be in 1.." + std::to_string(kMaxSimFrames) + ", got " + std::to_string(frames));
}

std::string frameName(int k) {
  char b[16];
  std::snprintf(b, sizeof b, "%06d", k);
  return b;
}

/// KITTI odometry pose line: the 3x4 [R | t] of T_world_lidar, row major.
std::string poseLine(const Eigen::Isometry3d& T) {
  std::ostringstream o;
  o << std::setprecision(9);
  const Eigen::Matrix<double, 3, 4> M = T.matrix().topRows<3>();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) o << (r + c ? " " : "") << M(r, c);
  o << "\n";
  return o.str();
}

/// Fills a temporary folder beside `dir`, then puts it in place of `dir` (io::OutputSet): no
/// partial output is left behind on failure or on SIGINT / SIGTERM, and an old `dir` stays as it
/// was until the new one is complete.
void writeFolder(const std::string& dir, const std::function<void(const fs::path&)>& write) {
  io::OutputSet outs;
  const fs::path tmp = outs.stageFolder(dir);
  write(tmp);
  outs.commit();
}

}  // namespace

std::string checkSimFolder(const std::string& dir_arg, bool force) {
  if (dir_arg.empty()) throw Error("the output folder is empty");
  const std::string dir = io::normalizeFolder(dir_arg);  // "out/" is "out", "." the current folder
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) throw FileError(dir_arg, "exists and is not a folder");
    if (!fs::is_empty(dir, ec) && !force) throw FileError(dir_arg, "exists and is not empty (use --force to replace it)");
  }
  return dir;
}

SimFolderResult writeRgbdFolder(const sim::RgbdParams& p, int frames, const std::string& dir) {
  checkFrames(frames);
  p.validate();
  Timer t;
  SimFolderResult res;
  const sim::RgbdSimulator simulator(p, frames);
  writeFolder(dir, [&](const fs::path& tmp) {
    for (const char* sub : {"rgb", "depth", "terrain"}) fs::create_directories(tmp / sub);
    std::string rgb = "# color images\n# file: 'terramap simulate rgbd'\n# timestamp filename\n";
    std::string depth = "# depth maps\n# file: 'terramap simulate rgbd'\n# timestamp filename\n";
    std::vector<io::StampedPose> poses;
    for (int k = 0; k < frames; ++k) {
      throwIfInterrupted();
      const sim::RgbdFrame f = simulator.frame(k);
      char stamp[32];
      std::snprintf(stamp, sizeof stamp, "%.6f", f.stamp);
      io::writeImage((tmp / "rgb" / (std::string(stamp) + ".png")).string(), f.rgb);
      io::writeImage((tmp / "depth" / (std::string(stamp) + ".png")).string(), f.depth);
      io::writeImage((tmp / "terrain" / (std::string(stamp) + ".png")).string(), f.terrain);
      rgb += std::string(stamp) + " rgb/" + stamp + ".png\n";
      depth += std::string(stamp) + " depth/" + stamp + ".png\n";
      poses.push_back({f.stamp, f.T_world_cam});
    }
    io::writeTextFile((tmp / "rgb.txt").string(), rgb);
    io::writeTextFile((tmp / "depth.txt").string(), depth);
    io::writeTumTrajectory((tmp / "groundtruth.txt").string(), poses, "ground truth trajectory");
    io::ParamsYaml y;
    y.add("command", "simulate rgbd");
    y.add("frames", frames);
    y.addSettings(sim::rgbdSettings(), p);
    y.addYaml("intrinsics", "{fx: 525, fy: 525, cx: 319.5, cy: 239.5, width: 640, height: 480}");
    y.add("depth_factor", sim::RgbdSimulator::kDepthFactor);
    y.addYaml("terrain_classes", "{0: background, 1: sidewalk, 2: road}");
    io::writeTextFile((tmp / "params.yaml").string(), y.text());
  });
  res.frames = size_t(frames);
  res.ms = t.ms();
  return res;
}

SimFolderResult writeStreetFolder(const sim::StreetParams& p, int frames, const std::string& dir) {
  checkFrames(frames);
  p.validate();
  Timer t;
  SimFolderResult res;
  const sim::StreetSimulator simulator(p, frames);
  size_t objects = 0;
  writeFolder(dir, [&](const fs::path& tmp) {
    fs::create_directories(tmp / "frames");
    io::writeImage((tmp / "terrain_gt.png").string(), simulator.terrainTruth());
    std::string list = "# frame id class x y width height visible_pixels (box of the object's 3D bounding box; "
                       "class person or vehicle)\n";
    for (int k = 0; k < frames; ++k) {
      throwIfInterrupted();
      const sim::StreetFrame f = simulator.frame(k);
      io::writeImage((tmp / "frames" / (frameName(k) + ".png")).string(), f.image);
      for (const sim::StreetObject& o : f.objects) {
        char b[160];
        std::snprintf(b, sizeof b, "%d %d %s %d %d %d %d %d\n", k, o.id, o.cls == 0 ? "person" : "vehicle", o.box.x, o.box.y,
                      o.box.width, o.box.height, o.visible_pixels);
        list += b;
        ++objects;
      }
    }
    io::writeTextFile((tmp / "objects.txt").string(), list);
    io::ParamsYaml y;
    y.add("command", "simulate street");
    y.add("frames", frames);
    y.addSettings(sim::streetSettings(), p);
    y.add("image", std::to_string(simulator.width()) + "x" + std::to_string(simulator.height()));
    y.addYaml("terrain_classes", "{0: background, 1: sidewalk, 2: road}");
    io::writeTextFile((tmp / "params.yaml").string(), y.text());
  });
  res.frames = size_t(frames);
  res.objects = objects;
  res.ms = t.ms();
  return res;
}

SimFolderResult writeForestFolder(const sim::ForestParams& p, int frames, const std::string& dir) {
  checkFrames(frames);
  p.validate();
  const bool dense = p.undergrowth == sim::ForestParams::Undergrowth::kDense;
  Timer t;
  SimFolderResult res;
  const sim::ForestSimulator simulator(p, frames);
  res.world_ms = t.lap();
  std::size_t points = 0;
  writeFolder(dir, [&](const fs::path& tmp) {
    for (const char* sub : {"velodyne", "labels", "image_2", "gt_2"}) fs::create_directories(tmp / sub);
    io::writeCalibrationYaml((tmp / "calib.yaml").string(), simulator.camera());
    std::string poses;
    for (int k = 0; k < frames; ++k) {
      throwIfInterrupted();
      const sim::ForestFrame f = simulator.frame(k);
      const std::string n = frameName(k);
      io::writeBin((tmp / "velodyne" / (n + ".bin")).string(), f.scan);
      io::writeLabelFile((tmp / "labels" / (n + ".label")).string(), f.labels);
      io::writeImage((tmp / "image_2" / (n + ".png")).string(), f.image);
      io::writeImage((tmp / "gt_2" / (n + ".png")).string(), f.truth);
      poses += poseLine(f.T_world_lidar);
      points += f.scan.size();
    }
    io::writeTextFile((tmp / "poses.txt").string(), poses);
    io::ParamsYaml y;
    y.add("command", "simulate forest");
    y.add("frames", frames);
    y.addSettings(sim::forestSettings(), p);  // seed, lidar, undergrowth, the scene's other settings
    y.addYaml("classes", std::string("{0: unknown/no return, 1: soil, 2: grass, 3: trunk, 4: canopy, 5: bush, 6: log, 7: sky") +
                         (dense ? ", 8: rock, 9: tall grass}" : "}"));
    y.addYaml("drivable", "[1, 2]");
    io::writeTextFile((tmp / "params.yaml").string(), y.text());
  });
  res.frames = size_t(frames);
  res.points = points;
  res.ms = t.ms() + res.world_ms;
  return res;
}

}  // namespace terramap
