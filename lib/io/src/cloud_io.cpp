// The strict PCD / PLY reader of terramap (no PCL). Formats:
//  - PCD v0.5 - 0.7: header lines VERSION, FIELDS (or COLUMNS), SIZE, TYPE, COUNT, WIDTH, HEIGHT,
//    VIEWPOINT, POINTS, DATA and '#' comments; TYPE F (4/8 bytes), I and U (1/2/4/8), B (1);
//    DATA ascii (one point a line), binary (point records) or binary_compressed (uint32
//    compressed size, uint32 uncompressed size, an LZF stream that unpacks to one block a field,
//    '_' padding fields left out).
//  - PLY 1.0: ascii, binary_little_endian, binary_big_endian; every element is walked (lists
//    included) and size-checked; the vertex element's properties are the fields; PCL's
//    range_grid element and obj_info num_cols / num_rows are honoured.
// Hostile input: every declared count is checked against the file size before anything is
// allocated (binary: the exact size; ascii: at least 2 bytes a value), with overflow-checked
// arithmetic; every text number goes through terramap/core/parse.hpp; the data must end exactly
// where the header says (ascii: with a newline).
#include "cloud_io.hpp"
#include "ply_header.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "cloud_io.cpp assumes a little-endian host"
#endif

namespace terramap::io::detail {
namespace {

using u64 = uint64_t;
constexpr u64 kU64Max = std::numeric_limits<u64>::max();

// ---- small helpers ----------------------------------------------------------------------------

bool mulOk(u64 a, u64 b, u64& out) { return !__builtin_mul_overflow(a, b, &out); }
bool addOk(u64 a, u64 b, u64& out) { return !__builtin_add_overflow(a, b, &out); }

std::string num(u64 v) { return std::to_string(v); }

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// Splits [b, e) on blanks into `out` (views into the text).
void splitTokens(const char* b, const char* e, std::vector<std::string_view>& out) {
  out.clear();
  while (b < e) {
    while (b < e && isBlank(*b)) ++b;
    if (b >= e) break;
    const char* t = b;
    while (b < e && !isBlank(*b)) ++b;
    out.emplace_back(t, size_t(b - t));
  }
}

/// Number of blank-separated tokens in [b, e).
size_t countTokens(const char* b, const char* e) {
  size_t n = 0;
  while (b < e) {
    while (b < e && isBlank(*b)) ++b;
    if (b >= e) break;
    ++n;
    while (b < e && !isBlank(*b)) ++b;
  }
  return n;
}

/// The whole file (its size taken by checkReadable()).
std::string readWholeFile(const std::string& path, u64 size) {
  if (size > u64(std::numeric_limits<size_t>::max() / 2))
    throw FileError(path, "file too large (" + num(size) + " bytes)");
  std::string data(size_t(size), '\0');
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
  const size_t got = size > 0 ? std::fread(&data[0], 1, size_t(size), f) : 0;
  const bool err = std::ferror(f) != 0;
  const int e = errno;
  std::fclose(f);
  if (err) throw FileError(path, std::string("read error: ") + std::strerror(e));
  if (got != size) throw FileError(path, "read error: file shrank while reading");
  return data;
}

template <typename T>
T loadAs(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

/// A native (little-endian) value of type t at p, converted to double.
double toDouble(Ty t, const uint8_t* p) {
  switch (t) {
    case Ty::Bool:
    case Ty::U8:
      return loadAs<uint8_t>(p);
    case Ty::I8:
      return loadAs<int8_t>(p);
    case Ty::I16:
      return loadAs<int16_t>(p);
    case Ty::U16:
      return loadAs<uint16_t>(p);
    case Ty::I32:
      return loadAs<int32_t>(p);
    case Ty::U32:
      return loadAs<uint32_t>(p);
    case Ty::I64:
      return static_cast<double>(loadAs<int64_t>(p));
    case Ty::U64:
      return static_cast<double>(loadAs<uint64_t>(p));
    case Ty::F32:
      return loadAs<float>(p);
    case Ty::F64:
      return loadAs<double>(p);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

/// A native integer value of type t at p: false when it is negative (or t is a float type).
bool toCount(Ty t, const uint8_t* p, u64& out) {
  int64_t s = 0;
  switch (t) {
    case Ty::Bool:
    case Ty::U8:
      out = loadAs<uint8_t>(p);
      return true;
    case Ty::U16:
      out = loadAs<uint16_t>(p);
      return true;
    case Ty::U32:
      out = loadAs<uint32_t>(p);
      return true;
    case Ty::U64:
      out = loadAs<uint64_t>(p);
      return true;
    case Ty::I8:
      s = loadAs<int8_t>(p);
      break;
    case Ty::I16:
      s = loadAs<int16_t>(p);
      break;
    case Ty::I32:
      s = loadAs<int32_t>(p);
      break;
    case Ty::I64:
      s = loadAs<int64_t>(p);
      break;
    default:
      return false;
  }
  if (s < 0) return false;
  out = u64(s);
  return true;
}

/// Reverses the bytes of one value in place (big-endian PLY).
void swapBytes(uint8_t* p, size_t n) {
  if (n == 2) {
    uint16_t v;
    std::memcpy(&v, p, 2);
    v = __builtin_bswap16(v);
    std::memcpy(p, &v, 2);
  } else if (n == 4) {
    uint32_t v;
    std::memcpy(&v, p, 4);
    v = __builtin_bswap32(v);
    std::memcpy(p, &v, 4);
  } else if (n == 8) {
    uint64_t v;
    std::memcpy(&v, p, 8);
    v = __builtin_bswap64(v);
    std::memcpy(p, &v, 8);
  }
}

enum class TokError { None, NotNumber, NotInteger, OutOfRange };

/// Parses one text value of type t (strictly, see parse.hpp) into native bytes at out (may be
/// null: validate only). NaN is accepted in float fields only.
TokError parseToken(std::string_view tok, Ty t, uint8_t* out) {
  if (isFloatTy(t)) {
    double d = 0.0;
    if (!parseDouble(tok, d, /*allow_nan=*/true)) {
      bool nonzero = false;
      return parse_detail::decimalGrammar(tok, nonzero) ? TokError::OutOfRange
                                                        : TokError::NotNumber;
    }
    if (t == Ty::F64) {
      if (out) std::memcpy(out, &d, 8);
      return TokError::None;
    }
    float f;
    if (std::isnan(d)) {
      f = std::numeric_limits<float>::quiet_NaN();
    } else {
      // Decimal -> float directly (as PCL and every float parser do), not via double: rounding
      // twice could differ in the last bit.
      const std::string buf(tok);
      f = std::strtof(buf.c_str(), nullptr);
      if (!std::isfinite(f) || (d != 0.0 && f == 0.0f)) return TokError::OutOfRange;
    }
    if (out) std::memcpy(out, &f, 4);
    return TokError::None;
  }
  const size_t size = tySize(t);
  const bool is_unsigned =
      t == Ty::Bool || t == Ty::U8 || t == Ty::U16 || t == Ty::U32 || t == Ty::U64;
  if (is_unsigned) {
    const u64 hi = t == Ty::Bool ? 1 : size == 8 ? kU64Max : (u64(1) << (8 * size)) - 1;
    u64 v = 0;
    if (parseUint64(tok, v, hi)) {
      if (out) std::memcpy(out, &v, size);  // little-endian: the low bytes
      return TokError::None;
    }
  } else {
    const int64_t hi =
        size == 8 ? std::numeric_limits<int64_t>::max() : int64_t((u64(1) << (8 * size - 1)) - 1);
    const int64_t lo = -hi - 1;
    int64_t v = 0;
    if (parseInt64(tok, v, lo, hi)) {
      if (out) std::memcpy(out, &v, size);
      return TokError::None;
    }
  }
  // Why it failed: an integer out of range, a real, or not a number at all.
  size_t i = (!tok.empty() && (tok[0] == '+' || tok[0] == '-')) ? 1 : 0;
  bool digits = i < tok.size();
  for (; i < tok.size(); ++i) digits = digits && parse_detail::isDigit(tok[i]);
  if (digits) return TokError::OutOfRange;
  double d;
  return parseDouble(tok, d) ? TokError::NotInteger : TokError::NotNumber;
}

std::string tokProblem(TokError e, std::string_view tok, Ty t) {
  switch (e) {
    case TokError::NotNumber:
      return quote(tok) + " is not a number";
    case TokError::NotInteger:
      return quote(tok) + " is not an integer";
    case TokError::OutOfRange:
      return quote(tok) + " is out of range for " + tyName(t);
    case TokError::None:
      break;
  }
  return {};
}

// ---- the decoded cloud ------------------------------------------------------------------------

/// A PCD field or a PLY vertex property.
struct FieldInfo {
  std::string name;
  Ty type = Ty::F32;
  u64 count = 1;      ///< values a point (PCD COUNT); 1 for PLY scalars
  bool list = false;  ///< a PLY list property
};

/// One extracted field: n native values.
struct Column {
  bool extracted = false;
  Ty type = Ty::F32;
  std::vector<uint8_t> bytes;
};

/// What load() returns: every field of the file, the point count and the columns asked for.
struct Loaded {
  std::vector<FieldInfo> fields;
  u64 n = 0;
  std::vector<int> field_of;  ///< per wanted name: index into fields, -1 when absent
  std::vector<Column> cols;   ///< per wanted name; extracted when scalar (count 1, no list)
  u64 rows = 1;               ///< organised clouds: rows of the grid
};

/// Sets up field_of / cols for the wanted names once `fields` is known; returns, per field, the
/// wanted column it feeds (-1: none).
std::vector<int> planColumns(Loaded& L, const std::vector<std::string>& wanted) {
  std::vector<int> col_of(L.fields.size(), -1);
  L.field_of.assign(wanted.size(), -1);
  L.cols.assign(wanted.size(), Column{});
  for (size_t w = 0; w < wanted.size(); ++w) {
    for (size_t f = 0; f < L.fields.size(); ++f)
      if (L.fields[f].name == wanted[w]) {
        L.field_of[w] = int(f);
        break;
      }
    const int f = L.field_of[w];
    if (f < 0 || L.fields[f].list || L.fields[f].count != 1) continue;
    if (col_of[f] >= 0) continue;  // the same name asked twice: the first column serves
    col_of[f] = int(w);
    L.cols[w].extracted = true;
    L.cols[w].type = L.fields[f].type;
  }
  return col_of;
}

/// Allocates the extracted columns for L.n points (L.n already checked against the file size).
void allocColumns(Loaded& L) {
  for (Column& c : L.cols)
    if (c.extracted) c.bytes.assign(size_t(L.n) * tySize(c.type), 0);
}

// ---- LZF --------------------------------------------------------------------------------------

/// Decompresses the LZF stream in[0, in_len) into out[0, out_len) (liblzf's format, as PCL writes
/// it). Returns the number of bytes produced, or sets `why` and returns 0 on a corrupt stream.
/// Never reads or writes outside the two buffers.
size_t lzfDecompress(const uint8_t* in, size_t in_len, uint8_t* out, size_t out_len,
                     std::string& why) {
  size_t ip = 0, op = 0;
  while (ip < in_len) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {  // a literal run of ctrl + 1 bytes
      const size_t len = size_t(ctrl) + 1;
      if (in_len - ip < len) {
        why = "literal run of " + num(len) + " bytes at compressed offset " + num(ip - 1) +
              " passes the end of the block";
        return 0;
      }
      if (out_len - op < len) {
        why = "unpacks to more than " + num(out_len) + " bytes";
        return 0;
      }
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
    } else {  // a back reference: length (ctrl >> 5) + 2, distance 13 bits + 1
      size_t len = ctrl >> 5;
      if (ip >= in_len) {
        why = "back reference cut at the end of the block";
        return 0;
      }
      if (len == 7) {
        len += in[ip++];
        if (ip >= in_len) {
          why = "back reference cut at the end of the block";
          return 0;
        }
      }
      const size_t dist = ((size_t(ctrl) & 0x1f) << 8) + in[ip++] + 1;
      len += 2;
      if (dist > op) {
        why = "back reference at compressed offset " + num(ip) + " points before the start";
        return 0;
      }
      if (out_len - op < len) {
        why = "unpacks to more than " + num(out_len) + " bytes";
        return 0;
      }
      for (size_t k = 0; k < len; ++k, ++op) out[op] = out[op - dist];  // may overlap
    }
  }
  return op;
}

/// The most bytes an LZF block of `c` bytes can unpack to (a 3-byte back reference gives 264).
u64 lzfMaxOutput(u64 c) { return c > kU64Max / 88 ? kU64Max : c * 88; }

// ---- PCD --------------------------------------------------------------------------------------

enum class PcdData { Ascii, Binary, Compressed };

struct PcdField {
  std::string name;
  Ty type = Ty::F32;
  u64 size = 0, count = 1, offset = 0;
};

struct PcdHeader {
  std::vector<PcdField> fields;
  u64 width = 0, height = 0, points = 0;
  PcdData data = PcdData::Ascii;
  size_t data_idx = 0;  ///< first byte of the data
  u64 record = 0;       ///< bytes a point (all fields, '_' included)
};

[[noreturn]] void badPcd(const std::string& path, const std::string& why) {
  throw FileError(path, "not a valid PCD file (" + why + ")");
}

u64 pcdUint(const std::string& path, const char* key, std::string_view tok) {
  u64 v = 0;
  if (!parseUint64(tok, v))
    badPcd(path, std::string(key) + " " + quote(tok) + " is not a non-negative integer");
  return v;
}

PcdHeader parsePcdHeader(const std::string& path, const std::string& file) {
  // Raw header entries, validated together once the DATA line is reached.
  std::vector<std::string_view> names, sizes, types, counts;
  bool have_version = false, have_fields = false, have_size = false, have_type = false,
       have_count = false, have_width = false, have_height = false, have_viewpoint = false,
       have_points = false, have_data = false;
  PcdHeader h;
  std::vector<std::string_view> tok;
  size_t pos = 0, line_no = 0;
  const auto once = [&](bool& seen, const std::string& key) {
    if (seen) badPcd(path, "two " + key + " lines in the header");
    seen = true;
  };
  while (pos < file.size()) {
    const size_t nl_pos = file.find('\n', pos);
    const size_t end = nl_pos == std::string::npos ? file.size() : nl_pos;
    ++line_no;
    splitTokens(file.data() + pos, file.data() + end, tok);
    const size_t next = nl_pos == std::string::npos ? file.size() : nl_pos + 1;
    if (tok.empty() || tok[0][0] == '#') {
      pos = next;
      continue;
    }
    const std::string_view key = tok[0];
    const size_t nv = tok.size() - 1;
    if (key == "VERSION") {
      once(have_version, "VERSION");
      static const char* const ok[] = {"0.5", "0.6", "0.7", ".5", ".6", ".7"};
      bool known = false;
      for (const char* v : ok) known = known || (nv == 1 && tok[1] == v);
      if (!known)
        badPcd(path,
               "unsupported VERSION " + (nv ? quote(tok[1]) : std::string("''")) + " (0.5 to 0.7)");
    } else if (key == "FIELDS" || key == "COLUMNS") {
      once(have_fields, "FIELDS");
      if (nv == 0) badPcd(path, "FIELDS line names no field");
      names.assign(tok.begin() + 1, tok.end());
    } else if (key == "SIZE") {
      once(have_size, "SIZE");
      sizes.assign(tok.begin() + 1, tok.end());
    } else if (key == "TYPE") {
      once(have_type, "TYPE");
      types.assign(tok.begin() + 1, tok.end());
    } else if (key == "COUNT") {
      once(have_count, "COUNT");
      counts.assign(tok.begin() + 1, tok.end());
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      const bool w = key == "WIDTH", ht = key == "HEIGHT";
      once(w ? have_width : ht ? have_height : have_points, std::string(key));
      if (nv != 1) badPcd(path, std::string(key) + " line needs one value, has " + num(nv));
      const u64 v = pcdUint(path, w ? "WIDTH" : ht ? "HEIGHT" : "POINTS", tok[1]);
      (w ? h.width : ht ? h.height : h.points) = v;
    } else if (key == "VIEWPOINT") {
      once(have_viewpoint, "VIEWPOINT");
      if (nv != 7) badPcd(path, "VIEWPOINT line needs 7 values, has " + num(nv));
      for (size_t i = 1; i <= 7; ++i) {
        double d;
        if (!parseDouble(tok[i], d))
          badPcd(path, "VIEWPOINT value " + quote(tok[i]) + " is not a number");
      }
    } else if (key == "DATA") {
      have_data = true;
      if (nv == 0) badPcd(path, "DATA line names no data type");
      std::string kw(tok[1]);
      for (char& c : kw) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (nv != 1 || (kw != "ascii" && kw != "binary" && kw != "binary_compressed"))
        throw FileError(
            path, "unknown PCD DATA type " +
                      quote(nv == 1 ? tok[1] : std::string_view(file.data() + pos, end - pos)) +
                      " (expected ascii, binary or binary_compressed)");
      h.data = kw == "ascii"    ? PcdData::Ascii
               : kw == "binary" ? PcdData::Binary
                                : PcdData::Compressed;
      if (nl_pos == std::string::npos)
        throw FileError(path, "truncated: the PCD DATA line has no newline");
      h.data_idx = next;
      break;
    } else {
      badPcd(path, "unknown header line " + quote(std::string_view(file.data() + pos, end - pos)));
    }
    pos = next;
  }
  if (!have_data) badPcd(path, "no DATA line in the header");
  if (!have_fields) badPcd(path, "no FIELDS line in the header");
  if (!have_size) badPcd(path, "no SIZE line in the header");
  if (!have_type) badPcd(path, "no TYPE line in the header");
  if (!have_points) badPcd(path, "no POINTS line in the header");
  const size_t nf = names.size();
  const auto sameCount = [&](const std::vector<std::string_view>& v, const char* key) {
    if (v.size() != nf)
      badPcd(path, std::string(key) + " has " + num(v.size()) + " entries, FIELDS has " + num(nf));
  };
  sameCount(sizes, "SIZE");
  sameCount(types, "TYPE");
  if (have_count) sameCount(counts, "COUNT");
  h.fields.resize(nf);
  u64 offset = 0;
  std::unordered_set<std::string_view> seen;  // linear in the field count, however many
  for (size_t i = 0; i < nf; ++i) {
    PcdField& f = h.fields[i];
    f.name = std::string(names[i]);
    if (f.name != "_" && !seen.insert(names[i]).second)
      badPcd(path, "field " + quote(f.name) + " appears twice in FIELDS");
    if (!parseUint64(sizes[i], f.size) ||
        (f.size != 1 && f.size != 2 && f.size != 4 && f.size != 8))
      badPcd(path,
             "SIZE " + quote(sizes[i]) + " of field " + quote(f.name) + " is not 1, 2, 4 or 8");
    const char t =
        types[i].size() == 1 ? char(std::toupper(static_cast<unsigned char>(types[i][0]))) : '?';
    bool ok = true;
    switch (t) {
      case 'F':
        ok = f.size == 4 || f.size == 8;
        f.type = f.size == 4 ? Ty::F32 : Ty::F64;
        break;
      case 'I':
        f.type = f.size == 1 ? Ty::I8 : f.size == 2 ? Ty::I16 : f.size == 4 ? Ty::I32 : Ty::I64;
        break;
      case 'U':
        f.type = f.size == 1 ? Ty::U8 : f.size == 2 ? Ty::U16 : f.size == 4 ? Ty::U32 : Ty::U64;
        break;
      case 'B':
        ok = f.size == 1;
        f.type = Ty::Bool;
        break;
      default:
        ok = false;
    }
    if (!ok)
      throw FileError(path, "field " + quote(f.name) +
                                " has an unknown SIZE/TYPE combination (SIZE " + num(f.size) +
                                ", TYPE " + quote(types[i]) + ")");
    if (have_count && (!parseUint64(counts[i], f.count) || f.count == 0))
      badPcd(path, "COUNT " + quote(counts[i]) + " of field " + quote(f.name) +
                       " is not a positive integer");
    f.offset = offset;
    u64 bytes = 0;
    if (!mulOk(f.size, f.count, bytes) || !addOk(offset, bytes, offset))
      badPcd(path, "the point record size (SIZE x COUNT) overflows 64 bits");
  }
  h.record = offset;
  // PCD v0.5 has no WIDTH / HEIGHT: an unorganized cloud of POINTS points.
  if (!have_width && !have_height) {
    h.width = h.points;
    h.height = 1;
  } else if (!have_width || !have_height) {
    badPcd(path, std::string(have_width ? "WIDTH" : "HEIGHT") + " without " +
                     (have_width ? "HEIGHT" : "WIDTH"));
  }
  u64 wh = 0;
  if (!mulOk(h.width, h.height, wh) || wh != h.points)
    badPcd(path, "POINTS " + num(h.points) + " is not WIDTH " + num(h.width) + " x HEIGHT " +
                     num(h.height));
  return h;
}

void loadPcdAscii(const std::string& path, const std::string& file, const PcdHeader& h, Loaded& L,
                  const std::vector<int>& col_of) {
  const char* body = file.data() + h.data_idx;
  const size_t body_size = file.size() - h.data_idx;
  u64 per_point = 0;
  for (const PcdField& f : h.fields)
    if (!addOk(per_point, f.count, per_point)) badPcd(path, "the values a point overflow 64 bits");
  if (body_size > 0 && body[body_size - 1] != '\n')
    throw FileError(path, "truncated: ascii PCD data does not end with a newline");
  // Each value needs at least 2 bytes (a digit and a blank or newline). When the data cannot
  // hold the declared points nothing is allocated: the data is only validated, to name the
  // first line at fault (the file is refused either way).
  u64 need = 0;
  const bool fits = mulOk(h.points, per_point, need) && mulOk(need, 2, need) && need <= body_size;
  if (fits) allocColumns(L);
  std::vector<std::string_view> tok;
  u64 line_no = 0, points = 0;
  size_t pos = 0;
  while (pos < body_size) {
    const char* nl = static_cast<const char*>(std::memchr(body + pos, '\n', body_size - pos));
    const size_t end = size_t(nl - body);  // the body ends with '\n': nl is never null
    ++line_no;
    const char* b = body + pos;
    const char* e = body + end;
    pos = end + 1;
    if (b == e) continue;      // empty lines are skipped; whitespace-only lines are not
    if (points == h.points) {  // one line too many: count them all for the message
      u64 lines = points + 1;
      for (size_t p = pos; p < body_size;) {
        const char* n2 = static_cast<const char*>(std::memchr(body + p, '\n', body_size - p));
        lines += body + p != n2;
        p = size_t(n2 - body) + 1;
      }
      throw FileError(path, "ascii PCD has " + num(lines) + " data lines, header says " +
                                num(h.points) + " points (data beyond the declared points)");
    }
    const size_t nt = countTokens(b, e);
    if (nt != per_point)
      throw FileError(path, "ascii PCD data line " + num(line_no) + " has " + num(nt) +
                                " values, the header needs " + num(per_point));
    splitTokens(b, e, tok);
    size_t t = 0;
    for (size_t f = 0; f < h.fields.size(); ++f) {
      const PcdField& fd = h.fields[f];
      const int c = col_of[f];
      for (u64 k = 0; k < fd.count; ++k, ++t) {
        uint8_t* out = fits && c >= 0 ? L.cols[c].bytes.data() + points * tySize(fd.type) : nullptr;
        const TokError err = parseToken(tok[t], fd.type, out);
        if (err != TokError::None)
          throw FileError(path, "ascii PCD data line " + num(line_no) + ": " +
                                    tokProblem(err, tok[t], fd.type) + " (field " + quote(fd.name) +
                                    " is " + tyName(fd.type) + ")");
      }
    }
    ++points;
  }
  if (points != h.points)
    throw FileError(path, "truncated: ascii PCD has " + num(points) + " data lines, header says " +
                              num(h.points) + " points");
  if (!fits)  // cannot happen (valid lines hold >= 2 bytes a value); kept as the guard
    throw FileError(path, "truncated: ascii PCD declares " + num(h.points) + " points of " +
                              num(per_point) + " values, more than its " + num(body_size) +
                              " bytes of data can hold");
}

/// pcl::PCDWriter (1.13) leaves up to a page of zero bytes after binary and binary_compressed
/// data: bytes [end, size) of the data may be zeros, at most kMaxPadding of them; anything else
/// there is data beyond the declared points.
constexpr u64 kMaxPadding = 65536;  // the largest page size PCL may round to
void checkZeroPadding(const std::string& path, const char* what, const uint8_t* body, u64 end,
                      u64 size, const char* after) {
  if (size <= end) return;
  bool zeros = size - end <= kMaxPadding;
  for (u64 i = end; zeros && i < size; ++i) zeros = body[i] == 0;
  if (!zeros)
    throw FileError(path, std::string(what) + " has " + num(size - end) +
                              " bytes after the declared " + after +
                              " (data beyond the declared points; only up to " + num(kMaxPadding) +
                              " zero bytes of padding may follow)");
}

void loadPcdBinary(const std::string& path, const std::string& file, const PcdHeader& h, Loaded& L,
                   const std::vector<int>& col_of) {
  const u64 body_size = file.size() - h.data_idx;
  u64 need = 0;
  if (!mulOk(h.points, h.record, need))
    throw FileError(path, "truncated: binary PCD declares " + num(h.points) + " points of " +
                              num(h.record) + " bytes, more than 2^64 bytes");
  if (body_size < need)
    throw FileError(path, "truncated: binary PCD data needs " + num(need) + " bytes for " +
                              num(h.points) + " points, file has " + num(body_size));
  checkZeroPadding(path, "binary PCD", reinterpret_cast<const uint8_t*>(file.data()) + h.data_idx,
                   need, body_size, "points");
  allocColumns(L);
  const uint8_t* body = reinterpret_cast<const uint8_t*>(file.data()) + h.data_idx;
  for (size_t f = 0; f < h.fields.size(); ++f) {
    if (col_of[f] < 0) continue;
    Column& c = L.cols[col_of[f]];
    const size_t sz = tySize(c.type);
    const u64 off = h.fields[f].offset;
    for (u64 i = 0; i < h.points; ++i)
      std::memcpy(c.bytes.data() + i * sz, body + i * h.record + off, sz);
  }
}

void loadPcdCompressed(const std::string& path, const std::string& file, const PcdHeader& h,
                       Loaded& L, const std::vector<int>& col_of) {
  const uint8_t* body = reinterpret_cast<const uint8_t*>(file.data()) + h.data_idx;
  const u64 body_size = file.size() - h.data_idx;
  if (h.points == 0 && body_size == 0) return;
  if (body_size < 8) throw FileError(path, "truncated: binary_compressed PCD has no data block");
  const u64 c = loadAs<uint32_t>(body), u = loadAs<uint32_t>(body + 4);
  if (body_size - 8 < c)
    throw FileError(path, "truncated: binary_compressed PCD data needs " + num(c) +
                              " compressed bytes, file has " + num(body_size - 8));
  checkZeroPadding(path, "binary_compressed PCD", body, 8 + c, body_size, "compressed block");
  // The unpacked layout: one block a field (field-by-field), '_' padding fields left out.
  u64 fsize = 0;
  for (const PcdField& f : h.fields)
    if (f.name != "_") fsize += f.size * f.count;  // <= record: no overflow
  u64 need = 0;
  if (!mulOk(h.points, fsize, need) || need != u)
    throw FileError(
        path, "corrupt: binary_compressed PCD unpacks to " + num(u) + " bytes, header needs " +
                  (mulOk(h.points, fsize, need) ? num(need) : std::string("more than 2^64")));
  if (u > lzfMaxOutput(c))
    throw FileError(path, "corrupt: binary_compressed PCD claims " + num(u) +
                              " bytes from a block of " + num(c) + " (LZF unpacks to at most " +
                              num(lzfMaxOutput(c)) + ")");
  std::vector<uint8_t> raw(static_cast<size_t>(u));
  std::string why;
  const size_t got = lzfDecompress(body + 8, size_t(c), raw.data(), raw.size(), why);
  if (!why.empty()) throw FileError(path, "corrupt: binary_compressed PCD data: " + why);
  if (got != u)
    throw FileError(path, "corrupt: binary_compressed PCD data unpacks to " + num(got) +
                              " bytes, header says " + num(u));
  allocColumns(L);
  u64 block = 0;
  for (size_t f = 0; f < h.fields.size(); ++f) {
    const PcdField& fd = h.fields[f];
    if (fd.name == "_") continue;
    if (col_of[f] >= 0) {
      Column& col = L.cols[col_of[f]];
      std::memcpy(col.bytes.data(), raw.data() + block, col.bytes.size());
    }
    block += h.points * fd.size * fd.count;
  }
}

void loadPcd(const std::string& path, const std::string& file, Loaded& L,
             const std::vector<std::string>& wanted) {
  const PcdHeader h = parsePcdHeader(path, file);
  for (const PcdField& f : h.fields) L.fields.push_back({f.name, f.type, f.count, false});
  L.n = h.points;
  L.rows = h.height;
  const std::vector<int> col_of = planColumns(L, wanted);
  switch (h.data) {
    case PcdData::Ascii:
      loadPcdAscii(path, file, h, L, col_of);
      break;
    case PcdData::Binary:
      loadPcdBinary(path, file, h, L, col_of);
      break;
    case PcdData::Compressed:
      loadPcdCompressed(path, file, h, L, col_of);
      break;
  }
}

// ---- PLY --------------------------------------------------------------------------------------

/// What the walk of a PLY body keeps: the vertex columns and PCL's range grid.
struct PlySinks {
  int vertex = -1;                  ///< index of the vertex element
  std::vector<int> col_of;          ///< per vertex property: the wanted column, -1 none
  int grid = -1, grid_prop = -1;    ///< range_grid element and its vertex_indices list
  std::vector<int64_t> grid_first;  ///< per cell: first vertex index, -1 when empty
};

/// The fewest bytes (binary) or values (ascii) one instance of e can take.
u64 minInstanceBinary(const PlyElement& e) {
  u64 s = 0;
  for (const PlyProperty& p : e.props) s += tySize(p.list ? p.count_type : p.type);
  return s;
}

void checkGridIndex(const std::string& path, u64 v, u64 vertices, u64 cell) {
  if (v >= vertices)
    throw FileError(path, "PLY range_grid cell " + num(cell) + " names vertex " + num(v) + " of " +
                              num(vertices));
}

void loadPlyBinary(const std::string& path, const std::string& file, const PlyHeader& h, Loaded& L,
                   PlySinks& S) {
  const bool swap = h.format == PlyFormat::BinaryBE;
  const uint8_t* data = reinterpret_cast<const uint8_t*>(file.data());
  const u64 body_size = file.size() - h.data_idx;
  // Before anything is allocated: every instance takes at least its scalars and list counts.
  u64 need = 0;
  for (const PlyElement& e : h.elements) {
    u64 b = 0;
    if (!mulOk(e.count, minInstanceBinary(e), b) || !addOk(need, b, need))
      throw FileError(path, "truncated: binary PLY element " + quote(e.name) + " declares " +
                                num(e.count) + " items, more than 2^64 bytes");
  }
  if (need > body_size)
    throw FileError(path, "truncated: binary PLY elements need at least " + num(need) +
                              " bytes, file has " + num(body_size) + " after the header");
  allocColumns(L);
  if (S.grid >= 0) S.grid_first.assign(size_t(h.elements[S.grid].count), -1);
  const u64 vertices = S.vertex >= 0 ? h.elements[S.vertex].count : 0;
  size_t pos = h.data_idx;
  const size_t end = file.size();
  uint8_t tmp[8];
  for (size_t ei = 0; ei < h.elements.size(); ++ei) {
    const PlyElement& e = h.elements[ei];
    const bool is_vertex = int(ei) == S.vertex, is_grid = int(ei) == S.grid;
    bool has_list = false, extract = false;
    for (size_t pi = 0; pi < e.props.size(); ++pi) {
      has_list = has_list || e.props[pi].list;
      extract = extract || (is_vertex && S.col_of[pi] >= 0);
    }
    if (!has_list && !extract) {  // fixed-size records, nothing kept: skip them in one step
      const u64 bytes = e.count * minInstanceBinary(e);  // <= need: no overflow
      if (bytes > end - pos)
        throw FileError(path, "truncated: binary PLY element " + quote(e.name) + " needs " +
                                  num(bytes) + " bytes, file has " + num(end - pos) + " left");
      pos += size_t(bytes);
      continue;
    }
    for (u64 i = 0; i < e.count; ++i) {
      for (size_t pi = 0; pi < e.props.size(); ++pi) {
        const PlyProperty& p = e.props[pi];
        if (!p.list) {
          const size_t sz = tySize(p.type);
          if (end - pos < sz)
            throw FileError(path, "truncated: binary PLY ends inside " + quote(e.name) + " " +
                                      num(i) + " of " + num(e.count));
          if (is_vertex && S.col_of[pi] >= 0) {
            uint8_t* out = L.cols[S.col_of[pi]].bytes.data() + i * sz;
            std::memcpy(out, data + pos, sz);
            if (swap) swapBytes(out, sz);
          }
          pos += sz;
          continue;
        }
        const size_t cs = tySize(p.count_type);
        if (end - pos < cs)
          throw FileError(path, "truncated: binary PLY ends inside " + quote(e.name) + " " +
                                    num(i) + " of " + num(e.count));
        std::memcpy(tmp, data + pos, cs);
        if (swap) swapBytes(tmp, cs);
        pos += cs;
        u64 n = 0;
        if (!toCount(p.count_type, tmp, n))
          throw FileError(path, "binary PLY " + quote(e.name) + " " + num(i) + ": list " +
                                    quote(p.name) + " has a negative length");
        const size_t isz = tySize(p.type);
        u64 bytes = 0;
        if (!mulOk(n, isz, bytes) || bytes > end - pos)
          throw FileError(path, "truncated: binary PLY " + quote(e.name) + " " + num(i) +
                                    ": list " + quote(p.name) + " of " + num(n) +
                                    " items passes the end of the file");
        if (is_grid && int(pi) == S.grid_prop) {
          for (u64 k = 0; k < n; ++k) {
            std::memcpy(tmp, data + pos + k * isz, isz);
            if (swap) swapBytes(tmp, isz);
            u64 v = 0;
            if (!toCount(p.type, tmp, v))
              throw FileError(path,
                              "PLY range_grid cell " + num(i) + " has a negative vertex index");
            checkGridIndex(path, v, vertices, i);
            if (k == 0) S.grid_first[i] = int64_t(v);
          }
        }
        pos += size_t(bytes);
      }
    }
  }
  if (pos != end)
    throw FileError(path,
                    "binary PLY has " + num(end - pos) +
                        " bytes after the declared elements (data beyond the declared elements)");
}

void loadPlyAscii(const std::string& path, const std::string& file, const PlyHeader& h, Loaded& L,
                  PlySinks& S) {
  const char* body = file.data() + h.data_idx;
  const size_t body_size = file.size() - h.data_idx;
  // Each value needs at least 2 bytes; an instance without values still needs its newline.
  u64 need = 0;
  for (const PlyElement& e : h.elements) {
    const u64 per = e.props.empty() ? 1 : 2 * u64(e.props.size());
    u64 b = 0;
    if (!mulOk(e.count, per, b) || !addOk(need, b, need)) need = kU64Max;
  }
  if (body_size > 0 && body[body_size - 1] != '\n')
    throw FileError(path, "truncated: ascii PLY data does not end with a newline");
  // As for ascii PCD: when the data cannot hold the declared elements nothing is allocated and
  // the walk only validates, to name the first line at fault.
  const bool fits = need <= body_size;
  if (fits) {
    allocColumns(L);
    if (S.grid >= 0) S.grid_first.assign(size_t(h.elements[S.grid].count), -1);
  }
  const u64 vertices = S.vertex >= 0 ? h.elements[S.vertex].count : 0;
  std::vector<std::string_view> tok;
  size_t pos = 0;
  u64 line_no = h.header_lines;
  uint8_t tmp[8];
  const auto where = [&](const PlyElement& e, u64 i) {
    return "ascii PLY line " + num(line_no) + " (" + printable(e.name) + " " + num(i) + ")";
  };
  for (size_t ei = 0; ei < h.elements.size(); ++ei) {
    const PlyElement& e = h.elements[ei];
    const bool is_vertex = int(ei) == S.vertex, is_grid = int(ei) == S.grid;
    for (u64 i = 0; i < e.count; ++i) {
      if (pos >= body_size)
        throw FileError(path, "truncated: ascii PLY ends after " + num(i) + " of " + num(e.count) +
                                  " " + quote(e.name) + " lines");
      const char* nl = static_cast<const char*>(std::memchr(body + pos, '\n', body_size - pos));
      const size_t end = size_t(nl - body);  // the body ends with '\n'
      ++line_no;
      splitTokens(body + pos, body + end, tok);
      pos = end + 1;
      size_t t = 0;
      for (size_t pi = 0; pi < e.props.size(); ++pi) {
        const PlyProperty& p = e.props[pi];
        if (t >= tok.size())
          throw FileError(
              path, where(e, i) + " has " + num(tok.size()) + " values, too few for the element");
        if (!p.list) {
          uint8_t* out = fits && is_vertex && S.col_of[pi] >= 0
                             ? L.cols[S.col_of[pi]].bytes.data() + i * tySize(p.type)
                             : nullptr;
          const TokError err = parseToken(tok[t], p.type, out);
          if (err != TokError::None)
            throw FileError(path, where(e, i) + ": " + tokProblem(err, tok[t], p.type) +
                                      " (property " + quote(p.name) + " is " + tyName(p.type) +
                                      ")");
          ++t;
          continue;
        }
        const TokError cerr = parseToken(tok[t], p.count_type, tmp);
        u64 n = 0;
        if (cerr != TokError::None || !toCount(p.count_type, tmp, n))
          throw FileError(path, where(e, i) + ": list length " + quote(tok[t]) + " of " +
                                    quote(p.name) + " is not a " + tyName(p.count_type) + " >= 0");
        ++t;
        if (n > tok.size() - t)
          throw FileError(path, where(e, i) + ": list " + quote(p.name) + " of " + num(n) +
                                    " items has only " + num(tok.size() - t) + " on the line");
        for (u64 k = 0; k < n; ++k, ++t) {
          const TokError err = parseToken(tok[t], p.type, tmp);
          if (err != TokError::None)
            throw FileError(path, where(e, i) + ": " + tokProblem(err, tok[t], p.type) + " (list " +
                                      quote(p.name) + " of " + tyName(p.type) + ")");
          if (is_grid && int(pi) == S.grid_prop) {
            u64 v = 0;
            if (!toCount(p.type, tmp, v))
              throw FileError(path, where(e, i) + ": negative range_grid vertex index");
            checkGridIndex(path, v, vertices, i);
            if (k == 0 && fits) S.grid_first[i] = int64_t(v);
          }
        }
      }
      if (t != tok.size())
        throw FileError(
            path, where(e, i) + " has " + num(tok.size()) + " values, the element needs " + num(t));
    }
  }
  // After the last element: blank lines only.
  for (size_t p = pos; p < body_size; ++p)
    if (!isBlank(body[p]) && body[p] != '\n') {
      for (size_t q = pos; q < p; ++q) line_no += body[q] == '\n';
      throw FileError(
          path, "ascii PLY has data after the declared elements (line " + num(line_no + 1) + ")");
    }
  if (!fits)  // cannot happen (valid lines hold >= 2 bytes a value); kept as the guard
    throw FileError(path, "truncated: ascii PLY elements need at least " +
                              (need == kU64Max ? std::string("2^64") : num(need)) +
                              " bytes, file has " + num(body_size) + " after the header");
}

void loadPly(const std::string& path, const std::string& file, Loaded& L,
             const std::vector<std::string>& wanted) {
  const PlyHeader h = parsePlyHeader(path, file);
  PlySinks S;
  for (size_t ei = 0; ei < h.elements.size(); ++ei) {
    const PlyElement& e = h.elements[ei];
    if (e.name == "vertex") S.vertex = int(ei);
    if (e.name == "range_grid")
      for (size_t pi = 0; pi < e.props.size(); ++pi)
        if (e.props[pi].list && e.props[pi].name == "vertex_indices") {
          if (isFloatTy(e.props[pi].type))
            badPly(path, "range_grid vertex_indices are not integers");
          S.grid = int(ei);
          S.grid_prop = int(pi);
        }
  }
  if (S.vertex >= 0) {
    const PlyElement& v = h.elements[S.vertex];
    for (const PlyProperty& p : v.props) L.fields.push_back({p.name, p.type, 1, p.list});
    L.n = v.count;
  }
  const std::vector<int> col_of = planColumns(L, wanted);
  S.col_of = col_of;
  if (h.format == PlyFormat::Ascii)
    loadPlyAscii(path, file, h, L, S);
  else
    loadPlyBinary(path, file, h, L, S);

  // pcl::PLYReader turns a uchar vertex intensity into a float32 field: the same values, but an
  // empty range-grid cell then holds NaN, as here.
  for (size_t w = 0; w < L.cols.size(); ++w) {
    Column& c = L.cols[w];
    if (!c.extracted || c.type != Ty::U8 || L.fields[size_t(L.field_of[w])].name != "intensity")
      continue;
    std::vector<uint8_t> f(c.bytes.size() * 4);
    for (size_t i = 0; i < c.bytes.size(); ++i) {
      const float v = c.bytes[i];
      std::memcpy(f.data() + 4 * i, &v, 4);
    }
    c.bytes.swap(f);
    c.type = Ty::F32;
    L.fields[size_t(L.field_of[w])].type = Ty::F32;
  }
  // PCL's organized clouds: a range grid with other than one cell a vertex maps cells to
  // vertices (an empty cell is a NaN point, integers 0), as pcl::PLYReader does.
  if (S.grid >= 0 && h.elements[S.grid].count > 0 && h.elements[S.grid].count != L.n) {
    const u64 cells = h.elements[S.grid].count;
    u64 wh = 0;
    if (h.have_cols && (!mulOk(h.cols, h.rows, wh) || wh != cells))
      throw FileError(path, "PLY range_grid has " + num(cells) + " cells, obj_info num_cols " +
                                num(h.cols) + " x num_rows " + num(h.rows) + " says otherwise");
    for (Column& c : L.cols) {
      if (!c.extracted) continue;
      const size_t sz = tySize(c.type);
      std::vector<uint8_t> out(size_t(cells) * sz, 0);
      for (u64 r = 0; r < cells; ++r) {
        uint8_t* o = out.data() + r * sz;
        if (S.grid_first[r] >= 0) {
          std::memcpy(o, c.bytes.data() + u64(S.grid_first[r]) * sz, sz);
        } else if (c.type == Ty::F32) {
          const float nan = std::numeric_limits<float>::quiet_NaN();
          std::memcpy(o, &nan, 4);
        } else if (c.type == Ty::F64) {
          const double nan = std::numeric_limits<double>::quiet_NaN();
          std::memcpy(o, &nan, 8);
        }
      }
      c.bytes.swap(out);
    }
    L.n = cells;
    if (h.have_cols) L.rows = h.rows;
  }
  // Without a range grid obj_info num_cols x num_rows is not checked: pcl::PLYWriter leaves
  // non-finite points out of unorganized clouds but still writes the full width there (and
  // pcl::PLYReader then pads the cloud with (0, 0, 0) points); the vertices are the points.
}

Loaded load(const std::string& path, const std::string& ext,
            const std::vector<std::string>& wanted) {
  const u64 size = checkReadable(path);
  if (ext != "pcd" && ext != "ply")
    throw FileError(path, "unknown point file extension '." + ext + "' (expected .pcd or .ply)");
  const std::string file = readWholeFile(path, size);
  Loaded L;
  if (ext == "pcd")
    loadPcd(path, file, L, wanted);
  else
    loadPly(path, file, L, wanted);
  return L;
}

/// The fields' names for a message: the first 16, then how many more (one short line whatever
/// the header declares).
std::string fieldList(const Loaded& L) {
  constexpr size_t kShown = 16;
  std::string s;
  for (size_t i = 0; i < L.fields.size() && i < kShown; ++i) s += (s.empty() ? "" : " ") + printable(L.fields[i].name);
  if (L.fields.size() > kShown) s += " ... (" + num(L.fields.size()) + " fields)";
  return s.empty() ? "none" : s;
}

/// Accessor to one wanted field of a loaded cloud.
class Field {
 public:
  /// valid() false when absent; throws when present but not a scalar.
  Field(const std::string& path, const Loaded& L, size_t wanted_index, const std::string& name)
      : col_(L.cols[wanted_index]) {
    const int f = L.field_of[wanted_index];
    if (f < 0) return;
    const FieldInfo& fi = L.fields[size_t(f)];
    if (fi.list)
      throw FileError(path, "field '" + name + "' is a list property (only scalars are supported)");
    if (fi.count != 1)
      throw FileError(
          path, "field '" + name + "' has count " + num(fi.count) + " (only count 1 is supported)");
    valid_ = col_.extracted;
    size_ = tySize(col_.type);
  }
  bool valid() const { return valid_; }
  Ty type() const { return col_.type; }
  const uint8_t* at(size_t i) const { return col_.bytes.data() + i * size_; }
  double value(size_t i) const { return toDouble(col_.type, at(i)); }

 private:
  const Column& col_;
  bool valid_ = false;
  size_t size_ = 0;
};

void requireXyz(const std::string& path, const Loaded& L, const Field& x, const Field& y,
                const Field& z) {
  if (!x.valid() || !y.valid() || !z.valid())
    throw FileError(path, "missing x/y/z fields (fields present: " + fieldList(L) + ")");
}

}  // namespace

RawCloud readPclFile(const std::string& path, const std::string& ext) {
  const Loaded L = load(path, ext, {"x", "y", "z", "intensity"});
  const Field fx(path, L, 0, "x"), fy(path, L, 1, "y"), fz(path, L, 2, "z");
  requireXyz(path, L, fx, fy, fz);
  const Field fi(path, L, 3, "intensity");
  RawCloud r;
  r.rows = L.rows;
  for (const auto& f : L.fields) r.field_names.push_back(f.name);
  const size_t n = size_t(L.n);
  r.x.resize(n);
  r.y.resize(n);
  r.z.resize(n);
  for (size_t i = 0; i < n; ++i) {
    r.x[i] = fx.value(i);
    r.y[i] = fy.value(i);
    r.z[i] = fz.value(i);
  }
  r.has_intensity = fi.valid();
  if (r.has_intensity) {
    r.intensity.resize(n);
    for (size_t i = 0; i < n; ++i) r.intensity[i] = static_cast<float>(fi.value(i));
  }
  return r;
}

std::vector<uint32_t> readPclField(const std::string& path, const std::string& ext,
                                   const std::string& field) {
  const Loaded L = load(path, ext, {field});
  const Field f(path, L, 0, field);
  if (!f.valid())
    throw FileError(path, "no field '" + field + "' (fields present: " + fieldList(L) + ")");
  const size_t n = size_t(L.n);
  std::vector<uint32_t> out(n);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* p = f.at(i);
    switch (f.type()) {  // exact integer paths; other types must hold a uint32 value
      case Ty::Bool:
      case Ty::U8:
        out[i] = loadAs<uint8_t>(p);
        continue;
      case Ty::U16:
        out[i] = loadAs<uint16_t>(p);
        continue;
      case Ty::U32:
        out[i] = loadAs<uint32_t>(p);
        continue;
      default:
        break;
    }
    const double v = f.value(i);
    if (!(v >= 0.0 && v <= 4294967295.0 && v == std::floor(v))) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%.17g", v);
      throw FileError(path, "field '" + field + "' value " + buf + " at point " +
                                std::to_string(i) + " is not a uint32");
    }
    out[i] = static_cast<uint32_t>(v);
  }
  return out;
}

std::vector<float> readPclXyzFloat(const std::string& path, const std::string& ext) {
  const Loaded L = load(path, ext, {"x", "y", "z"});
  const Field fx(path, L, 0, "x"), fy(path, L, 1, "y"), fz(path, L, 2, "z");
  requireXyz(path, L, fx, fy, fz);
  const size_t n = size_t(L.n);
  std::vector<float> out(3 * n);
  const Field* f[3] = {&fx, &fy, &fz};
  for (int k = 0; k < 3; ++k) {
    if (f[k]->type() == Ty::F32) {
      for (size_t i = 0; i < n; ++i) out[3 * i + k] = loadAs<float>(f[k]->at(i));
    } else {
      for (size_t i = 0; i < n; ++i) out[3 * i + k] = static_cast<float>(f[k]->value(i));
    }
  }
  return out;
}

std::vector<double> readCloudFieldAsDouble(const std::string& path, const std::string& ext,
                                           const std::string& field) {
  const Loaded L = load(path, ext, {field});
  const Field f(path, L, 0, field);
  if (!f.valid())
    throw FileError(path, "no field '" + field + "' (fields present: " + fieldList(L) + ")");
  std::vector<double> out(size_t(L.n));
  for (size_t i = 0; i < out.size(); ++i) out[i] = f.value(i);
  return out;
}

}  // namespace terramap::io::detail
