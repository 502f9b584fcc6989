#pragma once
// One description of a Params struct's settings, declared once beside the struct: key, type,
// field, unit, valid range and help. Everything that names or checks a setting is derived from
// it: the command-line flags (key with '_' -> '-'), validate()'s range checks, the model-file
// keys and values, params.yaml, pipeline-file keys and (issue 24) Python keyword arguments.
//
//   const Settings<GroundParams>& GroundParams::settings() {
//     static const Settings<GroundParams> t = {
//         setting::number<GroundParams>("ground_above", [](auto& p) -> auto& { return p.ground_above; },
//                                       "m", range::closed(0, 10), "points at most this far above the TIN are ground"),
//         ...};
//     return t;
//   }
//
// Text forms are strict (terramap/core/parse.hpp): model files give a setting's values as
// blank-separated tokens, flags as one word with list items separated by commas.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "terramap/core/error.hpp"

namespace terramap {

enum class SettingType {
  kBool,    ///< 0 / 1 in model files; flags also take true / false, on / off
  kInt,     ///< a decimal integer within the range
  kReal,    ///< a finite decimal real within the range
  kChoice,  ///< one of `choices`
  kReals,   ///< `count` reals (0: at least one), each within the range
  kNames,   ///< one or more names, each one of `choices` when choices are given, none twice
};

/// A numeric range: lo .. hi with either end open or absent (infinite), plus optionally one
/// value outside it that switches something off ("0 or [1, 500]"). Values must be finite.
struct SettingRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool has_off = false;
  double off = 0;
  bool contains(double v) const;
  /// "[0, 10]", "(0.01, 100]", "> 0", ">= 0", "finite", "0 or [1, 500]".
  std::string text() const;
  /// This range, or exactly `v` ("0 = off").
  SettingRange orOff(double v = 0) const {
    SettingRange r = *this;
    r.has_off = true;
    r.off = v;
    return r;
  }
};

namespace range {
inline SettingRange any() { return {}; }
inline SettingRange closed(double lo, double hi) { return {lo, hi, false, false, false, 0}; }
inline SettingRange leftOpen(double lo, double hi) { return {lo, hi, true, false, false, 0}; }
inline SettingRange open(double lo, double hi) { return {lo, hi, true, true, false, 0}; }
inline SettingRange atLeast(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false, false, 0}; }
inline SettingRange above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true, false, false, 0}; }
}  // namespace range

/// A setting's value, typed: bool (kBool), int64_t (kInt), double (kReal), string (kChoice),
/// reals (kReals), names (kNames).
using SettingValue = std::variant<bool, int64_t, double, std::string, std::vector<double>, std::vector<std::string>>;

/// The description of one setting, without its field.
struct SettingInfo {
  std::string key;   ///< snake_case: model-file key, params.yaml key; the flag is flag()
  SettingType type = SettingType::kReal;
  std::string unit;  ///< "m", "degrees", "" (none)
  SettingRange range;                ///< kInt, kReal and every item of kReals
  std::vector<std::string> choices;  ///< kChoice; kNames: the allowed names (empty: any)
  size_t count = 0;                  ///< kReals: the number of values (0: one or more)
  std::string help;
  bool in_model = true;  ///< stored in model files (false: a property of the input, e.g. its up axis)
  bool learned = false;  ///< a trained model depends on it: fixed once trained, no run-time override
  /// The default in the flag form, for descriptions shown without the struct (the executable's
  /// flag tables of the camera commands); "" = none shown. Tests check it against the struct.
  std::string default_text{};

  std::string flag() const;  ///< the key with '_' -> '-'
  /// The flag's metavar: "V", "N", "0|1", "a|b", "X,Y,Z", "LIST".
  std::string metavar() const;
  /// The help with the unit and the range: "points ... ground (m, [0, 10])".
  std::string describe() const;
};

