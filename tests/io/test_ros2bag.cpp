// ROS 2 bags: MCAP files and rosbag2 folders (sqlite3 and mcap storage).
//  - Fixtures written by others' code (scripts/bag-fixtures-ros2: @mcap/core's McapWriter,
//    @foxglove/rosmsg2-serialization's CDR, Python's sqlite3) in the folder named by the
//    environment variable TERRAMAP_BAG_FIXTURES: skipped with a reason when it is unset or absent.
//  - Files written here from the MCAP specification (a writer apart from the reader, with its own
//    bitwise CRC-32), read back message for message, and every kind of lie the reader must refuse.
#include "terramap/io/ros2bag.hpp"
#include "terramap/io/ros_messages.hpp"

#include <gtest/gtest.h>
#include <lz4frame.h>
#include <sqlite3.h>
#include <zstd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "terramap/core/error.hpp"
#include "test_util.hpp"

namespace terramap::io {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;
using terramap::testing::TempDir;

// --- an MCAP writer from the specification ------------------------------------------------------

void put16(Bytes& b, uint16_t v) { for (int i = 0; i < 2; ++i) b.push_back(uint8_t(v >> (8 * i))); }
void put32(Bytes& b, uint32_t v) { for (int i = 0; i < 4; ++i) b.push_back(uint8_t(v >> (8 * i))); }
void put64(Bytes& b, uint64_t v) { for (int i = 0; i < 8; ++i) b.push_back(uint8_t(v >> (8 * i))); }
void putStr(Bytes& b, const std::string& s) {
  put32(b, uint32_t(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}
void append(Bytes& b, const Bytes& x) { b.insert(b.end(), x.begin(), x.end()); }
void set32(Bytes& b, uint64_t at, uint32_t v) { for (int i = 0; i < 4; ++i) b[at + i] = uint8_t(v >> (8 * i)); }
void set64(Bytes& b, uint64_t at, uint64_t v) { for (int i = 0; i < 8; ++i) b[at + i] = uint8_t(v >> (8 * i)); }

/// CRC-32 bit by bit (the reader uses tables: two implementations).
uint32_t bitCrc(const uint8_t* p, size_t n) {
  uint32_t c = 0xffffffffu;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

Bytes record(uint8_t op, const Bytes& content) {
  Bytes r{op};
  put64(r, content.size());
  append(r, content);
  return r;
}

const uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

struct TMsg {
  uint16_t channel;
  uint64_t t;
  std::string payload;
};
struct TChunk {
  std::vector<TMsg> msgs;
  std::string compression;  ///< "", "zstd", "lz4", or any other name (then stored as is)
};
struct TChannel {
  uint16_t id;
  std::string topic, encoding = "cdr";
};
struct TFile {
  std::vector<TChannel> channels;
  std::vector<TChunk> chunks;
  std::vector<TMsg> loose;  ///< messages outside chunks, before them
  bool summary = true;
};
/// Where the writer put things (for the tests that make the file lie).
struct TLayout {
  std::vector<uint64_t> chunk_pos, chunk_index_pos, message_index_pos;
  uint64_t summary_start = 0, summary_offset_start = 0, footer_pos = 0;
};

Bytes compress(const Bytes& raw, const std::string& how) {
  if (how == "zstd") {
    Bytes out(ZSTD_compressBound(raw.size()));
    const size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), 3);
    EXPECT_FALSE(ZSTD_isError(n));
    out.resize(n);
    return out;
  }
  if (how == "lz4") {
    Bytes out(LZ4F_compressFrameBound(raw.size(), nullptr));
    const size_t n = LZ4F_compressFrame(out.data(), out.size(), raw.data(), raw.size(), nullptr);
    EXPECT_FALSE(LZ4F_isError(n));
    out.resize(n);
    return out;
  }
  return raw;
}

Bytes schemaContent() {
  Bytes s;
  put16(s, 1);
  putStr(s, "sensor_msgs/msg/PointCloud2");
  putStr(s, "ros2msg");
  putStr(s, "std_msgs/Header header\n...");
  return s;
}
Bytes channelContent(const TChannel& c) {
  Bytes s;
  put16(s, c.id);
  put16(s, 1);
  putStr(s, c.topic);
  putStr(s, c.encoding);
  put32(s, 0);  // metadata: an empty map
  return s;
}
Bytes messageRecord(const TMsg& m, uint32_t seq) {
  Bytes s;
  put16(s, m.channel);
  put32(s, seq);
  put64(s, m.t);
  put64(s, m.t);
  s.insert(s.end(), m.payload.begin(), m.payload.end());
  return record(0x05, s);
}

Bytes writeMcap(const TFile& f, TLayout* layout = nullptr) {
  TLayout lay;
  Bytes b(kMagic, kMagic + 8);
  Bytes header;
  putStr(header, "ros2");
  putStr(header, "terramap test");
  append(b, record(0x01, header));
  append(b, record(0x03, schemaContent()));
  for (const TChannel& c : f.channels) append(b, record(0x04, channelContent(c)));
  uint32_t seq = 0;
  std::map<uint16_t, uint64_t> counts;
  for (const TMsg& m : f.loose) {
    append(b, messageRecord(m, seq++));
    ++counts[m.channel];
  }
  Bytes chunk_indexes;
  uint64_t t_lo = ~0ull, t_hi = 0;
  for (const TChunk& k : f.chunks) {
    Bytes raw;
    std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> index;
    uint64_t lo = ~0ull, hi = 0;
    for (const TMsg& m : k.msgs) {
      index[m.channel].emplace_back(m.t, raw.size());
      append(raw, messageRecord(m, seq++));
      lo = std::min(lo, m.t);
      hi = std::max(hi, m.t);
      ++counts[m.channel];
    }
    t_lo = std::min(t_lo, lo);
    t_hi = std::max(t_hi, hi);
    const Bytes packed = compress(raw, k.compression);
    Bytes c;
    put64(c, lo);
    put64(c, hi);
    put64(c, raw.size());
    put32(c, bitCrc(raw.data(), raw.size()));
    putStr(c, k.compression);
    put64(c, packed.size());
    append(c, packed);
    const uint64_t chunk_pos = b.size();
    lay.chunk_pos.push_back(chunk_pos);
    append(b, record(0x06, c));
    const uint64_t chunk_len = b.size() - chunk_pos;
    const uint64_t mi_start = b.size();
    Bytes offsets;
    for (const auto& [ch, entries] : index) {
      put16(offsets, ch);
      put64(offsets, b.size());
      lay.message_index_pos.push_back(b.size());
      Bytes mi;
      put16(mi, ch);
      put32(mi, uint32_t(entries.size() * 16));
      for (const auto& [t, off] : entries) {
        put64(mi, t);
        put64(mi, off);
      }
      append(b, record(0x07, mi));
    }
    Bytes ci;
    put64(ci, lo);
    put64(ci, hi);
    put64(ci, chunk_pos);
    put64(ci, chunk_len);
    put32(ci, uint32_t(offsets.size()));
    append(ci, offsets);
    put64(ci, b.size() - mi_start);
    putStr(ci, k.compression);
    put64(ci, packed.size());
    put64(ci, raw.size());
    lay.chunk_index_pos.push_back(chunk_indexes.size());  // relative until the summary is placed
    append(chunk_indexes, record(0x08, ci));
  }
  Bytes data_end;
  put32(data_end, 0);
  append(b, record(0x0F, data_end));
  uint64_t summary_start = 0, summary_offset_start = 0;
  if (f.summary) {
    summary_start = b.size();
    const uint64_t schema_pos = b.size();
    append(b, record(0x03, schemaContent()));
    const uint64_t channel_pos = b.size();
    for (const TChannel& c : f.channels) append(b, record(0x04, channelContent(c)));
    const uint64_t channel_end = b.size();
    Bytes st;
    uint64_t total = 0;
    for (const auto& [ch, n] : counts) total += n;
    put64(st, total);
    put16(st, 1);
    put32(st, uint32_t(f.channels.size()));
    put32(st, 0);
    put32(st, 0);
    put32(st, uint32_t(f.chunks.size()));
    put64(st, total ? t_lo : 0);
    put64(st, total ? t_hi : 0);
    put32(st, uint32_t(counts.size() * 10));
    for (const auto& [ch, n] : counts) {
      put16(st, ch);
      put64(st, n);
    }
    append(b, record(0x0B, st));
    const uint64_t ci_pos = b.size();
    for (uint64_t& p : lay.chunk_index_pos) p += ci_pos;
    append(b, chunk_indexes);
    summary_offset_start = b.size();
    const auto offset = [&](uint8_t op, uint64_t start, uint64_t end) {
      Bytes so{op};
      put64(so, start);
      put64(so, end - start);
      append(b, record(0x0E, so));
    };
    offset(0x03, schema_pos, channel_pos);
    offset(0x04, channel_pos, channel_end);
    if (!f.chunks.empty()) offset(0x08, ci_pos, summary_offset_start);
  }
  lay.summary_start = summary_start;
  lay.summary_offset_start = summary_offset_start;
  lay.footer_pos = b.size();
  Bytes footer;
  put64(footer, summary_start);
  put64(footer, summary_offset_start);
  put32(footer, 0);
  append(b, record(0x02, footer));
  if (summary_start) set32(b, lay.footer_pos + 25, bitCrc(b.data() + summary_start, lay.footer_pos + 25 - summary_start));
  b.insert(b.end(), kMagic, kMagic + 8);
  if (layout) *layout = lay;
  return b;
}

/// The summary CRC again, after a test changed the summary.
void refreshSummaryCrc(Bytes& b, const TLayout& l) {
  set32(b, l.footer_pos + 25, bitCrc(b.data() + l.summary_start, l.footer_pos + 25 - l.summary_start));
}

void writeFile(const std::string& path, const Bytes& b) {
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

/// Two topics: /velodyne_points (channel 1) in chunks 0 and 1, /camera (channel 2) in chunk 1.
TFile twoTopics(const std::string& compression) {
  TFile f;
  f.channels = {{1, "/velodyne_points"}, {2, "/camera"}};
  f.chunks = {{{{1, 100, "cloud0"}, {1, 200, "cloud1"}}, compression},
              {{{2, 250, "image0"}, {1, 300, "cloud2"}, {2, 350, "image1"}}, compression}};
  return f;
}

std::vector<BagMessage> readAll(Bag& bag) {
  std::vector<BagMessage> out;
  BagMessage m;
  while (bag.next(m)) out.push_back(m);
  return out;
}
std::string text(const BagMessage& m) { return std::string(m.data.begin(), m.data.end()); }

/// Runs f, which must throw a FileError naming `path` whose message holds `problem`, on one line.
template <class F>
void expectFileError(F&& f, const std::string& path, const std::string& problem) {
  try {
    f();
  } catch (const FileError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.path(), path) << what;
    EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(problem), std::string::npos) << "expected '" << problem << "' in: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a FileError: " << e.what();
    return;
  }
  ADD_FAILURE() << "no error; expected '" << problem << "'";
}

// --- files written here -------------------------------------------------------------------------

TEST(McapBag, ReadsEveryCompressionInTimeOrder) {
  TempDir dir("ros2bag_compressions");
  for (const std::string comp : {"", "zstd", "lz4"}) {
    SCOPED_TRACE("compression '" + comp + "'");
    const std::string path = dir / ("two" + comp + ".mcap");
    writeFile(path, writeMcap(twoTopics(comp)));
    EXPECT_TRUE(isMcap(path));
    McapBag bag(path);
    EXPECT_FALSE(bag.scannedLinearly());
    const BagSummary& s = bag.summary();
    EXPECT_EQ(s.format, "MCAP");
    EXPECT_EQ(s.chunks, 2u);
    EXPECT_EQ(s.messages, 5u);
    EXPECT_EQ(s.chunks_none, comp.empty() ? 2u : 0u);
    EXPECT_EQ(s.chunks_zstd, comp == "zstd" ? 2u : 0u);
    EXPECT_EQ(s.chunks_lz4, comp == "lz4" ? 2u : 0u);
    EXPECT_EQ(s.start_ns, 100u);
    EXPECT_EQ(s.end_ns, 350u);
    ASSERT_EQ(s.connections.size(), 2u);
    EXPECT_EQ(s.connections[0].topic, "/velodyne_points");
    EXPECT_EQ(s.connections[0].type, "sensor_msgs/PointCloud2");
    EXPECT_EQ(bag.messageCount("/velodyne_points"), 3u);
    EXPECT_EQ(bag.messageCount("/camera"), 2u);
    const std::vector<BagMessage> all = readAll(bag);
    ASSERT_EQ(all.size(), 5u);
    const std::vector<std::string> order = {"cloud0", "cloud1", "image0", "cloud2", "image1"};
    for (size_t i = 0; i < all.size(); ++i) {
      EXPECT_EQ(text(all[i]), order[i]);
      EXPECT_EQ(all[i].encoding, MessageEncoding::Cdr);
    }
    EXPECT_EQ(all[3].index, 2u);
    EXPECT_EQ(all[4].index, 1u);
    EXPECT_EQ(all[4].topic, "/camera");
    EXPECT_EQ(all[4].stamp_ns, 350u);
    EXPECT_EQ(bag.chunksDecompressed(), 2u);
  }
}

TEST(McapBag, OneTopicDecompressesOnlyItsChunks) {
  TempDir dir("ros2bag_one_topic");
  const std::string path = dir / "two.mcap";
  writeFile(path, writeMcap(twoTopics("zstd")));
  McapBag bag(path);
  bag.select({"/camera"});
  const std::vector<BagMessage> cam = readAll(bag);
  ASSERT_EQ(cam.size(), 2u);
  EXPECT_EQ(text(cam[0]), "image0");
  EXPECT_EQ(cam[1].index, 1u);
  EXPECT_EQ(bag.chunksDecompressed(), 1u);
  // skip() passes over messages through the index alone.
  bag.select({"/velodyne_points"});
  EXPECT_EQ(bag.skip(2), 2u);
  BagMessage m;
  ASSERT_TRUE(bag.next(m));
  EXPECT_EQ(text(m), "cloud2");
  EXPECT_EQ(m.index, 2u);
  EXPECT_FALSE(bag.next(m));
  EXPECT_EQ(bag.skip(5), 0u);
}

TEST(McapBag, TiesAreReadInFileOrder) {
  TempDir dir("ros2bag_ties");
  TFile f;
  f.channels = {{1, "/a"}, {2, "/b"}};
  f.chunks = {{{{2, 50, "b0"}, {1, 50, "a0"}}, ""}, {{{1, 50, "a1"}, {2, 10, "b-early"}}, ""}};
  const std::string path = dir / "ties.mcap";
  writeFile(path, writeMcap(f));
  McapBag bag(path);
  const std::vector<BagMessage> all = readAll(bag);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(text(all[0]), "b-early");
  EXPECT_EQ(text(all[1]), "b0");
  EXPECT_EQ(text(all[2]), "a0");
  EXPECT_EQ(text(all[3]), "a1");
  EXPECT_EQ(all[1].index, 1u);
  EXPECT_EQ(all[3].index, 1u);
}

TEST(McapBag, ChunksThatOverlapInTimeAreReadInTimeOrder) {
  TempDir dir("ros2bag_overlap");
  TFile f;
  f.channels = {{1, "/a"}};
  f.chunks = {{{{1, 100, "a100"}, {1, 300, "a300"}}, "zstd"}, {{{1, 200, "a200"}, {1, 400, "a400"}}, "zstd"}};
  const std::string path = dir / "overlap.mcap";
  writeFile(path, writeMcap(f));
  McapBag bag(path);
  const std::vector<BagMessage> all = readAll(bag);
  ASSERT_EQ(all.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(text(all[i]), "a" + std::to_string(100 * (i + 1)));
    EXPECT_EQ(all[i].index, i);
  }
  EXPECT_EQ(bag.chunksDecompressed(), 4u);  // one chunk held at a time: back and forth
}

TEST(McapBag, WithoutSummaryTheDataSectionIsScanned) {
  TempDir dir("ros2bag_no_summary");
  TFile f = twoTopics("lz4");
  f.summary = false;
  const std::string path = dir / "nosummary.mcap";
  writeFile(path, writeMcap(f));
  McapBag bag(path);
  EXPECT_TRUE(bag.scannedLinearly());
  EXPECT_EQ(bag.summary().messages, 5u);
  EXPECT_EQ(bag.messageCount("/velodyne_points"), 3u);
  bag.select({"/velodyne_points"});
  const std::vector<BagMessage> v = readAll(bag);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(text(v[2]), "cloud2");
}

TEST(McapBag, MessagesOutsideChunksAreRead) {
  TempDir dir("ros2bag_loose");
  TFile f = twoTopics("");
  f.loose = {{2, 5, "loose-first"}, {1, 260, "loose-mid"}};
  for (const bool summary : {true, false}) {
    f.summary = summary;
    const std::string path = dir / (summary ? "loose.mcap" : "loose_nosummary.mcap");
    writeFile(path, writeMcap(f));
    McapBag bag(path);
    EXPECT_TRUE(bag.scannedLinearly());  // the statistics count messages no chunk index holds
    const std::vector<BagMessage> all = readAll(bag);
    ASSERT_EQ(all.size(), 7u);
    EXPECT_EQ(text(all[0]), "loose-first");
    EXPECT_EQ(text(all[3]), "image0");
    EXPECT_EQ(text(all[4]), "loose-mid");
    EXPECT_EQ(all[4].index, 2u);
  }
}

TEST(McapBag, OtherMessageEncodingsAreListedButNotRead) {
  TempDir dir("ros2bag_json");
  TFile f = twoTopics("");
  f.channels[1].encoding = "json";
  const std::string path = dir / "json.mcap";
  writeFile(path, writeMcap(f));
  McapBag bag(path);
  EXPECT_EQ(bag.messageCount("/camera"), 2u);
  expectFileError([&] { bag.select({"/camera"}); }, path, "topic /camera: message encoding 'json'");
  bag.select({"/velodyne_points"});
  EXPECT_EQ(readAll(bag).size(), 3u);
  bag.select({});
  BagMessage m;
  ASSERT_TRUE(bag.next(m));
  ASSERT_TRUE(bag.next(m));
  expectFileError([&] { bag.next(m); }, path, "topic /camera message 0: message encoding 'json'");
}

TEST(McapBag, Ros1EncodingIsRos1) {
  TempDir dir("ros2bag_ros1");
  TFile f = twoTopics("");
  f.channels[0].encoding = "ros1";
  const std::string path = dir / "ros1.mcap";
  writeFile(path, writeMcap(f));
  McapBag bag(path);
  bag.select({"/velodyne_points"});
  BagMessage m;
  ASSERT_TRUE(bag.next(m));
  EXPECT_EQ(m.encoding, MessageEncoding::Ros1);
}

// --- lies ---------------------------------------------------------------------------------------

TEST(McapBag, RefusesTruncatedFiles) {
  TempDir dir("ros2bag_truncated");
  const Bytes good = writeMcap(twoTopics("zstd"));
  const std::string half = dir / "half.mcap";
  writeFile(half, Bytes(good.begin(), good.begin() + std::ptrdiff_t(good.size() / 2)));
  expectFileError([&] { McapBag b(half); }, half, "no MCAP magic at its end (truncated");
  const std::string tiny = dir / "tiny.mcap";
  writeFile(tiny, Bytes(good.begin(), good.begin() + 20));
  expectFileError([&] { McapBag b(tiny); }, tiny, "too short for its footer (truncated?)");
  const std::string empty = dir / "empty.mcap";
  writeFile(empty, Bytes());
  expectFileError([&] { McapBag b(empty); }, empty, "not an MCAP file");
  // The end kept, a middle cut out: the summary's offsets now point past the file's records.
  const std::string cut = dir / "cut.mcap";
  Bytes c(good.begin(), good.begin() + 100);
  c.insert(c.end(), good.end() - 37, good.end());
  writeFile(cut, c);
  expectFileError([&] { McapBag b(cut); }, cut, "summary_start");
}

TEST(McapBag, RefusesBadMagic) {
  TempDir dir("ros2bag_magic");
  Bytes b = writeMcap(twoTopics(""));
  b[1] = 'X';
  const std::string path = dir / "bad.mcap";
  writeFile(path, b);
  EXPECT_FALSE(isMcap(path));
  expectFileError([&] { McapBag x(path); }, path, "not an MCAP file (no MCAP magic at its start)");
  b = writeMcap(twoTopics(""));
  b[b.size() - 3] = 'X';
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "no MCAP magic at its end");
  b = writeMcap(twoTopics(""));
  b[5] = '1';
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "another major version");
}

