#include "terramap/core/key_value.hpp"

#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"

namespace terramap {

namespace {

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string cut(std::string_view s) { return std::string(s.substr(0, 40)); }

}  // namespace

KeyValueReader::KeyValueReader(std::string_view text, std::string what) : text_(text), what_(std::move(what)) {
  if (!text_.empty() && text_.back() != '\n') fail("the text does not end with a newline (truncated?)");
}

void KeyValueReader::readVersion(std::string_view magic, int version) {
  std::string_view line;
  const std::vector<std::string_view> t = rawLine(line) ? splitBlankViews(line) : std::vector<std::string_view>{};
  if (t.empty() || t[0] != magic)
    throw Error("not a terramap " + what_ + " (first word should be '" + std::string(magic) + "')");
  int64_t v = 0;
  if (t.size() < 2) fail("missing format version");
  if (!parseInt64(t[1], v, 0, 1000000)) fail("bad format version " + describeBadNumber(t[1]));
  if (v != version)
    throw Error(what_ + " format version " + std::to_string(v) + ", this build reads " + std::to_string(version));
  if (t.size() > 2) fail("unexpected text after the format version: '" + cut(t[2]) + "'");
}

void KeyValueReader::allowRepeated(std::initializer_list<const char*> keys) {
  for (const char* k : keys) repeatable_.insert(k);
}

bool KeyValueReader::next() {
  std::string_view line;
  while (rawLine(line)) {
    std::vector<std::string_view> t = splitBlankViews(line);
    if (t.empty() || t[0][0] == '#') continue;
    line_ = line;
    tokens_ = std::move(t);
    key_.assign(tokens_[0]);
    if (!seen_.insert(key_).second && !repeatable_.count(key_)) fail("duplicate key '" + cut(key_) + "'");
    return true;
  }
  return false;
}

std::vector<std::string> KeyValueReader::values() const {
  return std::vector<std::string>(tokens_.begin() + 1, tokens_.end());
}

std::string_view KeyValueReader::rest() const {
  std::string_view r = line_.substr(size_t(tokens_[0].data() + tokens_[0].size() - line_.data()));
  while (!r.empty() && isBlank(r.front())) r.remove_prefix(1);
  while (!r.empty() && isBlank(r.back())) r.remove_suffix(1);
  return r;
}

void KeyValueReader::expect(size_t n) const {
  if (size() != n)
    fail("'" + key_ + "' needs " + std::to_string(n) + (n == 1 ? " value" : " values") + ", got " +
         std::to_string(size()));
}

double KeyValueReader::real(size_t k) const {
  double v = 0;
  if (!parseDouble(value(k), v)) fail("bad value for '" + key_ + "': " + describeBadNumber(value(k)));
  return v;
}

int64_t KeyValueReader::integer(size_t k, int64_t lo, int64_t hi) const {
  int64_t v = 0;
  if (!parseInt64(value(k), v, lo, hi))
    fail("bad value for '" + key_ + "': " + describeBadNumber(value(k)) + " (" + std::to_string(lo) + " to " +
         std::to_string(hi) + ")");
  return v;
}

double KeyValueReader::oneReal() const {
  expect(1);
  return real(0);
}

int64_t KeyValueReader::oneInteger(int64_t lo, int64_t hi) const {
  expect(1);
  return integer(0, lo, hi);
}

bool KeyValueReader::rawLine(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  const size_t end = text_.find('\n', pos_);  // != npos: the text ends with '\n'
  line = text_.substr(pos_, end - pos_);
  pos_ = end + 1;
  return true;
}

std::string_view KeyValueReader::rawBlock(size_t lines, size_t& got) {
  const size_t begin = pos_;
  std::string_view line;
  for (got = 0; got < lines && rawLine(line); ++got) {
  }
  return text_.substr(begin, pos_ - begin);
}

std::string_view KeyValueReader::takeRest() {
  const std::string_view r = text_.substr(pos_);
  pos_ = text_.size();
  return r;
}

void KeyValueReader::requireKeys(std::initializer_list<const char*> keys) const {
  for (const char* k : keys)
    if (!seen_.count(k)) fail(std::string("incomplete (no '") + k + "')");
}

void KeyValueReader::fail(const std::string& message) const { throw Error(what_ + ": " + message); }

void KeyValueReader::unknownKey() const { fail("unknown key '" + cut(key_) + "'"); }

}  // namespace terramap
