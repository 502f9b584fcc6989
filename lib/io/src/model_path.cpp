#include "terramap/io/model_path.hpp"

#include <filesystem>

#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"

namespace terramap::io {

std::string resolveModelPath(const std::string& v, const std::string& data, const std::string& data_origin) {
  namespace fs = std::filesystem;
  if (v.empty()) throw Error("the model is empty (a model file, or vehicle or airborne)");
  std::error_code ec;
  if (fs::is_regular_file(v, ec)) return v;
  if (v.find('/') != std::string::npos || fs::exists(v, ec)) readTextFile(v);  // names what is wrong
  const fs::path shipped = fs::path(data) / "models" / (v + ".model");
  if (fs::exists(shipped, ec)) return shipped.string();
  // No such file: name the data folder when it is the thing missing, so that the error points at
  // the cause rather than at the model name.
  if (!fs::is_directory(data, ec))
    throw FileError(data, "no such data folder (" + data_origin + "), needed for the shipped model '" + v +
                              "' (no model file of that name either)");
  throw FileError(v, "no such model file, and not a shipped model name (vehicle, airborne in " +
                         (fs::path(data) / "models").string() + ")");
}

}  // namespace terramap::io
