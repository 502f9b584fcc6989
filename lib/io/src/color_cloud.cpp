// Coloured, labelled clouds: binary PLY and PCL PointXYZRGBL PCD (color_cloud.hpp).
#include "terramap/io/color_cloud.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"

namespace terramap::io {

namespace {

std::string lowerExtension(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

constexpr size_t kPlyRecord = 12 + 3 + 4;
constexpr size_t kPcdRecord = 12 + 4 + 4;

}  // namespace

void writeColorLabelCloud(const std::string& path, const std::vector<ColorLabelPoint>& points) {
  const std::string ext = lowerExtension(path);
  if (ext != "ply" && ext != "pcd")
    throw FileError(path, "unknown extension " + (ext.empty() ? std::string("(none)") : "." + ext) +
                              " (coloured clouds are written as .ply or .pcd)");
  const size_t n = points.size();
  std::string header;
  if (ext == "ply") {
    header = "ply\nformat binary_little_endian 1.0\ncomment terramap coloured labelled cloud\nelement vertex " +
             std::to_string(n) +
             "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
             "property uchar blue\nproperty uint label\nend_header\n";
  } else {
    header = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb label\nSIZE 4 4 4 4 4\n"
             "TYPE F F F U U\nCOUNT 1 1 1 1 1\nWIDTH " + std::to_string(n) +
             "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA binary\n";
  }
  const size_t rec = ext == "ply" ? kPlyRecord : kPcdRecord;
  AtomicFile file(path);
  std::FILE* f = std::fopen(file.tmpPath().c_str(), "wb");
  if (!f) throw FileError(path, "cannot create temporary file " + file.tmpPath() + ": " + std::strerror(errno));
  bool ok = std::fwrite(header.data(), 1, header.size(), f) == header.size();
  constexpr size_t kChunk = 1 << 15;
  std::vector<unsigned char> buf(std::min(n, kChunk) * rec);
  for (size_t start = 0; ok && start < n; start += kChunk) {  // little-endian host (x86-64, aarch64)
    const size_t m = std::min(kChunk, n - start);
    for (size_t i = 0; i < m; ++i) {
      const ColorLabelPoint& p = points[start + i];
      unsigned char* o = &buf[i * rec];
      std::memcpy(o, &p.x, 4);
      std::memcpy(o + 4, &p.y, 4);
      std::memcpy(o + 8, &p.z, 4);
      if (ext == "ply") {
        o[12] = p.r;
        o[13] = p.g;
        o[14] = p.b;
        std::memcpy(o + 15, &p.label, 4);
      } else {
        const uint32_t rgba = (0xFFu << 24) | (uint32_t(p.r) << 16) | (uint32_t(p.g) << 8) | uint32_t(p.b);
        std::memcpy(o + 12, &rgba, 4);
        std::memcpy(o + 16, &p.label, 4);
      }
    }
    ok = std::fwrite(buf.data(), 1, m * rec, f) == m * rec;
  }
  const int err = errno;
  if (std::fclose(f) != 0 || !ok)
    throw FileError(path, std::string("write error: ") + std::strerror(ok ? errno : err));
  file.commit();
}

std::vector<ColorLabelPoint> readColorLabelCloud(const std::string& path) {
  const std::string ext = lowerExtension(path);
  if (ext != "ply" && ext != "pcd")
    throw FileError(path, "unknown extension (coloured clouds are read from .ply or .pcd)");
  ReadOptions opt;
  opt.origin_threshold = 0;  // coordinates as stored
  const Scan scan = readScan(path, opt);
  const size_t n = scan.size();
  std::vector<ColorLabelPoint> out(n);
  for (size_t i = 0; i < n; ++i) {
    out[i].x = scan.points[i].x;
    out[i].y = scan.points[i].y;
    out[i].z = scan.points[i].z;
  }
  auto field = [&](const std::string& name, bool required) {
    try {
      return readScanField(path, name);
    } catch (const FileError&) {
      if (required) throw;
      return std::vector<uint32_t>();
    }
  };
  if (ext == "ply") {
    const auto r = field("red", true), g = field("green", true), b = field("blue", true);
    for (size_t i = 0; i < n; ++i) {
      out[i].r = uint8_t(r[i]);
      out[i].g = uint8_t(g[i]);
      out[i].b = uint8_t(b[i]);
    }
  } else {
    auto rgb = field("rgb", false);
    if (rgb.empty()) rgb = field("rgba", true);
    for (size_t i = 0; i < n; ++i) {
      out[i].r = uint8_t(rgb[i] >> 16);
      out[i].g = uint8_t(rgb[i] >> 8);
      out[i].b = uint8_t(rgb[i]);
    }
  }
  const auto label = field("label", false);
  if (label.size() == n)
    for (size_t i = 0; i < n; ++i) out[i].label = label[i];
  return out;
}

}  // namespace terramap::io
