// Tests of terramap::io: round trips of every writer, hand-written PCD / PLY fixtures, every
// error message, AtomicFile, and the shared real data (skipped when absent).
#include "terramap/io/io.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "terramap/core/error.hpp"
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

template <typename T>
void append(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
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
    ADD_FAILURE() << "expected FileError, got: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected FileError for " << path << ", nothing thrown";
  return {};
}

/// Reads without any origin shift (sampleScan() holds a 3.4e38 coordinate).
const ReadOptions kNoShift{0.0};

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

void expectSamePoints(const Scan& a, const Scan& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    const Point &p = a.points[i], &q = b.points[i];
    EXPECT_TRUE(sameBits(p.x, q.x) && sameBits(p.y, q.y) && sameBits(p.z, q.z) &&
                sameBits(p.intensity, q.intensity))
        << "point " << i << ": (" << p.x << " " << p.y << " " << p.z << " " << p.intensity
        << ") vs (" << q.x << " " << q.y << " " << q.z << " " << q.intensity << ")";
  }
}

/// A small scan with awkward values: negatives, denormal, NaN and an exact (0,0,0) no-return.
Scan sampleScan() {
  Scan s;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  s.points = {{1.5f, -2.25f, 0.125f, 0.5f},
              {0.f, 0.f, 0.f, 0.f},
              {1e-40f, 3.4e38f, -7.f, 1.f},
              {nan, 2.f, 3.f, 0.25f},
              {123.456f, -654.321f, 9.87654f, 0.0115f}};
  for (int i = 0; i < 100; ++i)
    s.points.push_back({0.01f * i, -0.02f * i, 0.003f * i * i, float(i % 7) / 7.f});
  s.has_intensity = true;
  return s;
}

std::vector<uint32_t> sampleLabels(size_t n) {
  std::vector<uint32_t> l(n);
  for (size_t i = 0; i < n; ++i) l[i] = uint32_t(i * 2654435761u) ^ (uint32_t(i) << 16);
  return l;
}

// ---- round trips ------------------------------------------------------------------------------

TEST(IoRoundTrip, BinExact) {
  TempDir dir("io_bin_rt");
  const Scan s = sampleScan();
  const std::string p = dir / "scan.bin";
  writeBin(p, s);
  EXPECT_EQ(fs::file_size(p), s.size() * 16);
  const Scan r = readScan(p, kNoShift);
  expectSamePoints(s, r);
  EXPECT_TRUE(r.has_intensity);
  EXPECT_EQ(r.origin, Eigen::Vector3d::Zero());
  // With the default threshold the 3.4e38 coordinate triggers the origin shift.
  EXPECT_EQ(readScan(p).origin, Eigen::Vector3d(0.0, -655.0, 0.0));
}

TEST(IoRoundTrip, BinUppercaseExtension) {
  TempDir dir("io_bin_upper");
  const Scan s = sampleScan();
  const std::string p = dir / "SCAN.BIN";
  writeBin(p, s);
  expectSamePoints(s, readScan(p, kNoShift));
}

TEST(IoRoundTrip, LabelExact) {
  TempDir dir("io_label_rt");
  const std::vector<uint32_t> l = sampleLabels(1000);
  const std::string p = dir / "scan.label";
  writeLabelFile(p, l);
  EXPECT_EQ(fs::file_size(p), 4000u);
  EXPECT_EQ(readLabelFile(p), l);
  EXPECT_EQ(readLabelFile(p, 1000), l);
  EXPECT_EQ(labelClass(0x00AB0028u), 0x28u);
}

class CloudRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(CloudRoundTrip, WithLabelsExact) {
  TempDir dir("io_cloud_rt_" + GetParam());
  Scan s = sampleScan();
  s.origin = Eigen::Vector3d(500123.0, 5274357.0, 0.1);  // restored from the "origin" comment
  const std::vector<uint32_t> l = sampleLabels(s.size());
  const std::string p = dir / ("cloud." + GetParam());
  writeLabeledCloud(p, s, l);
  EXPECT_NE(slurp(p).find("origin 500123 5274357 0.10000000000000001\n"), std::string::npos);
  const Scan r = readScan(p, kNoShift);
  expectSamePoints(s, r);
  EXPECT_TRUE(r.has_intensity);
  EXPECT_EQ(r.origin, s.origin);
  EXPECT_EQ(readScanField(p, "label"), l);
  std::vector<uint32_t> self(s.size(), 1u);
  self[3] = 0;  // the NaN point never matches
  EXPECT_EQ(readGroundPointList(p, p), self);
}