TEST(McapBag, RefusesAChunkWhoseCrcLies) {
  TempDir dir("ros2bag_crc");
  for (const std::string comp : {"", "zstd", "lz4"}) {
    SCOPED_TRACE(comp);
    TLayout l;
    Bytes b = writeMcap(twoTopics(comp), &l);
    set32(b, l.chunk_pos[1] + 9 + 24, 0x12345678u);
    const std::string path = dir / ("crc" + comp + ".mcap");
    writeFile(path, b);
    McapBag bag(path);
    bag.select({"/velodyne_points"});
    BagMessage m;
    ASSERT_TRUE(bag.next(m));
    ASSERT_TRUE(bag.next(m));
    expectFileError([&] { bag.next(m); }, path,
                    "topic /velodyne_points message 2: the chunk at byte " + std::to_string(l.chunk_pos[1]) +
                        " does not match its CRC (corrupt?)");
  }
  // A byte of an uncompressed chunk's message changed: its CRC tells.
  TLayout l;
  Bytes b = writeMcap(twoTopics(""), &l);
  b[l.chunk_pos[0] + 9 + 8 + 8 + 8 + 4 + 4 + 8 + 30] ^= 0x20;
  const std::string path = dir / "flipped.mcap";
  writeFile(path, b);
  McapBag bag(path);
  BagMessage m;
  expectFileError([&] { bag.next(m); }, path, "topic /velodyne_points message 0: the chunk at byte");
  // The summary's own CRC.
  b = writeMcap(twoTopics(""), &l);
  b[l.summary_start + 12] ^= 1;
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "the summary section's CRC does not match");
}

