// `terramap ground` on LAZ (issue 26): each LAZ fixture of scripts/laz-fixtures (the shared
// Topography.laz written by LASzip, and the ISPRS samples as LAZ of point formats 0-3 and 6-8)
// against the same points as LAS, built from laz-perf's decoding of it (an independent decoder):
// the same labels, and `--output X.las` byte for byte the same decompressed, classified file.
// `--output X.laz` (our encoder) reads back to that file, and laz-perf decodes it to the same
// records. Fields (readScanField) and bad LAZ through the command line too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <set>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "terramap/io/io.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

namespace fs = std::filesystem;
using terramap::testing::CliRun;
using terramap::testing::slurp;
using terramap::testing::TempDir;

// The airborne model without its TIN densification (the slowest stage, and nothing LAZ-specific):
// the comparisons are of files, and this keeps the test at a few seconds, also under ASan.
const std::string kModel = "--model airborne --densify-cell 0";

// The fixtures whose `--output .laz` is checked: one of each point format family and chunking.
const std::set<std::string> kOutputChecked = {"topography",         "f0_las14_var",     "f3_las14_var_eb5",
                                              "f6_las14_fixed1000", "f7_las14_var_eb2", "f8_las14_var"};
#if defined(__SANITIZE_ADDRESS__)
const std::set<std::string> kAsanSubset = {"f0_las14_var", "f6_las14_fixed1000", "f7_las14_var_eb2"};
#endif

CliRun run(const TempDir& dir, const std::string& args) {
  return terramap::testing::runShell(dir, "'" TERRAMAP_EXE "' " + args);
}

std::string fixtureDir() {
  const char* e = std::getenv("TERRAMAP_LAZ_FIXTURES");
  const std::string d = e && *e ? std::string(e) : std::string(TERRAMAP_BINARY_DIR "/laz-fixtures");
  return fs::exists(d + "/manifest.tsv") ? d : "";
}

template <class T>
T at(const std::string& b, size_t o) {
  T v{};
  std::memcpy(&v, &b[o], sizeof(T));
  return v;
}
template <class T>
void put(std::string& b, size_t o, T v) {
  std::memcpy(&b[o], &v, sizeof(T));
}

/// The LAS file a LAZ file decompresses to, with `records` as its points: the LAZ header and
/// VLRs (the LASzip VLR removed, the compression bit cleared, the offset moved), then the records.
std::string lasOf(const std::string& laz, const std::string& records) {
  const uint16_t header_size = at<uint16_t>(laz, 94);
  const uint32_t offset = at<uint32_t>(laz, 96), nvlr = at<uint32_t>(laz, 100);
  std::string head = laz.substr(0, offset);
  size_t pos = header_size;
  for (uint32_t k = 0; k < nvlr; ++k) {
    const size_t len = 54 + at<uint16_t>(head, pos + 20);
    if (head.compare(pos + 2, 14, "laszip encoded") == 0 && at<uint16_t>(head, pos + 18) == 22204) {
      head.erase(pos, len);
      put<uint32_t>(head, 96, uint32_t(offset - len));
      put<uint32_t>(head, 100, nvlr - 1);
      break;
    }
    pos += len;
  }
  head[104] = char(uint8_t(head[104]) & 0x3F);
  return head + records;
}