TEST_P(CloudRoundTrip, WithoutLabels) {
  TempDir dir("io_cloud_nolabel_" + GetParam());
  const Scan s = sampleScan();
  const std::string p = dir / ("cloud." + GetParam());
  writeLabeledCloud(p, s, {});
  const Scan r = readScan(p, kNoShift);
  expectSamePoints(s, r);
  EXPECT_EQ(r.origin, Eigen::Vector3d::Zero());
  const std::string msg = fileErrorOf(p, [&] { readScanField(p, "label"); });
  EXPECT_NE(msg.find("no field 'label'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("x y z intensity"), std::string::npos) << msg;
}

TEST_P(CloudRoundTrip, LabelCountMismatchRefused) {
  TempDir dir("io_cloud_badlabels_" + GetParam());
  const std::string p = dir / ("cloud." + GetParam());
  const std::string msg = fileErrorOf(p, [&] { writeLabeledCloud(p, sampleScan(), {1, 2, 3}); });
  EXPECT_NE(msg.find("3 labels, scan has 105 points"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(p));
}

INSTANTIATE_TEST_SUITE_P(Formats, CloudRoundTrip, ::testing::Values("pcd", "ply"));

TEST(IoRoundTrip, TextFile) {
  TempDir dir("io_text");
  const std::string p = dir / "notes.txt";
  const std::string text = std::string("line one\nline two\n") + '\0' + "binary tail";
  writeTextFile(p, text);
  EXPECT_EQ(readTextFile(p), text);
  writeTextFile(p, "");
  EXPECT_EQ(readTextFile(p), "");
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1u) << "a temporary file was left behind";
}

// ---- hand-written fixtures ------------------------------------------------------------------

TEST(IoPcd, AsciiFloat64UtmOriginSubtracted) {
  TempDir dir("io_pcd_utm");
  const std::string p = dir / "utm.pcd";
  writeRaw(p,
           "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 8 8 8 4\nTYPE F F F F\n"
           "COUNT 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
           "500123.25 5274357.5 312.75 10\n"
           "500124.123456789 5274360.987654321 313.5 20\n"
           "500200 5274400.25 -1.5 30\n");
  const Scan s = readScan(p);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.origin, Eigen::Vector3d(500123.0, 5274357.0, 0.0));
  EXPECT_TRUE(s.has_intensity);
  EXPECT_EQ(s.points[0].x, 0.25f);
  EXPECT_EQ(s.points[0].y, 0.5f);
  EXPECT_EQ(s.points[0].z, 312.75f);
  EXPECT_EQ(s.points[0].intensity, 10.f);
  // The subtraction is done in double from the raw values, then rounded to float once.
  EXPECT_EQ(s.points[1].x, static_cast<float>(500124.123456789 - 500123.0));
  EXPECT_EQ(s.points[1].y, static_cast<float>(5274360.987654321 - 5274357.0));
  EXPECT_EQ(s.points[2].x, 77.f);
  EXPECT_EQ(s.points[2].y, 43.25f);
  EXPECT_EQ(s.points[2].z, -1.5f);

  ReadOptions never;
  never.origin_threshold = 0;
  const Scan raw = readScan(p, never);
  EXPECT_EQ(raw.origin, Eigen::Vector3d::Zero());
  EXPECT_EQ(raw.points[0].x, 500123.25f);
  EXPECT_EQ(raw.points[0].y, 5274357.5f);

  ReadOptions high;
  high.origin_threshold = 1e7;
  EXPECT_EQ(readScan(p, high).origin, Eigen::Vector3d::Zero());
}

TEST(IoPcd, OriginFloorOfNegativeMinimum) {
  TempDir dir("io_pcd_negorigin");
  const std::string p = dir / "neg.pcd";
  writeRaw(p,
           "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
           "POINTS 2\nDATA ascii\n-20000.5 3.25 1\n-19990 4 2\n");
  const Scan s = readScan(p);
  EXPECT_EQ(s.origin, Eigen::Vector3d(-20001.0, 3.0, 0.0));
  EXPECT_EQ(s.points[0].x, 0.5f);
  EXPECT_EQ(s.points[0].y, 0.25f);
  EXPECT_EQ(s.points[1].x, 11.f);
  EXPECT_FALSE(s.has_intensity);
}

TEST(IoBin, UtmSizedBinOriginSubtracted) {
  TempDir dir("io_bin_utm");
  Scan s;
  s.points = {{500123.25f, 5274357.5f, 300.f, 1.f}, {500130.5f, 5274358.f, 301.f, 2.f}};
  const std::string p = dir / "utm.bin";
  writeBin(p, s);
  const Scan r = readScan(p);
  EXPECT_EQ(r.origin, Eigen::Vector3d(500123.0, 5274357.0, 0.0));
  EXPECT_EQ(r.points[0].x, 0.25f);
  EXPECT_EQ(r.points[0].y, 0.5f);
  EXPECT_EQ(r.points[1].x, 7.5f);
  EXPECT_EQ(r.points[1].z, 301.f);
  EXPECT_EQ(r.points[1].intensity, 2.f);
}

TEST(IoBin, NonFinitePointsNeverTriggerOrSetTheOrigin) {
  TempDir dir("io_bin_inf");
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  Scan s;
  s.points = {{1.f, 2.f, 3.f, 0.f}, {inf, -inf, 0.f, 0.f}, {nan, nan, nan, 0.f}};
  writeBin(dir / "small.bin", s);
  EXPECT_EQ(readScan(dir / "small.bin").origin, Eigen::Vector3d::Zero());
  s.points.push_back({20000.5f, 30000.25f, 1.f, 0.f});
  writeBin(dir / "large.bin", s);
  const Scan r = readScan(dir / "large.bin");
  EXPECT_EQ(r.origin, Eigen::Vector3d(1.0, 2.0, 0.0));
  EXPECT_EQ(r.points[3].x, 19999.5f);
  EXPECT_EQ(r.points[1].x, inf);
  EXPECT_TRUE(std::isnan(r.points[2].y));
}

TEST(IoPcd, AsciiWithoutIntensity) {
  TempDir dir("io_pcd_noint");
  const std::string p = dir / "noint.pcd";
  writeRaw(p,
           "# hand-written\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
           "WIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n"
           "1 2 3\n-4.5 5.25 -6.125\n0 0 0\nnan nan nan\n");
  const Scan s = readScan(p);
  ASSERT_EQ(s.size(), 4u);  // (0,0,0) and NaN points are kept, in order
  EXPECT_FALSE(s.has_intensity);
  EXPECT_EQ(s.points[1].x, -4.5f);
  EXPECT_EQ(s.points[1].y, 5.25f);
  EXPECT_EQ(s.points[1].z, -6.125f);
  EXPECT_EQ(s.points[1].intensity, 0.f);
  EXPECT_TRUE(isInvalid(s.points[2]));
  EXPECT_TRUE(std::isnan(s.points[3].x));
}

TEST(IoPcd, BinaryMixedTypesFloat64Xyz) {
  // x y z float64, intensity uint16, classification uint8, a padding int16, ret int32.
  TempDir dir("io_pcd_mixed");
  const std::string p = dir / "mixed.pcd";
  std::string f =
      "VERSION 0.7\nFIELDS x y z intensity classification pad ret\nSIZE 8 8 8 2 1 2 4\n"
      "TYPE F F F U U I I\nCOUNT 1 1 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 3\nDATA binary\n";
  const double xs[3] = {273357.125, 273400.5, 273500.75};
  for (int i = 0; i < 3; ++i) {
    append<double>(f, xs[i]);
    append<double>(f, 5274357.0 + i);
    append<double>(f, 100.0 + 0.1 * i);
    append<uint16_t>(f, uint16_t(1000 * (i + 1)));
    append<uint8_t>(f, uint8_t(i == 1 ? 2 : 1));
    append<int16_t>(f, int16_t(-i));
    append<int32_t>(f, 7 * i);
  }
  writeRaw(p, f);
  const Scan s = readScan(p);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.origin, Eigen::Vector3d(273357.0, 5274357.0, 0.0));
  EXPECT_EQ(s.points[0].x, 0.125f);
  EXPECT_EQ(s.points[2].x, 143.75f);
  EXPECT_EQ(s.points[2].y, 2.f);
  EXPECT_EQ(s.points[1].z, static_cast<float>(100.1));
  EXPECT_TRUE(s.has_intensity);
  EXPECT_EQ(s.points[2].intensity, 3000.f);
  EXPECT_EQ(readScanField(p, "classification"), std::vector<uint32_t>({1, 2, 1}));
  EXPECT_EQ(readScanField(p, "intensity"), std::vector<uint32_t>({1000, 2000, 3000}));
  EXPECT_EQ(readScanField(p, "ret"), std::vector<uint32_t>({0, 7, 14}));
  const std::string msg = fileErrorOf(p, [&] { readScanField(p, "pad"); });  // -1, -2
  EXPECT_NE(msg.find("not a uint32"), std::string::npos) << msg;
  const std::string msg2 = fileErrorOf(p, [&] { readScanField(p, "label"); });
  EXPECT_NE(msg2.find("no field 'label' (fields present: x y z intensity classification pad ret)"),
            std::string::npos)
      << msg2;
}

