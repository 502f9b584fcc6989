// terramap view FILE...: the PCL viewer (clouds by label / class / height / intensity, TIN meshes,
// trajectories and frustums, a legend). The viewer itself (PCL visualization, VTK) is the module
// libterramap_viewer.so, loaded here with dlopen() only when this command runs: no other command
// loads VTK, and the terramap executable does not link it.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "commands.hpp"
#include "common.hpp"
#include "module.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/io.hpp"
#include "terramap/viewer/scene.hpp"
#include "terramap/viewer/viewer.hpp"

namespace terramap::app {

namespace {

using RunFn = int (*)(const viewer::ViewerScene*, const viewer::ViewOptions*, const char*, char*, size_t);
using AbiFn = int (*)();

/// The viewer module (see module.hpp: $TERRAMAP_VIEWER_MODULE, <exe dir>/../lib/ or
/// <exe dir>/../lib/terramap/).
RunFn loadViewer() {
  static const ModuleSpec kViewer = {"libterramap_viewer.so", "TERRAMAP_VIEWER_MODULE", "viewer module",
                                     "terramap_viewer_run", "terramap_viewer",
                                     "PCL visualization and VTK are needed"};
  std::string c;
  void* h = loadModule(kViewer, &c);
  auto abi = reinterpret_cast<AbiFn>(moduleSymbol(h, "terramap_viewer_abi"));
  auto run = reinterpret_cast<RunFn>(moduleSymbol(h, "terramap_viewer_run"));
  if (!abi) throw FileError(c, "not a terramap viewer module (terramap_viewer_abi missing)");
  if (abi() != viewer::kViewerAbi)
    throw FileError(c, "viewer module of another terramap version (ABI " + std::to_string(abi()) + ", want " +
                std::to_string(viewer::kViewerAbi) + "); rebuild terramap_viewer");
  return run;
}

}  // namespace

cli::Args viewArgs() {
  cli::Args a("view", "FILE... [--labels FILE.label ...] [--screenshot OUT.png] [options]",
              "Shows clouds, TIN meshes and trajectories in a PCL viewer window, or renders them off\n"
              "screen to a PNG (--screenshot; needs an X display, e.g. xvfb-run -a terramap view ...).\n"
              "FILE, by extension and content: a cloud (.bin, .pcd, .ply), a mesh (.ply with faces, e.g.\n"
              "terramap ground --tin), a trajectory (.txt: TUM 'stamp tx ty tz qx qy qz qw' camera poses,\n"
              "or KITTI poses.txt, 12 numbers a line, T_world_lidar). Labels: --labels (uint32 a point,\n"
              "the i-th file for the i-th cloud) or the `label` field of a .pcd / .ply written by\n"
              "terramap ground: 1 ground, 0 non-ground, 2 not classified; classes are the low 16 bits.\n"
              "Keys: 1..4 colour by label / class / height / intensity, t TIN on/off, w wireframe,\n"
              "p trajectories, l legend, h help, r reset camera, c print camera, q quit.");
  a.option("labels", "FILE.label", "labels of the i-th cloud (uint32 a point)", "", true);
  a.option("color-by", "label|class|height|intensity",
           "initial colouring (default: label for terramap ground labels, class for class ids, else height)");
  a.option("point-size", "N", "point size in pixels (1..64)", "2");
  a.option("size", "WxH", "window / image size in pixels (each side 16..16384, at most 100 Mpx)", "1280x800");
  a.option("camera", "SPEC",
           "camera: eye_x,eye_y,eye_z,at_x,at_y,at_z,up_x,up_y,up_z, or PCL's syntax "
           "near,far/focal/pos/up[/fovy_rad[/w,h[/x,y]]] (the c key prints it), or a .cam file; "
           "default: a view that fits the data");
  a.flag("wireframe", "draw meshes as wireframe (w toggles)");
  a.option("keys", "KEYS", "keys pressed before the first frame, in order (of 1234twplhcr; e.g. 3t: height, TIN off)");
  a.option("screenshot", "OUT.png", "render off screen to OUT.png and exit (no window)");
  return a;
}

int cmdView(int argc, char** argv) {
  cli::Args a = viewArgs();

  // FILE... : every argument that is neither a flag nor a flag's value (Args takes a fixed
  // number of positionals).
  static const std::set<std::string> kValued = {"labels", "color-by", "point-size", "size", "camera", "screenshot", "keys"};
  std::vector<char*> flags;
  std::vector<std::string> files;
  for (int i = 0; i < argc; ++i) {
    const std::string s = argv[i];
    if (s.size() > 2 && s.compare(0, 2, "--") == 0) {
      flags.push_back(argv[i]);
      if (s.find('=') == std::string::npos && kValued.count(s.substr(2)) && i + 1 < argc) flags.push_back(argv[++i]);
    } else if (s.size() > 1 && s[0] == '-') {
      flags.push_back(argv[i]);  // -h, or an error Args reports
    } else {
      files.push_back(s);
    }
  }
  if (!a.parse(int(flags.size()), flags.data())) return 0;
  if (files.empty()) throw cli::UsageError("give at least one FILE (a cloud, mesh or trajectory)");

  viewer::ViewOptions opt;
  const int64_t ps = a.integer("point-size");
  if (ps < 1 || ps > 64) throw cli::UsageError("--point-size must be 1..64, got " + a.str("point-size"));
  opt.point_size = int(ps);
  int cam_w = 0, cam_h = 0;
  viewer::CameraPose cam;
  try {
    viewer::parseSize(a.str("size"), opt.width, opt.height);
    if (a.has("camera")) cam = viewer::parseCamera(a.str("camera"), &cam_w, &cam_h);
    if (a.has("color-by")) opt.color_by = viewer::parseColorBy(a.str("color-by"));
  } catch (const FileError&) {
    throw;
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }
  if (!a.has("size") && cam_w > 0) opt.width = cam_w, opt.height = cam_h;
  const bool shot = a.has("screenshot");
  const std::string png = a.str("screenshot");
  if (shot && lowerExt(png) != ".png") throw cli::UsageError("--screenshot must end in .png, got '" + png + "'");

  Timer t;
  io::OutputSet outs;
  if (shot) {
    for (const auto& f : files) outs.protect(f);
    for (const auto& f : a.all("labels")) outs.protect(f);
    outs.stage(png);
  }
  viewer::SceneInputs in;
  try {
    in = viewer::loadInputs(files, a.all("labels"));
  } catch (const FileError&) {
    throw;
  } catch (const Interrupted&) {
    throw;
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }
  const viewer::ViewerScene scene = viewer::buildScene(in);
  if (!a.has("color-by")) opt.color_by = viewer::defaultColorBy(in);
  // A colouring is of points: a mesh or a trajectory alone is shown as it is, and only a
  // --color-by asked for and impossible is an error.
  if (!scene.available[int(opt.color_by)] && (a.has("color-by") || !scene.clouds.empty())) {
    const char* why = opt.color_by == viewer::ColorBy::kIntensity ? "no cloud has intensity"
                      : opt.color_by == viewer::ColorBy::kHeight
                          ? "no cloud given"
                          : "no labels (give --labels FILE.label, or a .pcd / .ply with a label field)";
    throw cli::UsageError(std::string("--color-by ") + viewer::toString(opt.color_by) + ": " + why);
  }
  opt.camera = a.has("camera") ? cam : viewer::fitCamera(scene, double(opt.width) / opt.height);
  opt.wireframe = a.on("wireframe");
  opt.keys = a.str("keys");
  if (opt.keys.find_first_not_of("1234twplhcr") != std::string::npos)
    throw cli::UsageError("--keys takes keys of 1234twplhcr, got '" + opt.keys + "'");
  opt.key_help = viewer::keyHelp();
  opt.title = "terramap view: " + files.front() + (files.size() > 1 ? " ..." : "");
  const double read_ms = t.lap();
  size_t points = 0, tris = 0;
  for (const auto& c : scene.clouds) points += c.xyz.size();
  for (const auto& m : scene.meshes) tris += m.triangles.size();

  const RunFn run = loadViewer();
  char err[1024] = {0};
  if (!shot) {
    // Nothing to clean up in a window session: Ctrl-C ends it as usual.
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    if (run(&scene, &opt, nullptr, err, sizeof err) != 0) throw Error(std::string("viewer: ") + err);
    return 0;
  }
  const std::string& tmp = outs.tmpOf(png);
  if (run(&scene, &opt, tmp.c_str(), err, sizeof err) != 0) {
    std::string e = err;
    if (e.compare(0, tmp.size(), tmp) == 0) e = png + e.substr(tmp.size());  // name the target
    throw Error(std::string("viewer: ") + e);
  }
  outs.commit();
  std::printf("view: %zu points, %zu triangles, %zu trajectories, colour by %s -> %s (%dx%d); read %.1f ms, render %.1f ms\n",
              points, tris, scene.trajectories.size(), scene.clouds.empty() ? "none (no cloud)" : viewer::toString(opt.color_by),
              png.c_str(), opt.width,
              opt.height, read_ms, t.lap());
  return 0;
}

}  // namespace terramap::app
