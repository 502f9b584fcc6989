// Tests of the strict PCD / PLY reader (lib/io/src/cloud_io.cpp):
//  (a) clouds written by pcl::PCDWriter / pcl::PLYWriter read back with exactly PCL's values,
//  (b) every .pcd / .ply of data/scans and of the shared data compared with pcl::PCDReader /
//      pcl::PLYReader (skipped when absent),
//  (c) the hostile inputs of issue 13, one test per finding, each a FileError naming the file.
// Set TERRAMAP_CLOUD_SEED_DIR to a folder to also save every hostile file there (the seeds of
// tests/fuzz/regress/cloud/ were made that way).
#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "../../lib/io/src/cloud_io.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"
#include "test_util.hpp"

namespace terramap::io {
namespace {

namespace fs = std::filesystem;
using terramap::testing::TempDir;

// ---- helpers ---------------------------------------------------------------------------------

void writeRaw(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(f.good()) << path;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

template <typename T>
void append(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

/// Writes a hostile file into the test's folder (and into $TERRAMAP_CLOUD_SEED_DIR when set).
std::string hostile(const TempDir& dir, const std::string& name, const std::string& bytes) {
  const std::string p = dir / name;
  writeRaw(p, bytes);
  if (const char* seeds = std::getenv("TERRAMAP_CLOUD_SEED_DIR"))
    writeRaw(fs::path(seeds) / name, bytes);
  return p;
}

/// The message of the FileError thrown by fn; fails the test when nothing (or another type) is
/// thrown. Checks the message is one line starting with "<path>: ".
template <typename Fn>
std::string fileErrorOf(const std::string& path, Fn fn) {
  try {
    fn();
  } catch (const FileError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << ": expected FileError, got: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected FileError for " << path << ", nothing thrown";
  return {};
}

/// Every reader entry point refuses the file with a FileError naming it; returns readScan's
/// message.
std::string refused(const std::string& p) {
  const std::string msg = fileErrorOf(p, [&] { readScan(p); });
  fileErrorOf(p, [&] { readScanField(p, "label"); });
  fileErrorOf(p, [&] { readGroundPointList(p, p); });
  return msg;
}

#define EXPECT_HAS(msg, part) EXPECT_NE((msg).find(part), std::string::npos) << (msg)

void quietPcl() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }

std::string pcdHeader(const std::string& fields, const std::string& sizes, const std::string& types,
                      const std::string& counts, uint64_t w, uint64_t h, const std::string& data) {
  return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " +
         sizes + "\nTYPE " + types + "\nCOUNT " + counts + "\nWIDTH " + std::to_string(w) +
         "\nHEIGHT " + std::to_string(h) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(w * h) + "\nDATA " + data + "\n";
}

std::string xyzHeader(uint64_t n, const std::string& data, const std::string& counts = "1 1 1") {
  return pcdHeader("x y z", "4 4 4", "F F F", counts, n, 1, data);
}

std::string floats(std::initializer_list<float> v) {
  std::string s;
  for (float f : v) append<float>(s, f);
  return s;
}

/// A small x y z cloud written by pcl::PCDWriter::writeBinaryCompressed.
std::string pclCompressedXyz(const TempDir& dir, size_t n) {
  pcl::PointCloud<pcl::PointXYZ> c;
  c.resize(n);
  for (size_t i = 0; i < n; ++i) c[i] = pcl::PointXYZ(0.5f * i, -1.f * i, 2.f + i);
  const std::string p = dir / "pcl_compressed_src.pcd";
  pcl::PCDWriter w;
  EXPECT_EQ(w.writeBinaryCompressed(p, c), 0);
  return slurp(p);
}

std::string replaceOnce(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

std::string plyHeader(const std::string& format, const std::string& vertex_count,
                      const std::string& more = "") {
  return "ply\nformat " + format + " 1.0\ncomment hostile\nelement vertex " + vertex_count +
         "\nproperty float x\nproperty float y\nproperty float z\n" + more + "end_header\n";
}

// ---- comparison with PCL ----------------------------------------------------------------------

std::string extOf(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  if (!e.empty()) e.erase(0, 1);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

/// Value k of field f at point i of a PCL cloud, as double.
double pclValue(const pcl::PCLPointCloud2& c, const pcl::PCLPointField& f, size_t i, size_t k = 0) {
  const size_t row = i / c.width, col = i % c.width;
  const uint8_t* p = c.data.data() + row * c.row_step + col * c.point_step + f.offset +
                     k * pcl::getFieldSize(f.datatype);
  const auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof(v));
    return static_cast<double>(v);
  };
  using F = pcl::PCLPointField;
  switch (f.datatype) {
    case F::BOOL:
    case F::UINT8:
      return get(uint8_t());
    case F::INT8:
      return get(int8_t());
    case F::INT16:
      return get(int16_t());
    case F::UINT16:
      return get(uint16_t());
    case F::INT32:
      return get(int32_t());
    case F::UINT32:
      return get(uint32_t());
    case F::INT64:
      return get(int64_t());
    case F::UINT64:
      return get(uint64_t());
    case F::FLOAT32:
      return get(float());
    case F::FLOAT64:
      return get(double());
  }
  ADD_FAILURE() << "unknown PCL datatype " << int(f.datatype);
  return 0;
}

/// Same value bit for bit (-0 is not +0), any NaN matching any NaN.
bool sameValue(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

/// Reads `path` with pcl::PCDReader / PLYReader and with our reader; every scalar field must hold
/// the same values. Returns the number of fields compared.
/// `pcl_pads`: the file is a pcl::PLYWriter cloud that lost its non-finite points (obj_info
/// still names the full width) and PCL pads it with zero points: ours must be the points PCL read
/// before the padding.
size_t expectSameAsPcl(const std::string& path, const std::vector<std::string>& skip = {},
                       bool pcl_pads = false) {
  quietPcl();
  const std::string ext = extOf(path);
  pcl::PCLPointCloud2 c;
  const int rc = ext == "pcd" ? pcl::PCDReader().read(path, c) : pcl::PLYReader().read(path, c);
  EXPECT_EQ(rc, 0) << path << ": PCL cannot read it";
  if (rc != 0) return 0;
  const size_t n = size_t(c.width) * c.height;
  size_t compared = 0;
  for (const pcl::PCLPointField& f : c.fields) {
    if (f.name == "_" || f.count != 1) continue;
    if (std::find(skip.begin(), skip.end(), f.name) != skip.end()) continue;
    // pcl::PLYReader packs uchar red / green / blue (/ alpha) into one rgb / rgba field.
    if (ext == "ply" && (f.name == "rgb" || f.name == "rgba")) continue;
    std::vector<double> ours;
    try {
      ours = detail::readCloudFieldAsDouble(path, ext, f.name);
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << ": field " << f.name << ": " << e.what();
      continue;
    }
    if (pcl_pads) {
      EXPECT_LT(ours.size(), n) << path << " field " << f.name;
      for (size_t i = ours.size(); i < n; ++i)
        EXPECT_EQ(pclValue(c, f, i), 0.0) << path << " padding";
    } else {
      EXPECT_EQ(ours.size(), n) << path << " field " << f.name;
    }
    if (ours.size() > n || (!pcl_pads && ours.size() != n)) continue;
    size_t bad = 0;
    for (size_t i = 0; i < ours.size(); ++i) {
      const double theirs = pclValue(c, f, i);
      if (!sameValue(ours[i], theirs) && bad++ < 3)
        ADD_FAILURE() << path << " field " << f.name << " point " << i << ": ours " << ours[i]
                      << ", PCL " << theirs;
    }
    EXPECT_EQ(bad, 0u) << path << " field " << f.name;
    ++compared;
  }
  // x y z as float32 through readXyzFloat's path: float32 fields bit for bit (NaN payloads
  // included), others as the float of PCL's value.
  const char* const axes[3] = {"x", "y", "z"};
  const pcl::PCLPointField* fa[3] = {nullptr, nullptr, nullptr};
  for (int k = 0; k < 3; ++k)
    for (const auto& f : c.fields)
      if (f.name == axes[k]) fa[k] = &f;
  if (fa[0] && fa[1] && fa[2]) {
    const std::vector<float> xyz = detail::readPclXyzFloat(path, ext);
    if (!pcl_pads) {
      EXPECT_EQ(xyz.size(), 3 * n) << path;
    }
    size_t bad = 0;
    for (size_t i = 0; i < n && 3 * i + 2 < xyz.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        float want;
        if (fa[k]->datatype == pcl::PCLPointField::FLOAT32) {
          const size_t row = i / c.width, col = i % c.width;
          std::memcpy(&want, c.data.data() + row * c.row_step + col * c.point_step + fa[k]->offset,
                      4);
        } else {
          want = static_cast<float>(pclValue(c, *fa[k], i));
        }
        if (std::memcmp(&xyz[3 * i + k], &want, 4) != 0 &&
            !(std::isnan(want) && std::isnan(xyz[3 * i + k]) &&
              fa[k]->datatype != pcl::PCLPointField::FLOAT32))
          ++bad;
      }
    EXPECT_EQ(bad, 0u) << path << ": readPclXyzFloat differs from PCL";
  }
  if (ext == "pcd") {  // the field list, in file order ('_' padding included)
    std::vector<std::string> names;
    for (const auto& f : c.fields) names.push_back(f.name);
    try {
      EXPECT_EQ(detail::readPclFile(path, ext).field_names, names) << path;
    } catch (const FileError& e) {  // files without x y z
      EXPECT_NE(std::string(e.what()).find("missing x/y/z"), std::string::npos) << e.what();
    }
  }
  return compared;
}

struct FieldSpec {
  const char* name;
  uint8_t type;
  uint32_t count;
};

/// An organized `w` x `h` cloud with the given fields and awkward values: extremes, NaN, -0,
/// denormals, negatives.
pcl::PCLPointCloud2 awkwardCloud(const std::vector<FieldSpec>& spec, uint32_t w, uint32_t h) {
  pcl::PCLPointCloud2 c;
  uint32_t off = 0;
  for (const FieldSpec& s : spec) {
    pcl::PCLPointField f;
    f.name = s.name;
    f.datatype = s.type;
    f.count = s.count;
    f.offset = off;
    off += s.count * uint32_t(pcl::getFieldSize(s.type));
    c.fields.push_back(f);
  }
  c.width = w;
  c.height = h;
  c.point_step = off;
  c.row_step = off * w;
  c.is_dense = false;
  c.data.assign(size_t(c.row_step) * h, 0);
  const size_t n = size_t(w) * h;
  using F = pcl::PCLPointField;
  for (size_t i = 0; i < n; ++i) {
    for (const auto& f : c.fields) {
      for (uint32_t k = 0; k < f.count; ++k) {
        uint8_t* p =
            c.data.data() + i * c.point_step + f.offset + k * pcl::getFieldSize(f.datatype);
        const int64_t v = int64_t(i * 7 + k * 3) - 40;  // -40 .. 70
        const auto put = [p](auto x) { std::memcpy(p, &x, sizeof(x)); };
        const int pick = int((i + k) % 9);
        switch (f.datatype) {
          case F::INT8:
            put(int8_t(pick == 0 ? -128 : pick == 1 ? 127 : v));
            break;
          case F::UINT8:
            put(uint8_t(pick == 0 ? 255 : v & 0xff));
            break;
          case F::INT16:
            put(int16_t(pick == 0 ? -32768 : pick == 1 ? 32767 : v * 300));
            break;
          case F::UINT16:
            put(uint16_t(pick == 0 ? 65535 : (v + 40) * 900));
            break;
          case F::INT32:
            put(int32_t(pick == 0   ? std::numeric_limits<int32_t>::min()
                        : pick == 1 ? std::numeric_limits<int32_t>::max()
                                    : v * 100000));
            break;
          case F::UINT32:
            put(uint32_t(pick == 0 ? 4294967295u : uint32_t(v + 40) * 60000000u));
            break;
          case F::INT64:
            put(int64_t(pick == 0   ? std::numeric_limits<int64_t>::min()
                        : pick == 1 ? std::numeric_limits<int64_t>::max()
                                    : v * 123456789012345ll));
            break;
          case F::UINT64:
            put(uint64_t(pick == 0 ? std::numeric_limits<uint64_t>::max()
                                   : uint64_t(v + 40) * 987654321098765ull));
            break;
          case F::FLOAT32: {
            const float vals[] = {std::numeric_limits<float>::quiet_NaN(),
                                  std::numeric_limits<float>::max(),
                                  -0.f,
                                  1e-40f,
                                  -123.456f,
                                  0.1f * float(v),
                                  5274357.5f,
                                  1.17549435e-38f,
                                  -std::numeric_limits<float>::max()};
            put(vals[pick]);
            break;
          }
          case F::FLOAT64: {
            const double vals[] = {std::numeric_limits<double>::quiet_NaN(),
                                   1e300,
                                   -0.0,
                                   500123.123456789,
                                   -1.0 / 3.0,
                                   0.1 * double(v),
                                   5274357.987654321,
                                   1e-300,
                                   -2.5};
            put(vals[pick]);
            break;
          }
          default:
            break;
        }
      }
    }
  }
  return c;
}

// ---- (a) what PCL writes ---------------------------------------------------------------------

TEST(CloudReaderPcl, PcdWriterAllTypesAllEncodings) {
  quietPcl();
  TempDir dir("cloud_pcl_pcd");
  using F = pcl::PCLPointField;
  const pcl::PCLPointCloud2 c = awkwardCloud({{"x", F::FLOAT32, 1},
                                              {"y", F::FLOAT64, 1},
                                              {"z", F::FLOAT32, 1},
                                              {"intensity", F::UINT16, 1},
                                              {"i8", F::INT8, 1},
                                              {"u8", F::UINT8, 1},
                                              {"i16", F::INT16, 1},
                                              {"normal", F::FLOAT32, 3},
                                              {"i32", F::INT32, 1},
                                              {"label", F::UINT32, 1},
                                              {"i64", F::INT64, 1},
                                              {"u64", F::UINT64, 1},
                                              {"hist", F::UINT8, 5},
                                              {"d", F::FLOAT64, 1}},
                                             7, 3);
  pcl::PCDWriter w;
  const Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  const Eigen::Quaternionf orient = Eigen::Quaternionf::Identity();
  const std::string ascii = dir / "ascii.pcd", ascii17 = dir / "ascii17.pcd",
                    binary = dir / "binary.pcd", comp = dir / "compressed.pcd";
  ASSERT_EQ(w.writeASCII(ascii, c, origin, orient, 8), 0);
  ASSERT_EQ(w.writeASCII(ascii17, c, origin, orient, 17), 0);
  ASSERT_EQ(w.writeBinary(binary, c, origin, orient), 0);
  ASSERT_EQ(w.writeBinaryCompressed(comp, c, origin, orient), 0);
  // pcl::PCDReader reads int64 max / uint64 max of ascii files wrongly (via double): those two
  // fields are checked against the source cloud instead.
  for (const std::string& p : {ascii, ascii17})
    for (size_t fi : {size_t(10), size_t(11)}) {
      const std::vector<double> v = detail::readCloudFieldAsDouble(p, "pcd", c.fields[fi].name);
      ASSERT_EQ(v.size(), 21u);
      for (size_t i = 0; i < 21; ++i)
        EXPECT_EQ(v[i], pclValue(c, c.fields[fi], i)) << p << " " << i;
    }
  for (const std::string& p : {ascii, ascii17, binary, comp}) {
    const bool text = p == ascii || p == ascii17;
    // every field but the two with count > 1 (and the two above for ascii)
    EXPECT_EQ(expectSameAsPcl(
                  p, text ? std::vector<std::string>{"i64", "u64"} : std::vector<std::string>{}),
              text ? 10u : 12u)
        << p;
    // Fields with count > 1 are read past but not as scalars.
    const std::string msg =
        fileErrorOf(p, [&] { detail::readCloudFieldAsDouble(p, "pcd", "normal"); });
    EXPECT_HAS(msg, "field 'normal' has count 3");
  }
  // Binary encodings hold the values exactly: check against the source cloud too.
  for (const std::string& p : {binary, comp, ascii17}) {
    const std::vector<double> y = detail::readCloudFieldAsDouble(p, "pcd", "y");
    const std::vector<double> i64 = detail::readCloudFieldAsDouble(p, "pcd", "i64");
    ASSERT_EQ(y.size(), 21u);
    for (size_t i = 0; i < 21; ++i) {
      EXPECT_TRUE(sameValue(y[i], pclValue(c, c.fields[1], i))) << p << " y " << i;
      EXPECT_EQ(i64[i], pclValue(c, c.fields[10], i)) << p << " i64 " << i;
    }
  }
  // Through the public API: readScan / readScanField.
  const Scan s = readScan(binary, ReadOptions{0});
  ASSERT_EQ(s.size(), 21u);
  EXPECT_TRUE(s.has_intensity);
  EXPECT_EQ(s.points[0].intensity, 65535.f);
  EXPECT_EQ(s.points[2].intensity, 12600.f);
  EXPECT_EQ(readScanField(comp, "label"), readScanField(binary, "label"));
  EXPECT_EQ(readScanField(ascii, "label"), readScanField(binary, "label"));
}

TEST(CloudReaderPcl, PcdPointTypesAndOldHeaders) {
  quietPcl();
  TempDir dir("cloud_pcl_pcd_types");
  pcl::PointCloud<pcl::PointXYZRGBNormal> c;
  c.width = 4;
  c.height = 2;
  c.resize(8);
  for (size_t i = 0; i < c.size(); ++i) {
    c[i].x = 0.25f * float(i);
    c[i].y = -1.5f * float(i);
    c[i].z = i == 3 ? std::numeric_limits<float>::quiet_NaN() : 100.f + float(i);
    c[i].r = uint8_t(i * 30);
    c[i].g = 200;
    c[i].b = uint8_t(255 - i);
    c[i].normal_x = 1.f;
    c[i].curvature = 0.5f * float(i);
  }
  pcl::PCDWriter w;
  for (const char* name : {"a.pcd", "b.pcd", "c.pcd"}) {
    const std::string p = dir / name;
    const int rc = name[0] == 'a'   ? w.writeASCII(p, c)
                   : name[0] == 'b' ? w.writeBinary(p, c)
                                    : w.writeBinaryCompressed(p, c);
    ASSERT_EQ(rc, 0);
    EXPECT_GE(expectSameAsPcl(p), 8u) << p;
  }
  // Hand-written: PCD v0.5 (COLUMNS, no WIDTH / HEIGHT), '_' padding in ascii and binary.
  const std::string v5 = dir / "v5.pcd";
  writeRaw(
      v5,
      "VERSION .5\nCOLUMNS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n");
  EXPECT_EQ(expectSameAsPcl(v5), 3u);
  const std::string pa = dir / "pad_ascii.pcd";
  writeRaw(pa,
           "VERSION 0.7\nFIELDS x _ y z\nSIZE 4 1 8 4\nTYPE F U F F\nCOUNT 1 2 1 1\nWIDTH 2\n"
           "HEIGHT 1\nPOINTS 2\nDATA ascii\n1 0 0 2 3\n4 0 0 5.000000001 6\n");
  EXPECT_EQ(expectSameAsPcl(pa), 3u);
  const std::string pb = dir / "pad_binary.pcd";
  std::string f =
      "VERSION 0.7\nFIELDS x y z _\nSIZE 4 4 4 1\nTYPE F F F U\nCOUNT 1 1 1 4\nWIDTH 2\n"
      "HEIGHT 1\nPOINTS 2\nDATA binary\n";
  for (int i = 0; i < 2; ++i) {
    for (float v : {1.f + i, 2.f + i, 3.f + i}) append<float>(f, v);
    f += std::string(4, '\xff');
  }
  writeRaw(pb, f);
  EXPECT_EQ(expectSameAsPcl(pb), 3u);
}

TEST(CloudReaderPcl, PlyWriterAsciiAndBinary) {
  quietPcl();
  TempDir dir("cloud_pcl_ply");
  using F = pcl::PCLPointField;
  const std::vector<FieldSpec> spec = {{"x", F::FLOAT32, 1},    {"y", F::FLOAT64, 1},
                                       {"z", F::FLOAT32, 1},    {"intensity", F::UINT8, 1},
                                       {"i8", F::INT8, 1},      {"i16", F::INT16, 1},
                                       {"u16", F::UINT16, 1},   {"i32", F::INT32, 1},
                                       {"label", F::UINT32, 1}, {"d", F::FLOAT64, 1}};
  pcl::PLYWriter w;
  const Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  const Eigen::Quaternionf orient = Eigen::Quaternionf::Identity();
  size_t files = 0;
  for (uint32_t height : {1u, 3u}) {
    const pcl::PCLPointCloud2 c = awkwardCloud(spec, 6, height);
    for (bool binary : {false, true})
      for (bool camera : {false, true}) {
        const std::string p = dir / ("h" + std::to_string(height) + (binary ? "_bin" : "_ascii") +
                                     (camera ? "_cam" : "") + ".ply");
        ASSERT_EQ(w.write(p, c, origin, orient, binary, camera), 0) << p;
        // Without camera an unorganized cloud loses its point with x = NaN (PCL pads it back
        // with a (0, 0, 0) point; we read the 5 points the file holds).
        const std::string text = slurp(p);
        const bool lost =
            height == 1 && !camera && text.find("element vertex 5\n") != std::string::npos;
        EXPECT_EQ(lost, height == 1 && !camera && !binary) << p;
        EXPECT_EQ(expectSameAsPcl(p, {}, lost), spec.size()) << p;
        if (lost) {
          EXPECT_EQ(detail::readCloudFieldAsDouble(p, "ply", "x").size(), 5u);
        }
        ++files;
      }
  }
  EXPECT_EQ(files, 8u);
  // An organized cloud with NaN points written without camera: PCL writes only the valid
  // points and a range_grid; both readers restore the width x height grid.
  const std::string grid = dir / "h3_ascii.ply";
  EXPECT_NE(slurp(grid).find("element range_grid 18"), std::string::npos);
  EXPECT_EQ(detail::readCloudFieldAsDouble(grid, "ply", "x").size(), 18u);
  // Point types through the templated writer (rgb becomes red / green / blue).
  pcl::PointCloud<pcl::PointXYZRGB> rgb;
  rgb.resize(3);
  for (size_t i = 0; i < 3; ++i) {
    rgb[i].x = float(i);
    rgb[i].r = uint8_t(10 * i);
  }
  for (bool binary : {false, true}) {
    const std::string p = dir / (binary ? "rgb_bin.ply" : "rgb_ascii.ply");
    ASSERT_EQ(w.write(p, rgb, binary), 0);
    EXPECT_GE(expectSameAsPcl(p), 3u);
    EXPECT_EQ(readScanField(p, "red"), std::vector<uint32_t>({0, 10, 20}));
  }
}

TEST(CloudReaderPcl, PlyBigEndianAndFaces) {
  quietPcl();
  TempDir dir("cloud_pcl_ply_be");
  // The same cloud little and big endian, with a face list element between the vertices and a
  // trailing element.
  std::string le =
      "ply\nformat binary_little_endian 1.0\nobj_info hand made\nelement vertex 3\n"
      "property float x\nproperty double y\nproperty float z\nproperty short s\n"
      "property uint label\nelement face 2\nproperty list uchar int vertex_indices\n"
      "element extra 1\nproperty uint8 e\nend_header\n";
  std::string be = le;
  be.replace(be.find("binary_little_endian"), 20, "binary_big_endian");
  const auto putBoth = [&](auto v) {
    append(le, v);
    std::string b(reinterpret_cast<const char*>(&v), sizeof(v));
    std::reverse(b.begin(), b.end());
    be += b;
  };
  for (int i = 0; i < 3; ++i) {
    putBoth(float(i) + 0.5f);
    putBoth(-1e10 * i);
    putBoth(i == 1 ? std::numeric_limits<float>::quiet_NaN() : float(i) * 3.f);
    putBoth(int16_t(-300 * i));
    putBoth(uint32_t(4000000000u - i));
  }
  for (int f = 0; f < 2; ++f) {
    putBoth(uint8_t(3));
    for (int k = 0; k < 3; ++k) putBoth(int32_t((f + k) % 3));
  }
  putBoth(uint8_t(7));
  const std::string pl = dir / "le.ply", pb = dir / "be.ply";
  writeRaw(pl, le);
  writeRaw(pb, be);
  EXPECT_EQ(expectSameAsPcl(pl), 5u);
  EXPECT_EQ(expectSameAsPcl(pb), 5u);
  EXPECT_EQ(readScanField(pb, "label"),
            std::vector<uint32_t>({4000000000u, 3999999999u, 3999999998u}));
  // Cut inside the face lists: truncated.
  const std::string cut = dir / "cut.ply";
  writeRaw(cut, be.substr(0, be.size() - 6));
  EXPECT_HAS(refused(cut), "truncated");
}

// ---- (b) the real files ------------------------------------------------------------------------

TEST(CloudReaderPcl, EveryRealFileMatchesPcl) {
  std::vector<std::string> files;
  for (const std::string& root :
       {std::string(TERRAMAP_SOURCE_DIR) + "/data/scans", std::string(TERRAMAP_SHARED_DATA)}) {
    std::error_code ec;
    if (!fs::is_directory(root, ec)) continue;
    for (auto it = fs::recursive_directory_iterator(root, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      const std::string e = extOf(it->path().string());
      if (it->is_regular_file() && (e == "pcd" || e == "ply")) files.push_back(it->path().string());
    }
  }
  if (files.empty()) GTEST_SKIP() << "no .pcd / .ply in data/scans or the shared data";
  std::sort(files.begin(), files.end());
  for (const std::string& f : files) {
    const size_t fields = expectSameAsPcl(f);
    EXPECT_GE(fields, 3u) << f;
    std::cout << "[ pcl ] " << f << ": " << fields << " fields identical\n";
  }
}

// ---- (c) hostile inputs, issue 13 ------------------------------------------------------------

// 1. SIZE x COUNT overflowing 32 bits (pcl::PCDReader segfaulted), and negative counts.
TEST(CloudReaderHostile, PcdCountOverflow) {
  quietPcl();
  TempDir dir("cloud_hostile_count");
  const std::string comp = pclCompressedXyz(dir, 10);
  const std::string pts = floats({1, 2, 3, 4, 5, 6});
  const std::vector<std::pair<std::string, std::string>> files = {
      {"pcd_count_overflow_compressed.pcd",
       replaceOnce(comp, "COUNT 1 1 1\n", "COUNT 1 1 1073741825\n")},
      {"pcd_count_overflow_binary.pcd", xyzHeader(2, "binary", "1 1 1073741825") + pts},
      {"pcd_count_overflow_ascii.pcd", xyzHeader(2, "ascii", "1 1 1073741825") + "1 2 3\n4 5 6\n"},
      {"pcd_count_negative_compressed.pcd", replaceOnce(comp, "COUNT 1 1 1\n", "COUNT 1 1 -1\n")},
      {"pcd_count_negative_binary.pcd", xyzHeader(2, "binary", "-1 1 1") + pts},
      {"pcd_count_zero_binary.pcd", xyzHeader(2, "binary", "1 0 1") + pts},
      {"pcd_count_2pow64_binary.pcd", xyzHeader(2, "binary", "1 1 4611686018427387905") + pts},
  };
  for (const auto& [name, bytes] : files) {
    const std::string p = hostile(dir, name, bytes);
    refused(p);
  }
  EXPECT_HAS(refused(dir / "pcd_count_negative_binary.pcd"), "COUNT '-1' of field 'x'");
  EXPECT_HAS(refused(dir / "pcd_count_overflow_binary.pcd"), "truncated");
  EXPECT_HAS(refused(dir / "pcd_count_2pow64_binary.pcd"), "overflows");
  // The finding as reported: the real ISPRS sample with its COUNT line edited.
  const std::string real = std::string(TERRAMAP_SOURCE_DIR) + "/data/scans/samp11-utm.pcd";
  if (fs::exists(real)) {
    const std::string p = dir / "c.pcd";
    writeRaw(p, replaceOnce(slurp(real), "\nCOUNT 1 1 1\n", "\nCOUNT 1 1 1073741825\n"));
    EXPECT_HAS(refused(p), "corrupt: binary_compressed PCD unpacks to 456120 bytes");
  }
}

// 2. A PLY vertex count of 2^32 or more (PCL aborted on an assertion).
TEST(CloudReaderHostile, PlyVertexCountOver32Bits) {
  TempDir dir("cloud_hostile_ply32");
  const std::string pts = floats({1, 2, 3, 4, 5, 6});
  for (const char* n : {"4294967296", "4294967297", "18446744073709551615"}) {
    const std::string suffix = std::string(n) == "4294967296"   ? "2pow32"
                               : std::string(n) == "4294967297" ? "2pow32p1"
                                                                : "2pow64m1";
    const std::string b = hostile(dir, "ply_vertex_" + suffix + "_binary.ply",
                                  plyHeader("binary_little_endian", n) + pts);
    EXPECT_HAS(refused(b), "truncated");
    const std::string a = hostile(dir, "ply_vertex_" + suffix + "_ascii.ply",
                                  plyHeader("ascii", n) + "1 2 3\n4 5 6\n");
    EXPECT_HAS(refused(a), "truncated");
  }
  const std::string over = hostile(dir, "ply_vertex_2pow64.ply",
                                   plyHeader("binary_little_endian", "18446744073709551616") + pts);
  EXPECT_HAS(refused(over), "count '18446744073709551616' is not a non-negative integer");
}

// 3. Size bombs: declared sizes are checked against the file before anything is allocated.
TEST(CloudReaderHostile, SizeBombsFailFast) {
  TempDir dir("cloud_hostile_bombs");
  // ~46 KB of data as in the finding, and ~1 KB for the other seeds.
  std::string ascii_body, binary_body;
  while (ascii_body.size() < 46000) ascii_body += "1.5 2.5 3.5\n";
  while (binary_body.size() < 46000) binary_body += floats({1.5f, 2.5f, 3.5f});
  const std::string ascii_1k = ascii_body.substr(0, 1200), binary_1k = binary_body.substr(0, 1200);
  const std::vector<std::pair<std::string, std::string>> files = {
      // ~46 KB declaring 5e8 points (7.8 GB in pcl::PCDReader)
      {"pcd_points_5e8_ascii.pcd", xyzHeader(500000000, "ascii") + ascii_body},
      {"pcd_points_5e8_binary.pcd", xyzHeader(500000000, "binary") + binary_body},
      // 4e9 points (std::bad_alloc in PCL)
      {"pcd_points_4e9_binary.pcd", xyzHeader(4000000000ull, "binary") + binary_1k},
      {"pcd_points_4e9_ascii.pcd", xyzHeader(4000000000ull, "ascii") + ascii_1k},
      // organized: WIDTH x HEIGHT = 5e8
      {"pcd_organized_5e8.pcd",
       pcdHeader("x y z", "4 4 4", "F F F", "1 1 1", 50000, 10000, "binary") + binary_1k},
      // PLY declaring 3e8 and 2e9 vertices
      {"ply_vertex_3e8_binary.ply", plyHeader("binary_little_endian", "300000000") + binary_1k},
      {"ply_vertex_3e8_ascii.ply", plyHeader("ascii", "300000000") + ascii_1k},
      {"ply_vertex_2e9_binary.ply", plyHeader("binary_big_endian", "2000000000") + binary_1k},
      // a face element declaring 1e12 lists after a good vertex element
      {"ply_face_1e12_binary.ply",
       plyHeader("binary_little_endian", "2",
                 "element face 1000000000000\nproperty list uchar int vertex_indices\n") +
           floats({1, 2, 3, 4, 5, 6}) + std::string(1000, '\0')},
  };
  for (const auto& [name, bytes] : files)
    EXPECT_HAS(refused(hostile(dir, name, bytes)), "truncated");

  // binary_compressed: 3e8 points whose uncompressed size (3.6e9) fits the uint32 of the block,
  // from a few compressed bytes.
  std::string comp = xyzHeader(300000000, "binary_compressed");
  append<uint32_t>(comp, 100);
  append<uint32_t>(comp, 3600000000u);
  comp += std::string(100, '\x1f');
  const std::string c = hostile(dir, "pcd_points_3e8_compressed.pcd", comp);
  EXPECT_HAS(refused(c), "LZF unpacks to at most 8800");
}

// 4. A DATA line without its keyword (vector::_M_range_check in PCL).
TEST(CloudReaderHostile, PcdDataLineWithoutType) {
  TempDir dir("cloud_hostile_data");
  const std::string head = xyzHeader(1, "ascii");
  const std::string bare = head.substr(0, head.rfind("DATA ascii\n"));
  for (const auto& [name, line] : std::vector<std::pair<std::string, std::string>>{
           {"pcd_data_no_type.pcd", "DATA\n1 2 3\n"},
           {"pcd_data_blank_type.pcd", "DATA \t\r\n1 2 3\n"},
           {"pcd_data_two_types.pcd", "DATA ascii binary\n1 2 3\n"},
           {"pcd_data_no_newline.pcd", "DATA ascii"}}) {
    const std::string p = hostile(dir, name, bare + line);
    refused(p);
  }
  EXPECT_HAS(refused(dir / "pcd_data_no_type.pcd"), "DATA line names no data type");
}

// 5. Strict numbers in ascii data: hex, negative unsigned, overflow, garbage, and text cut
//    inside the last number.
TEST(CloudReaderHostile, AsciiStrictNumbers) {
  TempDir dir("cloud_hostile_ascii");
  const std::string xyzl = pcdHeader("x y z label", "4 4 4 4", "F F F U", "1 1 1 1", 2, 1, "ascii");
  const std::string small =
      pcdHeader("x y z c s", "4 4 4 1 2", "F F F U I", "1 1 1 1 1", 2, 1, "ascii");
  const std::vector<std::tuple<std::string, std::string, std::string>> pcd = {
      {"pcd_ascii_hex.pcd", xyzHeader(2, "ascii") + "1 2 3\n4 0x1p3 6\n",
       "'0x1p3' is not a number"},
      {"pcd_ascii_negative_uint.pcd", xyzl + "1 2 3 4\n4 5 6 -5\n",
       "'-5' is out of range for uint32"},
      {"pcd_ascii_1e400.pcd", xyzHeader(2, "ascii") + "1 2 3\n4 1e400 6\n",
       "'1e400' is out of range"},
      {"pcd_ascii_1e39_float32.pcd", xyzHeader(2, "ascii") + "1 2 3\n4 1e39 6\n",
       "out of range for float32"},
      {"pcd_ascii_inf.pcd", xyzHeader(2, "ascii") + "1 2 3\ninf 5 6\n", "'inf' is not a number"},
      {"pcd_ascii_nan_uint.pcd", xyzl + "1 2 3 nan\n4 5 6 7\n", "'nan' is not a number"},
      {"pcd_ascii_real_uint.pcd", xyzl + "1 2 3 1.5\n4 5 6 7\n", "'1.5' is not an integer"},
      {"pcd_ascii_uint8_256.pcd", small + "1 2 3 255 -32768\n4 5 6 256 0\n",
       "'256' is out of range for uint8"},
      {"pcd_ascii_int16_32768.pcd", small + "1 2 3 255 32768\n4 5 6 0 0\n",
       "'32768' is out of range for int16"},
      {"pcd_ascii_trailing_garbage.pcd", xyzHeader(2, "ascii") + "1 2 3\n4 5 6x\n",
       "'6x' is not a number"},
      {"pcd_ascii_no_final_newline.pcd", xyzHeader(2, "ascii") + "1 2 3\n4 5 6",
       "does not end with a newline"},
      {"pcd_ascii_cut_in_number.pcd", xyzHeader(2, "ascii") + "1 2 3\n4 5 6.2",
       "does not end with a newline"},
  };
  for (const auto& [name, bytes, part] : pcd) EXPECT_HAS(refused(hostile(dir, name, bytes)), part);
  const std::string ply_int = "property int label\n";
  const std::vector<std::tuple<std::string, std::string, std::string>> ply = {
      {"ply_ascii_garbage.ply", plyHeader("ascii", "2") + "1 2 3\n4 abc 6\n",
       "'abc' is not a number"},
      {"ply_ascii_hex.ply", plyHeader("ascii", "2") + "1 2 3\n4 0x10 6\n",
       "'0x10' is not a number"},
      {"ply_ascii_1e400.ply", plyHeader("ascii", "2") + "1 2 3\n4 1e400 6\n", "out of range"},
      {"ply_ascii_nan_int.ply", plyHeader("ascii", "2", ply_int) + "1 2 3 4\n4 5 6 nan\n",
       "'nan' is not a number"},
      {"ply_ascii_negative_uchar_list.ply",
       plyHeader("ascii", "1", "element face 1\nproperty list uchar int vertex_indices\n") +
           "1 2 3\n-1 0\n",
       "list length '-1'"},
      {"ply_ascii_no_final_newline.ply", plyHeader("ascii", "2") + "1 2 3\n4 5 6",
       "does not end with a newline"},
      {"ply_ascii_short_line.ply", plyHeader("ascii", "2") + "1 2 3\n4 5\n", "too few"},
  };
  for (const auto& [name, bytes, part] : ply) EXPECT_HAS(refused(hostile(dir, name, bytes)), part);
  // NaN stays allowed in float fields (a missing return), also written "-nan" or "NaN".
  const std::string ok = dir / "nan_ok.pcd";
  writeRaw(ok, xyzl + "nan -nan NaN 4\n4 5 6 7\n");
  const Scan s = readScan(ok, ReadOptions{0});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_TRUE(std::isnan(s.points[0].x) && std::isnan(s.points[0].y) && std::isnan(s.points[0].z));
  EXPECT_EQ(readScanField(ok, "label"), std::vector<uint32_t>({4, 7}));
}

// 6. Fewer points declared than the file holds: the rest is data beyond the declared elements.
TEST(CloudReaderHostile, DataBeyondTheDeclaredPoints) {
  quietPcl();
  TempDir dir("cloud_hostile_extra");
  const std::string pts3 = floats({1, 2, 3, 4, 5, 6, 7, 8, 9});
  std::string comp = pclCompressedXyz(dir, 10);
  comp += "garbage";
  const std::vector<std::pair<std::string, std::string>> files = {
      {"pcd_binary_extra_points.pcd", xyzHeader(2, "binary") + pts3},
      {"pcd_binary_extra_byte.pcd", xyzHeader(3, "binary") + pts3 + "\n"},
      {"pcd_compressed_trailing_data.pcd", comp},
      {"ply_binary_extra_vertices.ply", plyHeader("binary_little_endian", "2") + pts3},
      {"ply_binary_extra_after_faces.ply",
       plyHeader("binary_little_endian", "3",
                 "element face 1\nproperty list uchar int vertex_indices\n") +
           pts3 + std::string("\x03\0\0\0\0\x01\0\0\0\x02\0\0\0", 13) + "x"},
      {"ply_ascii_extra_vertices.ply", plyHeader("ascii", "2") + "1 2 3\n4 5 6\n7 8 9\n"},
      {"ply_ascii_extra_value.ply", plyHeader("ascii", "2") + "1 2 3\n4 5 6 7\n"},
  };
  for (const auto& [name, bytes] : files) refused(hostile(dir, name, bytes));
  EXPECT_HAS(refused(dir / "pcd_binary_extra_points.pcd"), "data beyond the declared points");
  EXPECT_HAS(refused(dir / "ply_binary_extra_vertices.ply"), "data beyond the declared elements");
  EXPECT_HAS(refused(dir / "ply_ascii_extra_vertices.ply"),
             "data after the declared elements (line 11)");
  // The ascii PCD case (already refused before) and trailing blank lines (still fine).
  EXPECT_HAS(refused(hostile(dir, "pcd_ascii_extra_points.pcd",
                             xyzHeader(2, "ascii") + "1 2 3\n4 5 6\n7 8 9\n")),
             "3 data lines, header says 2 points");
  const std::string ok = dir / "ok.ply";
  writeRaw(ok, plyHeader("ascii", "2") + "1 2 3\n4 5 6\n\n \n");
  EXPECT_EQ(readScan(ok, ReadOptions{0}).size(), 2u);
}

// 7. Duplicate field names (PCL's '_' padding excepted).
TEST(CloudReaderHostile, DuplicateFieldNames) {
  TempDir dir("cloud_hostile_dup");
  const std::string p1 =
      hostile(dir, "pcd_duplicate_x.pcd",
              pcdHeader("x y z x", "4 4 4 4", "F F F F", "1 1 1 1", 1, 1, "ascii") + "1 2 3 4\n");
  EXPECT_HAS(refused(p1), "field 'x' appears twice in FIELDS");
  const std::string p2 = hostile(
      dir, "pcd_duplicate_label_binary.pcd",
      pcdHeader("x y z label label", "4 4 4 4 4", "F F F U U", "1 1 1 1 1", 1, 1, "binary") +
          floats({1, 2, 3, 0, 0}));
  EXPECT_HAS(refused(p2), "field 'label' appears twice");
  const std::string p3 = hostile(dir, "ply_duplicate_property.ply",
                                 plyHeader("ascii", "1", "property float x\n") + "1 2 3 4\n");
  EXPECT_HAS(refused(p3), "property 'x' appears twice in element 'vertex'");
  // '_' padding may repeat (and is skipped).
  const std::string ok = dir / "padded.pcd";
  std::string f = pcdHeader("x _ y _ z", "4 1 4 2 4", "F U F U F", "1 3 1 1 1", 2, 1, "binary");
  for (int i = 0; i < 2; ++i) {
    append<float>(f, 1.f + i);
    f += std::string(3, '\x7f');
    append<float>(f, 2.f + i);
    f += std::string(2, '\x7f');
    append<float>(f, 3.f + i);
  }
  writeRaw(ok, f);
  const Scan s = readScan(ok, ReadOptions{0});
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.points[1].x, 2.f);
  EXPECT_EQ(s.points[1].y, 3.f);
  EXPECT_EQ(s.points[1].z, 4.f);
}

}  // namespace
}  // namespace terramap::io