TEST(IoPly, AsciiDoubleCoordinatesWithFaces) {
  TempDir dir("io_ply_ascii");
  const std::string p = dir / "tri.ply";
  writeRaw(p,
           "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\n"
           "property double x\nproperty double y\nproperty double z\nproperty uchar intensity\n"
           "property int classification\n"
           "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
           "500123.25 5274357.5 10 7 2\n500124 5274358 11 8 1\n500125.5 5274359.25 12 9 2\n"
           "3 0 1 2\n");
  const Scan s = readScan(p);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.origin, Eigen::Vector3d(500123.0, 5274357.0, 0.0));
  EXPECT_EQ(s.points[0].x, 0.25f);
  EXPECT_EQ(s.points[2].y, 2.25f);
  EXPECT_EQ(s.points[1].z, 11.f);
  EXPECT_TRUE(s.has_intensity);
  EXPECT_EQ(s.points[2].intensity, 9.f);
  EXPECT_EQ(readScanField(p, "classification"), std::vector<uint32_t>({2, 1, 2}));
}

TEST(IoPly, BinaryWithoutIntensity) {
  TempDir dir("io_ply_noint");
  const std::string p = dir / "noint.ply";
  std::string f =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  for (float v : {1.f, 2.f, 3.f, -1.f, -2.f, -3.5f}) append<float>(f, v);
  writeRaw(p, f);
  const Scan s = readScan(p);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_FALSE(s.has_intensity);
  EXPECT_EQ(s.points[1].z, -3.5f);
}

