#pragma once
// The one strict reader of terramap's key-value text formats: the model files (ground, visual,
// terrain, object) and the SVM block inside them.
//
// A text is "MAGIC VERSION" on its first line (when the format has one), then lines of
// "key value value ...": tokens separated by blanks (space, tab, CR: splitBlankViews), blank lines and lines whose
// first token starts with '#' skipped. Each key appears at most once unless declared repeatable.
// The text must end with a newline: a file cut inside its last number ("-0.77" of "-0.77115678")
// would otherwise be read with a changed value. A format may embed a block of raw lines after a
// key (support vectors, one SVM per class pair); the reader hands those lines out one by one.
//
// Every message starts with what the text is ("ground model: ..."); quoted file text is cut to
// 40 bytes. The callers pass the whole message through cleanText (control bytes as \xNN).
#include <cstdint>
#include <initializer_list>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace terramap {

class KeyValueReader {
 public:
  /// `text` must outlive the reader; `what` names it in messages ("ground model", "SVM").
  /// Throws Error("<what>: the text does not end with a newline (truncated?)") unless `text` is
  /// empty (an empty text has no keys: the caller's completeness check names what is missing).
  KeyValueReader(std::string_view text, std::string what);
  KeyValueReader(std::string&& text, std::string what) = delete;  ///< the text would die first

  /// Reads the first line as "MAGIC VERSION". Throws Error("not a terramap <what> (first word
  /// should be 'MAGIC')"), "<what>: missing format version", "<what> format version N, this
  /// build reads V", or "<what>: unexpected text after the format version".
  void readVersion(std::string_view magic, int version);

  /// Keys that may appear more than once (blocks such as "pair A B LINES").
  void allowRepeated(std::initializer_list<const char*> keys);

  /// Moves to the next key line; false at the end of the text. Throws Error("<what>: duplicate
  /// key 'K'") for a key seen before that is not repeatable.
  bool next();

  const std::string& key() const { return key_; }
  /// The number of values after the key.
  size_t size() const { return tokens_.size() - 1; }
  /// Value k (0-based, k < size()).
  std::string_view value(size_t k) const { return tokens_[k + 1]; }
  std::vector<std::string> values() const;
  /// The line's text after the key, without surrounding blanks (names with spaces).
  std::string_view rest() const;

  /// Throws Error("<what>: 'K' needs N value(s), got M") unless size() == n.
  void expect(size_t n) const;
  /// Value k as a strict real (parse.hpp). Throws Error("<what>: bad value for 'K': '<token>'
  /// (<why>)").
  double real(size_t k) const;
  /// Value k as a strict integer in [lo, hi]; the message adds "(lo to hi)".
  int64_t integer(size_t k, int64_t lo, int64_t hi) const;
  /// expect(1) and real(0) / integer(0, lo, hi).
  double oneReal() const;
  int64_t oneInteger(int64_t lo, int64_t hi) const;

  /// The next raw line of an embedded block, without its newline; false at the end of the text.
  bool rawLine(std::string_view& line);
  /// The next `lines` raw lines as one span, newlines included; `got` is how many there were
  /// (fewer than `lines` at the end of the text).
  std::string_view rawBlock(size_t lines, size_t& got);
  /// The bytes after the current line (the size-bomb check of a block's declared row count).
  size_t bytesLeft() const { return text_.size() - pos_; }
  /// Everything after the current line, and the reader moves to the end (a trailing block).
  std::string_view takeRest();

  /// True when `key` has been read.
  bool seen(const std::string& key) const { return seen_.count(key) > 0; }
  /// Throws Error("<what>: incomplete (no 'K')") for the first of `keys` not read.
  void requireKeys(std::initializer_list<const char*> keys) const;

  /// Throws Error("<what>: <message>").
  [[noreturn]] void fail(const std::string& message) const;
  /// Throws Error("<what>: unknown key 'K'").
  [[noreturn]] void unknownKey() const;
  const std::string& what() const { return what_; }

 private:
  std::string_view text_;
  std::string what_;
  size_t pos_ = 0;
  std::string_view line_;
  std::string key_;
  std::vector<std::string_view> tokens_;
  std::set<std::string> seen_, repeatable_;
};

}  // namespace terramap
