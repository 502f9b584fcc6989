// The strict JSON parser of the report (RFC 8259), the CSV parser and the text helpers.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unordered_set>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/report/report.hpp"

namespace terramap::report {

namespace {

constexpr int kMaxDepth = 256;

/// Length of the well-formed UTF-8 sequence at s[i] (1..4), or 0 when it is not one (overlong
/// forms, surrogates and code points above U+10FFFF are not well-formed).
size_t utf8Length(std::string_view s, size_t i) {
  const auto b = [&](size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  if (c < 0x80) return 1;
  size_t n;
  unsigned char lo = 0x80, hi = 0xBF;
  if (c >= 0xC2 && c <= 0xDF) n = 2;
  else if (c == 0xE0) n = 3, lo = 0xA0;
  else if (c >= 0xE1 && c <= 0xEC) n = 3;
  else if (c == 0xED) n = 3, hi = 0x9F;
  else if (c >= 0xEE && c <= 0xEF) n = 3;
  else if (c == 0xF0) n = 4, lo = 0x90;
  else if (c >= 0xF1 && c <= 0xF3) n = 4;
  else if (c == 0xF4) n = 4, hi = 0x8F;
  else return 0;
  if (i + n > s.size()) return 0;
  if (b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (size_t k = 2; k < n; ++k)
    if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
  return n;
}

void appendUtf8(std::string& out, uint32_t cp) {
  if (cp < 0x80) {
    out += char(cp);
  } else if (cp < 0x800) {
    out += char(0xC0 | (cp >> 6));
    out += char(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += char(0xE0 | (cp >> 12));
    out += char(0x80 | ((cp >> 6) & 0x3F));
    out += char(0x80 | (cp & 0x3F));
  } else {
    out += char(0xF0 | (cp >> 18));
    out += char(0x80 | ((cp >> 12) & 0x3F));
    out += char(0x80 | ((cp >> 6) & 0x3F));
    out += char(0x80 | (cp & 0x3F));
  }
}

/// A key quoted for an error message: its first 60 bytes, control characters as \xNN (a key may
/// hold any character through escapes; the message stays one line).
std::string describeKey(const std::string& key) {
  return "\"" + cleanText(std::string_view(key).substr(0, 60)) + (key.size() > 60 ? "...\"" : "\"");
}

std::string describeChar(char c) {
  const auto u = static_cast<unsigned char>(c);
  char b[32];
  if (u >= 0x21 && u < 0x7F) std::snprintf(b, sizeof b, "'%c'", c);
  else std::snprintf(b, sizeof b, "byte 0x%02X", u);
  return b;
}

class JsonParser {
 public:
  JsonParser(std::string_view text, const std::string& path) : s_(text), path_(path) {}

  JsonValue parseDocument() {
    if (s_.size() >= 3 && s_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // a UTF-8 byte order mark
    skipWs();
    if (pos_ >= s_.size()) fail("empty file (no JSON value)");
    JsonValue v = value(0);
    skipWs();
    if (pos_ < s_.size()) fail("unexpected " + describeChar(s_[pos_]) + " after the JSON value");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const { failAt(pos_, problem); }
  [[noreturn]] void failAt(size_t at, const std::string& problem) const {
    size_t line = 1, col = 1;
    for (size_t i = 0; i < at && i < s_.size(); ++i) {
      if (s_[i] == '\n') ++line, col = 1;
      else if ((static_cast<unsigned char>(s_[i]) & 0xC0) != 0x80) ++col;  // count characters
    }
    throw FileError(path_, "line " + std::to_string(line) + ", column " + std::to_string(col) + ": " + problem);
  }

  void skipWs() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r')) ++pos_;
  }

  JsonValue value(int depth) {
    if (depth > kMaxDepth) fail("nesting deeper than " + std::to_string(kMaxDepth) + " levels");
    if (pos_ >= s_.size()) fail("unexpected end of file (a value was expected)");
    const char c = s_[pos_];
    JsonValue v;
    switch (c) {
      case '{': return object(depth);
      case '[': return array(depth);
      case '"':
        v.type = JsonValue::Type::String;
        v.text = string();
        return v;
      case 't': literal("true"); v.type = JsonValue::Type::Bool; v.boolean = true; return v;
      case 'f': literal("false"); v.type = JsonValue::Type::Bool; v.boolean = false; return v;
      case 'n': literal("null"); return v;
      default:
        if (c == '-' || (c >= '0' && c <= '9')) return number();
        if (c == '}' || c == ']') fail("unexpected " + describeChar(c) + " (a value was expected)");
        if (c == '\'') fail("strings must use double quotes");
        fail("unexpected " + describeChar(c) + " (a value was expected)");
    }
  }

  void literal(const char* word) {
    const std::string_view w(word);
    if (s_.substr(pos_, w.size()) != w) fail("unknown word (expected " + std::string(word) + ")");
    pos_ += w.size();
    if (pos_ < s_.size() && std::isalnum(static_cast<unsigned char>(s_[pos_])))
      fail("unknown word after '" + std::string(word) + "'");
  }

  JsonValue number() {
    const size_t start = pos_;
    auto digit = [&](size_t i) { return i < s_.size() && s_[i] >= '0' && s_[i] <= '9'; };
    size_t i = pos_;
    if (s_[i] == '-') ++i;
    if (!digit(i)) failAt(i, "a digit was expected in the number");
    if (s_[i] == '0') {
      ++i;
      if (digit(i)) failAt(start, "leading zeros are not allowed in numbers");
    } else {
      while (digit(i)) ++i;
    }
    if (i < s_.size() && s_[i] == '.') {
      ++i;
      if (!digit(i)) failAt(i, "a digit was expected after the decimal point");
      while (digit(i)) ++i;
    }
    if (i < s_.size() && (s_[i] == 'e' || s_[i] == 'E')) {
      ++i;
      if (i < s_.size() && (s_[i] == '+' || s_[i] == '-')) ++i;
      if (!digit(i)) failAt(i, "a digit was expected in the exponent");
      while (digit(i)) ++i;
    }
    if (i < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i])) || s_[i] == '.'))
      failAt(i, "unexpected " + describeChar(s_[i]) + " in a number");
    JsonValue v;
    v.type = JsonValue::Type::Number;
    v.text = std::string(s_.substr(start, i - start));
    if (!parseDouble(v.text, v.number))
      failAt(start, "number " + describeBadNumber(v.text) + " is out of range (overflow or underflow)");
    pos_ = i;
    return v;
  }

  uint32_t hex4() {
    if (pos_ + 4 > s_.size()) fail("unexpected end of file in a \\u escape");
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) {
      const char c = s_[pos_ + k];
      v <<= 4;
      if (c >= '0' && c <= '9') v |= uint32_t(c - '0');
      else if (c >= 'a' && c <= 'f') v |= uint32_t(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F') v |= uint32_t(c - 'A' + 10);
      else failAt(pos_ + k, "\\u needs four hex digits");
    }
    pos_ += 4;
    return v;
  }

  std::string string() {
    ++pos_;  // opening quote
    const size_t start = pos_ - 1;
    std::string out;
    for (;;) {
      if (pos_ >= s_.size()) failAt(start, "unterminated string");
      const char c = s_[pos_];
      const auto u = static_cast<unsigned char>(c);
      if (c == '"') {
        ++pos_;
        return out;
      }
      if (u < 0x20) fail("raw control character " + describeChar(c) + " in a string (escape it)");
      if (c == '\\') {
        ++pos_;
        if (pos_ >= s_.size()) failAt(start, "unterminated string");
        const char e = s_[pos_++];
        switch (e) {
          case '"': out += '"'; break;
          case '\\': out += '\\'; break;
          case '/': out += '/'; break;
          case 'b': out += '\b'; break;
          case 'f': out += '\f'; break;
          case 'n': out += '\n'; break;
          case 'r': out += '\r'; break;
          case 't': out += '\t'; break;
          case 'u': {
            const size_t at = pos_ - 2;
            uint32_t cp = hex4();
            if (cp >= 0xDC00 && cp <= 0xDFFF) failAt(at, "unpaired low surrogate \\u escape");
            if (cp >= 0xD800 && cp <= 0xDBFF) {
              if (pos_ + 2 > s_.size() || s_[pos_] != '\\' || s_[pos_ + 1] != 'u')
                failAt(at, "high surrogate \\u escape without its low surrogate");
              pos_ += 2;
              const uint32_t lo = hex4();
              if (lo < 0xDC00 || lo > 0xDFFF) failAt(at, "high surrogate \\u escape without its low surrogate");
              cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
            }
            appendUtf8(out, cp);
            break;
          }
          default: {
            const auto ue = static_cast<unsigned char>(e);
            failAt(pos_ - 2, ue >= 0x21 && ue < 0x7F ? "unknown escape \\" + std::string(1, e)
                                                     : "unknown escape: '\\' followed by " + describeChar(e));
          }
        }
        continue;
      }
      if (u < 0x80) {
        out += c;
        ++pos_;
        continue;
      }
      const size_t n = utf8Length(s_, pos_);
      if (n == 0) fail("invalid UTF-8 in a string");
      out.append(s_.substr(pos_, n));
      pos_ += n;
    }
  }

  JsonValue array(int depth) {
    ++pos_;
    JsonValue v;
    v.type = JsonValue::Type::Array;
    skipWs();
    if (pos_ < s_.size() && s_[pos_] == ']') {
      ++pos_;
      return v;
    }
    for (;;) {
      skipWs();
      if (pos_ < s_.size() && s_[pos_] == ']') fail("trailing comma in an array");
      v.items.push_back(value(depth + 1));
      skipWs();
      if (pos_ >= s_.size()) fail("unexpected end of file in an array (missing ']')");
      if (s_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (s_[pos_] == ']') {
        ++pos_;
        return v;
      }
      fail("expected ',' or ']' in an array, got " + describeChar(s_[pos_]));
    }
  }

  JsonValue object(int depth) {
    ++pos_;
    JsonValue v;
    v.type = JsonValue::Type::Object;
    std::unordered_set<std::string> keys;
    skipWs();
    if (pos_ < s_.size() && s_[pos_] == '}') {
      ++pos_;
      return v;
    }
    for (;;) {
      skipWs();
      if (pos_ >= s_.size()) fail("unexpected end of file in an object (missing '}')");
      if (s_[pos_] == '}') fail("trailing comma in an object");
      if (s_[pos_] != '"') fail("expected a double-quoted key, got " + describeChar(s_[pos_]));
      const size_t key_at = pos_;
      std::string key = string();
      if (!keys.insert(key).second) failAt(key_at, "duplicate key " + describeKey(key));
      skipWs();
      if (pos_ >= s_.size() || s_[pos_] != ':')
        fail("expected ':' after the key " + describeKey(key));
      ++pos_;
      skipWs();
      JsonValue member = value(depth + 1);
      v.members.emplace_back(std::move(key), std::move(member));
      skipWs();
      if (pos_ >= s_.size()) fail("unexpected end of file in an object (missing '}')");
      if (s_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (s_[pos_] == '}') {
        ++pos_;
        return v;
      }
      fail("expected ',' or '}' in an object, got " + describeChar(s_[pos_]));
    }
  }

  std::string_view s_;
  const std::string& path_;
  size_t pos_ = 0;
};

void compact(const JsonValue& v, std::string& out, size_t max_chars) {
  if (out.size() > max_chars) return;
  switch (v.type) {
    case JsonValue::Type::Null: out += "null"; break;
    case JsonValue::Type::Bool: out += v.boolean ? "true" : "false"; break;
    case JsonValue::Type::Number: out += v.text; break;
    case JsonValue::Type::String: out += '"' + v.text + '"'; break;
    case JsonValue::Type::Array:
      out += '[';
      for (size_t i = 0; i < v.items.size() && out.size() <= max_chars; ++i) {
        if (i) out += ", ";
        compact(v.items[i], out, max_chars);
      }
      out += ']';
      break;
    case JsonValue::Type::Object:
      out += '{';
      for (size_t i = 0; i < v.members.size() && out.size() <= max_chars; ++i) {
        if (i) out += ", ";
        out += '"' + v.members[i].first + "\": ";
        compact(v.members[i].second, out, max_chars);
      }
      out += '}';
      break;
  }
}

}  // namespace

const JsonValue* JsonValue::find(std::string_view key) const {
  if (type != Type::Object) return nullptr;
  for (const auto& m : members)
    if (m.first == key) return &m.second;
  return nullptr;
}

JsonValue parseJson(std::string_view text, const std::string& path) {
  return JsonParser(text, path).parseDocument();
}

std::string compactJson(const JsonValue& v, size_t max_chars) {
  std::string out;
  compact(v, out, max_chars);
  if (out.size() > max_chars) {
    out.resize(max_chars);
    while (!out.empty() && (static_cast<unsigned char>(out.back()) & 0xC0) == 0x80) out.pop_back();
    if (!out.empty() && static_cast<unsigned char>(out.back()) >= 0xC0) out.pop_back();
    out += "...";
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

int CsvTable::column(std::string_view name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return int(i);
  return -1;
}

CsvTable parseCsv(std::string_view text, const std::string& path) {
  CsvTable t;
  size_t i = 0, line = 1;
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") i = 3;
  bool have_header = false;
  while (i < text.size()) {
    // One record.
    const size_t record_line = line;
    std::vector<std::string> fields;
    std::string field;
    bool blank = true;
    for (;;) {
      if (i < text.size() && text[i] == '"') {
        blank = false;
        if (!field.empty())
          throw FileError(path, "line " + std::to_string(line) + ": '\"' inside an unquoted field");
        const size_t open_line = line;
        ++i;
        for (;;) {
          if (i >= text.size())
            throw FileError(path, "line " + std::to_string(open_line) + ": unterminated quoted field");
          if (text[i] == '"') {
            if (i + 1 < text.size() && text[i + 1] == '"') {
              field += '"';
              i += 2;
              continue;
            }
            ++i;
            break;
          }
          if (text[i] == '\n') ++line;
          field += text[i++];
        }
        if (i < text.size() && text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
        if (i < text.size() && text[i] != ',' && text[i] != '\n')
          throw FileError(path, "line " + std::to_string(line) + ": unexpected " + describeChar(text[i]) +
                                    " after a closing quote");
      } else {
        while (i < text.size() && text[i] != ',' && text[i] != '\n') {
          if (text[i] == '"')
            throw FileError(path, "line " + std::to_string(line) + ": '\"' inside an unquoted field");
          if (text[i] == '\r' && (i + 1 == text.size() || text[i + 1] == '\n')) {
            ++i;
            continue;
          }
          field += text[i++];
          blank = false;
        }
      }
      fields.push_back(std::move(field));
      field.clear();
      if (i < text.size() && text[i] == ',') {
        blank = false;
        ++i;
        continue;
      }
      if (i < text.size()) ++i, ++line;  // '\n'
      break;
    }
    if (blank) continue;
    if (!have_header) {
      t.header = std::move(fields);
      have_header = true;
      continue;
    }
    if (fields.size() != t.header.size())
      throw FileError(path, "line " + std::to_string(record_line) + ": " + std::to_string(fields.size()) +
                                " field(s), the header has " + std::to_string(t.header.size()));
    t.rows.push_back(std::move(fields));
    t.lines.push_back(record_line);
  }
  if (!have_header) throw FileError(path, "empty CSV file (no header line)");
  return t;
}

bool parseCell(std::string_view cell, double& out) {
  if (cell.empty()) return false;
  std::string_view t = cell;
  bool neg = false;
  if (t[0] == '+' || t[0] == '-') neg = t[0] == '-', t.remove_prefix(1);
  if (parse_detail::ieq(t, "inf") || parse_detail::ieq(t, "infinity")) {
    out = neg ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
    return true;
  }
  return parseDouble(cell, out, /*allow_nan=*/true);
}

// ---------------------------------------------------------------------------------------------

std::string htmlEscape(std::string_view s) {
  std::string out;
  out.reserve(s.size() + s.size() / 8);
  for (size_t i = 0; i < s.size();) {
    const char c = s[i];
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x80) {
      switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        case '\'': out += "&#39;"; break;
        case '\t': case '\n': out += c; break;
        default:
          if (u < 0x20 || u == 0x7F) out += "\xEF\xBF\xBD";
          else out += c;
      }
      ++i;
      continue;
    }
    const size_t n = utf8Length(s, i);
    if (n == 0) {
      out += "\xEF\xBF\xBD";
      ++i;
      continue;
    }
    // C1 controls (U+0080..U+009F) are not shown either.
    if (n == 2 && u == 0xC2 && static_cast<unsigned char>(s[i + 1]) < 0xA0) out += "\xEF\xBF\xBD";
    else out.append(s.substr(i, n));
    i += n;
  }
  return out;
}

std::string base64(std::string_view bytes) {
  static const char* const kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const uint32_t v = uint32_t(static_cast<unsigned char>(bytes[i])) << 16 |
                       uint32_t(static_cast<unsigned char>(bytes[i + 1])) << 8 |
                       uint32_t(static_cast<unsigned char>(bytes[i + 2]));
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  const size_t rest = bytes.size() - i;
  if (rest > 0) {
    uint32_t v = uint32_t(static_cast<unsigned char>(bytes[i])) << 16;
    if (rest == 2) v |= uint32_t(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string formatNumber(double v, int significant) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  significant = std::clamp(significant, 1, 17);
  char b[64];
  const double a = std::fabs(v);
  if (a == 0.0) return "0";
  if (a < 1e15 && v == std::floor(v)) {
    std::snprintf(b, sizeof b, "%.0f", v);
    return b;
  }
  if (a >= 1e-3 && a < 1e9) {
    const int mag = int(std::floor(std::log10(a)));
    const int dec = std::max(0, significant - 1 - mag);
    std::snprintf(b, sizeof b, "%.*f", dec, v);
    std::string s = b;
    if (s.find('.') != std::string::npos) {
      while (s.back() == '0') s.pop_back();
      if (s.back() == '.') s.pop_back();
    }
    if (s == "-0") s = "0";
    return s;
  }
  std::snprintf(b, sizeof b, "%.*g", significant, v);
  return b;
}

double trapezoidAuc(std::vector<RocPoint> points) {
  points.erase(std::remove_if(points.begin(), points.end(),
                              [](const RocPoint& p) { return !std::isfinite(p.fpr) || !std::isfinite(p.tpr); }),
               points.end());
  if (points.size() < 2) return 0.0;
  std::stable_sort(points.begin(), points.end(), [](const RocPoint& a, const RocPoint& b) {
    return a.fpr < b.fpr || (a.fpr == b.fpr && a.tpr < b.tpr);
  });
  double auc = 0.0;
  for (size_t i = 1; i < points.size(); ++i)
    auc += (points[i].fpr - points[i - 1].fpr) * (points[i].tpr + points[i - 1].tpr) * 0.5;
  return auc;
}

}  // namespace terramap::report