TEST(IoGround, MatchesExactFloatBits) {
  TempDir dir("io_ground");
  Scan all;
  all.points = {{1.f, 2.f, 3.f, 0.f}, {1.f, 2.f, 3.0000002f, 0.f}, {4.f, 5.f, 6.f, 0.f},
                {500123.25f, 5274357.5f, 7.f, 0.f}, {-0.f, 0.f, 0.f, 0.f}};
  Scan ground;
  ground.points = {{4.f, 5.f, 6.f, 9.f}, {1.f, 2.f, 3.f, 9.f}, {500123.25f, 5274357.5f, 7.f, 9.f},
                   {0.f, 0.f, 0.f, 0.f}};
  writeLabeledCloud(dir / "all.pcd", all, {});
  writeBin(dir / "ground.bin", ground);
  writeLabeledCloud(dir / "ground.ply", ground, {});
  const std::vector<uint32_t> want = {1, 0, 1, 1, 0};  // -0 is not the bit pattern of +0
  EXPECT_EQ(readGroundPointList(dir / "all.pcd", dir / "ground.bin"), want);
  EXPECT_EQ(readGroundPointList(dir / "all.pcd", dir / "ground.ply"), want);
}

// ---- errors -----------------------------------------------------------------------------------

TEST(IoErrors, BinSizeNotMultipleOf16) {
  TempDir dir("io_err_bin");
  const std::string p = dir / "bad.bin";
  writeRaw(p, std::string(16 * 3 + 5, '\0'));
  EXPECT_EQ(fileErrorOf(p, [&] { readScan(p); }),
            p + ": size 53 is not a multiple of 16 bytes (KITTI .bin: float32 x y z intensity)");
  EXPECT_EQ(fileErrorOf(p, [&] { readGroundPointList(p, p); }),
            p + ": size 53 is not a multiple of 16 bytes (KITTI .bin: float32 x y z intensity)");
}

TEST(IoErrors, TruncatedBinaryPcd) {
  TempDir dir("io_err_pcd_trunc");
  const Scan s = sampleScan();
  const std::string good = dir / "good.pcd";
  writeLabeledCloud(good, s, sampleLabels(s.size()));
  const std::string bytes = slurp(good);
  for (size_t cut : {size_t(1), size_t(20), size_t(1000), bytes.size() - bytes.find("DATA binary\n") - 12}) {
    const std::string p = dir / ("cut" + std::to_string(cut) + ".pcd");
    writeRaw(p, bytes.substr(0, bytes.size() - cut));
    const std::string msg = fileErrorOf(p, [&] { readScan(p); });
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
    fileErrorOf(p, [&] { readScanField(p, "label"); });
  }
}

