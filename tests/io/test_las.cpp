// Tests of the LAS reader / writer (lib/io/src/las.cpp): round trips of every point format 0 - 10
// and LAS 1.2 / 1.3 / 1.4, hand-built headers (VLRs, EVLRs, extra bytes), exact scale and offset,
// every header error, the classification rewrite, and the ISPRS samples converted to LAS.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "../../lib/io/src/las.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"
#include "test_util.hpp"

namespace terramap::io {
namespace {

namespace fs = std::filesystem;
using detail::LasPoint;
using terramap::testing::TempDir;

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

void writeRaw(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
  ASSERT_TRUE(f.good()) << path;
}

template <typename T>
void putAt(std::string& s, size_t pos, T v) {
  std::memcpy(&s[pos], &v, sizeof(T));
}
template <typename T>
T getAt(const std::string& s, size_t pos) {
  T v;
  std::memcpy(&v, &s[pos], sizeof(T));
  return v;
}

/// The message of the FileError fn throws; checks it is one line starting with "<path>: ".
template <typename Fn>
std::string fileErrorOf(const std::string& path, Fn fn) {
  try {
    fn();
  } catch (const FileError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected FileError, got: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected FileError from " << path;
  return "";
}

bool contains(const std::string& s, const std::string& w) { return s.find(w) != std::string::npos; }

/// n points with every field of `format` set to varied values within its bit widths.
std::vector<LasPoint> variedPoints(int format, size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  auto u = [&](uint32_t lo, uint32_t hi) { return uint32_t(std::uniform_int_distribution<uint32_t>(lo, hi)(rng)); };
  const bool ext = format >= 6;
  std::vector<LasPoint> pts(n);
  for (size_t i = 0; i < n; ++i) {
    LasPoint& p = pts[i];
    p.X = int32_t(u(0, 4000000000u) - 2000000000u);
    p.Y = int32_t(u(0, 200000)) - 100000;
    p.Z = int32_t(u(0, 50000));
    p.intensity = uint16_t(u(0, 65535));
    p.return_number = uint8_t(u(0, ext ? 15 : 7));
    p.number_of_returns = uint8_t(u(0, ext ? 15 : 7));
    p.scan_direction = uint8_t(u(0, 1));
    p.edge_of_flight_line = uint8_t(u(0, 1));
    p.classification = uint8_t(u(0, ext ? 255 : 31));
    p.synthetic = uint8_t(u(0, 1));
    p.key_point = uint8_t(u(0, 1));
    p.withheld = uint8_t(u(0, 1));
    if (ext) p.overlap = uint8_t(u(0, 1)), p.scanner_channel = uint8_t(u(0, 3));
    p.scan_angle = ext ? int16_t(int32_t(u(0, 60000)) - 30000) : int16_t(int32_t(u(0, 180)) - 90);
    p.user_data = uint8_t(u(0, 255));
    p.point_source_id = uint16_t(u(0, 65535));
    if (format == 1 || format >= 3) p.gps_time = double(u(0, 1000000)) * 0.125 + 1e8;
    if (format == 2 || format == 3 || format == 5 || format == 7 || format == 8 || format == 10)
      p.red = uint16_t(u(0, 65535)), p.green = uint16_t(u(0, 65535)), p.blue = uint16_t(u(0, 65535));
    if (format == 8 || format == 10) p.nir = uint16_t(u(0, 65535));
    if (format == 4 || format == 5 || format == 9 || format == 10) {
      p.wave_descriptor = uint8_t(u(1, 255));
      p.wave_offset = uint64_t(u(0, 4000000000u)) * 7;
      p.wave_size = u(0, 100000);
      p.wave_location = float(u(0, 1000)) * 0.5f;
      p.wave_xt = 0.25f, p.wave_yt = -0.5f, p.wave_zt = float(u(0, 10));
    }
  }
  return pts;
}

void expectSamePoint(const LasPoint& a, const LasPoint& b, size_t i) {
  SCOPED_TRACE("point " + std::to_string(i));
  EXPECT_EQ(a.X, b.X);
  EXPECT_EQ(a.Y, b.Y);
  EXPECT_EQ(a.Z, b.Z);
  EXPECT_EQ(a.intensity, b.intensity);
  EXPECT_EQ(a.return_number, b.return_number);
  EXPECT_EQ(a.number_of_returns, b.number_of_returns);
  EXPECT_EQ(a.scan_direction, b.scan_direction);
  EXPECT_EQ(a.edge_of_flight_line, b.edge_of_flight_line);
  EXPECT_EQ(a.classification, b.classification);
  EXPECT_EQ(a.synthetic, b.synthetic);
  EXPECT_EQ(a.key_point, b.key_point);
  EXPECT_EQ(a.withheld, b.withheld);
  EXPECT_EQ(a.overlap, b.overlap);
  EXPECT_EQ(a.scanner_channel, b.scanner_channel);
  EXPECT_EQ(a.scan_angle, b.scan_angle);
  EXPECT_EQ(a.user_data, b.user_data);
  EXPECT_EQ(a.point_source_id, b.point_source_id);
  EXPECT_EQ(a.gps_time, b.gps_time);
  EXPECT_EQ(a.red, b.red);
  EXPECT_EQ(a.green, b.green);
  EXPECT_EQ(a.blue, b.blue);
  EXPECT_EQ(a.nir, b.nir);
  EXPECT_EQ(a.wave_descriptor, b.wave_descriptor);
  EXPECT_EQ(a.wave_offset, b.wave_offset);
  EXPECT_EQ(a.wave_size, b.wave_size);
  EXPECT_EQ(a.wave_location, b.wave_location);
  EXPECT_EQ(a.wave_xt, b.wave_xt);
  EXPECT_EQ(a.wave_yt, b.wave_yt);
  EXPECT_EQ(a.wave_zt, b.wave_zt);
}

// ---- round trips ------------------------------------------------------------------------------

TEST(Las, EveryFormatAndVersionRoundTrips) {
  TempDir dir("las_rt");
  for (int format = 0; format <= 10; ++format) {
    for (int minor = 2; minor <= 4; ++minor) {
      if (format >= 6 && minor < 4) continue;  // formats 6 - 10 are LAS 1.4
      for (int extra : {0, 5}) {
        SCOPED_TRACE("format " + std::to_string(format) + " LAS 1." + std::to_string(minor) + " extra " +
                     std::to_string(extra));
        const std::string path = dir / ("f" + std::to_string(format) + "_" + std::to_string(minor) + ".las");
        detail::LasWriteSpec spec;
        spec.version_minor = uint8_t(minor);
        spec.point_format = uint8_t(format);
        spec.record_length = uint16_t(detail::lasMinRecordLength(format) + extra);
        spec.scale = {{0.01, 0.001, 0.0025}};
        spec.offset = {{500000.0, -20.5, 100.0}};
        const std::vector<LasPoint> pts = variedPoints(format, 301, uint32_t(format * 10 + minor));
        detail::writeLasPoints(path, spec, pts);
        const size_t header = minor == 4 ? 375 : minor == 3 ? 235 : 227;
        EXPECT_EQ(fs::file_size(path), header + pts.size() * spec.record_length);
        const detail::LasCloud c = detail::readLasFile(path);
        EXPECT_EQ(c.header.version_minor, minor);
        EXPECT_EQ(c.header.point_format, format);
        EXPECT_EQ(c.header.record_length, spec.record_length);
        EXPECT_EQ(c.header.point_count, pts.size());
        ASSERT_EQ(c.points.size(), pts.size());
        for (size_t i = 0; i < pts.size(); ++i) {
          expectSamePoint(c.points[i], pts[i], i);
          EXPECT_EQ(c.points[i].x, double(pts[i].X) * 0.01 + 500000.0);
          EXPECT_EQ(c.points[i].y, double(pts[i].Y) * 0.001 - 20.5);
          EXPECT_EQ(c.points[i].z, double(pts[i].Z) * 0.0025 + 100.0);
        }
        // The public readers agree with the decoded records.
        const std::vector<uint32_t> cls = readScanField(path, "classification");
        const std::vector<uint32_t> intensity = readScanField(path, "Intensity");
        const std::vector<uint32_t> rn = readScanField(path, "ReturnNumber");
        const std::vector<uint32_t> psid = readScanField(path, "point_source_id");
        ASSERT_EQ(cls.size(), pts.size());
        for (size_t i = 0; i < pts.size(); ++i) {
          EXPECT_EQ(cls[i], pts[i].classification);
          EXPECT_EQ(intensity[i], pts[i].intensity);
          EXPECT_EQ(rn[i], pts[i].return_number);
          EXPECT_EQ(psid[i], pts[i].point_source_id);
        }
        if (format == 8 || format == 10) {
          const std::vector<uint32_t> nir = readScanField(path, "infrared");
          for (size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(nir[i], pts[i].nir);
        } else {
          EXPECT_TRUE(contains(fileErrorOf(path, [&] { readScanField(path, "nir"); }), "no field 'nir'"));
        }
        ReadOptions raw;
        raw.origin_threshold = 0;
        const Scan s = readScan(path, raw);
        ASSERT_EQ(s.size(), pts.size());
        EXPECT_TRUE(s.has_intensity);
        for (size_t i = 0; i < pts.size(); i += 37) {
          EXPECT_EQ(s.points[i].x, float(double(pts[i].X) * 0.01 + 500000.0));
          EXPECT_EQ(s.points[i].z, float(double(pts[i].Z) * 0.0025 + 100.0));
          EXPECT_EQ(s.points[i].intensity, float(pts[i].intensity));
        }
      }
    }
  }
}

TEST(Las, ScaleAndOffsetAreAppliedExactlyInDouble) {
  TempDir dir("las_scale");
  const std::string path = dir / "s.las";
  detail::LasWriteSpec spec;
  spec.point_format = 0;
  spec.scale = {{0.001, 0.001, 0.01}};
  spec.offset = {{653000.0, 5402000.0, 0.0}};
  std::vector<LasPoint> pts(3);
  pts[0].X = 123456, pts[0].Y = 1, pts[0].Z = -5;
  pts[1].X = 0, pts[1].Y = 999999, pts[1].Z = 12345;
  pts[2].X = 2147483647, pts[2].Y = -2147483647 - 1, pts[2].Z = 0;
  detail::writeLasPoints(path, spec, pts);
  const detail::LasXyzi c = detail::readLasXyzi(path);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(c.x[i], double(pts[i].X) * 0.001 + 653000.0);
    EXPECT_EQ(c.y[i], double(pts[i].Y) * 0.001 + 5402000.0);
    EXPECT_EQ(c.z[i], double(pts[i].Z) * 0.01);
  }
  // readScan: UTM-sized coordinates are shifted by floor(min x), floor(min y).
  const Scan s = readScan(path);
  const double min_x = 653000.0, min_y = double(-2147483647 - 1) * 0.001 + 5402000.0;
  EXPECT_EQ(s.origin.x(), std::floor(min_x));
  EXPECT_EQ(s.origin.y(), std::floor(min_y));
  EXPECT_EQ(s.origin.z(), 0.0);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(s.points[i].x, float(c.x[i] - s.origin.x()));
    EXPECT_EQ(s.points[i].y, float(c.y[i] - s.origin.y()));
    EXPECT_EQ(s.points[i].z, float(c.z[i]));
  }
  EXPECT_EQ(s.points[0].x, 123.456f);
}

/// A LAS 1.2 format 0 file by hand: header, one VLR of `vlr_payload` bytes, n records of
/// 20 + extra bytes.
std::string handBuiltLas12(uint32_t n, uint16_t extra, uint16_t vlr_payload) {
  std::string s(227, '\0');
  std::memcpy(&s[0], "LASF", 4);
  s[24] = 1, s[25] = 2;
  putAt<uint16_t>(s, 94, 227);
  putAt<uint32_t>(s, 96, 227 + 54 + vlr_payload);
  putAt<uint32_t>(s, 100, 1);
  s[104] = 0;
  putAt<uint16_t>(s, 105, uint16_t(20 + extra));
  putAt<uint32_t>(s, 107, n);
  putAt<double>(s, 131, 0.5), putAt<double>(s, 139, 0.25), putAt<double>(s, 147, 0.125);
  putAt<double>(s, 155, 10.0), putAt<double>(s, 163, 20.0), putAt<double>(s, 171, 30.0);
  std::string vlr(54 + vlr_payload, 'v');
  std::memcpy(&vlr[2], "LASF_Projection\0", 16);
  putAt<uint16_t>(vlr, 18, 34735);
  putAt<uint16_t>(vlr, 20, vlr_payload);
  s += vlr;
  for (uint32_t i = 0; i < n; ++i) {
    std::string r(20 + extra, '\xAB');
    putAt<int32_t>(r, 0, int32_t(i));
    putAt<int32_t>(r, 4, -int32_t(i));
    putAt<int32_t>(r, 8, int32_t(2 * i));
    putAt<uint16_t>(r, 12, uint16_t(100 + i));
    r[14] = char(0x09);                  // return 1 of 1
    r[15] = char(0xE0 | (i % 2 ? 2 : 6));  // class 2 / 6 with all three flags
    s += r;
  }
  return s;
}

TEST(Las, HandBuiltLas12WithVlrAndExtraBytes) {
  TempDir dir("las_hand12");
  const std::string path = dir / "h.las";
  writeRaw(path, handBuiltLas12(4, 3, 10));
  ReadOptions raw;
  raw.origin_threshold = 0;
  const Scan s = readScan(path, raw);
  ASSERT_EQ(s.size(), 4u);
  for (uint32_t i = 0; i < 4; ++i) {
    EXPECT_EQ(s.points[i].x, float(i * 0.5 + 10.0));
    EXPECT_EQ(s.points[i].y, float(-double(i) * 0.25 + 20.0));
    EXPECT_EQ(s.points[i].z, float(2.0 * i * 0.125 + 30.0));
    EXPECT_EQ(s.points[i].intensity, float(100 + i));
  }
  EXPECT_EQ(readScanField(path, "classification"), (std::vector<uint32_t>{6, 2, 6, 2}));
  EXPECT_EQ(readScanField(path, "withheld"), (std::vector<uint32_t>{1, 1, 1, 1}));
  EXPECT_EQ(readScanField(path, "number_of_returns"), (std::vector<uint32_t>{1, 1, 1, 1}));
}

/// A LAS 1.4 format 6 file by hand: legacy count 0, the 64-bit count, and an EVLR after the
/// points.
std::string handBuiltLas14(uint64_t n, bool evlr) {
  std::string s(375, '\0');
  std::memcpy(&s[0], "LASF", 4);
  s[24] = 1, s[25] = 4;
  putAt<uint16_t>(s, 94, 375);
  putAt<uint32_t>(s, 96, 375);
  s[104] = 6;
  putAt<uint16_t>(s, 105, 30);
  for (int k = 0; k < 3; ++k) putAt<double>(s, 131 + 8 * k, 0.001);
  putAt<uint64_t>(s, 247, n);
  for (uint64_t i = 0; i < n; ++i) {
    std::string r(30, '\0');
    putAt<int32_t>(r, 0, int32_t(1000 * i + 1));
    putAt<int32_t>(r, 8, -7);
    r[14] = char(0x21);  // return 1 of 2
    r[15] = char(0x0F);  // all four flags
    r[16] = char(i == 0 ? 200 : 2);
    putAt<int16_t>(r, 18, int16_t(-1500));
    putAt<double>(r, 22, 1.5 * double(i));
    s += r;
  }
  if (evlr) {
    putAt<uint64_t>(s, 235, s.size());
    putAt<uint32_t>(s, 243, 1);
    std::string e(60 + 17, 'e');
    putAt<uint64_t>(e, 20, 17);
    s += e;
  }
  return s;
}

TEST(Las, HandBuiltLas14With64BitCountAndEvlr) {
  TempDir dir("las_hand14");
  const std::string path = dir / "h.las";
  writeRaw(path, handBuiltLas14(3, true));
  const Scan s = readScan(path);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.points[1].x, float(1.001));
  EXPECT_EQ(s.points[2].z, float(-0.007));
  EXPECT_EQ(readScanField(path, "classification"), (std::vector<uint32_t>{200, 2, 2}));
  EXPECT_EQ(readScanField(path, "overlap"), (std::vector<uint32_t>{1, 1, 1}));
  EXPECT_EQ(readScanField(path, "number_of_returns"), (std::vector<uint32_t>{2, 2, 2}));
  EXPECT_TRUE(contains(fileErrorOf(path, [&] { readScanField(path, "scan_angle"); }), "-1500"));
  EXPECT_TRUE(contains(fileErrorOf(path, [&] { readScanField(path, "gps_time"); }), "1.5, not a uint32"));
  EXPECT_TRUE(contains(fileErrorOf(path, [&] { readScanField(path, "label"); }),
                       "no field 'label' (LAS point format 6 has: x y z intensity"));
}

// ---- bad input --------------------------------------------------------------------------------

TEST(Las, EveryHeaderProblemIsAOneLineFileError) {
  TempDir dir("las_bad");
  const std::string good = handBuiltLas12(4, 0, 10);
  struct Case {
    const char* name;
    std::string bytes;
    const char* expect;
  };
  std::vector<Case> cases;
  auto with = [&](const char* name, const char* expect, auto edit) {
    std::string b = good;
    edit(b);
    cases.push_back({name, b, expect});
  };
  cases.push_back({"empty", "", "not a LAS file"});
  cases.push_back({"short_header", good.substr(0, 200), "truncated LAS header: 200 bytes"});
  with("signature", "no \"LASF\" signature", [](std::string& b) { b[0] = 'X'; });
  with("version2", "LAS version 2.0 is not supported", [](std::string& b) { b[24] = 2, b[25] = 0; });
  with("version15", "LAS version 1.5 is not supported", [](std::string& b) { b[25] = 5; });
  with("header_size", "header size 100 is below the 227 bytes", [](std::string& b) { putAt<uint16_t>(b, 94, 100); });
  with("offset_inside", "offset to point data 200 is inside", [](std::string& b) { putAt<uint32_t>(b, 96, 200); });
  with("offset_beyond", "truncated LAS file: offset to point data 4000000000",
       [](std::string& b) { putAt<uint32_t>(b, 96, 4000000000u); });
  with("format11", "point data format 11 is not supported", [](std::string& b) { b[104] = 11; });
  with("compressed_bit", "point format 0 has the compression bit but the file has no LASzip VLR",
       [](std::string& b) { b[104] = char(0x80); });
  with("compressed_format3", "record length 20 is below the 34 bytes of point format 3",
       [](std::string& b) { b[104] = char(0x80 | 3); });
  with("compressed_bit40", "point format 0 has the compression bit but", [](std::string& b) { b[104] = char(0x40); });
  with("record_short", "record length 19 is below the 20 bytes of point format 0",
       [](std::string& b) { putAt<uint16_t>(b, 105, 19); });
  with("count_more", "truncated LAS file: the header says 5 points of 20 bytes",
       [](std::string& b) { putAt<uint32_t>(b, 107, 5); });
  with("count_huge", "truncated LAS file: the header says 4294967295 points",
       [](std::string& b) { putAt<uint32_t>(b, 107, 0xFFFFFFFFu); });
  with("count_fewer", "LAS point count 3 disagrees with the file size: 80 bytes of point data hold 4 records",
       [](std::string& b) { putAt<uint32_t>(b, 107, 3); });
  with("trailing", "disagrees with the file size: 81 bytes", [](std::string& b) { b += 'x'; });
  with("truncated_points", "truncated LAS file", [](std::string& b) { b.resize(b.size() - 7); });
  with("zero_points", "no points", [](std::string& b) {
    putAt<uint32_t>(b, 107, 0);
    b.resize(227 + 64);
  });
  with("vlr_count", "1000 VLRs cannot fit in the 64 bytes", [](std::string& b) { putAt<uint32_t>(b, 100, 1000); });
  with("vlr_long", "VLR 0 (record id 34735, 11 bytes) runs past", [](std::string& b) { putAt<uint16_t>(b, 227 + 20, 11); });
  with("zero_scale", "LAS y scale factor 0 is not a finite non-zero number",
       [](std::string& b) { putAt<double>(b, 139, 0.0); });
  with("nan_offset", "LAS z offset nan is not finite", [](std::string& b) { putAt<double>(b, 171, std::nan("")); });
  {
    std::string b = handBuiltLas14(3, false);
    putAt<uint32_t>(b, 107, 2);
    cases.push_back({"legacy_vs_64", b, "legacy point count 2 disagrees with the 64-bit point count 3"});
    b = handBuiltLas14(3, true);
    putAt<uint64_t>(b, 235, 10);
    cases.push_back({"evlr_start", b, "start of the first EVLR 10 is outside the point data"});
    b = handBuiltLas14(3, false);
    putAt<uint16_t>(b, 94, 300);
    cases.push_back({"header14_short", b, "header size 300 is below the 375 bytes of LAS 1.4"});
  }
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir / (std::string(c.name) + ".las");
    writeRaw(path, c.bytes);
    const std::string msg = fileErrorOf(path, [&] { readScan(path); });
    EXPECT_TRUE(contains(msg, c.expect)) << msg;
    const std::string msg2 = fileErrorOf(path, [&] { readScanField(path, "classification"); });
    EXPECT_EQ(msg2, msg);
  }
}

