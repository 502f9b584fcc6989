// LAZ decoder (lib/io/src/laz.cpp) against laz-perf: fixtures from scripts/laz-fixtures OUT_DIR,
// found through TERRAMAP_LAZ_FIXTURES. Every X.laz must decode to X.laz-perf.bin byte for byte
// (or, where manifest.tsv notes laz-perf's scanner-channel bug, to X.input.bin, with the POINT14
// bytes still equal to laz-perf's). Damaged copies check that bad input gives one FileError line.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "../../lib/io/src/laz.hpp"
#include "terramap/core/error.hpp"

using terramap::FileError;
using terramap::io::detail::LazDecoder;
using terramap::io::detail::LazInfo;

namespace {

std::vector<uint8_t> slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
void spit(const std::string& path, const std::vector<uint8_t>& d) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(d.data()), std::streamsize(d.size()));
}
bool exists(const std::string& p) { return std::ifstream(p).good(); }

template <class T>
T get(const std::vector<uint8_t>& d, size_t o) {
  T v{};
  if (o + sizeof(T) <= d.size()) std::memcpy(&v, &d[o], sizeof(T));
  return v;
}
template <class T>
void put(std::vector<uint8_t>& d, size_t o, T v) {
  std::memcpy(&d[o], &v, sizeof(T));
}

/// The LAS header fields LazDecoder needs (what las.cpp will hand it), plus the VLR's offset.
struct Parsed {
  LazInfo info;
  size_t vlr_payload = 0;  // file offset of the LASzip VLR payload
};
Parsed parseLas(const std::vector<uint8_t>& d) {
  Parsed p;
  LazInfo& in = p.info;
  in.point_format = d[104] & 0x3F;
  in.record_length = get<uint16_t>(d, 105);
  in.offset_to_points = get<uint32_t>(d, 96);
  in.point_count = get<uint32_t>(d, 107);
  const uint16_t header_size = get<uint16_t>(d, 94);
  if (d[25] >= 4 && header_size >= 375 && get<uint64_t>(d, 247)) in.point_count = get<uint64_t>(d, 247);
  in.end = d.size();
  size_t off = header_size;
  const uint32_t nvlr = get<uint32_t>(d, 100);
  for (uint32_t i = 0; i < nvlr && off + 54 <= d.size(); ++i) {
    const uint16_t rid = get<uint16_t>(d, off + 18), len = get<uint16_t>(d, off + 20);
    if (std::memcmp(&d[off + 2], "laszip encoded", 14) == 0 && rid == 22204) {
      in.laszip_vlr.assign(d.begin() + long(off + 54), d.begin() + long(off + 54 + len));
      p.vlr_payload = off + 54;
    }
    off += 54 + len;
  }
  return p;
}

/// TERRAMAP_LAZ_FIXTURES, else the build folder's laz-fixtures (scripts/test writes it there).
std::string fixtureDir() {
  const char* e = std::getenv("TERRAMAP_LAZ_FIXTURES");
  std::string d = e && *e ? e : "";
#ifdef TERRAMAP_BINARY_DIR
  if (d.empty()) d = TERRAMAP_BINARY_DIR "/laz-fixtures";
#endif
  return exists(d + "/manifest.tsv") ? d : "";
}

struct Row {
  std::string name, check;
  int format = 0;
  size_t record_length = 0, count = 0;
};
std::vector<Row> manifest(const std::string& dir) {
  std::vector<Row> rows;
  std::ifstream f(dir + "/manifest.tsv");
  std::string line;
  std::getline(f, line);  // header
  while (std::getline(f, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, '\t')) c.push_back(cell);
    if (c.size() < 4) continue;
    Row r;
    r.name = c[0];
    r.format = std::stoi(c[1]);
    r.record_length = std::stoul(c[2]);
    r.count = std::stoul(c[3]);
    r.check = c.size() > 7 ? c[7] : "";
    rows.push_back(r);
  }
  return rows;
}

/// Decodes a whole file with odd batch sizes (exercises batches that end inside a chunk).
std::vector<uint8_t> decodeAll(const std::string& path, const LazInfo& info, size_t batch = 777) {
  LazDecoder d(path, info);
  std::vector<uint8_t> out(size_t(info.point_count) * info.record_length);
  size_t got = 0;
  while (got < info.point_count) {
    const size_t k = d.readPoints(out.data() + got * info.record_length,
                                  std::min<size_t>(batch, size_t(info.point_count) - got));
    if (k == 0) break;
    got += k;
  }
  out.resize(got * info.record_length);
  return out;
}

