#include "common.hpp"

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"
#include "terramap/learning/metrics.hpp"

namespace terramap::app {

std::string lowerExt(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (auto& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

void addTruthOptions(cli::Args& a, const std::string& default_ignore) {
  a.option("ground-classes", "IDS", "class ids that are ground, e.g. 1,3,10,23,31,33 (RELLIS) or 2 (ASPRS)");
  a.option("ignore-classes", "IDS", "class ids left out of training and metrics", default_ignore);
}

std::vector<uint32_t> loadTruth(const cli::Args& a, const std::string& spec,
                                const std::string& scan_path, size_t scan_size) {
  const std::string ext = lowerExt(spec);
  std::vector<uint32_t> classes;
  if (spec.rfind("field:", 0) == 0) {
    classes = io::readScanField(scan_path, spec.substr(6));
  } else if (ext == ".label") {
    classes = io::readLabelFile(spec, scan_size);
    for (auto& c : classes) c = io::labelClass(c);
  } else if (ext == ".pcd" || ext == ".ply") {
    auto t = io::readGroundPointList(scan_path, spec);
    if (t.size() != scan_size) throw FileError(spec, "ground list covers " + std::to_string(t.size()) + " points, scan has " + std::to_string(scan_size));
    return t;
  } else {
    throw cli::UsageError("truth '" + spec + "' must be a .label file, field:NAME, or an ISPRS ground-point .pcd/.ply");
  }
  if (classes.size() != scan_size)
    throw FileError(spec, std::to_string(classes.size()) + " labels, scan has " + std::to_string(scan_size) + " points");
  if (!a.has("ground-classes")) throw cli::UsageError("--ground-classes is required with class-id truth ('" + spec + "')");
  const auto ground = cli::parseUintList("ground-classes", a.str("ground-classes"));
  const auto ignore = a.str("ignore-classes").empty() ? std::vector<uint32_t>{}
                                                      : cli::parseUintList("ignore-classes", a.str("ignore-classes"));
  return groundTruthFromClasses(classes, ground, ignore);
}

std::string resolveModelPath(const std::string& v) {
  namespace fs = std::filesystem;
  if (v.empty()) throw cli::UsageError("--model is empty");
  if (fs::exists(v) && fs::is_regular_file(v)) return v;
  if (v.find('/') != std::string::npos || fs::exists(v)) io::readTextFile(v);  // names what is wrong
  const fs::path shipped = fs::path(cli::dataDir()) / "models" / (v + ".model");
  if (v.find('/') == std::string::npos && fs::exists(shipped)) return shipped.string();
  // No such file: name the data folder when it is the thing missing (a wrong TERRAMAP_DATA, an
  // incomplete install), so the error points at the cause rather than at the model name.
  const std::string data = cli::dataDir();
  std::error_code ec;
  if (v.find('/') == std::string::npos && !fs::is_directory(data, ec)) {
    const char* env = std::getenv("TERRAMAP_DATA");
    throw FileError(data, std::string("no such data folder") +
                              (env && *env ? " (TERRAMAP_DATA)" : " (the installed share/terramap)") +
                              ", needed for the shipped model '" + v + "' (no model file of that name either)");
  }
  throw FileError(v, "no such model file, and not a shipped model name (vehicle, airborne in " +
                         (fs::path(data) / "models").string() + ")");
}

GroundModel loadGroundModel(const std::string& v) {
  const std::string path = resolveModelPath(v);
  try {
    return GroundModel::deserialize(io::readTextFile(path));
  } catch (const FileError&) {
    throw;
  } catch (const Error& e) {
    throw FileError(path, e.what());
  }
}

std::string flagName(const char* key) {
  std::string f = key;
  for (auto& c : f) if (c == '_') c = '-';
  return f;
}

void addGroundOverrideOptions(cli::Args& a) {
  GroundParams p;
  a.option("column-size", "M", "column edge (m; the model's features were computed with its own value)");
  a.option("voxel-size", "M", "voxel edge for f7/f8 (m)");
  a.option("pyramid-levels", "N", "f7 pyramid depth (voxels)");
  for (const auto& s : p.scalars()) a.option(flagName(s.key), "V", s.help);
  a.option("sensor-origin", "X,Y,Z", "sensor position in the scan frame for the ray-tracing feature f8");
  a.option("up", "x|y|z|-x|-y|-z",
           "the clouds' up axis, rotated into z-up before the pipeline (a depth camera's frame, y down: -y); "
           "not stored in model files",
           "z");
}

void applyGroundOverrides(const cli::Args& a, GroundParams& p) {
  if (a.has("column-size")) p.grid.cell_size = a.num("column-size");
  if (a.has("voxel-size")) p.features.voxel_size = a.num("voxel-size");
  if (a.has("pyramid-levels")) p.features.pyramid_levels = a.integer("pyramid-levels");
  for (auto& s : p.scalars())
    if (a.has(flagName(s.key))) *s.value = a.num(flagName(s.key));
  if (a.has("up") && !parseUpAxis(a.str("up"), p.up))
    throw cli::UsageError("--up must be x, y, z, -x, -y or -z, got '" + a.str("up") + "'");
  if (a.has("sensor-origin")) {
    auto o = cli::parseDoubles("sensor-origin", a.str("sensor-origin"), 3);
    p.features.sensor_origin = Eigen::Vector3f(float(o[0]), float(o[1]), float(o[2]));
  }
  try {
    p.validate();
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }
}

void describeGroundParams(const GroundParams& p, cli::ParamsYaml& y) {
  y.add("column_size", p.grid.cell_size);
  y.add("voxel_size", p.features.voxel_size);
  y.add("pyramid_levels", p.features.pyramid_levels);
  y.add("ray_model", p.features.ray_model == GroundFeatureParams::RayModel::kOrigin ? "origin" : "vertical");
  std::ostringstream o;
  o << "[" << p.features.sensor_origin.x() << ", " << p.features.sensor_origin.y() << ", "
    << p.features.sensor_origin.z() << "]";
  y.add("sensor_origin", o.str());
  y.add("up", toString(p.up));
  y.add("rays_to_all_points", p.features.rays_to_all_points ? "true" : "false");
  std::string f;
  for (const auto& n : p.features.enabledNames()) f += (f.empty() ? "" : ", ") + n;
  y.add("features", "[" + f + "]");
  for (const auto& kv : p.scalars()) y.add(kv.first, kv.second);
}

std::string paramsYamlPath(const std::string& output_path) { return output_path + ".params.yaml"; }

}  // namespace terramap::app
