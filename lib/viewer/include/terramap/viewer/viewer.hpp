#pragma once
// The viewer facade: a scene of layers, plain data, free of PCL and VTK. The one implementation
// (src/viewer.cpp, PCL visualization + VTK) is built as the module libterramap_viewer.so, which
// `terramap view` loads with dlopen() only when it runs; nothing else links VTK.
// Everything is in the scene's view frame (metres; world = view + ViewerScene::origin).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace terramap::viewer {

using Rgb = std::array<uint8_t, 3>;
using Vec3 = std::array<float, 3>;

/// Point colourings; keys 1..4 of the interactive viewer, in this order.
enum class ColorBy : int { kLabel = 0, kClass = 1, kHeight = 2, kIntensity = 3 };
constexpr int kColorModes = 4;
inline const char* toString(ColorBy c) {
  switch (c) {
    case ColorBy::kLabel: return "label";
    case ColorBy::kClass: return "class";
    case ColorBy::kHeight: return "height";
    case ColorBy::kIntensity: return "intensity";
  }
  return "?";
}

struct LegendEntry {
  std::string text;
  Rgb rgb{{255, 255, 255}};
};

/// One cloud: positions and, per colouring, a colour a point (empty: colouring unavailable).
struct PointLayer {
  std::string name;
  std::vector<Vec3> xyz;
  std::array<std::vector<Rgb>, kColorModes> colors;
};

/// A triangle mesh (e.g. the TIN of `terramap ground --tin`).
struct MeshLayer {
  std::string name;
  std::vector<Vec3> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
  Rgb rgb{{240, 220, 165}};
};

/// A camera (or sensor) frustum: apex at the optical centre, four far corners in order.
struct Frustum {
  Vec3 apex{};
  std::array<Vec3, 4> corners{};
};

/// A trajectory: the path through every pose and frustums at some of them.
struct TrajectoryLayer {
  std::string name;
  std::vector<Vec3> path;
  std::vector<Frustum> frustums;
  Rgb rgb{{255, 210, 0}};
};

struct ViewerScene {
  std::vector<PointLayer> clouds;
  std::vector<MeshLayer> meshes;
  std::vector<TrajectoryLayer> trajectories;
  /// Per colouring: legend title, entries (top to bottom), whether any cloud has it.
  std::array<std::string, kColorModes> legend_titles;
  std::array<std::vector<LegendEntry>, kColorModes> legends;
  std::array<bool, kColorModes> available{};
  /// World coordinates of the view frame's origin (subtracted to keep float precision).
  std::array<double, 3> origin{};
  /// Bounds of everything drawn (view frame); min > max when the scene is empty.
  Vec3 bbox_min{{1, 1, 1}}, bbox_max{{0, 0, 0}};
};

struct CameraPose {
  Vec3 eye{{0, 0, 0}}, at{{0, 0, -1}}, up{{0, 1, 0}};
  double fovy_deg = 30.0;
  double clip_near = 0, clip_far = 0;  ///< 0: automatic
};

struct ViewOptions {
  ColorBy color_by = ColorBy::kHeight;
  int point_size = 2;
  int width = 1280, height = 800;
  CameraPose camera;
  bool show_meshes = true;
  bool wireframe = false;
  bool show_trajectories = true;
  bool show_legend = true;
  std::string title = "terramap view";
  std::string key_help;  ///< printed by the h key
  /// terramap view keys (1234twplhcr) applied in order before the first frame.
  std::string keys;
};

/// Opens a window and runs until the user quits (q / e / closing the window).
void showInteractive(const ViewerScene& scene, const ViewOptions& opt);
/// Renders off screen at opt.width x opt.height and writes a PNG. Needs an X display (Xvfb).
void renderToPng(const ViewerScene& scene, const ViewOptions& opt, const std::string& png);

// ---- the module's C entry points (looked up with dlsym by `terramap view`) ----

/// Bumped whenever a struct above changes layout; the module and the executable must agree.
constexpr int kViewerAbi = 2;
}  // namespace terramap::viewer

extern "C" {
/// Returns kViewerAbi of the module.
__attribute__((visibility("default"))) int terramap_viewer_abi();
/// png == nullptr: showInteractive, else renderToPng. Returns 0, or 1 with a one-line message in
/// err (NUL-terminated, cut to err_size).
__attribute__((visibility("default"))) int terramap_viewer_run(const terramap::viewer::ViewerScene* scene,
                                                              const terramap::viewer::ViewOptions* opt, const char* png,
                                                              char* err, size_t err_size);
}