TEST(IoErrors, TruncatedBinaryPly) {
  TempDir dir("io_err_ply_trunc");
  const Scan s = sampleScan();
  const std::string good = dir / "good.ply";
  writeLabeledCloud(good, s, sampleLabels(s.size()));
  const std::string bytes = slurp(good);
  for (size_t cut : {size_t(1), size_t(20), size_t(1000)}) {
    const std::string p = dir / ("cut" + std::to_string(cut) + ".ply");
    writeRaw(p, bytes.substr(0, bytes.size() - cut));
    fileErrorOf(p, [&] { readScan(p); });
  }
}

TEST(IoErrors, TruncatedAsciiPcd) {
  TempDir dir("io_err_ascii_trunc");
  const std::string p = dir / "short.pcd";
  writeRaw(p,
           "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 5\nHEIGHT 1\n"
           "POINTS 5\nDATA ascii\n1 2 3\n4 5 6\n");
  fileErrorOf(p, [&] { readScan(p); });
}

TEST(IoErrors, TruncatedBinaryCompressedPcd) {
  TERRAMAP_REQUIRE_SHARED(src, "isprs_filter_test/samp11-utm.pcd");
  TempDir dir("io_err_compressed_trunc");
  const std::string bytes = slurp(src);
  // samp11-utm.pcd carries 3913 bytes of padding after its compressed block: cut beyond it.
  for (size_t cut : {size_t(4000), size_t(50000), bytes.size() - 400, bytes.size() - 188}) {
    const std::string p = dir / ("cut" + std::to_string(cut) + ".pcd");
    writeRaw(p, bytes.substr(0, bytes.size() - cut));
    const std::string msg = fileErrorOf(p, [&] { readScan(p); });
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  }
}

TEST(IoErrors, GarbagePcdAndPly) {
  // PCL 1.13 accepts this "header" and then segfaults in PCDReader::read without our checks.
  TempDir dir("io_err_garbage");
  writeRaw(dir / "g.pcd", "this is not a point cloud\n");
  writeRaw(dir / "g.ply", "this is not a point cloud\n");
  const std::string m1 = fileErrorOf(dir / "g.pcd", [&] { readScan(dir / "g.pcd"); });
  EXPECT_NE(m1.find("not a valid PCD file"), std::string::npos) << m1;
  fileErrorOf(dir / "g.ply", [&] { readScan(dir / "g.ply"); });
}

TEST(IoErrors, MalformedAsciiPcd) {
  // PCL reads all of these "successfully" (bad values become 0) with only a console warning.
  TempDir dir("io_err_ascii_bad");
  const std::string head =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "POINTS 2\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {head + "DATA ascii\n1 2 3\n4 abc 6\n", "line 2: 'abc' is not a number"},
      {head + "DATA ascii\n1 2 3\n4 5\n", "line 2 has 2 values, the header needs 3"},
      {head + "DATA ascii\n1 2 3\n4 5 6\n7 8 9\n", "3 data lines, header says 2 points"},
      {head + "DATA ascii\n1 2 3\n", "truncated: ascii PCD has 1 data lines"},
      {head + "DATA foo\n1 2 3\n4 5 6\n", "unknown PCD DATA type 'foo'"},
      {head, "no DATA line"},
      {"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F Q F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
       "POINTS 1\nDATA ascii\n1 2 3\n",
       "field 'y'"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string p = dir / ("bad" + std::to_string(i) + ".pcd");
    writeRaw(p, cases[i].first);
    const std::string msg = fileErrorOf(p, [&] { readScan(p); });
    EXPECT_NE(msg.find(cases[i].second), std::string::npos) << "case " << i << ": " << msg;
  }
  // Empty lines and CRLF line ends are fine; a whitespace-only line is not (PCL reads zeros).
  const std::string ok = dir / "ok.pcd";
  writeRaw(ok, head + "DATA ascii\r\n1 2 3\r\n4 5 nan\r\n\n");
  const std::string ok2 = dir / "ok2.pcd";
  writeRaw(ok2, head + "DATA ascii\n1 2 3\n\n4 5 nan\n\n");
  const std::string bad = dir / "blank.pcd";
  writeRaw(bad, head + "DATA ascii\n1 2 3\n  \n4 5 nan\n");
  const std::string msg = fileErrorOf(bad, [&] { readScan(bad); });
  EXPECT_NE(msg.find("line 2 has 0 values"), std::string::npos) << msg;
  EXPECT_EQ(readScan(ok2).points[1].y, 5.f);
  const Scan s = readScan(ok);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.points[1].y, 5.f);
  EXPECT_TRUE(std::isnan(s.points[1].z));
}