TEST(Las, LazNamedFileWithoutCompressionIsNamedAsSuch) {
  TempDir dir("las_laz");
  const std::string path = dir / "tile.LAZ";
  writeRaw(path, handBuiltLas12(4, 0, 10));  // valid LAS bytes under a .laz name
  const std::string msg = fileErrorOf(path, [&] { readScan(path); });
  EXPECT_EQ(msg, path + ": a .laz file whose point format 0 has no compression bit: rename it .las if it is one");
  EXPECT_EQ(fileErrorOf(path, [&] { readScanField(path, "classification"); }), msg);
  EXPECT_TRUE(contains(fileErrorOf(dir / "missing.laz", [&] { readScan(dir / "missing.laz"); }), "no such file"));
}

// ---- writers ------------------------------------------------------------------------------------

TEST(Las, ClassifiedCopyChangesOnlyTheClassOfEachRecord) {
  TempDir dir("las_classified");
  for (int format : {0, 3, 5, 6, 8, 10}) {
    SCOPED_TRACE("format " + std::to_string(format));
    const std::string in = dir / "in.las", out = dir / "out.las";
    detail::LasWriteSpec spec;
    spec.version_minor = 4;
    spec.point_format = uint8_t(format);
    spec.record_length = uint16_t(detail::lasMinRecordLength(format) + 4);
    spec.creation_day = 77, spec.creation_year = 2019;
    const std::vector<LasPoint> pts = variedPoints(format, 500, 3u + uint32_t(format));
    detail::writeLasPoints(in, spec, pts);
    std::string bytes = slurp(in);
    // Extra bytes with content, and an EVLR after the points.
    const size_t reclen = spec.record_length;
    for (size_t i = 0; i < pts.size(); ++i)
      for (size_t k = reclen - 4; k < reclen; ++k) bytes[375 + i * reclen + k] = char(i + k);
    putAt<uint64_t>(bytes, 235, bytes.size());
    putAt<uint32_t>(bytes, 243, 1);
    bytes += std::string(60, 'E');
    writeRaw(in, bytes);
    std::vector<uint32_t> labels(pts.size());
    for (size_t i = 0; i < labels.size(); ++i) labels[i] = uint32_t(i % 3);  // 0 non-ground, 1 ground, 2 n/c
    writeLasClassified(out, in, labels);
    const std::string got = slurp(out);
    ASSERT_EQ(got.size(), bytes.size());
    EXPECT_EQ(got.substr(0, 375), bytes.substr(0, 375));  // header unchanged (creation date too)
    EXPECT_EQ(got.substr(375 + pts.size() * reclen), bytes.substr(375 + pts.size() * reclen));
    const size_t cls = format <= 5 ? 15 : 16;
    for (size_t i = 0; i < pts.size(); ++i) {
      const size_t r = 375 + i * reclen;
      for (size_t k = 0; k < reclen; ++k) {
        if (k == cls) continue;
        ASSERT_EQ(got[r + k], bytes[r + k]) << "record " << i << " byte " << k;
      }
      const uint8_t want = labels[i] == 1 ? 2 : 1;
      const uint8_t was = uint8_t(bytes[r + cls]), now = uint8_t(got[r + cls]);
      if (format <= 5) {
        EXPECT_EQ(now & 31, want);
        EXPECT_EQ(now & 0xE0, was & 0xE0);
      } else {
        EXPECT_EQ(now, want);
      }
    }
    std::vector<uint32_t> cls_field = readScanField(out, "classification");
    for (size_t i = 0; i < labels.size(); ++i) ASSERT_EQ(cls_field[i], labels[i] == 1 ? 2u : 1u);
    EXPECT_EQ(getAt<uint16_t>(got, 90), 77);
    EXPECT_TRUE(contains(fileErrorOf(out, [&] { writeLasClassified(out, in, {1, 0}); }), "2 labels"));
  }
}