TEST(McapBag, RefusesUnknownCompression) {
  TempDir dir("ros2bag_xyz");
  const std::string path = dir / "xyz.mcap";
  writeFile(path, writeMcap(twoTopics("xyz")));
  expectFileError([&] { McapBag b(path); }, path, "unknown compression 'xyz'");
  TFile f = twoTopics("x\ny");  // the name is cleaned before it is quoted
  writeFile(path, writeMcap(f));
  expectFileError([&] { McapBag b(path); }, path, "unknown compression 'x\\x0ay'");
}

TEST(McapBag, RefusesSizeBombsAndLengthsBeyondTheFile) {
  TempDir dir("ros2bag_bomb");
  const std::string path = dir / "bomb.mcap";
  // A zstd chunk declaring 2^40 bytes uncompressed (its chunk index agreeing).
  TLayout l;
  Bytes b = writeMcap(twoTopics("zstd"), &l);
  set64(b, l.chunk_pos[0] + 9 + 16, 1ull << 40);
  const uint64_t ci = l.chunk_index_pos[0];
  uint64_t ci_len;
  std::memcpy(&ci_len, b.data() + ci + 1, 8);
  set64(b, ci + 9 + ci_len - 8, 1ull << 40);
  refreshSummaryCrc(b, l);
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "bytes uncompressed from");
  expectFileError([&] { McapBag x(path); }, path, "(a size bomb?)");
  // 200x its compressed size, under 1 GiB: still a bomb.
  b = writeMcap(twoTopics("lz4"), &l);
  uint64_t packed;
  std::memcpy(&packed, b.data() + l.chunk_pos[0] + 9 + 28 + 4 + 3, 8);
  const uint64_t big = 200 * packed + (2u << 20);
  set64(b, l.chunk_pos[0] + 9 + 16, big);
  std::memcpy(&ci_len, b.data() + l.chunk_index_pos[0] + 1, 8);
  set64(b, l.chunk_index_pos[0] + 9 + ci_len - 8, big);
  refreshSummaryCrc(b, l);
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "(a size bomb?)");
  // A chunk whose uncompressed size lies (smaller than its records): decompression says so.
  b = writeMcap(twoTopics("zstd"), &l);
  uint64_t real;
  std::memcpy(&real, b.data() + l.chunk_pos[0] + 9 + 16, 8);
  set64(b, l.chunk_pos[0] + 9 + 16, real - 1);
  std::memcpy(&ci_len, b.data() + l.chunk_index_pos[0] + 1, 8);
  set64(b, l.chunk_index_pos[0] + 9 + ci_len - 8, real - 1);
  refreshSummaryCrc(b, l);
  writeFile(path, b);
  {
    McapBag x(path);
    BagMessage m;
    expectFileError([&] { x.next(m); }, path,
                    "topic /velodyne_points message 0: a zstd chunk at byte " + std::to_string(l.chunk_pos[0]) +
                        " does not decompress to its declared " + std::to_string(real - 1) + " bytes");
  }
  // A chunk record declaring a length past the end of the file.
  b = writeMcap(twoTopics(""), &l);
  set64(b, l.chunk_pos[1] + 1, 1ull << 50);
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "declares 1125899906842624 bytes, past the end of the data section");
  // A chunk whose records length runs past its record.
  b = writeMcap(twoTopics(""), &l);
  set64(b, l.chunk_pos[0] + 9 + 28 + 4, 1ull << 33);
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "bytes of records, past its record's end");
  // A message index whose records run past its record.
  b = writeMcap(twoTopics(""), &l);
  set32(b, l.message_index_pos[0] + 9 + 2, 1u << 30);
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "runs past the end of its record");
}