TEST(IoErrors, LabelCountMismatch) {
  TempDir dir("io_err_label");
  const std::string p = dir / "scan.label";
  writeLabelFile(p, {1, 2, 3});
  EXPECT_EQ(fileErrorOf(p, [&] { readLabelFile(p, 5); }), p + ": 3 labels, scan has 5 points");
  const std::string odd = dir / "odd.label";
  writeRaw(odd, "abcdef");
  EXPECT_EQ(fileErrorOf(odd, [&] { readLabelFile(odd); }),
            odd + ": size 6 is not a multiple of 4 bytes (.label: uint32 a point)");
}

TEST(IoErrors, EmptyCloud) {
  TempDir dir("io_err_empty");
  const std::string bin = dir / "empty.bin";
  writeBin(bin, Scan{});
  EXPECT_EQ(fileErrorOf(bin, [&] { readScan(bin); }), bin + ": no points");
  const std::string pcd = dir / "empty.pcd";
  writeLabeledCloud(pcd, Scan{}, {});
  EXPECT_EQ(fileErrorOf(pcd, [&] { readScan(pcd); }), pcd + ": no points");
  const std::string ascii = dir / "empty_ascii.pcd";
  writeRaw(ascii,
           "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\nHEIGHT 1\n"
           "POINTS 0\nDATA ascii\n");
  EXPECT_EQ(fileErrorOf(ascii, [&] { readScan(ascii); }), ascii + ": no points");
  const std::string ply = dir / "empty.ply";
  writeLabeledCloud(ply, Scan{}, {});
  EXPECT_EQ(fileErrorOf(ply, [&] { readScan(ply); }), ply + ": no points");
}

TEST(IoErrors, MissingXyz) {
  TempDir dir("io_err_noxyz");
  const std::string p = dir / "ab.pcd";
  writeRaw(p,
           "VERSION 0.7\nFIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
           "POINTS 1\nDATA ascii\n1 2 3\n");
  const std::string msg = fileErrorOf(p, [&] { readScan(p); });
  EXPECT_NE(msg.find("missing x/y/z fields (fields present: a b c)"), std::string::npos) << msg;
}

TEST(IoErrors, UnknownExtension) {
  TempDir dir("io_err_ext");
  const std::string p = dir / "scan.xyz";
  writeRaw(p, std::string(32, '\0'));
  EXPECT_EQ(fileErrorOf(p, [&] { readScan(p); }),
            p + ": unknown extension '.xyz' (expected .bin, .pcd, .ply, .las or .laz)");
  const std::string q = dir / "noext";
  writeRaw(q, std::string(32, '\0'));
  EXPECT_EQ(fileErrorOf(q, [&] { readScan(q); }),
            q + ": no extension (expected .bin, .pcd, .ply, .las or .laz)");
  fileErrorOf(p, [&] { readScanField(p, "label"); });
  const std::string out = dir / "out.las";
  fileErrorOf(out, [&] { writeLabeledCloud(out, sampleScan(), {}); });
  EXPECT_FALSE(fs::exists(out));
}

TEST(IoErrors, MissingFile) {
  TempDir dir("io_err_missing");
  for (const char* name : {"nope.bin", "nope.pcd", "nope.ply", "nope.xyz"}) {
    const std::string p = dir / name;
    EXPECT_EQ(fileErrorOf(p, [&] { readScan(p); }), p + ": cannot open: no such file");
  }
  const std::string l = dir / "nope.label";
  EXPECT_EQ(fileErrorOf(l, [&] { readLabelFile(l); }), l + ": cannot open: no such file");
  const std::string t = dir / "nope.txt";
  EXPECT_EQ(fileErrorOf(t, [&] { readTextFile(t); }), t + ": cannot open: no such file");
  const std::string f = dir / "nope.pcd";
  fileErrorOf(f, [&] { readScanField(f, "label"); });
  fileErrorOf(f, [&] { readGroundPointList(f, f); });
  const std::string d = dir / "subdir.pcd";
  fs::create_directories(d);
  EXPECT_EQ(fileErrorOf(d, [&] { readScan(d); }), d + ": is a folder, not a file");
}

