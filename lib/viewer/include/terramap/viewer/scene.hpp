#pragma once
// Building a ViewerScene from terramap data: colours, legends, frustums, the default camera, the
// --camera syntax, and reading the viewer's inputs. PCL-free and VTK-free (static library
// terramap_viewer_scene, linked into the terramap executable and the tests).
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "terramap/core/types.hpp"
#include "terramap/io/mesh.hpp"
#include "terramap/viewer/viewer.hpp"

namespace terramap::viewer {

// ---- colours ----
/// Colour of a `terramap ground` label: 1 ground (green), 0 non-ground (orange), 2 not
/// classified (grey); any other value: classColor(value).
Rgb labelColor(uint32_t label);
/// "ground (1)", "non-ground (0)", "not classified (2)", else "label N".
std::string labelName(uint32_t label);
/// A distinct colour per class id (golden-ratio hues, light); 0 (unlabelled) is grey.
Rgb classColor(uint32_t class_id);
/// Height / intensity ramp (dark blue - cyan - green - yellow - red); t is clamped to [0, 1].
Rgb rampColor(double t);
/// Points of a cloud that lacks the selected colouring (no labels, no intensity).
inline Rgb noDataColor() { return Rgb{{110, 110, 120}}; }
/// Values of `v` at the lo and hi fractions (e.g. 2 % and 98 %) of the finite ones; {0, 0}
/// when none is finite. Keeps one stray point from flattening a colour ramp.
std::pair<double, double> robustRange(std::vector<float> v, double lo = 0.02, double hi = 0.98);

// ---- scene building ----
/// A cloud to show; labels empty (no labels) or one raw uint32 a point.
struct CloudInput {
  std::string name;
  Scan scan;
  std::vector<uint32_t> labels;
};
struct MeshInput {
  std::string name;
  io::Mesh mesh;
};
/// Axes of a pose's frame: kCamera x right, y down, z forward (TUM); kLidar x forward, y left,
/// z up (KITTI poses.txt read as T_world_lidar).
enum class PoseConvention { kCamera, kLidar };
struct TrajectoryInput {
  std::string name;
  std::vector<Eigen::Isometry3d> poses;  ///< T_world_sensor
  PoseConvention convention = PoseConvention::kCamera;
};
struct SceneInputs {
  std::vector<CloudInput> clouds;
  std::vector<MeshInput> meshes;
  std::vector<TrajectoryInput> trajectories;
};

/// At most this many legend lines for classes and labels (then "+ N more").
constexpr size_t kMaxLegendEntries = 16;
/// At most this many frustums a trajectory (evenly spread, the last pose included).
constexpr size_t kMaxFrustums = 24;

/// Every colouring, legend, frustum and bound of the inputs. The view frame's origin is the first
/// cloud's origin (else the first mesh's). Invalid points (NaN, (0,0,0) no-returns) are left
/// out. Throws Error when a cloud's label count differs from its point count.
ViewerScene buildScene(const SceneInputs& in);
/// label when every cloud has labels in {0, 1, 2} (terramap ground output), class when labels
/// hold other values (SemanticKITTI ids), else height.
ColorBy defaultColorBy(const SceneInputs& in);
/// "label" / "class" / "height" / "intensity"; throws Error otherwise.
ColorBy parseColorBy(const std::string& s);

// ---- camera ----
/// A view that fits the scene: looking down at 35 degrees from behind-left (-x, -y) at the
/// robust (2..98 %) bounds of the points, grown towards meshes and trajectories by at most a
/// quarter of their size (all of them when there is no cloud); z up.
CameraPose fitCamera(const ViewerScene& s, double aspect);
/// --camera: "eye_x,eye_y,eye_z,at_x,at_y,at_z,up_x,up_y,up_z" (9 numbers), or PCL's syntax
/// "near,far/focal_x,focal_y,focal_z/pos_x,pos_y,pos_z/up_x,up_y,up_z[/fovy_rad[/w,h[/x,y]]]"
/// (what pcl_viewer's c key prints and its .cam files hold), or a .cam file of that line.
/// Window size from PCL's syntax goes to *win_w / *win_h (when given there; bounded as
/// parseSize()). Throws Error.
CameraPose parseCamera(const std::string& spec, int* win_w = nullptr, int* win_h = nullptr);
/// The largest window or off-screen render, W x H pixels: 100 Mpx, the pixel limit of image
/// reading (io::kDefaultMaxImagePixels). The off-screen renderer needs about 36 bytes a pixel
/// (16384 x 16384 took 9.8 GB), so a larger size is refused before anything is loaded.
inline constexpr int64_t kMaxRenderPixels = 100'000'000;
/// "WxH" with 16 <= W, H <= 16384 and W x H <= kMaxRenderPixels; throws Error.
void parseSize(const std::string& s, int& w, int& h);

/// The interactive keys, printed by h.
std::string keyHelp();

// ---- inputs ----
enum class InputKind { kCloud, kMesh, kTumTrajectory, kKittiPoses };
/// By extension and content: .bin / .pcd -> cloud; .ply -> mesh when it has faces, else cloud;
/// .txt -> TUM (8 values a line) or KITTI poses (12). Throws FileError naming the file.
InputKind classifyInput(const std::string& path);
/// KITTI odometry poses.txt: 12 numbers a line (row-major 3x4 [R|t]); strict numbers, R must
/// be a rotation (|R^T R - I| < 1e-3); at least one pose; final newline required.
std::vector<Eigen::Isometry3d> readKittiPoses(const std::string& path);
/// Reads every input. labels[i] (when given) is the .label file of the i-th cloud; without it
/// a .pcd / .ply cloud's `label` field is used when present. Throws FileError naming the file
/// (unreadable, bad content, a labels count that differs from its cloud's), Error on usage
/// problems (more labels files than clouds).
SceneInputs loadInputs(const std::vector<std::string>& files, const std::vector<std::string>& labels);

}  // namespace terramap::viewer
