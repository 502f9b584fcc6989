#pragma once
// What several commands share: truth loading, model lookup, parameter flags and params.yaml.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "cli.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/error_context.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/core/types.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/ground.hpp"

namespace terramap::app {

/// Declares --ground-classes and --ignore-classes.
void addTruthOptions(cli::Args& a, const std::string& default_ignore);
/// Truth per point (1 ground, 0 non-ground, 2 ignored) for `scan_path` from `spec`:
///  - FILE.label: class ids (low 16 bits), mapped with --ground-classes / --ignore-classes;
///  - field:NAME: the scan's own field NAME (e.g. field:classification, ASPRS 2 = ground);
///  - FILE.pcd / FILE.ply: ISPRS layout, ground iff the exact xyz appears in FILE.
std::vector<uint32_t> loadTruth(const cli::Args& a, const std::string& spec,
                                const std::string& scan_path, size_t scan_size);

/// Resolves --model: a shipped name (data/models/NAME.model) or a file path.
std::string resolveModelPath(const std::string& name_or_file);
GroundModel loadGroundModel(const std::string& name_or_file);

/// Declares a flag for every ground setting (GroundParams::settings()); without `training`, not
/// for those a trained model fixes (its features).
void addGroundOverrideOptions(cli::Args& a, bool training);
/// The setting's flag, when declared and given, parsed strictly and passed to `set`; an error
/// is a UsageError naming the flag.
void applySettingFlag(const cli::Args& a, const SettingInfo& s, const std::function<void(const SettingValue&)>& set);
/// Declares the flag of one setting: its help, unit, range and default_text, plus `help_suffix`.
void addSettingOption(cli::Args& a, const SettingInfo& s, const std::string& help_suffix = "");
/// Declares a flag for each setting of `infos` whose key is in `keys` (all when empty), with its
/// help, unit, range and default_text; `help_suffix` is added to each help.
void addSettingOptions(cli::Args& a, const std::vector<SettingInfo>& infos, const std::vector<std::string>& keys = {},
                       const std::string& help_suffix = "");
/// Declares a flag for every setting of a bound table, its default the value in `defaults`
/// (`help_prefix` before each help: "odometry: ").
template <class P>
void addSettingOptions(cli::Args& a, const Settings<P>& table, const P& defaults, const std::string& help_prefix = "") {
  for (const auto& s : table) a.option(s.flag(), s.metavar(), help_prefix + s.describe(), formatSetting(s, s.get(defaults), 6));
}
/// Every setting of `table` whose flag is declared and given, parsed strictly into `p`.
template <class P>
void applySettingFlags(const cli::Args& a, const Settings<P>& table, P& p) {
  for (const auto& s : table) applySettingFlag(a, s, [&](const SettingValue& v) { s.set(p, v); });
}
/// Applies the given overrides onto params, then validates them.
void applyGroundOverrides(const cli::Args& a, GroundParams& p);
/// Every ground setting into params.yaml.
void describeGroundParams(const GroundParams& p, cli::ParamsYaml& y);

/// Declares --units (m, ft, us-ft: overrides the units the input file says).
void addUnitsOption(cli::Args& a);
/// The units of `input`'s coordinates: --units when given, else what the file says
/// (io::readCloudUnits; bags: metres). A geographic CRS (degrees) is refused unless --units
/// is given: the thresholds are lengths.
io::CloudUnits resolveUnits(const cli::Args& a, const std::string& input, bool bag);
/// Read options that scale x y by the horizontal unit's metres and z by the vertical one's:
/// the scan is then in metres, where the thresholds are.
io::ReadOptions readOptionsFor(const io::CloudUnits& u);
/// units, units_m, vertical_units, vertical_units_m, units_source and units_note into params.yaml.
void describeUnits(const io::CloudUnits& u, cli::ParamsYaml& y);
/// Prints "terramap CMD: INPUT: note: units: NOTE" when the file leaves its units unknown.
void printUnitsNote(const std::string& cmd, const std::string& input, const io::CloudUnits& u);

/// `path` + ".params.yaml" (stage it in the command's io::OutputSet).
std::string paramsYamlPath(const std::string& output_path);

/// Runs f(); a terramap::Error that names no file becomes FileError(path, message), so errors
/// of an algorithm run on a file's content name that file.
template <class F>
auto blameFile(const std::string& path, F&& f) -> decltype(f()) {
  return withContext(path, "", std::forward<F>(f));  // the one rethrow helper (core/error_context.hpp)
}

std::string lowerExt(const std::string& path);

}  // namespace terramap::app
