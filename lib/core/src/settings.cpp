#include "terramap/core/settings.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "terramap/core/parse.hpp"

namespace terramap {

std::string setting::numberText(double v) {
  char b[32];
  if (v == std::floor(v) && std::fabs(v) < 1e15) std::snprintf(b, sizeof b, "%.0f", v);  // 100000, not 1e+05
  else std::snprintf(b, sizeof b, "%g", v);
  return b;
}

namespace {

std::string joined(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

/// " m" or "".
std::string unitSuffix(const SettingInfo& s) { return s.unit.empty() ? "" : " " + s.unit; }

/// What a value must be: "in [0, 10] m", "> 0", "0 or in [1, 500] m", "finite".
std::string mustBe(const SettingInfo& s) {
  SettingRange plain = s.range;
  plain.has_off = false;
  const std::string r = plain.text();
  const std::string p = r == "finite" ? r : (r[0] == '>' || r[0] == '<' ? "" : "in ") + r + unitSuffix(s);
  return s.range.has_off ? setting::numberText(s.range.off) + " or " + p : p;
}

[[noreturn]] void outOfRange(const SettingInfo& s, const std::string& got) {
  throw Error(s.key + " must be " + mustBe(s) + ", got " + got);
}

double parseReal(const SettingInfo& s, const std::string& t) {
  double v = 0;
  if (!parseDouble(t, v)) throw Error("bad value for '" + s.key + "': " + describeBadNumber(t));
  if (!s.range.contains(v)) outOfRange(s, t);
  return v;
}

[[noreturn]] void notAnInteger(const SettingInfo& s, const std::string& got) {
  const std::string m = mustBe(s);
  throw Error(s.key + " must be an integer" + (m == "finite" ? "" : " " + m) + ", got " + describeBadNumber(got));
}

int64_t parseInteger(const SettingInfo& s, const std::string& t) {
  int64_t v = 0;
  if (!parseInt64(t, v) || !s.range.contains(double(v))) notAnInteger(s, t);
  return v;
}

std::string choiceList(const std::vector<std::string>& c) {
  if (c.size() == 2) return c[0] + " or " + c[1];
  return "one of " + joined(c, ", ");
}

SettingValue parseItems(const SettingInfo& s, const std::vector<std::string>& t, bool flag_form) {
  const auto needs = [&](size_t n) {
    if (t.size() != n)
      throw Error("'" + s.key + "' needs " + std::to_string(n) + (n == 1 ? " value" : " values") + ", got " +
                  std::to_string(t.size()));
  };
  switch (s.type) {
    case SettingType::kBool: {
      needs(1);
      const std::string& w = t[0];
      if (w == "1" || (flag_form && (w == "true" || w == "on"))) return true;
      if (w == "0" || (flag_form && (w == "false" || w == "off"))) return false;
      throw Error(s.key + (flag_form ? " must be on or off (1 or 0), got " : " must be 0 or 1, got ") + describeBadNumber(w));
    }
    case SettingType::kInt:
      needs(1);
      return parseInteger(s, t[0]);
    case SettingType::kReal:
      needs(1);
      return parseReal(s, t[0]);
    case SettingType::kChoice:
      needs(1);
      for (const auto& c : s.choices)
        if (t[0] == c) return t[0];
      throw Error(s.key + " must be " + choiceList(s.choices) + ", got " + describeBadNumber(t[0]));
    case SettingType::kReals: {
      if (s.count > 0) needs(s.count);
      if (t.empty()) throw Error("'" + s.key + "' needs at least one value");
      std::vector<double> v;
      for (const auto& w : t) v.push_back(parseReal(s, w));
      return v;
    }
    case SettingType::kNames: {
      if (t.empty()) throw Error("'" + s.key + "' needs at least one name");
      for (size_t k = 0; k < t.size(); ++k) {
        if (t[k].empty()) throw Error("'" + s.key + "' has an empty item");
        for (size_t j = 0; j < k; ++j)
          if (t[j] == t[k]) throw Error(s.key + ": '" + cleanText(t[k].substr(0, 40)) + "' listed twice");
        if (!s.choices.empty()) {
          bool ok = false;
          for (const auto& c : s.choices) ok |= c == t[k];
          if (!ok) throw Error(s.key + ": unknown name " + describeBadNumber(t[k]) + " (" + joined(s.choices, ", ") + ")");
        }
      }
      return t;
    }
  }
  throw Error("setting '" + s.key + "': unknown type");
}

}  // namespace

bool SettingRange::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (has_off && v == off) return true;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string SettingRange::text() const {
  std::string r;
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    r = std::string(lo_open ? "(" : "[") + setting::numberText(lo) + ", " + setting::numberText(hi) + (hi_open ? ")" : "]");
  else if (has_lo)
    r = std::string(lo_open ? "> " : ">= ") + setting::numberText(lo);
  else if (has_hi)
    r = std::string(hi_open ? "< " : "<= ") + setting::numberText(hi);
  else
    r = "finite";
  return has_off ? setting::numberText(off) + " or " + r : r;
}

std::string SettingInfo::flag() const {
  std::string f = key;
  for (auto& c : f)
    if (c == '_') c = '-';
  return f;
}

std::string SettingInfo::metavar() const {
  switch (type) {
    case SettingType::kBool: return "on|off";
    case SettingType::kInt: return "N";
    case SettingType::kReal: return "V";
    case SettingType::kChoice: return joined(choices, "|");
    case SettingType::kReals:
      if (count == 3) return "X,Y,Z";
      return "V,...";
    case SettingType::kNames: return "LIST";
  }
  return "V";
}

std::string SettingInfo::describe() const {
  std::string extra;
  if (type == SettingType::kInt || type == SettingType::kReal || type == SettingType::kReals) {
    const std::string r = range.text();
    extra = unit;
    if (r != "finite") extra += (extra.empty() ? "" : ", ") + r;
  } else if (type == SettingType::kNames && !choices.empty()) {
    extra = "of " + joined(choices, ",");
  }
  return extra.empty() ? help : help + " (" + extra + ")";
}

SettingValue parseSettingTokens(const SettingInfo& s, const std::vector<std::string>& tokens) {
  return parseItems(s, tokens, false);
}

SettingValue parseSettingFlag(const SettingInfo& setting, const std::string& text) {
  // Messages name the flag, as the user typed it: "--up must be one of ...".
  SettingInfo s = setting;
  s.key = "--" + setting.flag();
  std::vector<std::string> items;
  if (s.type == SettingType::kReals || s.type == SettingType::kNames) {
    items = splitCommas(text);
    for (const auto& w : items)
      if (w.empty()) throw Error("'" + s.key + "' has an empty item: '" + cleanText(text.substr(0, 80)) + "'");
  } else {
    items.push_back(text);
  }
  return parseItems(s, items, true);
}

std::string formatSetting(const SettingInfo&, const SettingValue& v, int precision, char sep) {
  std::ostringstream o;
  o.precision(precision);
  const std::string sp(1, sep);
  if (const auto* b = std::get_if<bool>(&v)) o << (*b ? 1 : 0);
  else if (const auto* i = std::get_if<int64_t>(&v)) o << *i;
  else if (const auto* d = std::get_if<double>(&v)) o << *d;
  else if (const auto* c = std::get_if<std::string>(&v)) o << *c;
  else if (const auto* r = std::get_if<std::vector<double>>(&v)) {
    for (size_t k = 0; k < r->size(); ++k) o << (k ? sp : "") << (*r)[k];
  } else if (const auto* n = std::get_if<std::vector<std::string>>(&v)) {
    o << joined(*n, sp.c_str());
  }
  return o.str();
}

void checkSetting(const SettingInfo& s, const SettingValue& v) {
  switch (s.type) {
    case SettingType::kBool: return;
    case SettingType::kInt: {
      const int64_t i = std::get<int64_t>(v);
      if (!s.range.contains(double(i))) notAnInteger(s, std::to_string(i));
      return;
    }
    case SettingType::kReal: {
      const double d = std::get<double>(v);
      if (!s.range.contains(d)) outOfRange(s, setting::numberText(d));
      return;
    }
    case SettingType::kChoice: parseItems(s, {std::get<std::string>(v)}, false); return;
    case SettingType::kReals: {
      const auto& r = std::get<std::vector<double>>(v);
      if (s.count > 0 && r.size() != s.count)
        throw Error("'" + s.key + "' needs " + std::to_string(s.count) + " values, got " + std::to_string(r.size()));
      if (s.count == 0 && r.empty()) throw Error("'" + s.key + "' needs at least one value");
      for (double d : r)
        if (!s.range.contains(d)) outOfRange(s, setting::numberText(d));
      return;
    }
    case SettingType::kNames: parseItems(s, std::get<std::vector<std::string>>(v), false); return;
  }
}

}  // namespace terramap
