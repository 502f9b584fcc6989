// MCAP files (https://mcap.dev/spec) as an io::Bag: see ros2bag.hpp.
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "bag_file.hpp"
#include "terramap/io/ros2bag.hpp"

namespace terramap::io {

namespace {

constexpr uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr uint64_t kMagicLen = 8;
constexpr uint8_t kOpHeader = 0x01, kOpFooter = 0x02, kOpSchema = 0x03, kOpChannel = 0x04, kOpMessage = 0x05,
                  kOpChunk = 0x06, kOpMessageIndex = 0x07, kOpChunkIndex = 0x08, kOpStatistics = 0x0B,
                  kOpSummaryOffset = 0x0E, kOpDataEnd = 0x0F;
/// A record's opcode and its content length.
constexpr uint64_t kRecordHead = 9;
/// The footer record (summary_start, summary_offset_start, summary_crc).
constexpr uint64_t kFooterContent = 20;
/// A chunk's uncompressed size: at most this, and at most 100x its compressed size + 1 MiB. The
/// summary section, read whole, is held to the same bound.
constexpr uint64_t kMaxChunk = 1ull << 30;
/// A message record's fixed fields: channel_id u16, sequence u32, log_time u64, publish_time u64.
constexpr uint64_t kMessageFixed = 2 + 4 + 8 + 8;
constexpr uint32_t kNoChunk = 0xffffffffu;

// CRC-32 as zlib computes it (reflected polynomial 0xEDB88320), slicing by 8.
struct CrcTables {
  uint32_t t[8][256];
  CrcTables() {
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[0][i] = c;
    }
    for (uint32_t i = 0; i < 256; ++i)
      for (int s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xff];
  }
};

uint32_t crc32(const uint8_t* p, size_t n) {
  static const CrcTables tables;
  const auto& t = tables.t;
  uint32_t c = 0xffffffffu;
  for (; n >= 8; n -= 8, p += 8) {
    uint32_t lo, hi;
    std::memcpy(&lo, p, 4);  // little-endian machines only, as the rest of terramap
    std::memcpy(&hi, p + 4, 4);
    lo ^= c;
    c = t[7][lo & 0xff] ^ t[6][(lo >> 8) & 0xff] ^ t[5][(lo >> 16) & 0xff] ^ t[4][lo >> 24] ^ t[3][hi & 0xff] ^
        t[2][(hi >> 8) & 0xff] ^ t[1][(hi >> 16) & 0xff] ^ t[0][hi >> 24];
  }
  while (n--) c = t[0][(c ^ *p++) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

/// Reads the fields of one record's content, each checked against its end. Throws Error naming
/// the field that does not fit. Bytes after the last field the reader knows are ignored (the
/// spec lets later versions append fields).
class Fields {
 public:
  Fields(const uint8_t* p, uint64_t n) : p_(p), n_(n) {}
  uint8_t u8(const char* what) { return *take(1, what); }
  uint16_t u16(const char* what) { uint16_t v; std::memcpy(&v, take(2, what), 2); return v; }
  uint32_t u32(const char* what) { uint32_t v; std::memcpy(&v, take(4, what), 4); return v; }
  uint64_t u64(const char* what) { uint64_t v; std::memcpy(&v, take(8, what), 8); return v; }
  /// A uint32 length, then that many bytes.
  std::string str(const char* what) {
    const uint32_t len = u32(what);
    const uint8_t* s = take(len, what);
    return std::string(reinterpret_cast<const char*>(s), len);
  }
  /// A uint32 byte length, then those bytes, as a sub-reader.
  Fields block(const char* what) {
    const uint32_t len = u32(what);
    return Fields(take(len, what), len);
  }
  uint64_t left() const { return n_ - at_; }
  uint64_t at() const { return at_; }
  const uint8_t* here() const { return p_ + at_; }

 private:
  const uint8_t* take(uint64_t k, const char* what) {
    if (k > n_ - at_) throw Error(std::string("its ") + what + " runs past the end of its record");
    const uint8_t* r = p_ + at_;
    at_ += k;
    return r;
  }
  const uint8_t* p_;
  uint64_t n_, at_ = 0;
};

struct Schema {
  std::string name, encoding, data;
  bool operator==(const Schema& o) const { return name == o.name && encoding == o.encoding && data == o.data; }
};

struct Channel {
  uint16_t schema_id = 0;
  std::string topic, encoding;
  bool operator==(const Channel& o) const {
    return schema_id == o.schema_id && topic == o.topic && encoding == o.encoding;
  }
};

Schema parseSchema(const uint8_t* p, uint64_t n, uint16_t& id) {
  Fields f(p, n);
  id = f.u16("schema id");
  Schema s;
  s.name = f.str("schema name");
  s.encoding = f.str("schema encoding");
  s.data = f.str("schema data");
  return s;
}

Channel parseChannel(const uint8_t* p, uint64_t n, uint16_t& id) {
  Fields f(p, n);
  id = f.u16("channel id");
  Channel c;
  c.schema_id = f.u16("schema id");
  c.topic = f.str("topic");
  c.encoding = f.str("message encoding");
  Fields meta = f.block("metadata");
  while (meta.left() > 0) {
    meta.str("metadata key");
    meta.str("metadata value");
  }
  return c;
}

struct Chunk {
  uint64_t pos = 0;          ///< the chunk record
  uint64_t record_len = 0;   ///< its content length
  uint64_t records_pos = 0;  ///< its (compressed) records
  uint64_t records_len = 0;
  uint64_t size = 0;         ///< uncompressed
  uint32_t crc = 0;          ///< of the uncompressed records (0: not given)
  std::string compression;   ///< "" (none), "zstd", "lz4"
};

struct Entry {
  uint64_t stamp_ns = 0;
  uint64_t offset = 0;  ///< into the uncompressed chunk, or the record's file position (chunk == kNoChunk)
  uint32_t chunk = kNoChunk;
  uint16_t channel = 0;
};

std::string at(uint64_t pos) { return " at byte " + std::to_string(pos); }

}  // namespace

struct McapBag::Impl {
  std::string path;
  std::unique_ptr<detail::BagFile> file;
  uint64_t size = 0;
  uint64_t data_start = 0, data_end = 0;  ///< the records after the header, before the summary
  BagSummary summary;
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::map<uint16_t, size_t> conn_slot;  ///< channel id -> summary.connections index
  std::vector<Chunk> chunks;
  std::vector<Entry> entries;  ///< every message, in time order (ties in file order)
  bool linear = false;
  bool have_stats = false;
  uint64_t stats_messages = 0;
  // Reading.
  std::vector<uint32_t> selected;  ///< indexes into entries
  std::vector<size_t> ranks;
  size_t cursor = 0;
  bool have_selection = false;
  long current_chunk = -1;
  std::vector<uint8_t> chunk_bytes;
  size_t decompressed = 0;
  ZSTD_DCtx* zstd = nullptr;

  ~Impl() { ZSTD_freeDCtx(zstd); }

  [[noreturn]] void fail(const std::string& what) const { throw FileError(path, what); }

  std::vector<uint8_t> readAt(uint64_t pos, uint64_t n, const char* what) { return file->readAt(pos, n, what); }

  /// The opcode and content length of the record at `pos`, which must end by `end`.
  std::pair<uint8_t, uint64_t> recordAt(uint64_t pos, uint64_t end, const char* section) {
    if (pos > end || end - pos < kRecordHead)
      fail(std::string("a record") + at(pos) + " is cut short by the end of the " + section + " (truncated?)");
    const std::vector<uint8_t> h = readAt(pos, kRecordHead, "a record");
    uint64_t len;
    std::memcpy(&len, h.data() + 1, 8);
    if (len > end - pos - kRecordHead)
      fail("a record" + at(pos) + " declares " + std::to_string(len) + " bytes, past the end of the " + section +
           " (truncated?)");
    return {h[0], len};
  }

  void addSchema(uint16_t id, Schema s, uint64_t pos) {
    if (id == 0) fail("a schema of id 0 (reserved)" + at(pos));
    const auto it = schemas.find(id);
    if (it != schemas.end() && !(it->second == s)) fail("schema " + std::to_string(id) + " is declared twice, differently");
    schemas[id] = std::move(s);
  }
  void addChannel(uint16_t id, Channel c, uint64_t pos) {
    const auto it = channels.find(id);
    if (it != channels.end() && !(it->second == c))
      fail("channel " + std::to_string(id) + " is declared twice, differently" + at(pos));
    channels[id] = std::move(c);
  }

  void open() {
    file = std::make_unique<detail::BagFile>(path);
    size = file->size();
    const std::vector<uint8_t> head = readAt(0, std::min<uint64_t>(size, kMagicLen), "the magic");
    if (head.size() < kMagicLen || std::memcmp(head.data(), kMagic, kMagicLen) != 0) {
      if (head.size() >= 6 && std::memcmp(head.data(), kMagic, 5) == 0)
        fail("an MCAP file of another major version (terramap reads version 0)");
      fail("not an MCAP file (no MCAP magic at its start)");
    }
    if (size < 2 * kMagicLen + kRecordHead + kFooterContent)
      fail("an MCAP file of " + std::to_string(size) + " bytes is too short for its footer (truncated?)");
    const std::vector<uint8_t> tail = readAt(size - kMagicLen, kMagicLen, "the closing magic");
    if (std::memcmp(tail.data(), kMagic, kMagicLen) != 0)
      fail("no MCAP magic at its end (truncated, or still being written?)");
    // The header record.
    const auto [hop, hlen] = recordAt(kMagicLen, size - kMagicLen, "file");
    if (hop != kOpHeader) fail("the first record is not the MCAP header");
    data_start = kMagicLen + kRecordHead + hlen;
    // The footer.
    const uint64_t footer_pos = size - kMagicLen - kRecordHead - kFooterContent;
    if (footer_pos < data_start) fail("the footer overlaps the header (truncated?)");
    const std::vector<uint8_t> ft = readAt(footer_pos, kRecordHead + kFooterContent, "the footer");
    uint64_t flen, summary_start, summary_offset_start;
    uint32_t summary_crc;
    std::memcpy(&flen, ft.data() + 1, 8);
    std::memcpy(&summary_start, ft.data() + 9, 8);
    std::memcpy(&summary_offset_start, ft.data() + 17, 8);
    std::memcpy(&summary_crc, ft.data() + 25, 4);
    if (ft[0] != kOpFooter || flen != kFooterContent) fail("no footer record before the closing magic");
    if (summary_start != 0 && (summary_start < data_start || summary_start > footer_pos))
      fail("the footer's summary_start " + std::to_string(summary_start) + " lies outside the file's records");
    if (summary_offset_start != 0 &&
        (summary_start == 0 || summary_offset_start < summary_start || summary_offset_start > footer_pos))
      fail("the footer's summary_offset_start " + std::to_string(summary_offset_start) +
           " lies outside the summary");
    data_end = summary_start ? summary_start : footer_pos;

    bool indexed = false;
    if (summary_start != 0) indexed = readSummary(summary_start, summary_offset_start, footer_pos, summary_crc);
    if (!indexed) {
      linear = true;
      scanData();
    }
    finish();
  }

  /// Reads the summary and summary offset sections and each chunk's message indexes. False when
  /// they do not index every message (no chunk index, a chunk without message indexes, a channel
  /// missing, statistics counting more messages): the data section is then scanned.
  bool readSummary(uint64_t summary_start, uint64_t summary_offset_start, uint64_t footer_pos, uint32_t crc) {
    const uint64_t crc_end = footer_pos + kRecordHead + 16;  // through summary_offset_start
    if (crc_end - summary_start > kMaxChunk)
      fail("a summary section of " + std::to_string(crc_end - summary_start) + " bytes (over 1 GiB): refused");
    const std::vector<uint8_t> s = readAt(summary_start, crc_end - summary_start, "the summary section");
    if (crc != 0 && crc32(s.data(), s.size()) != crc) fail("the summary section's CRC does not match (corrupt?)");
    const uint64_t summary_end = summary_offset_start ? summary_offset_start : footer_pos;
    struct ChunkIndex {
      uint64_t pos, len, index_len, compressed, uncompressed;
      std::string compression;
      std::vector<std::pair<uint16_t, uint64_t>> index_offsets;
    };
    std::vector<ChunkIndex> cis;
    // Records of both sections; each must end by its section's end.
    for (uint64_t pos = summary_start; pos < footer_pos;) {
      const uint64_t end = pos < summary_end ? summary_end : footer_pos;
      const char* section = pos < summary_end ? "summary section" : "summary offset section";
      if (end - pos < kRecordHead) fail(std::string("a record") + at(pos) + " is cut short by the end of the " + section);
      const uint8_t* r = s.data() + (pos - summary_start);
      const uint8_t op = r[0];
      uint64_t len;
      std::memcpy(&len, r + 1, 8);
      if (len > end - pos - kRecordHead)
        fail("a record" + at(pos) + " declares " + std::to_string(len) + " bytes, past the end of the " + section);
      const uint8_t* c = r + kRecordHead;
      try {
        if (declaration(op, c, len, pos)) {
        } else if (op == kOpStatistics) {
          Fields f(c, len);
          stats_messages = f.u64("message count");
          have_stats = true;
        } else if (op == kOpChunkIndex) {
          Fields f(c, len);
          ChunkIndex ci;
          f.u64("message start time");
          f.u64("message end time");
          ci.pos = f.u64("chunk start offset");
          ci.len = f.u64("chunk length");
          Fields offs = f.block("message index offsets");
          while (offs.left() > 0) {
            const uint16_t ch = offs.u16("message index offsets");
            ci.index_offsets.emplace_back(ch, offs.u64("message index offsets"));
          }
          ci.index_len = f.u64("message index length");
          ci.compression = f.str("compression");
          ci.compressed = f.u64("compressed size");
          ci.uncompressed = f.u64("uncompressed size");
          cis.push_back(std::move(ci));
        } else if (op == kOpSummaryOffset) {
          Fields f(c, len);
          const uint8_t group = f.u8("group opcode");
          const uint64_t gstart = f.u64("group start"), glen = f.u64("group length");
          if (gstart < summary_start || gstart > summary_end || glen > summary_end - gstart)
            throw Error("a summary offset points outside the summary section (group start " + std::to_string(gstart) +
                        ", length " + std::to_string(glen) + ")");
          if (glen > 0 && s[gstart - summary_start] != group)
            throw Error("a summary offset points at a record of another opcode");
        }
        // Other records (attachment and metadata indexes, records of later versions) are skipped.
      } catch (const FileError&) {
        throw;
      } catch (const Error& e) {
        fail(std::string("summary record") + at(pos) + ": " + e.what());
      }
      pos += kRecordHead + len;
    }
    if (cis.empty()) return have_stats && stats_messages == 0;
    for (const ChunkIndex& ci : cis)
      if (ci.index_offsets.empty() || ci.index_len == 0) return false;
    // Each chunk, as its index says, checked against the chunk record; then its message indexes.
    for (const ChunkIndex& ci : cis) {
      if (ci.pos < data_start || ci.pos >= data_end || ci.len > data_end - ci.pos)
        fail("a chunk index points outside the data section (chunk" + at(ci.pos) + ", " + std::to_string(ci.len) +
             " bytes)");
      const Chunk k = chunkAt(ci.pos, data_end);
      if (ci.len != kRecordHead + k.record_len || ci.compression != k.compression || ci.compressed != k.records_len || ci.uncompressed != k.size)
        fail("a chunk index disagrees with its chunk" + at(ci.pos));
      const uint32_t kid = uint32_t(chunks.size());
      chunks.push_back(k);
      const uint64_t index_start = ci.pos + ci.len;
      if (ci.index_len > data_end - index_start)
        fail("the message indexes of the chunk" + at(ci.pos) + " run past the data section");
      for (const auto& [channel, off] : ci.index_offsets) {
        if (off < index_start || off >= index_start + ci.index_len)
          fail("a message index offset lies outside its chunk's message indexes (chunk" + at(ci.pos) + ")");
        const auto [op, len] = recordAt(off, index_start + ci.index_len, "chunk's message indexes");
        if (op != kOpMessageIndex) fail("a chunk index points at a record that is not a message index" + at(off));
        const std::vector<uint8_t> b = readAt(off + kRecordHead, len, "a message index");
        try {
          Fields f(b.data(), b.size());
          if (f.u16("channel id") != channel) throw Error("its channel differs from its chunk index's");
          Fields recs = f.block("records");
          if (recs.left() % 16 != 0) throw Error("its records are not 16 bytes each");
          while (recs.left() > 0) {
            Entry e;
            e.stamp_ns = recs.u64("records");
            e.offset = recs.u64("records");
            e.chunk = kid;
            e.channel = channel;
            if (e.offset >= k.size) throw Error("it points past its chunk's end");
            entries.push_back(e);
          }
        } catch (const Error& e) {
          fail("message index" + at(off) + " (channel " + std::to_string(channel) + "): " + e.what());
        }
      }
    }
    for (const Entry& e : entries)
      if (!channels.count(e.channel)) {
        entries.clear();
        chunks.clear();
        return false;
      }
    if (have_stats && stats_messages != entries.size()) {  // messages outside chunks
      entries.clear();
      chunks.clear();
      return false;
    }
    return true;
  }

  /// The chunk record at `pos` (its fields; its records not read), which must end by `end`.
  Chunk chunkAt(uint64_t pos, uint64_t end) {
    const auto [op, len] = recordAt(pos, end, "data section");
    if (op != kOpChunk) fail("a chunk index points at a record that is not a chunk" + at(pos));
    constexpr uint64_t kFixed = 8 + 8 + 8 + 4 + 4;  // times, uncompressed size, crc, compression's length
    if (len < kFixed) fail("a chunk record" + at(pos) + " is cut short");
    const std::vector<uint8_t> f = readAt(pos + kRecordHead, kFixed, "a chunk record");
    Chunk k;
    k.pos = pos;
    k.record_len = len;
    uint32_t clen;
    std::memcpy(&k.size, f.data() + 16, 8);
    std::memcpy(&k.crc, f.data() + 24, 4);
    std::memcpy(&clen, f.data() + 28, 4);
    if (uint64_t(clen) + 8 > len - kFixed) fail("a chunk record" + at(pos) + " is cut short in its compression field");
    const std::vector<uint8_t> g = readAt(pos + kRecordHead + kFixed, uint64_t(clen) + 8, "a chunk record");
    k.compression.assign(reinterpret_cast<const char*>(g.data()), clen);
    std::memcpy(&k.records_len, g.data() + clen, 8);
    k.records_pos = pos + kRecordHead + kFixed + clen + 8;
    if (k.records_len > len - kFixed - clen - 8)
      fail("a chunk" + at(pos) + " declares " + std::to_string(k.records_len) + " bytes of records, past its record's end");
    if (k.compression.empty()) {
      if (k.size != k.records_len) fail("an uncompressed chunk's size is not its length" + at(pos));
    } else if (k.compression != "zstd" && k.compression != "lz4") {
      fail("a chunk of unknown compression '" + cleanText(k.compression) + "'" + at(pos) +
           " (terramap reads none, zstd, lz4)");
    }
    if (k.size > kMaxChunk || (!k.compression.empty() && k.size > 100ull * k.records_len + (1u << 20)))
      fail("a chunk declares " + std::to_string(k.size) + " bytes uncompressed from " + std::to_string(k.records_len) +
           at(pos) + " (a size bomb?)");
    return k;
  }

  /// No usable summary: every record of the data section, each chunk decompressed once to list
  /// its schemas, channels and messages.
  void scanData() {
    for (uint64_t pos = data_start; pos < data_end;) {
      const auto [op, len] = recordAt(pos, data_end, "data section");
      if (op == kOpDataEnd) break;
      if (op == kOpSchema || op == kOpChannel || op == kOpMessage) {
        const std::vector<uint8_t> b = readAt(pos + kRecordHead, op == kOpMessage ? std::min(len, kMessageFixed) : len,
                                              "a record");
        contentRecord(op, b.data(), len, b.size(), pos, kNoChunk, pos);
      } else if (op == kOpChunk) {
        const uint32_t kid = uint32_t(chunks.size());
        chunks.push_back(chunkAt(pos, data_end));
        loadChunk(kid);
        const std::vector<uint8_t>& c = chunk_bytes;
        for (uint64_t q = 0; q < c.size();) {
          if (c.size() - q < kRecordHead) fail("a record is cut short by the end of its chunk (chunk" + at(pos) + ")");
          uint64_t rlen;
          std::memcpy(&rlen, c.data() + q + 1, 8);
          if (rlen > c.size() - q - kRecordHead)
            fail("a record is longer than its chunk (chunk" + at(pos) + ", offset " + std::to_string(q) + ")");
          contentRecord(c[q], c.data() + q + kRecordHead, rlen, rlen, pos, kid, q);
          q += kRecordHead + rlen;
        }
      }
      pos += kRecordHead + len;
    }
  }

  /// A schema or channel record (`len` bytes at `c`, met at `pos`) added to the declarations;
  /// false for a record of another op.
  bool declaration(uint8_t op, const uint8_t* c, uint64_t len, uint64_t pos) {
    uint16_t id = 0;
    if (op == kOpSchema) {
      Schema sc = parseSchema(c, len, id);  // sets id: parsed before it is passed
      addSchema(id, std::move(sc), pos);
    } else if (op == kOpChannel) {
      Channel ch = parseChannel(c, len, id);
      addChannel(id, std::move(ch), pos);
    } else {
      return false;
    }
    return true;
  }

  /// A schema, channel or message record met by scanData (`have` of its `len` bytes at `c`).
  void contentRecord(uint8_t op, const uint8_t* c, uint64_t len, uint64_t have, uint64_t chunk_pos, uint32_t chunk,
                     uint64_t offset) {
    const std::string where = chunk == kNoChunk ? at(offset) : " in the chunk" + at(chunk_pos);
    try {
      if (declaration(op, c, have, chunk_pos)) {
      } else if (op == kOpMessage) {
        if (len < kMessageFixed) throw Error("a message record shorter than its fixed fields");
        Entry e;
        std::memcpy(&e.channel, c, 2);
        std::memcpy(&e.stamp_ns, c + 6, 8);
        e.chunk = chunk;
        e.offset = offset;
        entries.push_back(e);
      }
    } catch (const FileError&) {
      throw;
    } catch (const Error& e) {
      fail(std::string("record") + where + ": " + e.what());
    }
  }

  void finish() {
    for (const auto& [id, c] : channels) {
      if (c.schema_id != 0 && !schemas.count(c.schema_id))
        fail("channel " + std::to_string(id) + " names an undeclared schema " + std::to_string(c.schema_id));
      BagConnection b;
      b.id = id;
      b.topic = c.topic;
      if (c.schema_id != 0) {
        b.type = rosTypeName(schemas[c.schema_id].name);
        b.message_definition = schemas[c.schema_id].data;
      }
      conn_slot[id] = summary.connections.size();
      summary.connections.push_back(std::move(b));
    }
    for (const Entry& e : entries) {
      const auto it = conn_slot.find(e.channel);
      if (it == conn_slot.end()) fail("a message of undeclared channel " + std::to_string(e.channel));
      ++summary.connections[it->second].messages;
    }
    const auto filePos = [&](const Entry& e) { return e.chunk == kNoChunk ? e.offset : chunks[e.chunk].pos; };
    std::sort(entries.begin(), entries.end(), [&](const Entry& a, const Entry& b) {
      if (a.stamp_ns != b.stamp_ns) return a.stamp_ns < b.stamp_ns;
      const uint64_t pa = filePos(a), pb = filePos(b);
      if (pa != pb) return pa < pb;
      return a.offset < b.offset;
    });
    for (const Chunk& k : chunks) {
      if (k.compression.empty()) ++summary.chunks_none;
      else if (k.compression == "zstd") ++summary.chunks_zstd;
      else ++summary.chunks_lz4;
    }
    summary.format = "MCAP";
    summary.chunks = chunks.size();
    summary.messages = entries.size();
    if (!entries.empty()) {
      summary.start_ns = entries.front().stamp_ns;
      summary.end_ns = entries.back().stamp_ns;
    }
  }

  void loadChunk(uint32_t k) {
    if (long(k) == current_chunk) return;
    current_chunk = -1;
    const Chunk& c = chunks[k];
    std::vector<uint8_t> raw = readAt(c.records_pos, c.records_len, "a chunk");
    const std::string what = "a " + c.compression + " chunk" + at(c.pos) + " does not decompress to its declared " +
                             std::to_string(c.size) + " bytes";
    if (c.compression.empty()) {
      chunk_bytes = std::move(raw);
    } else if (c.compression == "zstd") {
      chunk_bytes.assign(size_t(c.size), 0);
      if (c.size > 0) {
        if (!zstd && !(zstd = ZSTD_createDCtx())) fail("zstd: no decompression context");
        const size_t r = ZSTD_decompressDCtx(zstd, chunk_bytes.data(), chunk_bytes.size(), raw.data(), raw.size());
        if (ZSTD_isError(r) || r != c.size) fail(what);
      }
    } else {  // lz4: the LZ4 frame format
      chunk_bytes.assign(size_t(c.size), 0);
      if (!detail::lz4FrameDecompress(raw.data(), raw.size(), chunk_bytes.data(), chunk_bytes.size())) fail(what);
    }
    ++decompressed;
    if (c.crc != 0 && crc32(chunk_bytes.data(), chunk_bytes.size()) != c.crc)
      fail("the chunk" + at(c.pos) + " does not match its CRC (corrupt?)");
    current_chunk = long(k);
  }
};

McapBag::McapBag(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->open();
}

McapBag::~McapBag() = default;

const std::string& McapBag::path() const { return impl_->path; }
const BagSummary& McapBag::summary() const { return impl_->summary; }
size_t McapBag::chunksDecompressed() const { return impl_->decompressed; }
bool McapBag::scannedLinearly() const { return impl_->linear; }

namespace {


std::string encodingProblem(const std::string& encoding) {
  return "message encoding '" + cleanText(encoding) + "' (terramap reads cdr and ros1)";
}

}  // namespace

void McapBag::select(const std::vector<std::string>& topics) {
  Impl& m = *impl_;
  for (const std::string& t : topics) {
    bool found = false;
    for (const auto& [id, c] : m.channels) {
      if (c.topic != t) continue;
      found = true;
      MessageEncoding e;
      if (!detail::readableEncoding(c.encoding, e)) m.fail("topic " + cleanText(t) + ": " + encodingProblem(c.encoding));
    }
    if (!found) m.fail("no topic '" + cleanText(t) + "' in the bag");
  }
  std::vector<char> wanted(65536, topics.empty() ? 1 : 0);
  if (!topics.empty())
    for (const auto& [id, c] : m.channels)
      if (std::find(topics.begin(), topics.end(), c.topic) != topics.end()) wanted[id] = 1;
  m.selected.clear();
  m.ranks.clear();
  std::map<std::string, size_t> rank;
  for (uint32_t i = 0; i < m.entries.size(); ++i) {
    const Entry& e = m.entries[i];
    if (!wanted[e.channel]) continue;
    m.selected.push_back(i);
    m.ranks.push_back(rank[m.channels[e.channel].topic]++);
  }
  m.cursor = 0;
  m.have_selection = true;
}

bool McapBag::next(BagMessage& msg) {
  Impl& m = *impl_;
  if (!m.have_selection) select({});
  if (m.cursor >= m.selected.size()) return false;
  const Entry& e = m.entries[m.selected[m.cursor]];
  const size_t rank = m.ranks[m.cursor];
  ++m.cursor;
  const Channel& c = m.channels[e.channel];
  const std::string where = "topic " + cleanText(c.topic) + " message " + std::to_string(rank) + ": ";
  MessageEncoding enc;
  if (!detail::readableEncoding(c.encoding, enc)) m.fail(where + encodingProblem(c.encoding));
  const uint8_t* rec = nullptr;
  uint64_t len = 0;
  std::vector<uint8_t> file_record;
  try {
    if (e.chunk == kNoChunk) {
      const auto [op, n] = m.recordAt(e.offset, m.data_end, "data section");
      if (op != kOpMessage) throw Error("the index points at a record that is not a message");
      file_record = m.readAt(e.offset + kRecordHead, n, "a message");
      rec = file_record.data();
      len = n;
    } else {
      m.loadChunk(e.chunk);
      const std::vector<uint8_t>& b = m.chunk_bytes;
      if (e.offset > b.size() || b.size() - e.offset < kRecordHead)
        throw Error("the index points past the end of its chunk");
      std::memcpy(&len, b.data() + e.offset + 1, 8);
      if (b[e.offset] != kOpMessage) throw Error("the index points at a record that is not a message");
      if (len > b.size() - e.offset - kRecordHead) throw Error("the message is longer than its chunk");
      rec = b.data() + e.offset + kRecordHead;
    }
    if (len < kMessageFixed) throw Error("a message record shorter than its fixed fields");
    uint16_t channel;
    uint64_t log_time;
    std::memcpy(&channel, rec, 2);
    std::memcpy(&log_time, rec + 6, 8);
    if (channel != e.channel) throw Error("the message's channel differs from its index's");
    if (log_time != e.stamp_ns) throw Error("the message's log time differs from its index's");
  } catch (const FileError& x) {
    m.fail(where + x.problem());
  } catch (const Error& x) {
    m.fail(where + x.what());
  }
  msg.topic = c.topic;
  msg.connection = e.channel;
  msg.stamp_ns = e.stamp_ns;
  msg.index = rank;
  msg.encoding = enc;
  msg.data.assign(rec + kMessageFixed, rec + len);
  return true;
}

size_t McapBag::skip(size_t n) {
  Impl& m = *impl_;
  if (!m.have_selection) select({});
  const size_t k = std::min(n, m.selected.size() - m.cursor);
  m.cursor += k;
  return k;
}

std::unique_ptr<Bag> openMcap(const std::string& path) { return std::make_unique<McapBag>(path); }

bool isMcap(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char b[kMagicLen];
  return f.read(b, kMagicLen) && std::memcmp(b, kMagic, kMagicLen) == 0;
}

}  // namespace terramap::io
