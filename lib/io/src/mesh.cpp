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
#include "ply_header.hpp"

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

using detail::PlyElement;
using detail::PlyFormat;
using detail::PlyHeader;
using detail::PlyProperty;
using detail::Ty;

constexpr size_t kMaxPlyHeader = 1 << 16;  ///< bytes plyHasFaces() reads

/// "comment origin X Y Z" (writeMeshPly's offset of the vertices), or zero.
Eigen::Vector3d meshOrigin(const std::string& path, const PlyHeader& h) {
  for (const std::string& c : h.comments) {
    const std::vector<std::string_view> t = splitBlankViews(c);
    if (t.size() != 4 || t[0] != "origin") continue;
    double v[3];
    for (int k = 0; k < 3; ++k)
      if (!parseDouble(t[size_t(1 + k)], v[k])) throw FileError(path, "PLY origin comment: bad number " + describeBadNumber(t[size_t(1 + k)]));
    return Eigen::Vector3d(v[0], v[1], v[2]);
  }
  return Eigen::Vector3d::Zero();
}

/// Sequential reader of the PLY body: binary (either byte order) or ascii tokens.
class PlyBody {
 public:
  PlyBody(const std::string& path, const std::string& data, size_t pos, PlyFormat f)
      : path_(path), d_(data), pos_(pos), f_(f) {}
  size_t remaining() const { return d_.size() - pos_; }

  /// Next value as double (exact for every integer type up to 32 bits).
  double next(Ty t, const std::string& what) {
    if (f_ == PlyFormat::Ascii) return nextAscii(t, what);
    const size_t n = detail::tySize(t);
    if (remaining() < n) throw FileError(path_, "truncated PLY data (in " + what + ")");
    unsigned char b[8];
    std::memcpy(b, d_.data() + pos_, n);
    pos_ += n;
    const bool swap = (f_ == PlyFormat::BinaryBE);
    if (swap)
      for (size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    switch (t) {
      case Ty::I8: { int8_t v; std::memcpy(&v, b, 1); return v; }
      case Ty::U8: return b[0];
      case Ty::I16: { int16_t v; std::memcpy(&v, b, 2); return v; }
      case Ty::U16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
      case Ty::I32: { int32_t v; std::memcpy(&v, b, 4); return v; }
      case Ty::U32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
      case Ty::F32: { float v; std::memcpy(&v, b, 4); return v; }
      case Ty::F64: { double v; std::memcpy(&v, b, 8); return v; }
      case Ty::Bool: case Ty::I64: case Ty::U64: break;  // not PLY types: parsePlyHeader never gives them
    }
    return 0;
  }

 private:
  double nextAscii(Ty t, const std::string& what) {
    while (pos_ < d_.size() && std::strchr(" \t\r\n", d_[pos_]) && d_[pos_] != '\0') ++pos_;
    if (pos_ >= d_.size()) throw FileError(path_, "truncated PLY data (in " + what + ")");
    size_t e = pos_;
    while (e < d_.size() && !(d_[e] == ' ' || d_[e] == '\t' || d_[e] == '\r' || d_[e] == '\n')) ++e;
    const std::string_view tok(d_.data() + pos_, e - pos_);
    pos_ = e;
    if (!detail::isFloatTy(t)) {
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
  const PlyHeader h = detail::parsePlyHeader(path, data);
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
  if (!!detail::isFloatTy(face->props[size_t(iidx)].type))
    throw FileError(path, "PLY face indices are not integers");
  if (vert->count > std::numeric_limits<uint32_t>::max())
    throw FileError(path, "PLY declares more than 2^32-1 vertices");

  Mesh m;
  m.origin = meshOrigin(path, h);
  PlyBody body(path, data, h.data_idx, h.format);
  for (const PlyElement& e : h.elements) {
    // Smallest record: every scalar, every list count (lists may be empty); ascii: 2 characters
    // a value. Refuses counts the file cannot hold before anything is allocated.
    size_t min_rec = 0;
    for (const PlyProperty& p : e.props)
      min_rec += h.format == PlyFormat::Ascii ? 2 : detail::tySize(p.list ? p.count_type : p.type);
    if (min_rec == 0) continue;  // no properties: its records hold no data, whatever their count
    const std::string name = detail::printable(e.name);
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
        if (h.format != PlyFormat::Ascii && n * detail::tySize(p.type) > body.remaining())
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
    h = detail::parsePlyHeader(path, head);
  } catch (const Error&) {
    return false;
  }
  for (const PlyElement& e : h.elements)
    if (e.name == "face") return e.count > 0;
  return false;
}

}  // namespace terramap::io