size_t differing(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b, size_t rl, size_t cols) {
  size_t n = 0;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    if ((i % rl) < cols && a[i] != b[i]) ++n;
  return n + (a.size() > b.size() ? a.size() - b.size() : b.size() - a.size());
}

std::string tempDir() {
  const char* t = std::getenv("TMPDIR");
  std::string base = (t && *t) ? t : "/tmp";
  char tmpl[512];
  std::snprintf(tmpl, sizeof tmpl, "%s/terramap_laz_XXXXXX", base.c_str());
  const char* d = mkdtemp(tmpl);
  return d ? d : base;
}

/// Expects decoding `path` (with `info`) to throw a one-line FileError mentioning `needle`.
void expectFileError(const std::string& path, const LazInfo& info, const std::string& needle) {
  try {
    decodeAll(path, info, 5000);
    ADD_FAILURE() << path << ": decoded without error, expected \"" << needle << "\"";
  } catch (const FileError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
  }
}

}  // namespace

TEST(Laz, FixturesMatchLazPerf) {
  const std::string dir = fixtureDir();
  if (dir.empty()) GTEST_SKIP() << "TERRAMAP_LAZ_FIXTURES unset or without manifest.tsv (run scripts/laz-fixtures DIR)";
  const auto rows = manifest(dir);
  ASSERT_FALSE(rows.empty());
  for (const Row& r : rows) {
    SCOPED_TRACE(r.name);
    const std::string path = dir + "/" + r.name;
    const Parsed p = parseLas(slurp(path));
    EXPECT_EQ(p.info.point_format, r.format);
    EXPECT_EQ(p.info.record_length, r.record_length);
    EXPECT_EQ(p.info.point_count, r.count);
    const std::vector<uint8_t> mine = decodeAll(path, p.info);
    const std::vector<uint8_t> lazperf = slurp(path + "-perf.bin");
    const std::string input = dir + "/" + r.name.substr(0, r.name.size() - 4) + ".input.bin";
    if (exists(input)) {
      // laz-perf's scanner-channel bug affects RGB / NIR / extra bytes only: POINT14 must agree
      const size_t d14 = differing(mine, lazperf, r.record_length, 30);
      const size_t din = differing(mine, slurp(input), r.record_length, r.record_length);
      EXPECT_EQ(d14, 0u) << "POINT14 bytes differ from laz-perf";
      EXPECT_EQ(din, 0u) << "differ from the encoded input";
      std::printf("laz: %-28s format %d, %7zu points, %zu bytes of records: %zu POINT14 bytes differ from laz-perf, "
                  "%zu bytes from the encoded input\n", r.name.c_str(), r.format, r.count, mine.size(), d14, din);
    } else {
      const size_t d = differing(mine, lazperf, r.record_length, r.record_length);
      EXPECT_EQ(d, 0u) << "bytes differ from laz-perf";
      std::printf("laz: %-28s format %d, %7zu points, %zu bytes of records: %zu bytes differ from laz-perf\n",
                  r.name.c_str(), r.format, r.count, mine.size(), d);
    }
  }
}

TEST(Laz, SharedTopographyMatchesLazPerf) {
#ifdef TERRAMAP_SOURCE_DIR
  const std::string topo = TERRAMAP_SOURCE_DIR "/../shared/data/lidr_topography/Topography.laz";
#else
  const std::string topo = "../shared/data/lidr_topography/Topography.laz";
#endif
  if (!exists(topo)) GTEST_SKIP() << topo << " absent";
  const std::string dir = fixtureDir();
  if (dir.empty() || !exists(dir + "/topography.laz-perf.bin"))
    GTEST_SKIP() << "laz-perf reference (TERRAMAP_LAZ_FIXTURES/topography.laz-perf.bin) absent";
  const Parsed p = parseLas(slurp(topo));
  EXPECT_EQ(p.info.point_count, 73403u);
  const std::vector<uint8_t> mine = decodeAll(topo, p.info, 100000);
  const std::vector<uint8_t> ref = slurp(dir + "/topography.laz-perf.bin");
  ASSERT_EQ(mine.size(), ref.size());
  EXPECT_EQ(differing(mine, ref, p.info.record_length, p.info.record_length), 0u);
}

