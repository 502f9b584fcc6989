#include "terramap/io/rosbag.hpp"

#include <bzlib.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "bag_file.hpp"

namespace terramap::io {

namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr size_t kMagicLen = 13;
constexpr uint8_t kOpMessage = 0x02, kOpBagHeader = 0x03, kOpIndex = 0x04, kOpChunk = 0x05, kOpChunkInfo = 0x06,
                  kOpConnection = 0x07;
/// A record header larger than this is refused (real ones are tens of bytes).
constexpr uint32_t kMaxHeader = 1u << 20;
/// A chunk's uncompressed size: at most this, and at most 100x its compressed size + 1 MiB.
constexpr uint64_t kMaxChunk = 1ull << 30;

uint32_t u32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;  // bags are little-endian, as is every machine terramap builds for
}
uint64_t u64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
/// A ROS time (uint32 sec, uint32 nsec) in ns.
uint64_t timeNs(const uint8_t* p) { return uint64_t(u32(p)) * 1000000000ull + u32(p + 4); }

/// A record's header fields ("name=value", each with its length) and where its data lies.
struct Record {
  std::map<std::string, std::string> fields;
  uint64_t data_pos = 0;  ///< in its source (the file, or a chunk's bytes)
  uint32_t data_len = 0;
  uint64_t end = 0;       ///< the next record's position
  uint8_t op = 0;
};

/// Parses "name=value" fields, each with its length: a record header, or a connection's header.
/// Throws Error on a field that overruns them or has no '='.
void parseFieldList(const uint8_t* h, uint32_t len, std::map<std::string, std::string>& fields) {
  uint32_t at = 0;
  while (at < len) {
    if (len - at < 4) throw Error("a record header field is cut short");
    const uint32_t flen = u32(h + at);
    at += 4;
    if (flen > len - at) throw Error("a record header field is longer than its header");
    const char* f = reinterpret_cast<const char*>(h + at);
    const void* eq = std::memchr(f, '=', flen);
    if (!eq) throw Error("a record header field has no '='");
    const size_t nlen = size_t(static_cast<const char*>(eq) - f);
    fields[std::string(f, nlen)] = std::string(f + nlen + 1, flen - nlen - 1);
    at += flen;
  }
}

/// Parses a record header (its fields and its op).
void parseFields(const uint8_t* h, uint32_t len, Record& r) {
  parseFieldList(h, len, r.fields);
  const auto op = r.fields.find("op");
  if (op == r.fields.end() || op->second.size() != 1) throw Error("a record has no op field");
  r.op = uint8_t(op->second[0]);
}

const std::string& field(const Record& r, const char* name) {
  const auto it = r.fields.find(name);
  if (it == r.fields.end()) throw Error(std::string("a record lacks its '") + name + "' field");  // names are ours
  return it->second;
}
uint32_t fieldU32(const Record& r, const char* name) {
  const std::string& v = field(r, name);
  if (v.size() != 4) throw Error(std::string("the '") + name + "' field is not 4 bytes");
  return u32(reinterpret_cast<const uint8_t*>(v.data()));
}
uint64_t fieldU64(const Record& r, const char* name) {
  const std::string& v = field(r, name);
  if (v.size() != 8) throw Error(std::string("the '") + name + "' field is not 8 bytes");
  return u64(reinterpret_cast<const uint8_t*>(v.data()));
}

/// Parses the record at `pos` of a byte buffer (a decompressed chunk).
Record recordIn(const std::vector<uint8_t>& b, uint64_t pos) {
  if (pos > b.size() || b.size() - pos < 4) throw Error("a record starts past the end of its chunk");
  const uint32_t hlen = u32(b.data() + pos);
  if (hlen > b.size() - pos - 4) throw Error("a record header is longer than its chunk");
  Record r;
  parseFields(b.data() + pos + 4, hlen, r);
  const uint64_t dpos = pos + 4 + hlen;
  if (b.size() - dpos < 4) throw Error("a record's data length is cut short");
  r.data_len = u32(b.data() + dpos);
  r.data_pos = dpos + 4;
  if (r.data_len > b.size() - r.data_pos) throw Error("a record's data is longer than its chunk");
  r.end = r.data_pos + r.data_len;
  return r;
}