/// Strict parsing of the model-file form (blank-separated tokens after the key). Throws Error
/// naming the key: "'sensor_origin' needs 3 values, got 4", "bad value for 'ground_above':
/// '0.3abc'", "pyramid_levels must be an integer in [1, 50], got '4.5'", and range errors.
SettingValue parseSettingTokens(const SettingInfo& s, const std::vector<std::string>& tokens);
/// Strict parsing of the flag form (one word; list items separated by commas). Messages name
/// the flag ("--ground-above must be in [0, 10] m, got 11").
SettingValue parseSettingFlag(const SettingInfo& s, const std::string& text);
/// The model-file form: reals with `precision` significant digits (17: exact), lists joined by
/// `sep`, bools as 0 / 1.
std::string formatSetting(const SettingInfo& s, const SettingValue& v, int precision = 17, char sep = ' ');
/// Throws Error("KEY must be in RANGE UNIT, got V") when the value is outside the description.
void checkSetting(const SettingInfo& s, const SettingValue& v);

/// A setting of a Params struct P: its description and how to read and write its field.
template <class P>
struct Setting : SettingInfo {
  std::function<SettingValue(const P&)> get;
  std::function<void(P&, const SettingValue&)> set;
};

template <class P>
using Settings = std::vector<Setting<P>>;

/// The setting of that key, or nullptr.
template <class P>
const Setting<P>* findSetting(const Settings<P>& t, std::string_view key) {
  for (const auto& s : t)
    if (s.key == key) return &s;
  return nullptr;
}

/// Checks every setting's value against its description (the ranges of P::validate()).
template <class P>
void checkSettings(const Settings<P>& t, const P& p) {
  for (const auto& s : t) checkSetting(s, s.get(p));
}
/// The same, the message led by what the settings are of ("mean shift: bandwidth must be > 0, got 0").
template <class P>
void checkSettings(const Settings<P>& t, const P& p, std::string_view what) {
  try {
    checkSettings(t, p);
  } catch (const Error& e) {
    throw Error(std::string(what) + ": " + e.what());
  }
}

/// Builders of the common kinds. `field` is a generic accessor, [](auto& p) -> auto& { return
/// p.grid.cell_size; }, so that one lambda serves reading and writing.
namespace setting {

template <class P, class F>
Setting<P> number(std::string key, F field, std::string unit, SettingRange r, std::string help) {
  using T = std::remove_cv_t<std::remove_reference_t<decltype(field(std::declval<P&>()))>>;
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>, "setting::number needs an int or a real field");
  Setting<P> s;
  s.key = std::move(key);
  s.type = std::is_integral_v<T> ? SettingType::kInt : SettingType::kReal;
  s.unit = std::move(unit);
  s.range = r;
  s.help = std::move(help);
  s.get = [field](const P& p) -> SettingValue {
    if constexpr (std::is_integral_v<T>) return int64_t(field(p));
    else return double(field(p));
  };
  s.set = [field](P& p, const SettingValue& v) {
    if constexpr (std::is_integral_v<T>) field(p) = T(std::get<int64_t>(v));
    else field(p) = T(std::get<double>(v));
  };
  return s;
}

template <class P, class F>
Setting<P> boolean(std::string key, F field, std::string help) {
  Setting<P> s;
  s.key = std::move(key);
  s.type = SettingType::kBool;
  s.help = std::move(help);
  s.get = [field](const P& p) -> SettingValue { return bool(field(p)); };
  s.set = [field](P& p, const SettingValue& v) { field(p) = std::get<bool>(v); };
  return s;
}

/// An enum (or any field) shown by name: `names` pairs each name with its value.
template <class P, class F, class E>
Setting<P> choice(std::string key, F field, std::vector<std::pair<std::string, E>> names, std::string help) {
  Setting<P> s;
  s.key = std::move(key);
  s.type = SettingType::kChoice;
  for (const auto& n : names) s.choices.push_back(n.first);
  s.help = std::move(help);
  s.get = [field, names](const P& p) -> SettingValue {
    for (const auto& n : names)
      if (field(p) == n.second) return n.first;
    return std::string("?");
  };
  s.set = [field, names](P& p, const SettingValue& v) {
    for (const auto& n : names)
      if (std::get<std::string>(v) == n.first) field(p) = n.second;
  };
  return s;
}

