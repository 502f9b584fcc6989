// `terramap ground` on LAS files as a user runs it: IN.las --output OUT.las keeps every byte of
// the input but the ASPRS classification (2 ground, 1 unclassified), a non-LAS input written as
// LAS 1.2 format 1, ground-train field:classification on LAS, and bad LAS input (truncated, a
// point count that disagrees with the file size, LAZ): one line naming the file, exit 1, no
// output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "../../lib/io/src/las.hpp"
#include "cli_util.hpp"
#include "terramap/io/io.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

namespace fs = std::filesystem;
using terramap::testing::CliRun;
using terramap::testing::slurp;
using terramap::testing::TempDir;

const std::string kPcd = TERRAMAP_SOURCE_DIR "/data/scans/samp11-utm.pcd";

CliRun run(const TempDir& dir, const std::string& args) {
  return terramap::testing::runShell(dir, "'" TERRAMAP_EXE "' " + args);
}

size_t lineCount(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

void writeRaw(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
  ASSERT_TRUE(f.good()) << path;
}

/// The ISPRS sample as a LAS file of `format` (1.4 for 6-10, else 1.2) with 3 extra bytes a
/// record, a VLR, and every other field filled with varied values.
std::string writeSampleLas(const TempDir& dir, int format) {
  const Scan s = io::readScan(kPcd);
  io::detail::LasWriteSpec spec;
  spec.version_minor = format >= 6 ? 4 : 2;
  spec.point_format = uint8_t(format);
  spec.record_length = uint16_t(io::detail::lasMinRecordLength(format) + 3);
  spec.offset = {{s.origin.x(), s.origin.y(), s.origin.z()}};
  spec.creation_day = 100, spec.creation_year = 2020;
  std::mt19937 rng{uint32_t(format)};
  std::vector<io::detail::LasPoint> pts(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    io::detail::LasPoint& p = pts[i];
    p.X = int32_t(std::lround(double(s.points[i].x) * 1000));
    p.Y = int32_t(std::lround(double(s.points[i].y) * 1000));
    p.Z = int32_t(std::lround(double(s.points[i].z) * 1000));
    p.intensity = uint16_t(rng());
    p.return_number = 1 + rng() % 3, p.number_of_returns = 3;
    p.classification = uint8_t(rng() % (format >= 6 ? 256 : 32));
    p.synthetic = rng() % 2, p.key_point = rng() % 2, p.withheld = rng() % 2;
    p.scan_angle = int16_t(int(rng() % 61) - 30);
    p.user_data = uint8_t(rng()), p.point_source_id = uint16_t(rng());
    p.gps_time = double(i) * 0.001;
    p.red = uint16_t(rng()), p.green = uint16_t(rng()), p.blue = uint16_t(rng()), p.nir = uint16_t(rng());
  }
  const std::string tmp = dir / "plain.las", path = dir / ("in" + std::to_string(format) + ".las");
  io::detail::writeLasPoints(tmp, spec, pts);
  std::string b = slurp(tmp);
  fs::remove(tmp);
  // A 20-byte VLR between header and points, extra bytes with content.
  const size_t hs = spec.version_minor == 4 ? 375 : 227;
  std::string vlr(54 + 20, 'V');
  const uint16_t len = 20;
  std::memcpy(&vlr[20], &len, 2);
  const uint32_t offset = uint32_t(hs + vlr.size()), nvlr = 1;
  std::memcpy(&b[96], &offset, 4);
  std::memcpy(&b[100], &nvlr, 4);
  b.insert(hs, vlr);
  for (size_t i = 0; i < pts.size(); ++i)
    for (size_t k = 1; k <= 3; ++k) b[offset + (i + 1) * spec.record_length - k] = char(i * k);
  writeRaw(path, b);
  return path;
}

TEST(CliLas, GroundOnLasSetsOnlyTheClassification) {
  TempDir dir("cli_las_ground");
  for (int format : {1, 3, 8}) {
    SCOPED_TRACE("format " + std::to_string(format));
    const std::string in = writeSampleLas(dir, format);
    const CliRun r = run(dir, "ground " + in + " --model airborne --output out.las");
    ASSERT_EQ(r.code, 0) << r.err;
    const CliRun rl = run(dir, "ground " + in + " --model airborne --output out.label");
    ASSERT_EQ(rl.code, 0) << rl.err;
    const std::string a = slurp(in), b = slurp(dir / "out.las");
    ASSERT_EQ(a.size(), b.size());
    const io::detail::LasHeader h = io::detail::readLasHeader(in);
    EXPECT_EQ(a.substr(0, h.offset_to_points), b.substr(0, h.offset_to_points));  // header and VLR
    const std::vector<uint32_t> labels = io::readLabelFile(dir / "out.label", h.point_count);
    const size_t cls = format <= 5 ? 15 : 16;
    size_t ground = 0;
    for (size_t i = 0; i < h.point_count; ++i) {
      const size_t r0 = h.offset_to_points + i * h.record_length;
      for (size_t k = 0; k < h.record_length; ++k) {
        if (k == cls) continue;
        ASSERT_EQ(a[r0 + k], b[r0 + k]) << "point " << i << " byte " << k;
      }
      const uint8_t was = uint8_t(a[r0 + cls]), now = uint8_t(b[r0 + cls]);
      const uint8_t want = labels[i] == 1 ? 2 : 1;
      ground += labels[i] == 1;
      if (format <= 5) {
        ASSERT_EQ(now & 31, want) << i;
        ASSERT_EQ(now & 0xE0, was & 0xE0) << i;
      } else {
        ASSERT_EQ(now, want) << i;
      }
    }
    EXPECT_GT(ground, h.point_count / 10);
    EXPECT_LT(ground, h.point_count);
    EXPECT_EQ(io::readScanField(dir / "out.las", "classification").size(), h.point_count);
  }
}

TEST(CliLas, GroundOnPcdWritesLas12Format1) {
  TempDir dir("cli_las_from_pcd");
  const CliRun r = run(dir, "ground " + kPcd + " --model airborne --output out.las");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(run(dir, "ground " + kPcd + " --model airborne --output out.label").code, 0);
  const io::detail::LasHeader h = io::detail::readLasHeader(dir / "out.las");
  EXPECT_EQ(h.version_minor, 2);
  EXPECT_EQ(h.point_format, 1);
  EXPECT_EQ(h.scale[0], 0.001);
  const Scan pcd = io::readScan(kPcd);
  EXPECT_EQ(h.offset[0], pcd.origin.x());
  const std::vector<uint32_t> labels = io::readLabelFile(dir / "out.label");
  const std::vector<uint32_t> cls = io::readScanField(dir / "out.las", "classification");
  ASSERT_EQ(cls.size(), labels.size());
  for (size_t i = 0; i < cls.size(); ++i) ASSERT_EQ(cls[i], labels[i] == 1 ? 2u : 1u) << i;
  // And back: ground on the LAS output gives the same labels.
  ASSERT_EQ(run(dir, "ground out.las --model airborne --output again.label").code, 0);
  const std::vector<uint32_t> again = io::readLabelFile(dir / "again.label");
  size_t same = 0;
  for (size_t i = 0; i < labels.size(); ++i) same += again[i] == labels[i];
  EXPECT_GT(double(same), 0.99 * double(labels.size()));
}

TEST(CliLas, GroundTrainAndEvalReadLasClassification) {
  TempDir dir("cli_las_train");
  const std::string in = writeSampleLas(dir, 6);
  ASSERT_EQ(run(dir, "ground " + in + " --model airborne --output cls.las").code, 0);
  ASSERT_EQ(run(dir, "ground " + in + " --model airborne --output cls.label").code, 0);
  const CliRun t = run(dir, "ground-train --scan cls.las --labels field:classification --ground-classes 2 "
                            "--ray-model vertical --folds 0 --max-samples 500 --output m.model");
  EXPECT_EQ(t.code, 0) << t.err;
  EXPECT_TRUE(fs::exists(dir / "m.model"));
  // The LAS classification (2 ground) scored against the labels it was written from: F1 1.
  const CliRun e = run(dir, "ground-eval --pred cls.label --truth field:classification --ground-classes 2 --scan cls.las");
  EXPECT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.out.find("F1 1.0000"), std::string::npos) << e.out;
  // A LAS prediction (classification 2 = ground) is read by ground-eval as such.
  const CliRun p = run(dir, "ground-eval --pred cls.las --truth field:classification --ground-classes 2 --scan cls.las");
  EXPECT_EQ(p.code, 0) << p.err;
  EXPECT_NE(p.out.find("F1 1.0000"), std::string::npos) << p.out;
}