TEST(Laz, BadInputGivesOneFileErrorLine) {
  const std::string dir = fixtureDir();
  if (dir.empty()) GTEST_SKIP() << "TERRAMAP_LAZ_FIXTURES unset or without manifest.tsv (run scripts/laz-fixtures DIR)";
  const std::string tmp = tempDir();
  for (const std::string name : {"f1_las12_fixed1000.laz", "f6_las14_fixed1000.laz", "f0_las14_var.laz"}) {
    SCOPED_TRACE(name);
    if (!exists(dir + "/" + name)) continue;
    const std::vector<uint8_t> good = slurp(dir + "/" + name);
    const Parsed p = parseLas(good);
    const size_t table_ptr = size_t(p.info.offset_to_points);
    const uint64_t table_pos = get<uint64_t>(good, table_ptr);
    const std::string path = tmp + "/" + name;

    // truncated in the middle of a chunk, chunk table (at the end) lost with it
    std::vector<uint8_t> cut(good.begin(), good.begin() + long(table_ptr + 8 + (table_pos - table_ptr) / 2));
    spit(path, cut);
    LazInfo info = p.info;
    info.end = cut.size();
    expectFileError(path, info, "chunk table offset");
    // the same, and the writer never wrote a chunk table: the chunks are walked until the data ends
    put<int64_t>(cut, table_ptr, 0);
    spit(path, cut);
    if (name.find("var") == std::string::npos)
      expectFileError(path, info, "truncated");
    else
      expectFileError(path, info, "no chunk table");

    // chunk table offset past the end of the file
    std::vector<uint8_t> far = good;
    put<uint64_t>(far, table_ptr, good.size() + 4096);
    spit(path, far);
    expectFileError(path, p.info, "past the end of the file");

    // chunk table that lies about the points (header and table disagree)
    spit(path, good);
    info = p.info;
    info.point_count += 5;
    expectFileError(path, info, "chunk");
    info.point_count = p.info.point_count * 1000000000ull;  // size bomb: no allocation by count
    expectFileError(path, info, "chunk table");

    // chunk table entry pointing past the table (byte sizes that lie)
    std::vector<uint8_t> lie = good;
    put<uint32_t>(lie, size_t(table_pos) + 4, get<uint32_t>(good, size_t(table_pos) + 4));
    for (size_t i = size_t(table_pos) + 8; i < lie.size(); ++i) lie[i] = 0xFF;
    spit(path, lie);
    expectFileError(path, p.info, "chunk");

    // VLR claiming absurd item counts, chunk size 0, item sizes that do not add up
    std::vector<uint8_t> vlr = good;
    put<uint16_t>(vlr, p.vlr_payload + 32, 65535);
    spit(path, vlr);
    Parsed q = parseLas(vlr);
    expectFileError(path, q.info, "claims 65535 items");
    vlr = good;
    put<uint32_t>(vlr, p.vlr_payload + 12, 0);
    spit(path, vlr);
    q = parseLas(vlr);
    expectFileError(path, q.info, "chunk size is 0");
    vlr = good;
    put<uint16_t>(vlr, p.vlr_payload + 34 + 2, 60000);
    spit(path, vlr);
    q = parseLas(vlr);
    expectFileError(path, q.info, "add up to");
    info = p.info;
    info.laszip_vlr.resize(10);
    spit(path, good);
    expectFileError(path, info, "LASzip VLR");
  }
  std::remove((tmp + "/f1_las12_fixed1000.laz").c_str());
  std::remove((tmp + "/f6_las14_fixed1000.laz").c_str());
  std::remove((tmp + "/f0_las14_var.laz").c_str());
  std::remove(tmp.c_str());
}

TEST(Laz, MissingFileAndUnsupportedFormat) {
  LazInfo info;
  info.point_format = 1;
  info.record_length = 28;
  info.point_count = 1;
  EXPECT_THROW(LazDecoder("/nonexistent/x.laz", info), FileError);
  const std::string dir = fixtureDir();
  if (dir.empty()) GTEST_SKIP() << "TERRAMAP_LAZ_FIXTURES unset";
  const std::string path = dir + "/f1_las12_fixed1000.laz";
  Parsed p = parseLas(slurp(path));
  p.info.point_format = 4;  // waveform formats are not supported
  expectFileError(path, p.info, "not supported");
}
