// libterramap_camera.so: the entry points of the camera module (see camera_module.hpp).
#include <cstring>

#include "camera_module.hpp"

#define TERRAMAP_CAMERA_EXPORT __attribute__((visibility("default")))

extern "C" TERRAMAP_CAMERA_EXPORT const char* terramap_camera_version() { return TERRAMAP_VERSION; }

extern "C" TERRAMAP_CAMERA_EXPORT int terramap_camera_main(const char* name, int argc, char** argv) {
  using namespace terramap::app;
#define TERRAMAP_COMMAND(NAME, RUN, ARGS, STAGE, SUMMARY, ...)
#define TERRAMAP_CAMERA_COMMAND(NAME, RUN, BODY, ARGS, STAGE, SUMMARY, ...) \
  if (std::strcmp(name, NAME) == 0) return BODY(argc, argv);
#include "command_list.hpp"
#undef TERRAMAP_COMMAND
#undef TERRAMAP_CAMERA_COMMAND
  return -1;
}
