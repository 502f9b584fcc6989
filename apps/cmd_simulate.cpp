// terramap simulate forest --frames N --seed S --output-dir D: synthetic recordings with exact
// ground truth, in the layouts of the real data sets.
// Part of the camera module libterramap_camera.so (camera_module.hpp); the flags are in camera_args.cpp.
#include <cstdio>

#include "camera_module.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/pipeline/sim_folders.hpp"
#include "terramap/sim/forest.hpp"
#include "terramap/sim/sim_settings.hpp"
#include "terramap/sim/rgbd.hpp"
#include "terramap/sim/street.hpp"

namespace terramap::app {

namespace {

/// A library error on the scene's settings is a usage error (exit 2, before anything is written).
template <class P>
P sceneParams(const cli::Args& a, const Settings<P>& table) {
  P p;
  applySettingFlags(a, table, p);
  try {
    p.validate();
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }
  return p;
}

int simulateRgbd(const cli::Args& a, int frames, const std::string& dir) {
  const SimFolderResult r = writeRgbdFolder(sceneParams(a, sim::rgbdSettings()), frames, dir);
  std::printf("simulate rgbd: %d frames, 640x480 RGB-D -> %s; %.0f ms\n", frames, dir.c_str(), r.ms);
  return 0;
}

int simulateStreet(const cli::Args& a, int frames, const std::string& dir) {
  const SimFolderResult r = writeStreetFolder(sceneParams(a, sim::streetSettings()), frames, dir);
  std::printf("simulate street: %d frames, %zu object boxes -> %s; %.0f ms\n", frames, r.objects, dir.c_str(), r.ms);
  return 0;
}

int simulateForest(const cli::Args& a, int frames, const std::string& dir) {
  const sim::ForestParams p = sceneParams(a, sim::forestSettings());
  const SimFolderResult r = writeForestFolder(p, frames, dir);
  std::printf("simulate forest: %d frames, %zu points, %dx%d images -> %s; %.0f ms (world %.0f ms)\n", frames, r.points,
              p.image_width, p.image_height, dir.c_str(), r.ms, r.world_ms);
  return 0;
}

}  // namespace

int cameraSimulate(int argc, char** argv) {
  cli::Args a = simulateArgs();
  if (!a.parse(argc, argv)) return 0;
  if (a.positionals().size() != 1) throw cli::UsageError("give one scene: forest");
  const std::string scene = a.positionals()[0];
  if (!a.has("frames")) throw cli::UsageError("--frames is required");
  if (!a.has("output-dir")) throw cli::UsageError("--output-dir is required");
  const int frames = a.integer("frames");
  if (frames < 1 || frames > kMaxSimFrames)
    throw cli::UsageError("--frames must be in 1.." + std::to_string(kMaxSimFrames) + ", got " + std::to_string(frames));
  // Every setting checked before the disk is looked at (the scene's own are applied below), and
  // a forest setting on another scene is a mistake, not a no-op.
  for (const SettingInfo& s : sim::simulateSettingInfo()) applySettingFlag(a, s, [](const SettingValue&) {});
  for (const char* f : {"lidar", "undergrowth"})
    if (scene != "forest" && a.has(f))
      throw cli::UsageError(std::string("--") + f + " is for the forest scene, not " + scene);
  const std::string dir_arg = a.str("output-dir");
  if (dir_arg.empty()) throw cli::UsageError("--output-dir is empty");
  const std::string dir = checkSimFolder(dir_arg, a.has("force"));
  if (scene == "forest") return simulateForest(a, frames, dir);
  if (scene == "rgbd") return simulateRgbd(a, frames, dir);
  if (scene == "street") return simulateStreet(a, frames, dir);
  throw cli::UsageError("unknown scene '" + scene + "' (forest, street, rgbd)");
}

}  // namespace terramap::app
