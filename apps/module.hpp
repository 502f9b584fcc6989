#pragma once
// Shared modules that the terramap executable loads with dlopen() only when a command needs them,
// so that every other command starts without their libraries: the viewer (PCL visualization,
// VTK: `terramap view`) and the camera commands (OpenCV: those camera_module.cpp dispatches).
#include <string>

namespace terramap::app {

struct ModuleSpec {
  const char* file;         ///< e.g. "libterramap_camera.so"
  const char* env;          ///< variable naming the module file instead, e.g. "TERRAMAP_CAMERA_MODULE"
  const char* what;         ///< e.g. "camera module"
  const char* entry;        ///< a symbol every such module has (checked)
  const char* target;       ///< the CMake target that builds it
  const char* needs;        ///< what building it needs, e.g. "OpenCV is needed"
};

/// dlopen()s the module: $ENV when set, else <exe dir>/../lib/FILE (build tree) or
/// <exe dir>/../lib/terramap/FILE (installed prefix). Throws FileError when the file is there but
/// does not load (the loader's reason) or lacks `entry`, and Error naming every place looked at
/// when it is nowhere. `path` (optional) receives the file loaded. The handle is never closed.
void* loadModule(const ModuleSpec& spec, std::string* path = nullptr);

/// The address of `symbol` in a module from loadModule (nullptr when absent).
void* moduleSymbol(void* handle, const char* symbol);

}  // namespace terramap::app
