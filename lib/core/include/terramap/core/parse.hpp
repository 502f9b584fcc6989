#pragma once
// Strict number parsing: the one parser behind every text format terramap reads (ASCII PCD and
// PLY bodies, model files, calibrations, trajectories) and every numeric command-line flag.
//
// Accepted: plain decimal numbers only, the whole token, nothing around it:
//   integers   [+-]?[0-9]+                                   (range-checked, no wrap-around)
//   reals      [+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?
// Refused: hex (0x10, 0x1p3), inf / infinity, leading or trailing blanks, empty tokens,
// a value that overflows the target type (1e400), and a nonzero literal that underflows to zero
// or to a denormal (1e-400). `nan` is accepted only where a caller asks for it (point-cloud
// fields, where NaN marks a missing return).
#include <algorithm>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "terramap/core/clean_text.hpp"

namespace terramap {

namespace parse_detail {
inline bool isDigit(char c) { return c >= '0' && c <= '9'; }
inline bool ieq(std::string_view a, const char* b) {
  size_t i = 0;
  for (; b[i]; ++i) {
    if (i >= a.size()) return false;
    char c = a[i];
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
    if (c != b[i]) return false;
  }
  return i == a.size();
}
/// True when `s` matches the decimal real grammar above; `nonzero` tells whether any mantissa
/// digit is not '0'.
inline bool decimalGrammar(std::string_view s, bool& nonzero) {
  size_t i = 0;
  nonzero = false;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  size_t mant = 0;
  while (i < s.size() && isDigit(s[i])) nonzero |= s[i++] != '0', ++mant;
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && isDigit(s[i])) nonzero |= s[i++] != '0', ++mant;
  }
  if (mant == 0) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    size_t ed = 0;
    while (i < s.size() && isDigit(s[i])) ++i, ++ed;
    if (ed == 0) return false;
  }
  return i == s.size();
}
}  // namespace parse_detail

/// Parses a decimal real (see the file comment). `allow_nan`: also "nan" / "-nan" (any case).
/// Returns false, leaving `out` unchanged, on anything else.
inline bool parseDouble(std::string_view s, double& out, bool allow_nan = false) {
  if (allow_nan) {
    std::string_view t = s;
    if (!t.empty() && (t[0] == '-' || t[0] == '+')) t.remove_prefix(1);
    if (parse_detail::ieq(t, "nan")) {
      out = std::numeric_limits<double>::quiet_NaN();
      return true;
    }
  }
  bool nonzero = false;
  if (s.empty() || s.size() > 4096 || !parse_detail::decimalGrammar(s, nonzero)) return false;
  const std::string buf(s);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(buf.c_str(), &end);
  if (end != buf.c_str() + buf.size() || !std::isfinite(v)) return false;
  if (nonzero && (v == 0.0 || std::fabs(v) < DBL_MIN)) return false;  // underflow
  out = v;
  return true;
}

/// As parseDouble, and the value must fit a float32 (|v| <= FLT_MAX, no float underflow).
inline bool parseFloat(std::string_view s, float& out, bool allow_nan = false) {
  double d;
  if (!parseDouble(s, d, allow_nan)) return false;
  if (std::isnan(d)) {
    out = std::numeric_limits<float>::quiet_NaN();
    return true;
  }
  if (std::fabs(d) > double(FLT_MAX)) return false;
  if (d != 0.0 && std::fabs(d) < double(FLT_MIN)) return false;
  out = static_cast<float>(d);
  return true;
}

/// Parses a decimal integer [+-]?[0-9]+ into [lo, hi]. Returns false on anything else.
inline bool parseInt64(std::string_view s, int64_t& out,
                       int64_t lo = std::numeric_limits<int64_t>::min(),
                       int64_t hi = std::numeric_limits<int64_t>::max()) {
  size_t i = 0;
  bool neg = false;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) neg = s[i++] == '-';
  if (i >= s.size() || s.size() - i > 19 + 1) return false;
  uint64_t mag = 0;
  for (; i < s.size(); ++i) {
    if (!parse_detail::isDigit(s[i])) return false;
    const uint64_t d = uint64_t(s[i] - '0');
    if (mag > (std::numeric_limits<uint64_t>::max() - d) / 10) return false;
    mag = mag * 10 + d;
  }
  // |int64 min| = 2^63
  if (!neg && mag > uint64_t(std::numeric_limits<int64_t>::max())) return false;
  if (neg && mag > uint64_t(std::numeric_limits<int64_t>::max()) + 1) return false;
  const int64_t v = neg ? (mag == uint64_t(std::numeric_limits<int64_t>::max()) + 1
                               ? std::numeric_limits<int64_t>::min()
                               : -int64_t(mag))
                        : int64_t(mag);
  if (v < lo || v > hi) return false;
  out = v;
  return true;
}

/// Parses a non-negative decimal integer [+]?[0-9]+ (no minus sign) up to `hi`.
inline bool parseUint64(std::string_view s, uint64_t& out,
                        uint64_t hi = std::numeric_limits<uint64_t>::max()) {
  size_t i = 0;
  if (i < s.size() && s[i] == '+') ++i;
  if (i >= s.size() || s.size() - i > 20) return false;
  uint64_t v = 0;
  for (; i < s.size(); ++i) {
    if (!parse_detail::isDigit(s[i])) return false;
    const uint64_t d = uint64_t(s[i] - '0');
    if (v > (std::numeric_limits<uint64_t>::max() - d) / 10) return false;
    v = v * 10 + d;
  }
  if (v > hi) return false;
  out = v;
  return true;
}

/// A token quoted for an error message: cut at 40 characters, control bytes as \xNN (one line).
inline std::string describeBadNumber(std::string_view token) {
  return "'" + cleanText(token.substr(0, 40)) + (token.size() > 40 ? "..." : "") + "'";
}

/// "a/b/c" split at `sep` -> items, empty items kept ("a//" -> a, "", ""): empty items are the
/// caller's error.
inline std::vector<std::string> splitOn(const std::string& s, char sep) {
  std::vector<std::string> items;
  size_t start = 0;
  while (true) {
    const size_t c = s.find(sep, start);
    items.push_back(s.substr(start, c == std::string::npos ? std::string::npos : c - start));
    if (c == std::string::npos) break;
    start = c + 1;
  }
  return items;
}

/// "a,b,c" -> items, empty items kept ("a,," -> a, "", "").
inline std::vector<std::string> splitCommas(const std::string& s) { return splitOn(s, ','); }

/// The blank-separated tokens of a text line (blanks: space, tab, CR), in order, as views into
/// `line` (which must outlive them).
inline std::vector<std::string_view> splitBlankViews(std::string_view line) {
  std::vector<std::string_view> t;
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && blank(line[i])) ++i;
    const size_t b = i;
    while (i < line.size() && !blank(line[i])) ++i;
    if (i > b) t.push_back(line.substr(b, i - b));
  }
  return t;
}

/// splitBlankViews as strings.
inline std::vector<std::string> splitBlanks(std::string_view line) {
  std::vector<std::string> t;
  for (std::string_view v : splitBlankViews(line)) t.emplace_back(v);
  return t;
}

}  // namespace terramap