struct Chunk {
  uint64_t pos = 0;        ///< the chunk record
  uint64_t data_pos = 0;   ///< its compressed bytes
  uint32_t data_len = 0;
  uint32_t size = 0;       ///< uncompressed
  std::string compression;
  uint64_t start_ns = 0, end_ns = 0;
};

struct Entry {
  uint64_t stamp_ns = 0;
  uint32_t chunk = 0;   ///< index into chunks
  uint32_t offset = 0;  ///< into the uncompressed chunk
  uint32_t conn = 0;
};

}  // namespace

struct Ros1Bag::Impl {
  std::string path;
  std::unique_ptr<detail::BagFile> file;
  uint64_t size = 0;
  BagSummary summary;
  std::vector<Chunk> chunks;
  std::vector<Entry> entries;             ///< every message, file order of the index
  std::map<uint32_t, size_t> conn_slot;   ///< connection id -> summary.connections index
  // Reading.
  std::vector<Entry> selected;
  std::vector<size_t> ranks;
  size_t cursor = 0;
  bool have_selection = false;  ///< select() ran (next() selects every topic otherwise)
  long current_chunk = -1;
  std::vector<uint8_t> chunk_bytes;
  size_t decompressed = 0;

  [[noreturn]] void fail(const std::string& what) const { throw FileError(path, what); }

  std::vector<uint8_t> readAt(uint64_t pos, uint64_t n, const char* what) { return file->readAt(pos, n, what); }

  /// The record at `pos` of the file, its data not read.
  Record recordAt(uint64_t pos) {
    const std::vector<uint8_t> hl = readAt(pos, 4, "a record");
    const uint32_t hlen = u32(hl.data());
    if (hlen > kMaxHeader) fail("a record header of " + std::to_string(hlen) + " bytes at byte " + std::to_string(pos));
    const std::vector<uint8_t> h = readAt(pos + 4, uint64_t(hlen) + 4, "a record header");
    Record r;
    try {
      parseFields(h.data(), hlen, r);
    } catch (const Error& e) {
      fail(std::string(e.what()) + " (record at byte " + std::to_string(pos) + ")");
    }
    r.data_len = u32(h.data() + hlen);
    r.data_pos = pos + 4 + hlen + 4;
    if (r.data_pos > size || r.data_len > size - r.data_pos)
      fail("a record's data runs past the end of the file (truncated?) at byte " + std::to_string(pos));
    r.end = r.data_pos + r.data_len;
    return r;
  }

