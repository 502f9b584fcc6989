// File formats without PCL: KITTI .bin, .label, text files, atomic writes, the PCD / PLY writers,
// and the readScan() dispatch. PCD / PLY reading lives in cloud_io.cpp.
#include "terramap/io/io.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <unordered_set>

#include "cloud_io.hpp"
#include "las.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "terramap::io writes little-endian binary files and assumes a little-endian host"
#endif

namespace terramap::io {

namespace fs = std::filesystem;

std::string resolvedPath(const std::string& path) {
  std::error_code ec;
  fs::path a = fs::absolute(path, ec);
  if (ec) a = fs::path(path);
  fs::path c = fs::weakly_canonical(a, ec);
  if (ec) c = a;
  std::string s = c.lexically_normal().string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

std::string pathKind(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (st.type() == fs::file_type::not_found || ec) return "";
  switch (st.type()) {
    case fs::file_type::regular: return "a file";
    case fs::file_type::directory: return "a folder";
    case fs::file_type::fifo: return "a FIFO (named pipe)";
    case fs::file_type::socket: return "a socket";
    case fs::file_type::character:
    case fs::file_type::block: return "a device";
    default: return "not a regular file";
  }
}

std::string notRegularFileReason(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (st.type() == fs::file_type::not_found) {
    std::error_code ec2;
    return fs::is_symlink(fs::symlink_status(path, ec2)) ? "cannot open: no such file (a broken link)"
                                                          : "cannot open: no such file";
  }
  if (ec) return "cannot open: " + ec.message();
  const std::string kind = pathKind(path);
  if (kind == "a file") return "";
  if (kind == "a folder") return "is a folder, not a file";
  if (kind == "not a regular file") return "cannot open: not a regular file";
  return "is " + kind + ", not a regular file";
}

void requireRegularFile(const std::string& path) {
  const std::string why = notRegularFileReason(path);
  if (!why.empty()) throw FileError(path, why);
}

namespace detail {

uint64_t checkReadable(const std::string& path) {
  requireRegularFile(path);
  std::error_code ec;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
  std::fclose(f);
  const uint64_t size = fs::file_size(path, ec);
  if (ec) throw FileError(path, "cannot read the file size: " + ec.message());
  return size;
}

}  // namespace detail

namespace {

using detail::checkReadable;

/// Lowercase extension without the dot ("" when none).
std::string extensionOf(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  if (!e.empty() && e[0] == '.') e.erase(0, 1);
  std::transform(e.begin(), e.end(), e.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

std::string describeExtension(const std::string& ext) {
  return ext.empty() ? std::string("no extension") : "unknown extension '." + ext + "'";
}

/// RAII FILE* for reading.
struct InFile {
  std::FILE* f = nullptr;
  explicit InFile(const std::string& path) : f(std::fopen(path.c_str(), "rb")) {
    if (!f) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
  }
  ~InFile() {
    if (f) std::fclose(f);
  }
  InFile(const InFile&) = delete;
  InFile& operator=(const InFile&) = delete;
};

/// Reads exactly `size` bytes of `path` into `out` (one fread).
void readExactly(const std::string& path, void* out, uint64_t size) {
  InFile in(path);
  if (size > 0 && std::fread(out, 1, size, in.f) != size)
    throw FileError(path, std::string("read error: ") +
                              (std::ferror(in.f) ? std::strerror(errno) : "file shrank while reading"));
}

/// Writes a sequence of byte blocks atomically to `path`.
class AtomicWriter {
 public:
  explicit AtomicWriter(const std::string& path) : file_(path) {
    f_ = std::fopen(file_.tmpPath().c_str(), "wb");
    if (!f_)
      throw FileError(path, "cannot create temporary file " + file_.tmpPath() + ": " +
                                std::strerror(errno));
  }
  ~AtomicWriter() {
    if (f_) std::fclose(f_);
  }
  AtomicWriter(const AtomicWriter&) = delete;
  AtomicWriter& operator=(const AtomicWriter&) = delete;

  void write(const void* data, size_t n) {
    if (n > 0 && std::fwrite(data, 1, n, f_) != n)
      throw FileError(file_.path(), std::string("write error: ") + std::strerror(errno));
  }
  void write(const std::string& s) { write(s.data(), s.size()); }

  void commit() {
    std::FILE* f = f_;
    f_ = nullptr;
    if (std::fclose(f) != 0)
      throw FileError(file_.path(), std::string("write error: ") + std::strerror(errno));
    file_.commit();
  }

 private:
  AtomicFile file_;
  std::FILE* f_ = nullptr;
};

std::string fmt17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

/// "origin X Y Z" from a header comment of a .pcd ("# origin ...") or .ply ("comment origin ...")
/// written by writeLabeledCloud(); zero when absent.
Eigen::Vector3d readOriginComment(const std::string& path, const std::string& ext) {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return origin;
  char buf[8192];
  const size_t n = std::fread(buf, 1, sizeof(buf) - 1, f);
  std::fclose(f);
  buf[n] = '\0';
  const std::string prefix = ext == "pcd" ? "#" : "comment";
  const char* end_marker = ext == "pcd" ? "DATA" : "end_header";
  const char* line = buf;
  while (line < buf + n) {
    const char* nl = static_cast<const char*>(std::memchr(line, '\n', buf + n - line));
    const std::string l(line, nl ? nl : buf + n);
    if (l.compare(0, std::strlen(end_marker), end_marker) == 0) break;
    if (l.compare(0, prefix.size(), prefix) == 0) {
      const char* p = l.c_str() + prefix.size();
      while (*p == ' ' || *p == '\t') ++p;
      if (std::strncmp(p, "origin ", 7) == 0) {
        p += 7;
        char* e = nullptr;
        double v[3];
        bool ok = true;
        for (double& x : v) {
          x = std::strtod(p, &e);
          if (e == p) ok = false;
          p = e;
        }
        if (ok && std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]))
          origin = Eigen::Vector3d(v[0], v[1], v[2]);
      }
    }
    if (!nl) break;
    line = nl + 1;
  }
  return origin;
}

/// KITTI .bin as stored (no origin shift).
Scan readBinRaw(const std::string& path) {
  const uint64_t size = checkReadable(path);
  if (size % sizeof(Point) != 0)
    throw FileError(path, "size " + std::to_string(size) +
                              " is not a multiple of 16 bytes (KITTI .bin: float32 x y z intensity)");
  if (size == 0) throw FileError(path, "no points");
  Scan scan;
  scan.points.resize(size / sizeof(Point));
  readExactly(path, scan.points.data(), size);
  scan.has_intensity = true;
  return scan;
}

/// The shift ReadOptions asks for, from coordinates x(i), y(i) (finite values only).
template <typename GetX, typename GetY>
Eigen::Vector3d originShift(size_t n, GetX x, GetY y, const ReadOptions& opt) {
  if (!(opt.origin_threshold > 0.0)) return Eigen::Vector3d::Zero();
  // Fast branch-free test first (NaN compares false, infinities are left out); the minima only
  // when a shift is needed.
  const double t = opt.origin_threshold, big = std::numeric_limits<double>::max();
  bool large = false;
  for (size_t i = 0; i < n; ++i) {
    const double ax = std::fabs(x(i)), ay = std::fabs(y(i));
    large |= ((ax > t) & (ax <= big)) | ((ay > t) & (ay <= big));
  }
  if (!large) return Eigen::Vector3d::Zero();
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
  for (size_t i = 0; i < n; ++i) {
    const double xi = x(i), yi = y(i);
    if (std::isfinite(xi)) min_x = std::min(min_x, xi);
    if (std::isfinite(yi)) min_y = std::min(min_y, yi);
  }
  return Eigen::Vector3d(std::isfinite(min_x) ? std::floor(min_x) : 0.0,
                         std::isfinite(min_y) ? std::floor(min_y) : 0.0, 0.0);
}

/// Points read as double (PCD, PLY, LAS) as a Scan, shifted as ReadOptions asks (the shift in
/// scan.origin). `intensity` empty: none.
Scan scanFromXyz(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z,
                 const std::vector<float>& intensity, const ReadOptions& opt) {
  const size_t n = x.size();
  const Eigen::Vector3d shift = originShift(
      n, [&](size_t i) { return x[i]; }, [&](size_t i) { return y[i]; }, opt);
  const bool has_intensity = !intensity.empty();
  Scan scan;
  scan.points.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Point& p = scan.points[i];
    p.x = static_cast<float>(x[i] - shift.x());
    p.y = static_cast<float>(y[i] - shift.y());
    p.z = static_cast<float>(z[i]);
    p.intensity = has_intensity ? intensity[i] : 0.f;
  }
  scan.has_intensity = has_intensity;
  scan.origin = shift;
  return scan;
}

std::vector<float> readXyzFloat(const std::string& path) {
  const std::string ext = extensionOf(path);
  if (ext == "bin") {
    const Scan s = readBinRaw(path);
    std::vector<float> out(3 * s.size());
    for (size_t i = 0; i < s.size(); ++i) {
      out[3 * i] = s.points[i].x;
      out[3 * i + 1] = s.points[i].y;
      out[3 * i + 2] = s.points[i].z;
    }
    return out;
  }
  if (ext == "pcd" || ext == "ply") return detail::readPclXyzFloat(path, ext);
  checkReadable(path);
  throw FileError(path, describeExtension(ext) + " (expected .bin, .pcd or .ply)");
}

struct XyzKey {
  uint32_t b[3];
  bool operator==(const XyzKey& o) const {
    return b[0] == o.b[0] && b[1] == o.b[1] && b[2] == o.b[2];
  }
};
struct XyzHash {
  size_t operator()(const XyzKey& k) const {
    uint64_t h = 0x9E3779B97F4A7C15ull;
    for (uint32_t v : k.b) {
      h ^= v + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
      h *= 0xBF58476D1CE4E5B9ull;
    }
    return static_cast<size_t>(h ^ (h >> 31));
  }
};

XyzKey keyOf(const float* p) {
  XyzKey k;
  std::memcpy(k.b, p, sizeof(k.b));
  return k;
}

bool finite3(const float* p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Reading

Scan scanFromDoubles(const double* xyz, size_t n, size_t cols, const ReadOptions& opt) {
  require(cols >= 3, "scanFromDoubles: need at least x y z");
  const Eigen::Vector3d shift = originShift(
      n, [&](size_t i) { return xyz[cols * i]; }, [&](size_t i) { return xyz[cols * i + 1]; }, opt);
  Scan scan;
  scan.points.resize(n);
  scan.has_intensity = cols >= 4;
  for (size_t i = 0; i < n; ++i) {
    const double* q = xyz + cols * i;
    scan.points[i] = Point{static_cast<float>(q[0] - shift.x()), static_cast<float>(q[1] - shift.y()),
                           static_cast<float>(q[2]), cols >= 4 ? static_cast<float>(q[3]) : 0.f};
  }
  scan.origin = shift;
  return scan;
}

/// Multiplies x y and z by the ReadOptions' unit scales (nothing when both are 1).
static void scaleUnits(std::vector<double>& x, std::vector<double>& y, std::vector<double>& z, const ReadOptions& opt) {
  if (opt.scale_xy != 1.0)
    for (size_t i = 0; i < x.size(); ++i) x[i] *= opt.scale_xy, y[i] *= opt.scale_xy;
  if (opt.scale_z != 1.0)
    for (double& v : z) v *= opt.scale_z;
}

Scan readScan(const std::string& path, const ReadOptions& opt) {
  if (!(opt.scale_xy > 0) || !(opt.scale_z > 0) || !std::isfinite(opt.scale_xy) || !std::isfinite(opt.scale_z))
    throw Error("readScan: unit scales must be finite and > 0");
  const std::string ext = extensionOf(path);
  if (ext == "bin") {
    Scan scan = readBinRaw(path);
    auto& pts = scan.points;
    if (opt.scale_xy != 1.0 || opt.scale_z != 1.0)
      for (Point& p : pts) {
        p.x = float(double(p.x) * opt.scale_xy);
        p.y = float(double(p.y) * opt.scale_xy);
        p.z = float(double(p.z) * opt.scale_z);
      }
    const Eigen::Vector3d shift = originShift(
        pts.size(), [&](size_t i) { return double(pts[i].x); },
        [&](size_t i) { return double(pts[i].y); }, opt);
    if (shift.x() != 0.0 || shift.y() != 0.0) {
      for (Point& p : pts) {
        p.x = static_cast<float>(double(p.x) - shift.x());
        p.y = static_cast<float>(double(p.y) - shift.y());
      }
    }
    scan.origin = shift;
    return scan;
  }
  if (ext == "las" || ext == "laz") {
    detail::LasXyzi raw = detail::readLasXyzi(path);
    scaleUnits(raw.x, raw.y, raw.z, opt);
    Scan scan = scanFromXyz(raw.x, raw.y, raw.z, raw.intensity, opt);
    scan.has_intensity = true;  // LAS always has an intensity field
    return scan;
  }
  if (ext == "pcd" || ext == "ply") {
    detail::RawCloud raw = detail::readPclFile(path, ext);
    if (raw.size() == 0) throw FileError(path, "no points");
    scaleUnits(raw.x, raw.y, raw.z, opt);
    Scan scan = scanFromXyz(raw.x, raw.y, raw.z, raw.has_intensity ? raw.intensity : std::vector<float>{}, opt);
    const Eigen::Vector3d oc = readOriginComment(path, ext);
    scan.origin += Eigen::Vector3d(oc.x() * opt.scale_xy, oc.y() * opt.scale_xy, oc.z() * opt.scale_z);
    scan.rows = size_t(raw.rows);
    return scan;
  }
  checkReadable(path);
  throw FileError(path, describeExtension(ext) + " (expected .bin, .pcd, .ply, .las or .laz)");
}

std::vector<uint32_t> readLabelFile(const std::string& path, size_t expected_count) {
  const uint64_t size = checkReadable(path);
  if (size % 4 != 0)
    throw FileError(path, "size " + std::to_string(size) +
                              " is not a multiple of 4 bytes (.label: uint32 a point)");
  std::vector<uint32_t> labels(size / 4);
  readExactly(path, labels.data(), size);
  if (expected_count > 0 && labels.size() != expected_count)
    throw FileError(path, std::to_string(labels.size()) + " labels, scan has " +
                              std::to_string(expected_count) + " points");
  return labels;
}

std::vector<uint32_t> readScanField(const std::string& path, const std::string& field) {
  const std::string ext = extensionOf(path);
  if (ext == "las" || ext == "laz") return detail::readLasField(path, field);
  if (ext != "pcd" && ext != "ply") {
    checkReadable(path);
    throw FileError(path, describeExtension(ext) + " (fields are read from .pcd or .ply)");
  }
  std::vector<uint32_t> v = detail::readPclField(path, ext, field);
  if (v.empty()) throw FileError(path, "no points");
  return v;
}

std::vector<uint32_t> readGroundPointList(const std::string& all_path,
                                          const std::string& ground_path) {
  const std::vector<float> all = readXyzFloat(all_path);
  if (all.empty()) throw FileError(all_path, "no points");
  const std::vector<float> ground = readXyzFloat(ground_path);
  std::unordered_set<XyzKey, XyzHash> set;
  set.reserve(ground.size() / 3);
  for (size_t i = 0; i < ground.size(); i += 3)
    if (finite3(&ground[i])) set.insert(keyOf(&ground[i]));
  std::vector<uint32_t> out(all.size() / 3, 0u);
  for (size_t i = 0; i < out.size(); ++i) {
    const float* p = &all[3 * i];
    out[i] = (finite3(p) && set.count(keyOf(p))) ? 1u : 0u;
  }
  return out;
}

std::string readTextFile(const std::string& path) {
  const uint64_t size = checkReadable(path);
  InFile in(path);
  std::string text;
  text.resize(size);
  const size_t got = size > 0 ? std::fread(&text[0], 1, size, in.f) : 0;
  if (std::ferror(in.f)) throw FileError(path, std::string("read error: ") + std::strerror(errno));
  text.resize(got);
  // The file may have grown since the size was taken (or be a pseudo file): read the rest.
  char buf[4096];
  size_t k;
  while ((k = std::fread(buf, 1, sizeof(buf), in.f)) > 0) text.append(buf, k);
  if (std::ferror(in.f)) throw FileError(path, std::string("read error: ") + std::strerror(errno));
  return text;
}

// ---------------------------------------------------------------------------------------------
// Writing

namespace detail {

void writeFileAtomically(const std::string& path, const void* data, size_t size) {
  AtomicWriter w(path);
  w.write(data, size);
  w.commit();
}

}  // namespace detail

void writeTextFile(const std::string& path, const std::string& text) {
  AtomicWriter w(path);
  w.write(text);
  w.commit();
}

void writeBin(const std::string& path, const Scan& scan) {
  AtomicWriter w(path);
  w.write(scan.points.data(), scan.points.size() * sizeof(Point));
  w.commit();
}

void writeLabelFile(const std::string& path, const std::vector<uint32_t>& labels) {
  AtomicWriter w(path);
  w.write(labels.data(), labels.size() * sizeof(uint32_t));
  w.commit();
}

void writeLabeledCloud(const std::string& path, const Scan& scan,
                       const std::vector<uint32_t>& labels) {
  const std::string ext = extensionOf(path);
  if (ext != "pcd" && ext != "ply")
    throw FileError(path, describeExtension(ext) + " (clouds are written as .pcd or .ply)");
  if (!labels.empty() && labels.size() != scan.size())
    throw FileError(path, std::to_string(labels.size()) + " labels, scan has " +
                              std::to_string(scan.size()) + " points");
  const bool with_label = !labels.empty();
  const size_t n = scan.size();
  const std::string origin = "origin " + fmt17(scan.origin.x()) + " " + fmt17(scan.origin.y()) +
                             " " + fmt17(scan.origin.z());
  std::string header;
  if (ext == "pcd") {
    header = "# .PCD v0.7 - Point Cloud Data file format\n# " + origin + "\nVERSION 0.7\n";
    header += with_label ? "FIELDS x y z intensity label\nSIZE 4 4 4 4 4\nTYPE F F F F U\n"
                           "COUNT 1 1 1 1 1\n"
                         : "FIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n";
    header += "WIDTH " + std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
              std::to_string(n) + "\nDATA binary\n";
  } else {
    header = "ply\nformat binary_little_endian 1.0\ncomment " + origin + "\nelement vertex " +
             std::to_string(n) +
             "\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\n";
    if (with_label) header += "property uint label\n";
    header += "end_header\n";
  }
  AtomicWriter w(path);
  w.write(header);
  if (!with_label) {
    w.write(scan.points.data(), n * sizeof(Point));
  } else {
    constexpr size_t kRec = sizeof(Point) + sizeof(uint32_t);
    constexpr size_t kChunk = 1 << 16;  // points a block
    std::vector<unsigned char> buf(std::min(n, kChunk) * kRec);
    for (size_t start = 0; start < n; start += kChunk) {
      const size_t m = std::min(kChunk, n - start);
      for (size_t i = 0; i < m; ++i) {
        std::memcpy(&buf[i * kRec], &scan.points[start + i], sizeof(Point));
        std::memcpy(&buf[i * kRec + sizeof(Point)], &labels[start + i], sizeof(uint32_t));
      }
      w.write(buf.data(), m * kRec);
    }
  }
  w.commit();
}

bool naturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      size_t is = i, js = j;  // skip leading zeros
      while (is + 1 < ie && a[is] == '0') ++is;
      while (js + 1 < je && b[js] == '0') ++js;
      if (ie - is != je - js) return ie - is < je - js;
      const int c = a.compare(is, ie - is, b, js, je - js);
      if (c != 0) return c < 0;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
      ++i;
      ++j;
    }
  }
  if ((a.size() - i) != (b.size() - j)) return a.size() - i < b.size() - j;
  return a < b;
}

std::vector<std::string> listFiles(const std::string& folder, const std::vector<std::string>& exts) {
  namespace fs = std::filesystem;
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    throwIfInterrupted();  // a folder of a million entries, on a slow file system
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    std::string ext = it->path().extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (!exts.empty() && std::find(exts.begin(), exts.end(), ext) == exts.end()) continue;
    std::error_code dir_ec;
    if (exts.empty() && fs::is_directory(it->path(), dir_ec)) continue;  // every file: not the sub-folders
    // A FIFO, folder, device, broken link or link loop named like a frame is reported, not
    // dropped (a sequence silently one frame short; opening a FIFO later would block).
    const std::string why = notRegularFileReason(it->path().string());
    if (!why.empty()) throw FileError(it->path().string(), why);
    names.push_back(name);
  }
  if (ec) throw FileError(folder, "cannot list the folder: " + ec.message());
  std::sort(names.begin(), names.end(), naturalLess);
  return names;
}

}  // namespace terramap::io