TEST(Las, ScanWriterIsLas12Format1AtTheMillimetre) {
  TempDir dir("las_scanwriter");
  Scan scan;
  scan.origin = Eigen::Vector3d(653000.0, 5402000.0, 12.0);
  scan.points = {{1.2344f, 2.0f, -3.5f, 17.4f}, {100.0f, 0.0005f, 0.0f, 70000.f}, {NAN, 1.f, 1.f, -3.f}};
  scan.has_intensity = true;
  const std::string path = dir / "w.las";
  writeLas(path, scan, {1, 0, 2});
  const detail::LasCloud c = detail::readLasFile(path);
  EXPECT_EQ(c.header.version_minor, 2);
  EXPECT_EQ(c.header.point_format, 1);
  EXPECT_EQ(c.header.scale[0], 0.001);
  EXPECT_EQ(c.header.offset[0], 653000.0);
  EXPECT_EQ(c.header.offset[2], 12.0);
  ASSERT_EQ(c.points.size(), 3u);
  EXPECT_EQ(c.points[0].X, 1234);
  EXPECT_EQ(c.points[0].Z, -3500);
  EXPECT_EQ(c.points[0].intensity, 17);
  EXPECT_EQ(c.points[1].intensity, 65535);
  EXPECT_EQ(c.points[2].intensity, 0);
  EXPECT_EQ(c.points[2].X, 0);  // NaN: at the offset
  EXPECT_EQ(c.points[0].classification, 2);
  EXPECT_EQ(c.points[1].classification, 1);
  EXPECT_EQ(c.points[2].classification, 1);
  EXPECT_EQ(c.points[0].return_number, 1);
  EXPECT_EQ(c.points[0].number_of_returns, 1);
  Scan far = scan;
  far.points[1].x = 3.0e6f;
  EXPECT_TRUE(contains(fileErrorOf(dir / "far.las", [&] { writeLas(dir / "far.las", far, {}); }),
                       "point 1 is beyond the LAS int32 range"));
  EXPECT_FALSE(fs::exists(dir / "far.las"));
}