// ---- atomic writes ----------------------------------------------------------------------------

TEST(IoAtomic, NothingLeftWithoutCommit) {
  TempDir dir("io_atomic");
  const std::string p = dir / "out.txt";
  std::string tmp;
  {
    AtomicFile f(p);
    tmp = f.tmpPath();
    EXPECT_EQ(f.path(), p);
    EXPECT_EQ(fs::path(tmp).parent_path(), fs::path(p).parent_path());
    // A short name of terramap's own naming, whatever the length of the target's name.
    EXPECT_EQ(fs::path(tmp).filename().string().rfind(".terramap-", 0), 0u) << tmp;
    EXPECT_LE(fs::path(tmp).filename().string().size(), 32u) << tmp;
    writeRaw(tmp, "half written");
    EXPECT_TRUE(fs::exists(tmp));
  }
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_FALSE(fs::exists(p));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(IoAtomic, OldContentKeptWithoutCommit) {
  TempDir dir("io_atomic_keep");
  const std::string p = dir / "out.txt";
  writeTextFile(p, "old");
  {
    AtomicFile f(p);
    writeRaw(f.tmpPath(), "new but abandoned");
  }
  EXPECT_EQ(readTextFile(p), "old");
  {
    AtomicFile f(p);
    writeRaw(f.tmpPath(), "new");
    f.commit();
    EXPECT_FALSE(fs::exists(f.tmpPath()));
  }
  EXPECT_EQ(readTextFile(p), "new");
}

TEST(IoAtomic, CommitFailureThrows) {
  TempDir dir("io_atomic_fail");
  const std::string p = dir / "out.txt";
  AtomicFile f(p);  // nothing written to the temporary: rename fails
  fileErrorOf(p, [&] { f.commit(); });
  EXPECT_FALSE(fs::exists(p));
}

TEST(IoAtomic, WriteIntoMissingFolderLeavesNothing) {
  TempDir dir("io_atomic_nodir");
  const std::string p = dir / "no/such/dir/out.bin";
  const std::string msg = fileErrorOf(p, [&] { writeBin(p, sampleScan()); });
  EXPECT_NE(msg.find("cannot create temporary file"), std::string::npos) << msg;
  fileErrorOf(p, [&] { writeLabelFile(p, {1}); });
  fileErrorOf(p + ".pcd", [&] { writeLabeledCloud(p + ".pcd", sampleScan(), {}); });
  fileErrorOf(p, [&] { writeTextFile(p, "x"); });
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(IoAtomic, WriterTemporaryNamesAreDistinct) {
  TempDir dir("io_atomic_names");
  AtomicFile a(dir / "x"), b(dir / "x");
  EXPECT_NE(a.tmpPath(), b.tmpPath());
}

// ---- shared real data -------------------------------------------------------------------------

TEST(IoShared, RellisBinAndLabels) {
  TERRAMAP_REQUIRE_SHARED(bin, "rellis3d_000104/000104.bin");
  TERRAMAP_REQUIRE_SHARED(label, "rellis3d_000104/000104.label");
  const Scan s = readScan(bin);
  EXPECT_EQ(s.size(), 131072u);
  EXPECT_EQ(s.origin, Eigen::Vector3d::Zero());
  size_t zeros = 0;
  for (const Point& p : s.points) zeros += (p.x == 0.f && p.y == 0.f && p.z == 0.f);
  EXPECT_EQ(zeros, 53364u);
  const std::vector<uint32_t> l = readLabelFile(label, s.size());
  EXPECT_EQ(l.size(), 131072u);
  std::set<uint32_t> classes;
  for (uint32_t v : l) classes.insert(labelClass(v));
  EXPECT_EQ(classes, std::set<uint32_t>({0, 3, 4, 17, 18, 19, 23, 31, 33}));
  EXPECT_EQ(fileErrorOf(label, [&] { readLabelFile(label, 124668); }),
            label + ": 131072 labels, scan has 124668 points");
}

TEST(IoShared, RellisPly) {
  TERRAMAP_REQUIRE_SHARED(ply, "rellis3d_000104/frame000104-1581624663_170.ply");
  const Scan s = readScan(ply);
  EXPECT_EQ(s.size(), 131072u);
  EXPECT_TRUE(s.has_intensity);
  EXPECT_EQ(s.origin, Eigen::Vector3d::Zero());
  size_t nonzero_intensity = 0;
  for (const Point& p : s.points) nonzero_intensity += p.intensity != 0.f;
  EXPECT_GT(nonzero_intensity, 0u);
  const std::vector<uint32_t> ring = readScanField(ply, "ring");
  ASSERT_EQ(ring.size(), 131072u);
  EXPECT_LT(*std::max_element(ring.begin(), ring.end()), 128u);
}

TEST(IoShared, IsprsCompressedPcdAndGround) {
  TERRAMAP_REQUIRE_SHARED(all, "isprs_filter_test/samp11-utm.pcd");
  TERRAMAP_REQUIRE_SHARED(ground, "isprs_filter_test/samp11-utm-ground.pcd");
  const Scan s = readScan(all);
  EXPECT_EQ(s.size(), 38010u);
  EXPECT_FALSE(s.has_intensity);
  EXPECT_NE(s.origin.x(), 0.0);
  EXPECT_NE(s.origin.y(), 0.0);
  EXPECT_EQ(s.origin.z(), 0.0);
  float min_x = 1e30f, min_y = 1e30f;
  for (const Point& p : s.points) {
    min_x = std::min(min_x, p.x);
    min_y = std::min(min_y, p.y);
  }
  EXPECT_GE(min_x, 0.f);
  EXPECT_LT(min_x, 1.f);
  EXPECT_GE(min_y, 0.f);
  EXPECT_LT(min_y, 1.f);

  const Scan g = readScan(ground, ReadOptions{0});
  std::set<std::tuple<float, float, float>> distinct;
  for (const Point& p : g.points) distinct.insert({p.x, p.y, p.z});
  const Scan a = readScan(all, ReadOptions{0});
  std::set<std::tuple<float, float, float>> all_distinct;
  for (const Point& p : a.points) all_distinct.insert({p.x, p.y, p.z});
  size_t ground_in_all = 0;
  for (const auto& t : distinct) ground_in_all += all_distinct.count(t);
  EXPECT_EQ(ground_in_all, distinct.size()) << "every ground point is in the all-points file";
  size_t all_marked_expected = 0;
  for (const Point& p : a.points) all_marked_expected += distinct.count({p.x, p.y, p.z});
  const std::vector<uint32_t> mark = readGroundPointList(all, ground);
  ASSERT_EQ(mark.size(), s.size());
  const size_t marked = std::count(mark.begin(), mark.end(), 1u);
  std::cout << "[ isprs ] samp11: " << s.size() << " points (" << all_distinct.size()
            << " distinct), ground file " << g.size() << " points (" << distinct.size()
            << " distinct), marked " << marked << "\n";
  EXPECT_EQ(marked, all_marked_expected);
  if (distinct.size() == g.size())
    EXPECT_EQ(marked, g.size());
  else
    EXPECT_GE(marked, distinct.size());  // duplicates in the ground file: each marks >= 1 point
}

TEST(IoShared, LidrTopographyClassification) {
  TERRAMAP_REQUIRE_SHARED(pcd, "lidr_topography/Topography_converted.pcd");
  const Scan s = readScan(pcd);
  EXPECT_EQ(s.size(), 73403u);
  EXPECT_TRUE(s.has_intensity);
  const std::vector<uint32_t> cls = readScanField(pcd, "classification");
  ASSERT_EQ(cls.size(), 73403u);
  EXPECT_EQ(std::count(cls.begin(), cls.end(), 2u), 8159);
  const std::string msg = fileErrorOf(pcd, [&] { readScanField(pcd, "label"); });
  EXPECT_NE(msg.find("x y z intensity classification return_number"), std::string::npos) << msg;
}

TEST(IoShared, KittiBinFast) {
  TERRAMAP_REQUIRE_SHARED(bin, "kitti_odometry_00/velodyne/000000.bin");
  Scan s = readScan(bin);  // warm the page cache
  EXPECT_EQ(s.size(), 124668u);
  const auto t0 = std::chrono::steady_clock::now();
  constexpr int kReps = 10;
  for (int i = 0; i < kReps; ++i) s = readScan(bin);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
      kReps;
  std::cout << "[ kitti ] readScan(000000.bin): " << ms << " ms\n";
  EXPECT_EQ(s.size(), 124668u);
  EXPECT_LT(ms, 100.0);  // ~1 ms in Release, ~25 ms under ASan Debug: loose on purpose
}

}  // namespace
}  // namespace terramap::io