/// Any other kind: the description and a reader and a writer of the typed value.
template <class P>
Setting<P> custom(SettingInfo info, std::function<SettingValue(const P&)> get,
                  std::function<void(P&, const SettingValue&)> set) {
  Setting<P> s;
  static_cast<SettingInfo&>(s) = std::move(info);
  s.get = std::move(get);
  s.set = std::move(set);
  return s;
}

/// " from 0 to 255" for a type narrower than int64_t, else "".
template <class T>
std::string wholeRange() {
  if constexpr (sizeof(T) >= 8) return "";
  else return " from " + std::to_string(int64_t(std::numeric_limits<T>::lowest())) + " to " +
              std::to_string(int64_t(std::numeric_limits<T>::max()));
}
/// A real as a message shows it ("100000", "2.5", "1e+300"): the form of every range and value in
/// the settings' messages.
std::string numberText(double v);

template <class A>
struct IsStdArray : std::false_type {};
template <class T, size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};

/// Integers described by `info` as reals (kReals): a std::array (its size is the count: haar_sizes
/// 3,7,11; per_class 400,200,200; a colour 0,230,255) or a std::vector (one or more: icp_iterations
/// 6,6,8). The writer refuses a value that is not a whole number the field can hold.
template <class P, class F>
Setting<P> integers(SettingInfo info, F field) {
  using A = std::remove_cv_t<std::remove_reference_t<decltype(field(std::declval<P&>()))>>;
  using T = typename A::value_type;
  static_assert(std::is_integral_v<T>, "setting::integers needs a std::array or std::vector of integers");
  Setting<P> s;
  static_cast<SettingInfo&>(s) = std::move(info);
  s.type = SettingType::kReals;
  if constexpr (IsStdArray<A>::value) s.count = std::tuple_size<A>::value;
  s.get = [field](const P& p) -> SettingValue {
    std::vector<double> v;
    for (const auto x : field(p)) v.push_back(double(x));
    return v;
  };
  s.set = [field, key = s.key](P& p, const SettingValue& v) {
    const auto& r = std::get<std::vector<double>>(v);
    if constexpr (IsStdArray<A>::value)
      require(r.size() == std::tuple_size<A>::value, "'" + key + "' needs " + std::to_string(std::tuple_size<A>::value) +
                                                         " values, got " + std::to_string(r.size()));
    for (const double d : r)
      if (!(std::isfinite(d) && d == std::floor(d) && d >= double(std::numeric_limits<T>::lowest()) &&
            d <= double(std::numeric_limits<T>::max())))
        throw Error("'" + key + "' needs whole numbers" + wholeRange<T>() + ", got " + numberText(d));
    auto& out = field(p);
    if constexpr (!IsStdArray<A>::value) out.resize(r.size());
    for (size_t k = 0; k < r.size(); ++k) out[k] = T(r[k]);
  };
  return s;
}

/// The description of `key` in `infos`, descriptions alone (std::vector<SettingInfo>) or a bound
/// table (Settings<P>, a part's: TinLabelParams::settings()); throws Error naming `key` when there
/// is none (a table that names a setting nobody described is a programming error, found on first use).
template <class I>
const SettingInfo& findInfo(const std::vector<I>& infos, std::string_view key) {
  static_assert(std::is_base_of_v<SettingInfo, I>, "setting::findInfo needs SettingInfo or Setting<P> items");
  for (const SettingInfo& i : infos)
    if (i.key == key) return i;
  throw Error("no setting '" + std::string(key) + "' described");
}

/// `from` under another key and, when given, another help and default (a part's description as
/// the setting of a struct that holds the part, or a field like it: the range and unit stay one).
inline SettingInfo renamed(SettingInfo from, std::string key, std::string help = {}, std::string default_text = {}) {
  from.key = std::move(key);
  if (!help.empty()) from.help = std::move(help);
  if (!default_text.empty()) from.default_text = std::move(default_text);
  return from;
}

