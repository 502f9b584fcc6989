#include "common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/model_path.hpp"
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
  if (v.empty()) throw cli::UsageError("--model is empty");
  const char* env = std::getenv("TERRAMAP_DATA");
  return io::resolveModelPath(v, cli::dataDir(), env && *env ? "TERRAMAP_DATA" : "the installed share/terramap");
}

GroundModel loadGroundModel(const std::string& v) {
  const std::string path = resolveModelPath(v);
  return blameFile(path, [&] { return GroundModel::deserialize(io::readTextFile(path)); });
}

void addGroundOverrideOptions(cli::Args& a, bool training) {
  for (const auto& s : GroundParams::settings())
    if (training || !s.learned) addSettingOption(a, s);
}

void addSettingOptions(cli::Args& a, const std::vector<SettingInfo>& infos, const std::vector<std::string>& keys,
                       const std::string& help_suffix) {
  for (const std::string& k : keys) {
    bool found = false;
    for (const SettingInfo& s : infos) found |= s.key == k;
    if (!found) throw Error("addSettingOptions: no setting '" + k + "'");
  }
  for (const SettingInfo& s : infos)
    if (keys.empty() || std::find(keys.begin(), keys.end(), s.key) != keys.end()) addSettingOption(a, s, help_suffix);
}

void addSettingOption(cli::Args& a, const SettingInfo& s, const std::string& help_suffix) {
  a.option(s.flag(), s.metavar(), s.describe() + help_suffix, s.default_text);
}

void applySettingFlag(const cli::Args& a, const SettingInfo& s, const std::function<void(const SettingValue&)>& set) {
  const std::string f = s.flag();
  if (!a.knows(f) || !a.has(f)) return;
  if (a.isFlag(f)) {  // a bool setting declared as a bare flag (online's --fixed) that turns it on
    if (s.type != SettingType::kBool) throw Error("applySettingFlag: --" + f + " is a bare flag, '" + s.key + "' no bool");
    set(SettingValue(true));
    return;
  }
  try {
    set(parseSettingFlag(s, a.str(f)));
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }
}

void applyGroundOverrides(const cli::Args& a, GroundParams& p) {
  applySettingFlags(a, GroundParams::settings(), p);
  try {
    p.validate();
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }
}

void describeGroundParams(const GroundParams& p, cli::ParamsYaml& y) {
  for (const auto& s : GroundParams::settings()) y.add(s, s.get(p));
}

void addUnitsOption(cli::Args& a) {
  a.option("units", "m|ft|us-ft",
           "units of the input's coordinates, overriding its CRS (default: the LAS file's GeoTIFF keys or WKT; "
           "metres for other formats); every length setting stays in metres and is applied in these units");
}

io::CloudUnits resolveUnits(const cli::Args& a, const std::string& input, bool bag) {
  if (a.knows("units") && a.has("units")) {
    io::CloudUnits u;
    try {
      u.horizontal = u.vertical = io::parseLengthUnit(a.str("units"));
    } catch (const Error& e) {
      throw cli::UsageError(std::string("--units: ") + e.what());
    }
    u.source = "--units";
    return u;
  }
  if (bag) {
    io::CloudUnits u;
    u.horizontal = u.vertical = {"m", 1.0};
    u.source = "the format's convention (metres)";
    return u;
  }
  io::CloudUnits u = io::readCloudUnits(input);
  if (u.geographic)
    throw FileError(input, u.note + "; the ground filter needs a projected CRS in metres or feet: reproject it first "
                                    "(e.g. `pdal translate IN OUT reprojection --filters.reprojection.out_srs=EPSG:326ZZ`), "
                                    "or give --units if the file's CRS records are wrong");
  return u;
}

io::ReadOptions readOptionsFor(const io::CloudUnits& u) {
  io::ReadOptions o;
  o.scale_xy = u.horizontal.metres;
  o.scale_z = u.vertical.metres;
  return o;
}

void describeUnits(const io::CloudUnits& u, cli::ParamsYaml& y) {
  auto num = [](double m) {
    char b[32];
    std::snprintf(b, sizeof(b), "%.12g", m);
    return std::string(b);
  };
  y.add("units", u.horizontal.name);
  y.add("units_m", num(u.horizontal.metres));
  y.add("vertical_units", u.vertical.name);
  y.add("vertical_units_m", num(u.vertical.metres));
  y.add("units_source", u.source.empty() ? std::string("none") : u.source);
  if (!u.note.empty()) y.add("units_note", u.note);
}

void printUnitsNote(const std::string& cmd, const std::string& input, const io::CloudUnits& u) {
  if (!u.note.empty()) std::fprintf(stderr, "terramap %s: %s: note: units: %s\n", cmd.c_str(), input.c_str(), u.note.c_str());
}

std::string paramsYamlPath(const std::string& output_path) { return output_path + ".params.yaml"; }

}  // namespace terramap::app
