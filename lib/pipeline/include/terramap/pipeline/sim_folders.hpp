#pragma once
// The simulated recordings (terramap/sim) written as the folders of the real sets they imitate,
// as `terramap simulate` writes them (the Python module's simulate_forest too): the frames, the
// exact truth and a params.yaml. Each folder is staged under a temporary name beside `dir` and
// put in place of `dir` when complete (io::OutputSet): nothing partial is left on failure or on
// SIGINT / SIGTERM, and an old `dir` stays as it was until the new one is complete. The same
// params and frames give the same bytes.
#include <cstddef>
#include <string>

#include "terramap/sim/forest.hpp"
#include "terramap/sim/rgbd.hpp"
#include "terramap/sim/street.hpp"

namespace terramap {

/// Frames a simulated folder may hold.
constexpr int kMaxSimFrames = 100000;

struct SimFolderResult {
  size_t frames = 0;
  size_t points = 0;   ///< forest: LIDAR points written
  size_t objects = 0;  ///< street: object boxes written
  double world_ms = 0, ms = 0;  ///< building the scene; in all
};

/// The output folder checked before anything is simulated: FileError naming `dir` when it exists
/// and is not a folder, or is not empty and `force` is false. Returns the folder normalised ("out/"
/// is "out").
std::string checkSimFolder(const std::string& dir, bool force);

/// KITTI-like: velodyne/NNNNNN.bin, labels/NNNNNN.label, image_2/, gt_2/ (class ids), calib.yaml,
/// poses.txt, params.yaml. Each writer throws terramap::Error on invalid params (validate()) or
/// frames outside [1, kMaxSimFrames], FileError on a write that fails.
SimFolderResult writeForestFolder(const sim::ForestParams& params, int frames, const std::string& dir);
/// PETS-like still camera: frames/NNNNNN.png, terrain_gt.png, objects.txt, params.yaml.
SimFolderResult writeStreetFolder(const sim::StreetParams& params, int frames, const std::string& dir);
/// TUM RGB-D layout: rgb/, depth/, rgb.txt, depth.txt, groundtruth.txt, terrain/, params.yaml.
SimFolderResult writeRgbdFolder(const sim::RgbdParams& params, int frames, const std::string& dir);

}  // namespace terramap
