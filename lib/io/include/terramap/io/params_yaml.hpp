#pragma once
// A params.yaml: the effective parameters a command or a library pipeline writes beside its
// outputs, its keys in the order added, written through yaml-cpp's emitter (a string that YAML
// would read as something else, a path with ": " or a leading '[', is quoted).
#include <memory>
#include <string>
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap::io {

/// A params.yaml: its keys in the order added, written through yaml-cpp's emitter (a string
/// that YAML would read as something else, a path with ": " or a leading '[', is quoted).
class ParamsYaml {
 public:
  ParamsYaml();
  ~ParamsYaml();
  ParamsYaml(ParamsYaml&&) noexcept;
  ParamsYaml& operator=(ParamsYaml&&) noexcept;
  /// A string: written plain when YAML reads it back as that text, else quoted ("true" and
  /// "0.6" stay plain, so callers may pass preformatted booleans and numbers).
  void add(const std::string& key, const std::string& value);
  void add(const std::string& key, const char* value) { add(key, std::string(value)); }
  /// A number, with 10 significant digits.
  void add(const std::string& key, double v);
  void addBool(const std::string& key, bool v);
  void addList(const std::string& key, const std::vector<std::string>& items);
  void addList(const std::string& key, const std::vector<double>& items);
  /// A YAML value given as flow text ("{0: background, 1: road}", "[1, 2]"), written inline.
  void addYaml(const std::string& key, const std::string& flow);
  /// A setting of a settings table (terramap/core/settings.hpp), typed.
  void add(const SettingInfo& s, const SettingValue& v);
  /// Every setting of a table, in the table's order, with its value in `p`.
  template <class P>
  void addSettings(const Settings<P>& table, const P& p) {
    for (const auto& s : table) add(s, s.get(p));
  }
  /// A nested map: `key:`, then `inner`'s keys indented below it (a part of a pipeline's params).
  void addSection(const std::string& key, const ParamsYaml& inner);
  /// A section holding every setting of a table.
  template <class P>
  void addSection(const std::string& key, const Settings<P>& table, const P& p) {
    addSection(key, of(table, p));
  }
  /// Every setting of a table (a section to add subsections to before it is added).
  template <class P>
  static ParamsYaml of(const Settings<P>& table, const P& p) {
    ParamsYaml y;
    y.addSettings(table, p);
    return y;
  }
  std::string text() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace terramap::io