  void open() {
    file = std::make_unique<detail::BagFile>(path);
    size = file->size();
    const std::vector<uint8_t> magic = readAt(0, std::min<uint64_t>(size, kMagicLen), "the bag's first line");
    if (magic.size() < kMagicLen || std::memcmp(magic.data(), kMagic, kMagicLen) != 0) {
      if (magic.size() >= 10 && std::memcmp(magic.data(), "#ROSBAG V", 9) == 0)
        fail("a ROS bag of another format version (terramap reads 2.0)");
      fail("not a ROS 1 bag (no '#ROSBAG V2.0' line)");
    }
    const Record h = recordAt(kMagicLen);
    if (h.op != kOpBagHeader) fail("the first record is not the bag header");
    uint64_t index_pos = 0;
    uint32_t conn_count = 0, chunk_count = 0;
    try {
      index_pos = fieldU64(h, "index_pos");
      conn_count = fieldU32(h, "conn_count");
      chunk_count = fieldU32(h, "chunk_count");
    } catch (const Error& e) {
      fail(std::string("bag header: ") + e.what());
    }
    if (index_pos == 0) fail("the bag is not indexed (its recording was not closed; 'rosbag reindex' it)");
    if (index_pos < h.end || index_pos > size) fail("the bag header's index_pos lies outside the file");
    // The summary: connections, then chunk infos, to the end of the file.
    std::map<uint32_t, BagConnection> conns;
    std::vector<std::vector<std::pair<uint32_t, uint32_t>>> chunk_counts;
    for (uint64_t pos = index_pos; pos < size;) {
      const Record r = recordAt(pos);
      try {
        if (r.op == kOpConnection) {
          BagConnection c;
          c.id = fieldU32(r, "conn");
          c.topic = field(r, "topic");
          const std::vector<uint8_t> d = readAt(r.data_pos, r.data_len, "a connection header");
          Record ch;
          parseFieldList(d.data(), uint32_t(d.size()), ch.fields);
          c.type = field(ch, "type");
          c.md5sum = field(ch, "md5sum");
          const auto def = ch.fields.find("message_definition");
          if (def != ch.fields.end()) c.message_definition = def->second;
          if (conns.count(c.id)) throw Error("connection " + std::to_string(c.id) + " is declared twice");
          conns[c.id] = c;
        } else if (r.op == kOpChunkInfo) {
          if (fieldU32(r, "ver") != 1) throw Error("a chunk info of version " + std::to_string(fieldU32(r, "ver")));
          Chunk k;
          k.pos = fieldU64(r, "chunk_pos");
          if (field(r, "start_time").size() != 8 || field(r, "end_time").size() != 8)
            throw Error("a chunk info's times are not 8 bytes");
          k.start_ns = timeNs(reinterpret_cast<const uint8_t*>(field(r, "start_time").data()));
          k.end_ns = timeNs(reinterpret_cast<const uint8_t*>(field(r, "end_time").data()));
          const uint32_t count = fieldU32(r, "count");
          if (uint64_t(count) * 8 != r.data_len) throw Error("a chunk info's count does not match its data");
          const std::vector<uint8_t> d = readAt(r.data_pos, r.data_len, "a chunk info");
          std::vector<std::pair<uint32_t, uint32_t>> cc;
          for (uint32_t i = 0; i < count; ++i) cc.emplace_back(u32(d.data() + 8 * i), u32(d.data() + 8 * i + 4));
          chunks.push_back(k);
          chunk_counts.push_back(std::move(cc));
        } else {
          throw Error("a record of op " + std::to_string(int(r.op)) + " in the summary");
        }
      } catch (const FileError&) {
        throw;
      } catch (const Error& e) {
        fail(std::string(e.what()) + " (summary record at byte " + std::to_string(pos) + ")");
      }
      pos = r.end;
    }
    if (conns.size() != conn_count)
      fail("the bag header says " + std::to_string(conn_count) + " connections, its summary holds " + std::to_string(conns.size()));
    if (chunks.size() != chunk_count)
      fail("the bag header says " + std::to_string(chunk_count) + " chunks, its summary holds " + std::to_string(chunks.size()));
    for (auto& [id, c] : conns) {
      conn_slot[id] = summary.connections.size();
      summary.connections.push_back(c);
    }
    // Each chunk record, and the index data records after it.
    for (size_t k = 0; k < chunks.size(); ++k) {
      Chunk& c = chunks[k];
      if (c.pos < h.end || c.pos >= index_pos) fail("a chunk info points outside the chunks (byte " + std::to_string(c.pos) + ")");
      const Record r = recordAt(c.pos);
      if (r.op != kOpChunk) fail("a chunk info points at a record that is not a chunk (byte " + std::to_string(c.pos) + ")");
      try {
        c.compression = field(r, "compression");
        c.size = fieldU32(r, "size");
      } catch (const Error& e) {
        fail(std::string("chunk at byte ") + std::to_string(c.pos) + ": " + e.what());
      }
      c.data_pos = r.data_pos;
      c.data_len = r.data_len;
      if (c.compression == "none") {
        if (c.size != c.data_len) fail("an uncompressed chunk's size is not its length (byte " + std::to_string(c.pos) + ")");
        ++summary.chunks_none;
      } else if (c.compression == "bz2") {
        ++summary.chunks_bz2;
      } else if (c.compression == "lz4") {
        ++summary.chunks_lz4;
      } else {
        fail("a chunk of unknown compression '" + cleanText(c.compression) + "' (terramap reads none, bz2, lz4)");
      }
      if (c.size > kMaxChunk || uint64_t(c.size) > 100ull * c.data_len + (1u << 20))
        fail("a chunk declares " + std::to_string(c.size) + " bytes uncompressed from " + std::to_string(c.data_len) +
             " (a size bomb?)");
      std::map<uint32_t, uint32_t> declared(chunk_counts[k].begin(), chunk_counts[k].end());
      uint64_t pos = r.end;
      for (size_t n = 0; n < declared.size(); ++n) {
        const Record ix = recordAt(pos);
        if (ix.op != kOpIndex) fail("chunk at byte " + std::to_string(c.pos) + " is not followed by its index data");
        uint32_t conn = 0, count = 0;
        try {
          if (fieldU32(ix, "ver") != 1) throw Error("index data of another version");
          conn = fieldU32(ix, "conn");
          count = fieldU32(ix, "count");
        } catch (const Error& e) {
          fail(std::string("index data at byte ") + std::to_string(pos) + ": " + e.what());
        }
        if (!conn_slot.count(conn)) fail("index data of an undeclared connection " + std::to_string(conn));
        if (uint64_t(count) * 12 != ix.data_len) fail("index data whose count does not match its length");
        const auto d = declared.find(conn);
        if (d == declared.end() || d->second != count)
          fail("index data of connection " + std::to_string(conn) + " disagrees with its chunk info");
        const std::vector<uint8_t> b = readAt(ix.data_pos, ix.data_len, "index data");
        for (uint32_t i = 0; i < count; ++i) {
          Entry e;
          e.stamp_ns = timeNs(b.data() + 12 * i);
          e.offset = u32(b.data() + 12 * i + 8);
          e.chunk = uint32_t(k);
          e.conn = conn;
          if (e.offset >= c.size) fail("index data points past its chunk's end (connection " + std::to_string(conn) + ")");
          entries.push_back(e);
        }
        summary.connections[conn_slot[conn]].messages += count;
        pos = ix.end;
      }
    }
    summary.format = "ROS 1 bag 2.0";
    summary.chunks = chunks.size();
    summary.messages = entries.size();
    if (!entries.empty()) {
      summary.start_ns = entries[0].stamp_ns;
      summary.end_ns = entries[0].stamp_ns;
      for (const Entry& e : entries) {
        summary.start_ns = std::min(summary.start_ns, e.stamp_ns);
        summary.end_ns = std::max(summary.end_ns, e.stamp_ns);
      }
    }
  }

