#pragma once
// The camera commands (those terramap_camera_main() in camera_module.cpp dispatches) and
// everything of terramap that needs OpenCV (lib/vision, lib/sim, terramap_image, terramap_selfsup) are the
// shared module libterramap_camera.so. The executable keeps their flag tables (camera_args.cpp:
// `--help`, usage errors and `terramap run` stage checks need no OpenCV) and dlopen()s the module
// when one of them runs, so that ground, ground-train, ground-eval, report, run over ground
// stages and --version start without OpenCV, TBB, BLAS / LAPACK and X11.
// The module takes the rest of terramap (core, io, geometry, learning, pipeline, the apps' shared
// code) from the executable, which exports it: one copy of each, so interrupts, temporaries and
// the log sink are the executable's.

namespace terramap::app {
/// The commands inside the module; the executable's cmdSelfSup & co. forward to them.
int cameraSelfSup(int argc, char** argv);
int cameraVisualClassify(int argc, char** argv);
int cameraVisualEval(int argc, char** argv);
int cameraSimulate(int argc, char** argv);
int cameraRgbdMap(int argc, char** argv);
int cameraTerrainTrain(int argc, char** argv);
int cameraTerrainEval(int argc, char** argv);
int cameraObjectTrain(int argc, char** argv);
int cameraObjectEval(int argc, char** argv);
int cameraObserve(int argc, char** argv);
int cameraOnline(int argc, char** argv);
}  // namespace terramap::app

extern "C" {
/// The terramap version the module was built with: the executable refuses a module of another.
const char* terramap_camera_version();
/// Runs the camera command `name` ("selfsup", "visual-classify", "visual-eval", "simulate") on
/// argv (the words after the command name); its exceptions reach the caller as the command's
/// own would. -1 for another name.
int terramap_camera_main(const char* name, int argc, char** argv);
}
