#pragma once
// Text taken from an input file and quoted in an error message: the project promises one-line
// error messages, so a key or token holding control bytes must not break the line.
#include <cstdio>
#include <string>
#include <string_view>

namespace terramap {

/// `s` with every control character (bytes below 0x20, tab included, and 0x7f) written as
/// \xNN: one clean line whatever a hostile file holds. Other bytes (UTF-8 included) are kept.
inline std::string cleanText(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

}  // namespace terramap
