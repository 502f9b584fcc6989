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
/// The commands inside the module (command_list.hpp); the executable's cmdSelfSup & co. forward
/// to them.
#define TERRAMAP_COMMAND(NAME, RUN, ARGS, STAGE, SUMMARY, ...)
#define TERRAMAP_CAMERA_COMMAND(NAME, RUN, BODY, ARGS, STAGE, SUMMARY, ...) int BODY(int argc, char** argv);
#include "command_list.hpp"
#undef TERRAMAP_COMMAND
#undef TERRAMAP_CAMERA_COMMAND
}  // namespace terramap::app

extern "C" {
/// The terramap version the module was built with: the executable refuses a module of another.
const char* terramap_camera_version();
/// Runs the camera command `name` (a TERRAMAP_CAMERA_COMMAND of command_list.hpp) on argv (the words after the command name); its exceptions reach the caller as the command's
/// own would. -1 for another name.
int terramap_camera_main(const char* name, int argc, char** argv);
}