/// Bad LAS input: exit 1, one line on stderr naming the file and `expect`, no output.
void expectRefused(const TempDir& dir, const std::string& in, const std::string& expect) {
  SCOPED_TRACE(in);
  const CliRun r = run(dir, "ground " + in + " --model airborne --output out.las");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(lineCount(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find(in + ": "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.las"));
  EXPECT_FALSE(fs::exists(dir / "out.las.params.yaml"));
  for (const auto& e : fs::directory_iterator(dir.path()))
    EXPECT_NE(e.path().filename().string().rfind(".terramap-", 0), 0u) << e.path();
}

TEST(CliLas, TruncatedLasIsRefused) {
  TempDir dir("cli_las_truncated");
  const std::string good = slurp(writeSampleLas(dir, 3));
  writeRaw(dir / "cut.las", good.substr(0, good.size() - 1000));
  expectRefused(dir, dir / "cut.las", "truncated LAS file: the header says");
  writeRaw(dir / "cuthead.las", good.substr(0, 100));
  expectRefused(dir, dir / "cuthead.las", "truncated LAS header");
}

TEST(CliLas, PointCountThatDisagreesWithTheFileSizeIsRefused) {
  TempDir dir("cli_las_count");
  std::string b = slurp(writeSampleLas(dir, 1));
  uint32_t n;
  std::memcpy(&n, &b[107], 4);
  n -= 1;
  std::memcpy(&b[107], &n, 4);
  writeRaw(dir / "count.las", b);
  expectRefused(dir, dir / "count.las", "point count " + std::to_string(n) + " disagrees with the file size");
}

TEST(CliLas, CompressionBitWithoutLaszipVlrIsRefused) {
  TempDir dir("cli_las_laz");
  std::string b = slurp(writeSampleLas(dir, 1));
  writeRaw(dir / "tile.laz", b);
  expectRefused(dir, dir / "tile.laz", "a .laz file whose point format 1 has no compression bit");
  b[104] = char(0x80 | 1);  // a compressed point format without the LASzip VLR
  writeRaw(dir / "packed.las", b);
  expectRefused(dir, dir / "packed.las", "point format 1 has the compression bit but the file has no LASzip VLR");
}

}  // namespace
}  // namespace terramap
