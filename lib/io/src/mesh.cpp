#include "terramap/io/mesh.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/io/io.hpp"
#include "cloud_io.hpp"  // detail::writeFileAtomically

namespace terramap::io {

void writeMeshPly(const std::string& path, const std::vector<Point>& vertices,
                  const std::vector<std::array<uint32_t, 3>>& triangles, const Eigen::Vector3d& origin) {
  char org[128];
  std::snprintf(org, sizeof(org), "%.17g %.17g %.17g", origin.x(), origin.y(), origin.z());
  std::ostringstream out;
  out << "ply\nformat binary_little_endian 1.0\ncomment terramap TIN\ncomment origin " << org
      << "\nelement vertex " << vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << triangles.size()
      << "\nproperty list uchar uint vertex_indices\nend_header\n";
  for (const Point& p : vertices) {
    const float v[3] = {p.x, p.y, p.z};
    out.write(reinterpret_cast<const char*>(v), sizeof(v));
  }
  for (const auto& t : triangles) {
    const unsigned char n = 3;
    out.write(reinterpret_cast<const char*>(&n), 1);
    out.write(reinterpret_cast<const char*>(t.data()), 12);
  }
  const std::string bytes = out.str();
  detail::writeFileAtomically(path, bytes.data(), bytes.size());  // a failed write names its reason
}

namespace {

// ---- PLY mesh reader ----

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool plyTypeOf(const std::string& s, PlyType& t) {
  static const struct { const char* name; PlyType t; } kTypes[] = {
      {"char", PlyType::kInt8},     {"int8", PlyType::kInt8},     {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},   {"short", PlyType::kInt16},   {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16}, {"uint16", PlyType::kUint16}, {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},   {"uint", PlyType::kUint32},   {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32}, {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& k : kTypes)
    if (s == k.name) {
      t = k.t;
      return true;
    }
  return false;
}

size_t plySize(PlyType t) {
  switch (t) {
    case PlyType::kInt8: case PlyType::kUint8: return 1;
    case PlyType::kInt16: case PlyType::kUint16: return 2;
    case PlyType::kInt32: case PlyType::kUint32: case PlyType::kFloat32: return 4;
    case PlyType::kFloat64: return 8;
  }
  return 1;
}

bool plyIsInteger(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
};

enum class PlyFormat { kAscii, kLittle, kBig };

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  size_t body = 0;  ///< offset of the first byte after "end_header\n"
};

constexpr size_t kMaxPlyHeader = 1 << 16;

/// A header word for an error message: cut at 40 characters, control bytes as \xNN (one line).
std::string clean(const std::string& word) {
  return cleanText(std::string_view(word).substr(0, 40)) + (word.size() > 40 ? "..." : "");
}
std::string quoted(const std::string& word) { return "'" + clean(word) + "'"; }

/// Parses the header of `data`. `strict`: throw on problems (else return false).
bool parsePlyHeader(const std::string& path, const std::string& data, PlyHeader& h, bool strict) {
  auto fail = [&](const std::string& msg) -> bool {
    if (strict) throw FileError(path, msg);
    return false;
  };
  if (data.compare(0, 3, "ply") != 0 || (data.size() > 3 && data[3] != '\n' && data[3] != '\r'))
    return fail("not a PLY file (no 'ply' first line)");
  size_t pos = 0, line_no = 0;
  bool have_format = false;
  while (true) {
    if (pos >= data.size() || pos > kMaxPlyHeader) return fail("PLY header has no end_header line");
    const size_t nl = data.find('\n', pos);
    if (nl == std::string::npos) return fail("PLY header has no end_header line");
    const std::string line = data.substr(pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    const std::string where = "PLY header line " + std::to_string(line_no) + ": ";
    const std::vector<std::string> t = splitBlanks(line);
    if (line_no == 1) continue;  // "ply"
    if (t.empty()) continue;
    if (t[0] == "end_header") break;
    if (t[0] == "comment") {
      if (t.size() == 5 && t[1] == "origin") {
        double v[3];
        for (int k = 0; k < 3; ++k)
          if (!parseDouble(t[2 + k], v[k])) return fail(where + "bad origin number " + describeBadNumber(t[2 + k]));
        h.origin = Eigen::Vector3d(v[0], v[1], v[2]);
      }
      continue;
    }
    if (t[0] == "obj_info") continue;
    if (t[0] == "format") {
      if (t.size() != 3) return fail(where + "expected 'format TYPE 1.0'");
      if (t[1] == "ascii") h.format = PlyFormat::kAscii;
      else if (t[1] == "binary_little_endian") h.format = PlyFormat::kLittle;
      else if (t[1] == "binary_big_endian") h.format = PlyFormat::kBig;
      else return fail(where + "unknown format " + quoted(t[1]));
      have_format = true;
      continue;
    }
    if (t[0] == "element") {
      if (t.size() != 3) return fail(where + "expected 'element NAME COUNT'");
      PlyElement e;
      e.name = t[1];
      if (!parseUint64(t[2], e.count)) return fail(where + "bad element count " + describeBadNumber(t[2]));
      h.elements.push_back(e);
      continue;
    }
    if (t[0] == "property") {
      if (h.elements.empty()) return fail(where + "property before any element");
      PlyProperty p;
      if (t.size() == 5 && t[1] == "list") {
        p.list = true;
        if (!plyTypeOf(t[2], p.count_type) || !plyIsInteger(p.count_type))
          return fail(where + "bad list count type " + quoted(t[2]));
        if (!plyTypeOf(t[3], p.type)) return fail(where + "unknown type " + quoted(t[3]));
        p.name = t[4];
      } else if (t.size() == 3) {
        if (!plyTypeOf(t[1], p.type)) return fail(where + "unknown type " + quoted(t[1]));
        p.name = t[2];
      } else {
        return fail(where + "expected 'property TYPE NAME' or 'property list CTYPE TYPE NAME'");
      }
      h.elements.back().props.push_back(p);
      continue;
    }
    return fail(where + "unknown keyword " + quoted(t[0]));
  }
  if (!have_format) return fail("PLY header has no format line");
  h.body = pos;
  return true;
}

/// Sequential reader of the PLY body: binary (either byte order) or ascii tokens.
class PlyBody {
 public:
  PlyBody(const std::string& path, const std::string& data, size_t pos, PlyFormat f)
      : path_(path), d_(data), pos_(pos), f_(f) {}
  size_t remaining() const { return d_.size() - pos_; }

  /// Next value as double (exact for every integer type up to 32 bits).
  double next(PlyType t, const std::string& what) {
    if (f_ == PlyFormat::kAscii) return nextAscii(t, what);
    const size_t n = plySize(t);
    if (remaining() < n) throw FileError(path_, "truncated PLY data (in " + what + ")");
    unsigned char b[8];
    std::memcpy(b, d_.data() + pos_, n);
    pos_ += n;
    const bool swap = (f_ == PlyFormat::kBig);
    if (swap)
      for (size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    switch (t) {
      case PlyType::kInt8: { int8_t v; std::memcpy(&v, b, 1); return v; }
      case PlyType::kUint8: return b[0];
      case PlyType::kInt16: { int16_t v; std::memcpy(&v, b, 2); return v; }
      case PlyType::kUint16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
      case PlyType::kInt32: { int32_t v; std::memcpy(&v, b, 4); return v; }
      case PlyType::kUint32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
      case PlyType::kFloat32: { float v; std::memcpy(&v, b, 4); return v; }
      case PlyType::kFloat64: { double v; std::memcpy(&v, b, 8); return v; }
    }
    return 0;
  }

 private:
  double nextAscii(PlyType t, const std::string& what) {
    while (pos_ < d_.size() && std::strchr(" \t\r\n", d_[pos_]) && d_[pos_] != '\0') ++pos_;
    if (pos_ >= d_.size()) throw FileError(path_, "truncated PLY data (in " + what + ")");
    size_t e = pos_;
    while (e < d_.size() && !(d_[e] == ' ' || d_[e] == '\t' || d_[e] == '\r' || d_[e] == '\n')) ++e;
    const std::string_view tok(d_.data() + pos_, e - pos_);
    pos_ = e;
    if (plyIsInteger(t)) {
      int64_t v = 0;
      if (!parseInt64(tok, v, -2147483648LL, 4294967295LL))
        throw FileError(path_, "bad integer " + describeBadNumber(tok) + " in " + what);
      return double(v);
    }
    double v = 0;
    if (!parseDouble(tok, v, true)) throw FileError(path_, "bad number " + describeBadNumber(tok) + " in " + what);
    return v;
  }

  const std::string& path_;
  const std::string& d_;
  size_t pos_;
  PlyFormat f_;
};

std::string readWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw FileError(path, "read failed");
  return ss.str();
}

}  // namespace

Mesh readMeshPly(const std::string& path) {
  const std::string data = readWholeFile(path);
  PlyHeader h;
  parsePlyHeader(path, data, h, true);
  const PlyElement* vert = nullptr;
  const PlyElement* face = nullptr;
  for (const PlyElement& e : h.elements) {
    if (e.name == "vertex" && !vert) vert = &e;
    if (e.name == "face" && !face) face = &e;
  }
  if (!vert) throw FileError(path, "PLY has no vertex element");
  int ix = -1, iy = -1, iz = -1;
  for (size_t i = 0; i < vert->props.size(); ++i) {
    const PlyProperty& p = vert->props[i];
    if (p.list) continue;
    if (p.name == "x") ix = int(i);
    if (p.name == "y") iy = int(i);
    if (p.name == "z") iz = int(i);
  }
  if (ix < 0 || iy < 0 || iz < 0) throw FileError(path, "PLY vertex element lacks x, y or z");
  if (!face || face->count == 0) throw FileError(path, "PLY has no faces (a point cloud, not a mesh)");
  int iidx = -1;
  for (size_t i = 0; i < face->props.size(); ++i)
    if (face->props[i].list) {
      iidx = int(i);
      break;
    }
  if (iidx < 0) throw FileError(path, "PLY face element has no vertex index list");
  if (!plyIsInteger(face->props[size_t(iidx)].type))
    throw FileError(path, "PLY face indices are not integers");
  if (vert->count > std::numeric_limits<uint32_t>::max())
    throw FileError(path, "PLY declares more than 2^32-1 vertices");

  Mesh m;
  m.origin = h.origin;
  PlyBody body(path, data, h.body, h.format);
  for (const PlyElement& e : h.elements) {
    // Smallest record: every scalar, every list count (lists may be empty); ascii: 2 characters
    // a value. Refuses counts the file cannot hold before anything is allocated.
    size_t min_rec = 0;
    for (const PlyProperty& p : e.props)
      min_rec += h.format == PlyFormat::kAscii ? 2 : plySize(p.list ? p.count_type : p.type);
    if (min_rec == 0) continue;  // no properties: its records hold no data, whatever their count
    const std::string name = clean(e.name);
    if (e.count > (body.remaining() + 1) / min_rec)
      throw FileError(path, "PLY element '" + name + "' declares " + std::to_string(e.count) +
                                " records, more than the file holds (truncated?)");
    const bool is_vert = &e == vert, is_face = &e == face;
    if (is_vert) m.vertices.reserve(size_t(e.count));
    if (is_face) m.triangles.reserve(size_t(e.count));
    std::vector<int64_t> poly;
    for (uint64_t r = 0; r < e.count; ++r) {
      Point pt;
      for (size_t i = 0; i < e.props.size(); ++i) {
        const PlyProperty& p = e.props[i];
        if (!p.list) {
          const double v = body.next(p.type, name + " " + std::to_string(r));
          if (is_vert && (int(i) == ix || int(i) == iy || int(i) == iz)) {
            if (!std::isfinite(v) || std::fabs(v) > double(std::numeric_limits<float>::max()))
              throw FileError(path, "vertex " + std::to_string(r) + " has a non-finite coordinate");
            (int(i) == ix ? pt.x : int(i) == iy ? pt.y : pt.z) = float(v);
          }
          continue;
        }
        const double nd = body.next(p.count_type, name + " " + std::to_string(r));
        if (nd < 0) throw FileError(path, name + " " + std::to_string(r) + ": negative list length");
        const size_t n = size_t(nd);
        if (h.format != PlyFormat::kAscii && n * plySize(p.type) > body.remaining())
          throw FileError(path, "truncated PLY data (in " + name + " " + std::to_string(r) + ")");
        const bool indices = is_face && int(i) == iidx;
        if (indices) poly.clear();
        for (size_t k = 0; k < n; ++k) {
          const double v = body.next(p.type, name + " " + std::to_string(r));
          if (indices) {
            if (!(v >= 0 && v < double(vert->count)))
              throw FileError(path, "face " + std::to_string(r) + ": vertex index " + std::to_string(int64_t(v)) +
                                        " out of range (" + std::to_string(vert->count) + " vertices)");
            poly.push_back(int64_t(v));
          }
        }
        if (indices) {
          if (poly.size() < 3)
            throw FileError(path, "face " + std::to_string(r) + " has " + std::to_string(poly.size()) + " vertices");
          for (size_t k = 1; k + 1 < poly.size(); ++k)
            m.triangles.push_back({uint32_t(poly[0]), uint32_t(poly[k]), uint32_t(poly[k + 1])});
        }
      }
      if (is_vert) m.vertices.push_back(pt);
    }
    if (!m.vertices.empty() && !m.triangles.empty() && is_face && vert < face) break;  // nothing else needed
  }
  return m;
}

bool plyHasFaces(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string head(kMaxPlyHeader + 1, '\0');
  in.read(&head[0], std::streamsize(head.size()));
  head.resize(size_t(in.gcount()));
  PlyHeader h;
  try {
    if (!parsePlyHeader(path, head, h, false)) return false;
  } catch (const Error&) {
    return false;
  }
  for (const PlyElement& e : h.elements)
    if (e.name == "face") return e.count > 0;
  return false;
}

}  // namespace terramap::io