  void loadChunk(uint32_t k) {
    if (long(k) == current_chunk) return;
    const Chunk& c = chunks[k];
    std::vector<uint8_t> raw = readAt(c.data_pos, c.data_len, "a chunk");
    if (c.compression == "none") {
      chunk_bytes = std::move(raw);
    } else if (c.compression == "bz2") {
      chunk_bytes.assign(c.size, 0);
      unsigned int out = c.size;
      const int rc = BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(chunk_bytes.data()), &out,
                                                reinterpret_cast<char*>(raw.data()), c.data_len, 0, 0);
      if (rc != BZ_OK || out != c.size)
        fail("a bz2 chunk does not decompress to its declared " + std::to_string(c.size) + " bytes (byte " +
             std::to_string(c.pos) + ")");
    } else {  // lz4: the LZ4 frame format
      chunk_bytes.assign(c.size, 0);
      if (!detail::lz4FrameDecompress(raw.data(), raw.size(), chunk_bytes.data(), chunk_bytes.size()))
        fail("an lz4 chunk does not decompress to its declared " + std::to_string(c.size) + " bytes (byte " +
             std::to_string(c.pos) + ")");
    }
    current_chunk = long(k);
    ++decompressed;
  }
};

Ros1Bag::Ros1Bag(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->open();
}

