// libterramap_camera.so: the entry points of the camera module (see camera_module.hpp).
#include <cstring>

#include "camera_module.hpp"

#define TERRAMAP_CAMERA_EXPORT __attribute__((visibility("default")))

extern "C" TERRAMAP_CAMERA_EXPORT const char* terramap_camera_version() { return TERRAMAP_VERSION; }

extern "C" TERRAMAP_CAMERA_EXPORT int terramap_camera_main(const char* name, int argc, char** argv) {
  using namespace terramap::app;
  if (std::strcmp(name, "selfsup") == 0) return cameraSelfSup(argc, argv);
  if (std::strcmp(name, "visual-classify") == 0) return cameraVisualClassify(argc, argv);
  if (std::strcmp(name, "visual-eval") == 0) return cameraVisualEval(argc, argv);
  if (std::strcmp(name, "simulate") == 0) return cameraSimulate(argc, argv);
  if (std::strcmp(name, "rgbd-map") == 0) return cameraRgbdMap(argc, argv);
  if (std::strcmp(name, "terrain-train") == 0) return cameraTerrainTrain(argc, argv);
  if (std::strcmp(name, "terrain-eval") == 0) return cameraTerrainEval(argc, argv);
  if (std::strcmp(name, "object-train") == 0) return cameraObjectTrain(argc, argv);
  if (std::strcmp(name, "object-eval") == 0) return cameraObjectEval(argc, argv);
  if (std::strcmp(name, "observe") == 0) return cameraObserve(argc, argv);
  if (std::strcmp(name, "online") == 0) return cameraOnline(argc, argv);
  return -1;
}