TEST(McapBag, RefusesAChunkIndexThatLies) {
  TempDir dir("ros2bag_lying_index");
  const std::string path = dir / "lie.mcap";
  TLayout l;
  // Its chunk length one byte short.
  Bytes b = writeMcap(twoTopics(""), &l);
  uint64_t len;
  std::memcpy(&len, b.data() + l.chunk_index_pos[0] + 9 + 24, 8);
  set64(b, l.chunk_index_pos[0] + 9 + 24, len - 1);
  refreshSummaryCrc(b, l);
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "a chunk index disagrees with its chunk at byte");
  // Its chunk start outside the data section.
  b = writeMcap(twoTopics(""), &l);
  set64(b, l.chunk_index_pos[0] + 9 + 16, b.size() + 10);
  refreshSummaryCrc(b, l);
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "a chunk index points outside the data section");
  // Pointing at the message index instead of the chunk.
  b = writeMcap(twoTopics(""), &l);
  set64(b, l.chunk_index_pos[0] + 9 + 16, l.message_index_pos[0]);
  refreshSummaryCrc(b, l);
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "points at a record that is not a chunk");
  // A message index entry pointing past its chunk.
  b = writeMcap(twoTopics(""), &l);
  set64(b, l.message_index_pos[0] + 9 + 2 + 4 + 8, 1u << 20);
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "it points past its chunk's end");
  // A message index entry pointing inside a message: the record there is no message.
  b = writeMcap(twoTopics(""), &l);
  set64(b, l.message_index_pos[0] + 9 + 2 + 4 + 8, 3);
  writeFile(path, b);
  {
    McapBag x(path);
    BagMessage m;
    expectFileError([&] { x.next(m); }, path, "topic /velodyne_points message 0: ");
  }
  // A message index entry whose time differs from its message's.
  b = writeMcap(twoTopics(""), &l);
  set64(b, l.message_index_pos[0] + 9 + 2 + 4, 101);
  writeFile(path, b);
  {
    McapBag x(path);
    BagMessage m;
    expectFileError([&] { x.next(m); }, path,
                    "topic /velodyne_points message 0: the message's log time differs from its index's");
  }
}