/// readScan of a PCD, written as LAS and read back: the same points to 1 mm, and the LAS
/// coordinates exactly idempotent at 0.001 m.
void expectSameAsPcd(const std::string& pcd, const TempDir& dir) {
  SCOPED_TRACE(pcd);
  const Scan a = readScan(pcd);
  const std::string las = dir / "conv.las", las2 = dir / "conv2.las";
  writeLas(las, a, {});
  const Scan b = readScan(las);
  ASSERT_EQ(b.size(), a.size());
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const Point &p = a.points[i], &q = b.points[i];
    if (!std::isfinite(p.x)) continue;
    worst = std::max({worst, std::fabs((double(p.x) + a.origin.x()) - (double(q.x) + b.origin.x())),
                      std::fabs((double(p.y) + a.origin.y()) - (double(q.y) + b.origin.y())),
                      std::fabs((double(p.z) + a.origin.z()) - (double(q.z) + b.origin.z()))});
  }
  EXPECT_LE(worst, 1e-3);
  writeLas(las2, b, {});
  const detail::LasXyzi c1 = detail::readLasXyzi(las), c2 = detail::readLasXyzi(las2);
  ASSERT_EQ(c1.x.size(), c2.x.size());
  for (size_t i = 0; i < c1.x.size(); ++i) {
    ASSERT_EQ(c1.x[i], c2.x[i]) << i;
    ASSERT_EQ(c1.y[i], c2.y[i]) << i;
    ASSERT_EQ(c1.z[i], c2.z[i]) << i;
  }
}

TEST(Las, IsprsSampleAsLasGivesThePcdPoints) {
  TempDir dir("las_isprs");
  expectSameAsPcd(TERRAMAP_SOURCE_DIR "/data/scans/samp11-utm.pcd", dir);
}

TEST(Las, SharedIsprsSamplesAsLasGiveThePcdPoints) {
  TERRAMAP_REQUIRE_SHARED(folder, "isprs_filter_test");
  TempDir dir("las_isprs_shared");
  size_t n = 0;
  for (const char* s : {"samp21-utm.pcd", "samp41-utm.pcd", "samp21-utm-ground.pcd"}) {
    const std::string p = folder + "/" + s;
    if (!fs::exists(p)) continue;
    expectSameAsPcd(p, dir);
    ++n;
  }
  EXPECT_GT(n, 0u);
}

}  // namespace
}  // namespace terramap::io
