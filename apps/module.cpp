#include "module.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "cli.hpp"
#include "terramap/core/error.hpp"

namespace terramap::app {

void* loadModule(const ModuleSpec& spec, std::string* path) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv(spec.env); env && *env) {
    candidates.push_back(env);
  } else {
    const std::filesystem::path dir = cli::exeDir();
    if (!dir.empty()) {
      candidates.push_back((dir / ".." / "lib" / spec.file).lexically_normal().string());
      candidates.push_back((dir / ".." / "lib" / "terramap" / spec.file).lexically_normal().string());
    }
  }
  std::string tried;
  for (const std::string& c : candidates) {
    tried += (tried.empty() ? "" : ", ") + c;
    if (!std::filesystem::exists(c)) continue;
    // An absolute path: dlopen() would search the library path for a name without a slash.
    void* h = dlopen(std::filesystem::absolute(c).c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      const char* e = dlerror();
      throw FileError(c, std::string("cannot load the ") + spec.what + ": " + (e ? e : "dlopen failed"));
    }
    if (!dlsym(h, spec.entry))
      throw FileError(c, std::string("not a terramap ") + spec.what + " (" + spec.entry + " missing)");
    if (path) *path = c;
    return h;
  }
  throw Error(std::string("the ") + spec.what + " " + spec.file + " was not found (looked for " + tried +
              "); build the " + spec.target + " target (" + spec.needs + ")");
}

void* moduleSymbol(void* handle, const char* symbol) { return dlsym(handle, symbol); }

}  // namespace terramap::app