TEST(McapBag, RefusesSummaryOffsetsOutsideTheFile) {
  TempDir dir("ros2bag_offsets");
  const std::string path = dir / "offsets.mcap";
  TLayout l;
  Bytes b = writeMcap(twoTopics(""), &l);
  set64(b, l.footer_pos + 9, b.size() * 2);
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path,
                  "the footer's summary_start " + std::to_string(b.size() * 2) + " lies outside the file's records");
  b = writeMcap(twoTopics(""), &l);
  set64(b, l.footer_pos + 17, b.size() + 1);
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "the footer's summary_offset_start");
  // A summary offset record whose group lies past the summary.
  b = writeMcap(twoTopics(""), &l);
  set64(b, l.summary_offset_start + 9 + 1, 1ull << 40);
  refreshSummaryCrc(b, l);
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "a summary offset points outside the summary section");
  // No footer record before the closing magic.
  b = writeMcap(twoTopics(""), &l);
  b[l.footer_pos] = 0x0F;
  writeFile(path, b);
  expectFileError([&] { McapBag x(path); }, path, "no footer record before the closing magic");
}

TEST(McapBag, RefusesAbsentTopics) {
  TempDir dir("ros2bag_absent");
  const std::string path = dir / "two.mcap";
  writeFile(path, writeMcap(twoTopics("")));
  McapBag bag(path);
  expectFileError([&] { bag.select({"/x"}); }, path, "no topic '/x' in the bag");
  expectFileError([&] { bag.select({"/camera", "/x\t"}); }, path, "no topic '/x\\x09' in the bag");
}

// --- rosbag2 folders written here ---------------------------------------------------------------

/// A .db3 in rosbag2's schema, messages (topic id, time, payload) in the given order.
void writeDb3(const std::string& path, const std::vector<std::pair<std::string, std::string>>& topics,
              const std::vector<std::tuple<int, uint64_t, std::string>>& msgs, bool index = true) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  std::string sql =
      "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, serialization_format "
      "TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
      "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, data "
      "BLOB NOT NULL);";
  if (index) sql += "CREATE INDEX timestamp_idx ON messages (timestamp ASC);";
  for (size_t i = 0; i < topics.size(); ++i)
    sql += "INSERT INTO topics VALUES (" + std::to_string(i + 1) + ", '" + topics[i].first + "', '" +
           topics[i].second + "', 'cdr', '');";
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_stmt* s = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id, timestamp, data) VALUES (?, ?, ?)", -1, &s, nullptr),
            SQLITE_OK);
  for (const auto& [topic, t, payload] : msgs) {
    sqlite3_bind_int(s, 1, topic);
    sqlite3_bind_int64(s, 2, sqlite3_int64(t));
    sqlite3_bind_blob(s, 3, payload.data(), int(payload.size()), SQLITE_TRANSIENT);
    ASSERT_EQ(sqlite3_step(s), SQLITE_DONE);
    sqlite3_reset(s);
  }
  sqlite3_finalize(s);
  sqlite3_close(db);
}

