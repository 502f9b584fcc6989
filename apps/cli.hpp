#pragma once
// Minimal strict flag parser shared by every command: declared flags only, `--flag value` or
// `--flag=value`, repeatable flags keep every value in order, unknown or malformed flags are
// errors. Also the helpers every command shares (params.yaml, number lists, data dir).
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "terramap/core/parse.hpp"
#include "terramap/core/settings.hpp"
#include "terramap/io/params_yaml.hpp"

namespace terramap::cli {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  Args(std::string command, std::string synopsis, std::string description);
  /// A flag taking a value. `repeat`: may be given several times.
  void option(const std::string& name, const std::string& metavar, const std::string& help,
              const std::string& def = "", bool repeat = false);
  /// A flag without value.
  void flag(const std::string& name, const std::string& help);
  /// Positional arguments: their names for the help text, and how many are required.
  void positional(const std::string& name, const std::string& help);
  /// Parses argv (after the command word). Returns false when --help was printed.
  bool parse(int argc, char** argv);

  bool has(const std::string& name) const;  ///< given on the command line
  std::string str(const std::string& name) const;  ///< value or default
  std::vector<std::string> all(const std::string& name) const;
  double num(const std::string& name) const;  ///< strict: whole string must be a number
  int integer(const std::string& name) const;
  bool on(const std::string& name) const { return has(name); }
  const std::vector<std::string>& positionals() const { return pos_values_; }
  std::string help() const;

  // Introspection (the pipeline runner checks stage keys against a command's flags).
  bool knows(const std::string& name) const { return opts_.count(name) > 0; }
  bool isFlag(const std::string& name) const { auto it = opts_.find(name); return it != opts_.end() && it->second.is_flag; }
  bool isRepeatable(const std::string& name) const { auto it = opts_.find(name); return it != opts_.end() && it->second.repeat; }
  const std::vector<std::string>& names() const { return order_; }
  std::vector<std::string> positionalNames() const {
    std::vector<std::string> v;
    for (const auto& p : pos_) v.push_back(p.first);
    return v;
  }
  const std::string& command() const { return command_; }

 private:
  struct Opt {
    std::string metavar, help, def;
    bool repeat = false, is_flag = false;
  };
  std::string command_, synopsis_, description_;
  std::vector<std::string> order_;
  std::map<std::string, Opt> opts_;
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::pair<std::string, std::string>> pos_;
  std::vector<std::string> pos_values_;
};

/// "1,3,10" -> {1,3,10}; throws UsageError naming the flag.
std::vector<uint32_t> parseUintList(const std::string& flag, const std::string& s);
/// "a,b,c" -> items, empty items kept ("a,," -> a, "", "") (terramap/core/parse.hpp).
using ::terramap::splitCommas;
/// "0.1,0.2" -> doubles (at least one; strict decimal numbers, no empty items).
std::vector<double> parseDoubleList(const std::string& flag, const std::string& s);
/// "x,y,z" -> three doubles.
std::vector<double> parseDoubles(const std::string& flag, const std::string& s, size_t count);

/// Folder of the running executable, from /proc/self/exe ("" when it cannot be read).
std::string exeDir();

/// Folder of the shipped data (models, calibrations, pipelines): $TERRAMAP_DATA, else
/// <exe>/../share/terramap (an installed binary, found through /proc/self/exe), else the source
/// tree's data/ (a build-tree binary).
std::string dataDir();

/// A params.yaml (terramap/io/params_yaml.hpp): written through yaml-cpp, its keys in the order added.
using ParamsYaml = io::ParamsYaml;

}  // namespace terramap::cli