/// A description alone (no field): for tables the executable shows without the struct.
inline SettingInfo info(std::string key, SettingType type, std::string unit, SettingRange r, std::string help,
                        std::string default_text, std::vector<std::string> choices = {}) {
  SettingInfo s;
  s.key = std::move(key);
  s.type = type;
  s.unit = std::move(unit);
  s.range = r;
  s.help = std::move(help);
  s.default_text = std::move(default_text);
  s.choices = std::move(choices);
  return s;
}

/// The setting `key` described in `infos` (a description kept apart from the struct, e.g. for the
/// executable's flag tables, which must not need the struct's headers), bound to its field: a
/// bool, integer or real field, read and written as the description's type says.
template <class P, class F>
Setting<P> bound(const SettingInfo& info, F field) {
  using T = std::remove_cv_t<std::remove_reference_t<decltype(field(std::declval<P&>()))>>;
  constexpr bool kList = std::is_same_v<T, std::vector<double>>;
  static_assert(std::is_arithmetic_v<T> || kList,
                "setting::bound needs a bool, int, real or std::vector<double> field (boundChoice for names)");
  Setting<P> s;
  static_cast<SettingInfo&>(s) = info;
  s.get = [field](const P& p) -> SettingValue {
    if constexpr (kList) return field(p);
    else if constexpr (std::is_same_v<T, bool>) return bool(field(p));
    else if constexpr (std::is_integral_v<T>) return int64_t(field(p));
    else return double(field(p));
  };
  s.set = [field](P& p, const SettingValue& v) {
    if constexpr (kList) field(p) = std::get<std::vector<double>>(v);
    else if constexpr (std::is_same_v<T, bool>) field(p) = std::get<bool>(v);
    else if constexpr (std::is_integral_v<T>) field(p) = T(std::get<int64_t>(v));
    else field(p) = T(std::get<double>(v));
  };
  return s;
}

template <class P, class F>
Setting<P> bound(const std::vector<SettingInfo>& infos, std::string_view key, F field) {
  return bound<P>(findInfo(infos, key), field);
}

/// bound() for a kChoice described in `infos`: each of its choices paired with a field value.
template <class P, class F, class E>
Setting<P> boundChoice(const std::vector<SettingInfo>& infos, std::string_view key, F field,
                       std::vector<std::pair<std::string, E>> values) {
  Setting<P> s = choice<P>(std::string(key), field, values, "");
  static_cast<SettingInfo&>(s) = findInfo(infos, key);
  require(s.type == SettingType::kChoice && s.choices.size() == values.size(),
          "setting::boundChoice: '" + std::string(key) + "' is not a choice of those names");
  for (size_t k = 0; k < values.size(); ++k)
    require(s.choices[k] == values[k].first, "setting::boundChoice: '" + std::string(key) + "' names differ");
  return s;
}

/// A setting of a part C of P (e.g. ObserveParams::motion) as a setting of P: `part` is a generic
/// accessor, [](auto& p) -> auto& { return p.motion; }.
template <class P, class C, class M>
Setting<P> member(const Setting<C>& s, M part) {
  Setting<P> r;
  static_cast<SettingInfo&>(r) = s;
  r.get = [get = s.get, part](const P& p) { return get(part(p)); };
  r.set = [set = s.set, part](P& p, const SettingValue& v) { set(part(p), v); };
  return r;
}

/// A setting of P described by `info`, reached through a setting `s` of a part C (setting::member
/// under another key and help: GroundParams' column_size is its grid's cell_size).
template <class P, class C, class M>
Setting<P> memberAs(const Setting<C>& s, M part, SettingInfo info) {
  Setting<P> r = member<P>(s, part);
  static_cast<SettingInfo&>(r) = std::move(info);
  return r;
}

/// The same setting marked `learned` (a trained model fixes it).
template <class P>
Setting<P> learned(Setting<P> s) {
  s.learned = true;
  return s;
}

}  // namespace setting

}  // namespace terramap