void writeMetadata(const std::string& folder, const std::string& storage, const std::vector<std::string>& files,
                   int version = 5) {
  std::ofstream f(folder + "/metadata.yaml");
  f << "rosbag2_bagfile_information:\n  version: " << version << "\n  storage_identifier: " << storage
    << "\n  duration:\n    nanoseconds: 0\n  starting_time:\n    nanoseconds_since_epoch: 0\n  message_count: 0\n"
    << "  topics_with_message_count:\n    - topic_metadata:\n        name: /velodyne_points\n"
    << "        type: sensor_msgs/msg/PointCloud2\n        serialization_format: cdr\n"
    << "        offered_qos_profiles: ''\n      message_count: 0\n  compression_format: ''\n"
    << "  compression_mode: ''\n  relative_file_paths:\n";
  for (const std::string& p : files) f << "    - " << p << "\n";
}

TEST(Ros2Bag, MergesStorageFilesInTimeOrder) {
  TempDir dir("ros2bag_merge");
  // mcap storage: two files whose times interleave, a tie between them (file order wins).
  fs::create_directories(dir.path() / "m");
  TFile a, b;
  a.channels = {{1, "/velodyne_points"}};
  b.channels = {{4, "/camera"}, {7, "/velodyne_points"}};
  a.chunks = {{{{1, 100, "a100"}, {1, 300, "a300"}}, "zstd"}, {{{1, 500, "a500"}}, "zstd"}};
  b.chunks = {{{{4, 200, "b200"}, {7, 300, "b300"}, {7, 600, "b600"}}, "lz4"}};
  writeFile((dir.path() / "m" / "m_0.mcap").string(), writeMcap(a));
  writeFile((dir.path() / "m" / "m_1.mcap").string(), writeMcap(b));
  writeMetadata((dir.path() / "m").string(), "mcap", {"m_0.mcap", "m_1.mcap"});
  {
    const std::string folder = (dir.path() / "m").string();
    EXPECT_TRUE(isRos2BagFolder(folder));
    const auto bag = openRos2Bag(folder);
    EXPECT_EQ(bag->path(), folder);
    EXPECT_EQ(bag->summary().format, "ROS 2 bag (mcap)");
    EXPECT_EQ(bag->summary().messages, 6u);
    EXPECT_EQ(bag->summary().chunks, 3u);
    EXPECT_EQ(bag->summary().start_ns, 100u);
    EXPECT_EQ(bag->summary().end_ns, 600u);
    EXPECT_EQ(bag->messageCount("/velodyne_points"), 5u);
    EXPECT_EQ(bag->topicType("/velodyne_points"), "sensor_msgs/PointCloud2");
    const std::vector<BagMessage> all = readAll(*bag);
    const std::vector<std::string> order = {"a100", "b200", "a300", "b300", "a500", "b600"};
    ASSERT_EQ(all.size(), order.size());
    for (size_t i = 0; i < all.size(); ++i) EXPECT_EQ(text(all[i]), order[i]) << i;
    EXPECT_EQ(all[3].index, 2u);
    EXPECT_EQ(all[5].index, 4u);
    EXPECT_EQ(all[3].connection, all[0].connection);  // one connection a topic across the files
    EXPECT_EQ(bag->chunksDecompressed(), 3u);
    bag->select({"/camera"});
    const std::vector<BagMessage> cam = readAll(*bag);
    ASSERT_EQ(cam.size(), 1u);
    EXPECT_EQ(text(cam[0]), "b200");
    expectFileError([&] { bag->select({"/x"}); }, folder, "no topic '/x' in the bag");
  }
  // sqlite3 storage, one file without a timestamp index; through metadata.yaml's path.
  fs::create_directories(dir.path() / "d");
  writeDb3((dir.path() / "d" / "d_0.db3").string(), {{"/velodyne_points", "sensor_msgs/msg/PointCloud2"}},
           {{1, 300, "a300"}, {1, 100, "a100"}, {1, 300, "a300bis"}});
  writeDb3((dir.path() / "d" / "d_1.db3").string(),
           {{"/camera", "sensor_msgs/msg/Image"}, {"/velodyne_points", "sensor_msgs/msg/PointCloud2"}},
           {{1, 200, "b200"}, {2, 300, "b300"}, {2, 50, "b50"}}, false);
  writeMetadata((dir.path() / "d").string(), "sqlite3", {"d_0.db3", "d_1.db3"});
  {
    const auto bag = openRos2Bag((dir.path() / "d" / "metadata.yaml").string());
    EXPECT_EQ(bag->summary().format, "ROS 2 bag (sqlite3)");
    EXPECT_EQ(bag->messageCount("/velodyne_points"), 5u);
    EXPECT_EQ(bag->topicType("/camera"), "sensor_msgs/Image");
    const std::vector<BagMessage> all = readAll(*bag);
    const std::vector<std::string> order = {"b50", "a100", "b200", "a300", "a300bis", "b300"};
    ASSERT_EQ(all.size(), order.size());
    for (size_t i = 0; i < all.size(); ++i) EXPECT_EQ(text(all[i]), order[i]) << i;
    EXPECT_EQ(all[5].index, 4u);
    EXPECT_EQ(all[5].encoding, MessageEncoding::Cdr);
    EXPECT_EQ(bag->chunksDecompressed(), 0u);
  }
  // A .db3 alone: its topics from its topics table.
  {
    const std::string db = (dir.path() / "d" / "d_1.db3").string();
    EXPECT_TRUE(isSqliteFile(db));
    const auto bag = openRos2Bag(db);
    EXPECT_EQ(bag->summary().format, "ROS 2 bag (sqlite3)");
    EXPECT_EQ(bag->summary().messages, 3u);
    EXPECT_EQ(bag->summary().start_ns, 50u);
    bag->select({"/velodyne_points"});
    EXPECT_EQ(bag->skip(1), 1u);
    BagMessage m;
    ASSERT_TRUE(bag->next(m));
    EXPECT_EQ(text(m), "b300");
    EXPECT_EQ(m.index, 1u);
    expectFileError([&] { bag->select({"/x"}); }, db, "no topic '/x' in the bag");
  }
  // Before version 4, rosbag2 wrote the paths relative to the folder's parent.
  writeMetadata((dir.path() / "m").string(), "mcap", {"m/m_0.mcap", "m/m_1.mcap"}, 3);
  EXPECT_EQ(openRos2Bag((dir.path() / "m").string())->summary().messages, 6u);
}