Ros1Bag::~Ros1Bag() = default;

const std::string& Ros1Bag::path() const { return impl_->path; }
const BagSummary& Ros1Bag::summary() const { return impl_->summary; }

void Ros1Bag::select(const std::vector<std::string>& topics) {
  Impl& m = *impl_;
  for (const std::string& t : topics) {
    bool found = false;
    for (const BagConnection& c : m.summary.connections) found |= c.topic == t;
    if (!found) m.fail("no topic '" + cleanText(t) + "' in the bag");
  }
  const auto wanted = [&](uint32_t conn) {
    if (topics.empty()) return true;
    const std::string& t = m.summary.connections[m.conn_slot.at(conn)].topic;
    return std::find(topics.begin(), topics.end(), t) != topics.end();
  };
  m.selected.clear();
  for (const Entry& e : m.entries)
    if (wanted(e.conn)) m.selected.push_back(e);
  std::stable_sort(m.selected.begin(), m.selected.end(), [&](const Entry& a, const Entry& b) {
    if (a.stamp_ns != b.stamp_ns) return a.stamp_ns < b.stamp_ns;
    if (a.chunk != b.chunk) return m.chunks[a.chunk].pos < m.chunks[b.chunk].pos;
    return a.offset < b.offset;
  });
  std::map<std::string, size_t> rank;
  m.ranks.clear();
  for (const Entry& e : m.selected) m.ranks.push_back(rank[m.summary.connections[m.conn_slot.at(e.conn)].topic]++);
  m.cursor = 0;
  m.have_selection = true;
}

bool Ros1Bag::next(BagMessage& msg) {
  Impl& m = *impl_;
  if (!m.have_selection) select({});
  if (m.cursor >= m.selected.size()) return false;
  const Entry& e = m.selected[m.cursor];
  const size_t rank = m.ranks[m.cursor];
  ++m.cursor;
  const BagConnection& c = m.summary.connections[m.conn_slot.at(e.conn)];
  const std::string where = "topic " + cleanText(c.topic) + " message " + std::to_string(rank) + ": ";
  try {
    m.loadChunk(e.chunk);
  } catch (const FileError& x) {
    m.fail(where + x.problem());
  }
  Record r;
  try {
    r = recordIn(m.chunk_bytes, e.offset);
    if (r.op != kOpMessage) throw Error("the index points at a record that is not a message");
    if (fieldU32(r, "conn") != e.conn) throw Error("the message's connection differs from its index's");
    const std::string& t = field(r, "time");
    if (t.size() != 8) throw Error("the message's time is not 8 bytes");
    msg.stamp_ns = timeNs(reinterpret_cast<const uint8_t*>(t.data()));
    if (msg.stamp_ns != e.stamp_ns) throw Error("the message's time differs from its index's");
  } catch (const Error& x) {
    m.fail(where + x.what());
  }
  msg.topic = c.topic;
  msg.connection = e.conn;
  msg.index = rank;
  msg.data.assign(m.chunk_bytes.begin() + std::ptrdiff_t(r.data_pos), m.chunk_bytes.begin() + std::ptrdiff_t(r.end));
  return true;
}

size_t Ros1Bag::skip(size_t n) {
  Impl& m = *impl_;
  if (!m.have_selection) select({});
  const size_t k = std::min(n, m.selected.size() - m.cursor);
  m.cursor += k;
  return k;
}

size_t Ros1Bag::chunksDecompressed() const { return impl_->decompressed; }

bool isRos1Bag(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char b[kMagicLen];
  return f.read(b, kMagicLen) && std::memcmp(b, kMagic, kMagicLen) == 0;
}

}  // namespace terramap::io