void writeRaw(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

TEST(CliLaz, GroundOnLazEqualsGroundOnTheLazPerfDecodedLas) {
  const std::string fx = fixtureDir();
  if (fx.empty()) GTEST_SKIP() << "no LAZ fixtures (scripts/laz-fixtures BUILD/laz-fixtures; needs ../shared/data and npm)";
  TempDir dir("cli_laz");
  std::ifstream manifest(fx + "/manifest.tsv");
  std::string line;
  size_t files = 0, lazperf_checked = 0;
  while (std::getline(manifest, line)) {
    std::istringstream ls(line);
    std::string name;
    std::getline(ls, name, '\t');
    if (name.size() < 5 || name.substr(name.size() - 4) != ".laz") continue;  // the header row
    const std::string stem = name.substr(0, name.size() - 4);
    // laz-perf decodes the colour of multi-channel files wrongly (docs/laz.md):
    // those are checked against the encoded input by test_io's Laz tests, not here.
    if (fs::exists(fx + "/" + stem + ".input.bin")) continue;
#if defined(__SANITIZE_ADDRESS__)
    // Under ASan (scripts/test --sanitize) 3 files, both compressors: 85 s for all 15, and the
    // decoder itself meets every fixture in test_io's Laz tests.
    if (!kAsanSubset.count(stem)) continue;
#endif
    SCOPED_TRACE(name);
    const std::string laz = fx + "/" + name;
    writeRaw(dir / (stem + ".las"), lasOf(slurp(laz), slurp(fx + "/" + stem + ".laz-perf.bin")));
    CliRun r = run(dir, "ground '" + laz + "' " + kModel + " --output " + stem + ".laz.label");
    ASSERT_EQ(r.code, 0) << r.err;
    r = run(dir, "ground " + stem + ".las " + kModel + " --output " + stem + ".las.label");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(slurp(dir / (stem + ".laz.label")), slurp(dir / (stem + ".las.label")));
    // The classified copy of the LAZ input is the decompressed file with the classification set.
    r = run(dir, "ground '" + laz + "' " + kModel + " --output " + stem + ".from_laz.las");
    ASSERT_EQ(r.code, 0) << r.err;
    r = run(dir, "ground " + stem + ".las " + kModel + " --output " + stem + ".from_las.las");
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string a = slurp(dir / (stem + ".from_laz.las")), b = slurp(dir / (stem + ".from_las.las"));
    EXPECT_EQ(a.size(), b.size());
    EXPECT_TRUE(a == b) << "the classified LAS of the LAZ differs from that of the laz-perf LAS";
    // --output X.laz: the same classified copy compressed by our encoder. laz-perf decodes it to
    // the records of the classified LAS, and terramap reads it back to the same LAS. (On one
    // file of each point format family and chunking, to keep the suite's time.)
    if (kOutputChecked.count(stem)) {
      r = run(dir, "ground '" + laz + "' " + kModel + " --output " + stem + ".out.laz");
      ASSERT_EQ(r.code, 0) << r.err;
      r = run(dir, "ground " + stem + ".out.laz " + kModel + " --output " + stem + ".out.las");
      ASSERT_EQ(r.code, 0) << r.err;
      EXPECT_TRUE(slurp(dir / (stem + ".out.las")) == a) << "the LAZ output does not read back to the classified LAS";
      r = terramap::testing::runShell(dir, "command -v node >/dev/null && node '" TERRAMAP_SOURCE_DIR
                                           "/scripts/laz-fixtures-node/decode.mjs' '" + fx + "' " + stem + ".out.laz " +
                                           stem + ".out.lp.bin");
      if (r.code == 0) {
        const uint32_t offset = at<uint32_t>(a, 96);
        EXPECT_TRUE(slurp(dir / (stem + ".out.lp.bin")) == a.substr(offset)) << "laz-perf decodes our LAZ output otherwise";
        ++lazperf_checked;
      }
    }
    // Every standard field reads the same from the LAZ as from the LAS.
    for (const char* field : {"classification", "intensity", "return_number", "point_source_id"})
      EXPECT_EQ(io::readScanField(laz, field), io::readScanField(dir / (stem + ".las"), field)) << field;
    ++files;
  }
#if defined(__SANITIZE_ADDRESS__)
  EXPECT_EQ(files, kAsanSubset.size()) << "the manifest lacks a file of the ASan subset";
  EXPECT_EQ(lazperf_checked, kAsanSubset.size()) << "node / laz-perf did not decode the LAZ outputs";
#else
  EXPECT_GE(files, 10u) << "the manifest lists fewer LAZ files than scripts/laz-fixtures writes";
  EXPECT_GE(lazperf_checked, kOutputChecked.size()) << "node / laz-perf did not decode the LAZ outputs";
#endif
  std::printf("laz: %zu LAZ fixtures labelled as their laz-perf-decoded LAS, byte for byte; %zu LAZ outputs decoded by "
              "laz-perf to the classified LAS's records\n", files, lazperf_checked);
}

TEST(CliLaz, DamagedLazIsOneLineNamingTheFileWithNoOutput) {
  const std::string fx = fixtureDir();
  if (fx.empty() || !fs::exists(fx + "/f1_las12_fixed1000.laz")) GTEST_SKIP() << "no LAZ fixtures";
  TempDir dir("cli_laz_bad");
  const std::string good = slurp(fx + "/f1_las12_fixed1000.laz");
  writeRaw(dir / "cut.laz", good.substr(0, good.size() * 2 / 3));  // truncated inside a chunk
  std::string vlr = good;
  put<uint32_t>(vlr, 107, at<uint32_t>(vlr, 107) * 1000);  // a size bomb: 1000x the points
  writeRaw(dir / "bomb.laz", vlr);
  for (const char* f : {"cut.laz", "bomb.laz"}) {
    SCOPED_TRACE(f);
    const CliRun r = run(dir, std::string("ground ") + f + " " + kModel + " --output out.las");
    EXPECT_EQ(r.code, 1);
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(std::string(f) + ": "), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.las"));
    EXPECT_FALSE(fs::exists(dir / "out.las.params.yaml"));
  }
}

}  // namespace
}  // namespace terramap