TEST(Ros2Bag, RefusesBrokenFolders) {
  TempDir dir("ros2bag_folders");
  const std::string empty = (dir.path() / "empty").string();
  fs::create_directories(empty);
  EXPECT_FALSE(isRos2BagFolder(empty));
  expectFileError([&] { openRos2Bag(empty); }, empty, "no metadata.yaml");
  const std::string f = (dir.path() / "f").string();
  fs::create_directories(f);
  writeMetadata(f, "sqlite3", {"f_0.db3"});
  expectFileError([&] { openRos2Bag(f); }, f + "/metadata.yaml", "storage file 'f_0.db3' is absent");
  writeMetadata(f, "sqlite3", {"../empty/x.db3"});
  expectFileError([&] { openRos2Bag(f); }, f + "/metadata.yaml", "leaves the bag folder");
  writeMetadata(f, "rosbag_v2", {"f_0.db3"});
  expectFileError([&] { openRos2Bag(f); }, f + "/metadata.yaml", "storage_identifier 'rosbag_v2'");
  {
    std::ofstream m(f + "/metadata.yaml");
    m << "rosbag2_bagfile_information:\n  version: 5\n  version: 6\n";
  }
  expectFileError([&] { openRos2Bag(f); }, f + "/metadata.yaml", "duplicate key");
  {
    std::ofstream m(f + "/metadata.yaml");
    m << "something: else\n";
  }
  expectFileError([&] { openRos2Bag(f); }, f + "/metadata.yaml", "no rosbag2_bagfile_information map");
  // A storage file that is no database.
  writeMetadata(f, "sqlite3", {"f_0.db3"});
  writeFile(f + "/f_0.db3", Bytes(100, 'x'));
  expectFileError([&] { openRos2Bag(f); }, f + "/f_0.db3", "not an SQLite database");
  // A broken mcap inside a folder: the error names the file.
  writeMetadata(f, "mcap", {"f_0.mcap"});
  writeFile(f + "/f_0.mcap", Bytes(kMagic, kMagic + 8));
  expectFileError([&] { openRos2Bag(f); }, f + "/f_0.mcap", "too short for its footer");
  const std::string other = (dir.path() / "other.txt").string();
  writeFile(other, Bytes(64, 'a'));
  expectFileError([&] { openRos2Bag(other); }, other, "not a ROS 2 bag");
  const std::string none = (dir.path() / "none").string();
  expectFileError([&] { openRos2Bag(none); }, none, "no such file or folder");
}

// --- fixtures written by others' code -----------------------------------------------------------

/// TERRAMAP_BAG_FIXTURES, else BUILD/bag-fixtures (where scripts/test writes them).
std::string fixtures() {
  const char* e = std::getenv("TERRAMAP_BAG_FIXTURES");
  const std::string d = e && *e ? e : TERRAMAP_BINARY_DIR "/bag-fixtures";
  return fs::is_directory(d) ? d : std::string();
}

#define REQUIRE_FIXTURE(var, name)                                                                       \
  const std::string fixture_dir_ = fixtures();                                                          \
  if (fixture_dir_.empty())                                                                             \
    GTEST_SKIP() << "no bag fixtures folder (TERRAMAP_BAG_FIXTURES or BUILD/bag-fixtures: "               \
                    "scripts/bag-fixtures-ros2 OUT_DIR writes them)";                                   \
  const std::string var = fixture_dir_ + "/" + (name);                                                  \
  if (!fs::exists(var)) GTEST_SKIP() << var << " is absent (scripts/bag-fixtures-ros2 writes it)"

class KittiFixture : public ::testing::TestWithParam<std::string> {};

TEST_P(KittiFixture, HoldsTheNineScansInOrder) {
  REQUIRE_FIXTURE(path, GetParam());
  const std::string p = GetParam();
  const bool lone_mcap = p.size() > 5 && p.compare(p.size() - 5, 5, ".mcap") == 0;
  const bool db3 = p.find("db3") != std::string::npos;
  const auto bag = lone_mcap && p.find('/') == std::string::npos ? openMcap(path) : openRos2Bag(path);
  const BagSummary& s = bag->summary();
  EXPECT_EQ(s.format, lone_mcap ? "MCAP" : db3 ? "ROS 2 bag (sqlite3)" : "ROS 2 bag (mcap)");
  EXPECT_EQ(s.messages, 9u);
  EXPECT_EQ(bag->messageCount("/velodyne_points"), 9u);
  EXPECT_EQ(bag->topicType("/velodyne_points"), "sensor_msgs/PointCloud2");
  if (!db3) {
    EXPECT_EQ(s.chunks, 9u);
  }
  if (p == "kitti_zstd.mcap" || p.rfind("kitti_mcap", 0) == 0) {
    EXPECT_EQ(s.chunks_zstd, 9u);
  }
  if (p == "kitti_lz4.mcap") {
    EXPECT_EQ(s.chunks_lz4, 9u);
  }
  if (p == "kitti_none.mcap") {
    EXPECT_EQ(s.chunks_none, 9u);
  }
  std::vector<std::string> bins;
  const std::string velodyne = terramap::testing::sharedData("kitti_odometry_00/velodyne");
  if (!velodyne.empty())
    for (const auto& e : fs::directory_iterator(velodyne))
      if (e.path().extension() == ".bin") bins.push_back(e.path().string());
  std::sort(bins.begin(), bins.end());
  bag->select({"/velodyne_points"});
  BagMessage m;
  size_t n = 0;
  uint64_t last = 0;
  while (bag->next(m)) {
    EXPECT_EQ(m.topic, "/velodyne_points");
    EXPECT_EQ(m.index, n);
    EXPECT_EQ(m.encoding, MessageEncoding::Cdr);
    EXPECT_GT(m.stamp_ns, last);
    last = m.stamp_ns;
    const uint64_t stamp = 1700000000ull * 1000000000ull + n * 100000000ull;
    EXPECT_EQ(m.stamp_ns, stamp + 20000000ull);
    PointCloud2Info info;
    const Scan scan = decodePointCloud2(m.data.data(), m.data.size(), &info, MessageEncoding::Cdr);
    EXPECT_EQ(info.stamp_ns, stamp);
    EXPECT_EQ(info.frame_id, "velodyne");
    EXPECT_EQ(info.point_step, 16u);
    EXPECT_EQ(info.height, 1u);
    if (n < bins.size()) {  // the points are the .bin file's
      std::ifstream f(bins[n], std::ios::binary);
      std::vector<float> raw(fs::file_size(bins[n]) / 4);
      f.read(reinterpret_cast<char*>(raw.data()), std::streamsize(raw.size() * 4));
      ASSERT_EQ(scan.points.size() * 4, raw.size());
      size_t same = 0;
      for (size_t i = 0; i < scan.points.size(); ++i)
        same += scan.points[i].x == raw[4 * i] && scan.points[i].y == raw[4 * i + 1] &&
                scan.points[i].z == raw[4 * i + 2] && scan.points[i].intensity == raw[4 * i + 3];
      EXPECT_EQ(same, scan.points.size());
    }
    ++n;
  }
  EXPECT_EQ(n, 9u);
  EXPECT_EQ(bag->chunksDecompressed(), db3 ? 0u : 9u);  // each chunk once
}

INSTANTIATE_TEST_SUITE_P(Fixtures, KittiFixture,
                         ::testing::Values("kitti_none.mcap", "kitti_zstd.mcap", "kitti_lz4.mcap", "kitti_db3",
                                           "kitti_mcap", "kitti_db3/metadata.yaml", "kitti_db3/kitti_db3_0.db3",
                                           "kitti_mcap/kitti_mcap_0.mcap"),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n = i.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

class IclFixture : public ::testing::TestWithParam<std::string> {};

TEST_P(IclFixture, HoldsColourDepthAndCameraInfo) {
  REQUIRE_FIXTURE(path, GetParam());
  const auto bag = openRos2Bag(path);
  EXPECT_EQ(bag->summary().messages, 30u);
  EXPECT_EQ(bag->topicType("/camera/rgb/image_raw"), "sensor_msgs/Image");
  EXPECT_EQ(bag->topicType("/camera/depth/image_raw"), "sensor_msgs/Image");
  EXPECT_EQ(bag->topicType("/camera/rgb/camera_info"), "sensor_msgs/CameraInfo");
  bag->select({"/camera/rgb/image_raw", "/camera/depth/image_raw", "/camera/rgb/camera_info"});
  BagMessage m;
  std::map<std::string, std::vector<uint64_t>> stamps;
  uint64_t last = 0;
  while (bag->next(m)) {
    EXPECT_GE(m.stamp_ns, last);
    last = m.stamp_ns;
    EXPECT_EQ(m.index, stamps[m.topic].size());
    if (m.topic == "/camera/rgb/camera_info") {
      const CameraInfoMessage c = decodeCameraInfo(m.data.data(), m.data.size(), MessageEncoding::Cdr);
      EXPECT_EQ(c.K[0], 525.0);
      EXPECT_EQ(c.K[2], 319.5);
      EXPECT_EQ(c.K[5], 239.5);
      stamps[m.topic].push_back(c.stamp_ns);
    } else {
      const ImageMessage im = decodeImageMessage(m.data.data(), m.data.size(), MessageEncoding::Cdr);
      EXPECT_EQ(im.width, 640u);
      EXPECT_EQ(im.height, 480u);
      EXPECT_EQ(im.encoding, m.topic == "/camera/rgb/image_raw" ? "rgb8" : "16UC1");
      stamps[m.topic].push_back(im.stamp_ns);
    }
  }
  ASSERT_EQ(stamps["/camera/rgb/image_raw"].size(), 10u);
  ASSERT_EQ(stamps["/camera/depth/image_raw"].size(), 10u);
  ASSERT_EQ(stamps["/camera/rgb/camera_info"].size(), 10u);
  for (size_t k = 0; k < 10; ++k) {
    const uint64_t t = 1700000000ull * 1000000000ull + k * 1000000000ull / 30;
    EXPECT_EQ(stamps["/camera/rgb/image_raw"][k], t);
    EXPECT_EQ(stamps["/camera/rgb/camera_info"][k], t);
    EXPECT_EQ(stamps["/camera/depth/image_raw"][k], t + 5000000);
  }
  if (GetParam() == "icl_mcap") {
    EXPECT_EQ(bag->chunksDecompressed(), bag->summary().chunks);
  }
}

INSTANTIATE_TEST_SUITE_P(Fixtures, IclFixture, ::testing::Values("icl_db3", "icl_mcap"));

TEST(Ros2BagFixtures, TinyFilesOpenWithAndWithoutSummary) {
  for (const char* name : {"tiny_none.mcap", "tiny_zstd.mcap", "tiny_lz4.mcap", "tiny_nosummary.mcap"}) {
    REQUIRE_FIXTURE(path, name);
    SCOPED_TRACE(name);
    McapBag bag(path);
    EXPECT_EQ(bag.scannedLinearly(), std::string(name) == "tiny_nosummary.mcap");
    EXPECT_EQ(bag.summary().messages, 3u);
    EXPECT_EQ(bag.messageCount("/velodyne_points"), 2u);
    bag.select({"/velodyne_points"});
    BagMessage m;
    size_t n = 0;
    while (bag.next(m)) {
      const Scan s = decodePointCloud2(m.data.data(), m.data.size(), nullptr, MessageEncoding::Cdr);
      ASSERT_EQ(s.points.size(), 3u);
      EXPECT_EQ(s.points[2].x, 3.0f + float(n));
      ++n;
    }
    EXPECT_EQ(n, 2u);
    expectFileError([&] { bag.select({"/x"}); }, path, "no topic '/x' in the bag");
  }
}

}  // namespace
}  // namespace terramap::io
