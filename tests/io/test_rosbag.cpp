// ROS 1 bags (format 2.0): a bag written here from the format's description (a writer apart from
// the reader: records, chunks in none / bz2 / lz4, index data after each chunk, the summary at
// index_pos), read back message for message; and every kind of lie the reader must refuse.
#include "terramap/io/rosbag.hpp"
#include "terramap/io/ros_messages.hpp"

#include <bzlib.h>
#include <lz4frame.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "terramap/core/error.hpp"
#include "test_util.hpp"

namespace terramap::io {
namespace {

using Bytes = std::vector<uint8_t>;

void put32(Bytes& b, uint32_t v) { for (int i = 0; i < 4; ++i) b.push_back(uint8_t(v >> (8 * i))); }
void put64(Bytes& b, uint64_t v) { for (int i = 0; i < 8; ++i) b.push_back(uint8_t(v >> (8 * i))); }
std::string le32(uint32_t v) { Bytes b; put32(b, v); return std::string(b.begin(), b.end()); }
std::string le64(uint64_t v) { Bytes b; put64(b, v); return std::string(b.begin(), b.end()); }
std::string rosTime(uint64_t ns) { return le32(uint32_t(ns / 1000000000ull)) + le32(uint32_t(ns % 1000000000ull)); }

/// A record: its header fields, then its data.
Bytes record(const std::vector<std::pair<std::string, std::string>>& fields, const Bytes& data) {
  Bytes h;
  for (const auto& [k, v] : fields) {
    put32(h, uint32_t(k.size() + 1 + v.size()));
    h.insert(h.end(), k.begin(), k.end());
    h.push_back('=');
    h.insert(h.end(), v.begin(), v.end());
  }
  Bytes r;
  put32(r, uint32_t(h.size()));
  r.insert(r.end(), h.begin(), h.end());
  put32(r, uint32_t(data.size()));
  r.insert(r.end(), data.begin(), data.end());
  return r;
}

struct Msg {
  uint32_t conn;
  uint64_t ns;
  std::string payload;
};

struct Conn {
  uint32_t id;
  std::string topic, type;
};

Bytes connectionRecord(const Conn& c) {
  Bytes d;
  for (const std::string& f : {"topic=" + c.topic, "type=" + c.type, std::string("md5sum=0123456789abcdef0123456789abcdef"),
                              std::string("message_definition=uint8[] data\n")}) {
    put32(d, uint32_t(f.size()));
    d.insert(d.end(), f.begin(), f.end());
  }
  return record({{"op", "\x07"}, {"conn", le32(c.id)}, {"topic", c.topic}}, d);
}

Bytes compress(const std::string& how, const Bytes& raw) {
  if (how == "none") return raw;
  Bytes out(raw.size() * 2 + 1024);
  if (how == "bz2") {
    unsigned int n = unsigned(out.size());
    EXPECT_EQ(BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(out.data()), &n, const_cast<char*>(reinterpret_cast<const char*>(raw.data())),
                                       unsigned(raw.size()), 9, 0, 0), BZ_OK);
    out.resize(n);
    return out;
  }
  out.resize(LZ4F_compressFrameBound(raw.size(), nullptr));
  const size_t n = LZ4F_compressFrame(out.data(), out.size(), raw.data(), raw.size(), nullptr);
  EXPECT_FALSE(LZ4F_isError(n));
  out.resize(n);
  return out;
}

/// A whole bag: `chunks` lists each chunk's compression and messages (in file order).
struct BagSpec {
  std::vector<Conn> conns;
  std::vector<std::pair<std::string, std::vector<Msg>>> chunks;
};

Bytes writeBag(const BagSpec& spec) {
  Bytes bag(std::begin("#ROSBAG V2.0\n"), std::begin("#ROSBAG V2.0\n") + 13);
  const size_t header_at = bag.size();
  Bytes header_placeholder(4096, ' ');
  bag.insert(bag.end(), header_placeholder.begin(), header_placeholder.end());
  struct Info { uint64_t pos, start, end; std::map<uint32_t, uint32_t> counts; };
  std::vector<Info> infos;
  for (const auto& [how, msgs] : spec.chunks) {
    Bytes raw;
    std::map<uint32_t, std::vector<std::pair<uint64_t, uint32_t>>> index;
    std::map<uint32_t, bool> declared;
    Info info{bag.size(), ~0ull, 0, {}};
    for (const Msg& m : msgs) {
      if (!declared[m.conn]) {  // a connection record before its first message in the chunk
        for (const Conn& c : spec.conns)
          if (c.id == m.conn) { const Bytes cr = connectionRecord(c); raw.insert(raw.end(), cr.begin(), cr.end()); }
        declared[m.conn] = true;
      }
      index[m.conn].emplace_back(m.ns, uint32_t(raw.size()));
      const Bytes mr = record({{"op", "\x02"}, {"conn", le32(m.conn)}, {"time", rosTime(m.ns)}},
                              Bytes(m.payload.begin(), m.payload.end()));
      raw.insert(raw.end(), mr.begin(), mr.end());
      info.start = std::min(info.start, m.ns);
      info.end = std::max(info.end, m.ns);
      ++info.counts[m.conn];
    }
    const Bytes chunk = record({{"op", "\x05"}, {"compression", how}, {"size", le32(uint32_t(raw.size()))}}, compress(how, raw));
    bag.insert(bag.end(), chunk.begin(), chunk.end());
    for (const auto& [conn, rows] : index) {
      Bytes d;
      for (const auto& [ns, off] : rows) {
        const std::string t = rosTime(ns);
        d.insert(d.end(), t.begin(), t.end());
        put32(d, off);
      }
      const Bytes ix = record({{"op", "\x04"}, {"ver", le32(1)}, {"conn", le32(conn)}, {"count", le32(uint32_t(rows.size()))}}, d);
      bag.insert(bag.end(), ix.begin(), ix.end());
    }
    infos.push_back(info);
  }
  const uint64_t index_pos = bag.size();
  for (const Conn& c : spec.conns) {
    const Bytes cr = connectionRecord(c);
    bag.insert(bag.end(), cr.begin(), cr.end());
  }
  for (const Info& i : infos) {
    Bytes d;
    for (const auto& [conn, n] : i.counts) { put32(d, conn); put32(d, n); }
    const Bytes ci = record({{"op", "\x06"}, {"ver", le32(1)}, {"chunk_pos", le64(i.pos)}, {"start_time", rosTime(i.start)},
                             {"end_time", rosTime(i.end)}, {"count", le32(uint32_t(i.counts.size()))}}, d);
    bag.insert(bag.end(), ci.begin(), ci.end());
  }
  Bytes h = record({{"op", "\x03"}, {"index_pos", le64(index_pos)}, {"conn_count", le32(uint32_t(spec.conns.size()))},
                    {"chunk_count", le32(uint32_t(spec.chunks.size()))}}, {});
  // Padded to the placeholder's 4096 bytes with its data (as rosbag pads the header record).
  const size_t pad = 4096 - h.size();
  h = record({{"op", "\x03"}, {"index_pos", le64(index_pos)}, {"conn_count", le32(uint32_t(spec.conns.size()))},
              {"chunk_count", le32(uint32_t(spec.chunks.size()))}}, Bytes(pad, ' '));
  std::copy(h.begin(), h.end(), bag.begin() + std::ptrdiff_t(header_at));
  return bag;
}

void writeFile(const std::string& path, const Bytes& b) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

BagSpec twoTopics() {
  BagSpec s;
  s.conns = {{0, "/velodyne_points", "sensor_msgs/PointCloud2"}, {1, "/camera/image", "sensor_msgs/Image"}};
  const uint64_t t0 = 1581624663000000000ull;
  // Chunk 1 holds times out of order within it; chunk 3 overlaps chunk 2 in time.
  s.chunks = {{"none", {{0, t0 + 100, "scan0"}, {1, t0 + 50, "img0"}, {1, t0 + 150, "img1"}}},
              {"bz2", {{0, t0 + 200, "scan1"}, {1, t0 + 250, "img2"}, {0, t0 + 300, "scan2"}}},
              {"lz4", {{1, t0 + 280, "img3"}, {0, t0 + 400, std::string(5000, 'x')}}}};
  return s;
}

TEST(Ros1Bag, ReadsEveryMessageInTimeOrderFromEachCompression) {
  testing::TempDir dir("rosbag_read");
  const std::string path = (dir.path() / "two.bag").string();
  writeFile(path, writeBag(twoTopics()));
  // TERRAMAP_WRITE_BAG_SEED=FILE also writes the bag there (tests/fuzz/seeds/rosbag1/two.bag was made so).
  if (const char* seed = std::getenv("TERRAMAP_WRITE_BAG_SEED"); seed && *seed) writeFile(seed, writeBag(twoTopics()));
  EXPECT_TRUE(isRos1Bag(path));
  Ros1Bag bag(path);
  const BagSummary& s = bag.summary();
  EXPECT_EQ(s.chunks, 3u);
  EXPECT_EQ(s.messages, 8u);
  EXPECT_EQ(s.chunks_none, 1u);
  EXPECT_EQ(s.chunks_bz2, 1u);
  EXPECT_EQ(s.chunks_lz4, 1u);
  ASSERT_EQ(s.connections.size(), 2u);
  EXPECT_EQ(s.connections[0].type, "sensor_msgs/PointCloud2");
  EXPECT_EQ(s.connections[1].md5sum, "0123456789abcdef0123456789abcdef");
  EXPECT_EQ(bag.messageCount("/velodyne_points"), 4u);
  EXPECT_EQ(bag.messageCount("/camera/image"), 4u);
  EXPECT_EQ(bag.topicType("/camera/image"), "sensor_msgs/Image");
  EXPECT_NEAR(s.durationS(), 350e-9, 1e-15);
  std::vector<std::string> got;
  std::vector<uint64_t> times;
  BagMessage m;
  while (bag.next(m)) {
    got.push_back(m.topic + ":" + std::to_string(m.index) + ":" + std::string(m.data.begin(), m.data.end()).substr(0, 5));
    times.push_back(m.stamp_ns);
  }
  const std::vector<std::string> want = {"/camera/image:0:img0", "/velodyne_points:0:scan0", "/camera/image:1:img1",
                                         "/velodyne_points:1:scan1", "/camera/image:2:img2", "/camera/image:3:img3",
                                         "/velodyne_points:2:scan2", "/velodyne_points:3:xxxxx"};
  EXPECT_EQ(got, want);
  EXPECT_TRUE(std::is_sorted(times.begin(), times.end()));
  // One topic: only its chunks are decompressed, each once.
  Ros1Bag one(path);
  one.select({"/camera/image"});
  size_t n = 0;
  while (one.next(m)) {
    EXPECT_EQ(m.topic, "/camera/image");
    EXPECT_EQ(m.index, n++);
  }
  EXPECT_EQ(n, 4u);
  EXPECT_EQ(one.chunksDecompressed(), 3u);  // the images are in all three chunks, in time order
  one.select({"/velodyne_points"});
  while (one.next(m)) {
  }
  EXPECT_EQ(m.data.size(), 5000u);
  const std::string absent = testing::errorOf([&] { one.select({"/nothing"}); });
  EXPECT_NE(absent.find("two.bag: no topic '/nothing' in the bag"), std::string::npos) << absent;
}

/// The message of opening (and reading all of) a bag, "" when it succeeds.
std::string openError(const std::string& path) {
  return testing::errorOf([&] {
    Ros1Bag bag(path);
    BagMessage m;
    while (bag.next(m)) {
    }
  });
}

TEST(Ros1BagHostile, EveryTruncationAndLieIsOneLineNamingTheBag) {
  testing::TempDir dir("rosbag_bad");
  const Bytes good = writeBag(twoTopics());
  const std::string path = (dir.path() / "bad.bag").string();
  // Every truncation: an error naming the bag, never a crash or a partial success.
  for (size_t n = 0; n < good.size(); n += (n < 4200 ? 97 : 13)) {
    writeFile(path, Bytes(good.begin(), good.begin() + std::ptrdiff_t(n)));
    const std::string e = openError(path);
    EXPECT_NE(e, "") << n;
    EXPECT_EQ(e.rfind(path + ": ", 0), 0u) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  // Each byte of the index region and the chunks flipped: an error or the same messages, never a crash.
  for (size_t at = 13; at < good.size(); at += 29) {
    Bytes b = good;
    b[at] ^= 0xA5;
    writeFile(path, b);
    const std::string e = openError(path);
    if (!e.empty()) {
      EXPECT_EQ(e.rfind(path + ": ", 0), 0u) << e;
    }
  }
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s(good.begin(), good.end());
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    return Bytes(s.begin(), s.end());
  };
  writeFile(path, replaced("compression=bz2", "compression=zst"));
  EXPECT_NE(openError(path).find("unknown compression 'zst'"), std::string::npos) << openError(path);
  writeFile(path, replaced("#ROSBAG V2.0", "#ROSBAG V1.2"));
  EXPECT_NE(openError(path).find("another format version"), std::string::npos);
  writeFile(path, replaced("#ROSBAG V2.0", "#ROSBAX V2.0"));
  EXPECT_NE(openError(path).find("not a ROS 1 bag"), std::string::npos);
  // index_pos 0: a recording that was not closed.
  {
    BagSpec s = twoTopics();
    Bytes b = writeBag(s);
    std::string t(b.begin(), b.end());
    const size_t at = t.find("index_pos=") + 10;
    for (int i = 0; i < 8; ++i) b[at + size_t(i)] = 0;
    writeFile(path, b);
    EXPECT_NE(openError(path).find("not indexed"), std::string::npos) << openError(path);
  }
  // A size bomb: a chunk declaring 3 GB uncompressed.
  {
    std::string t(good.begin(), good.end());
    const size_t at = t.find("compression=lz4");
    const size_t size_at = t.find("size=", at) + 5;
    Bytes b = good;
    const uint32_t huge = 3000000000u;
    std::memcpy(b.data() + size_at, &huge, 4);
    writeFile(path, b);
    EXPECT_NE(openError(path).find("size bomb"), std::string::npos) << openError(path);
  }
  // A chunk whose declared size lies (smaller than its content): refused when it is read.
  {
    std::string t(good.begin(), good.end());
    const size_t at = t.find("compression=bz2");
    const size_t size_at = t.find("size=", at) + 5;
    Bytes b = good;
    uint32_t v;
    std::memcpy(&v, b.data() + size_at, 4);
    v -= 7;
    std::memcpy(b.data() + size_at, &v, 4);
    writeFile(path, b);
    const std::string e = openError(path);
    EXPECT_NE(e.find("does not decompress to its declared"), std::string::npos) << e;
    EXPECT_NE(e.find("topic /velodyne_points message 1"), std::string::npos) << e;
  }
  writeFile(path, Bytes{});
  EXPECT_NE(openError(path).find("not a ROS 1 bag"), std::string::npos);
  EXPECT_NE(openError((dir.path() / "missing.bag").string()).find("not a readable file"), std::string::npos);
}

// ---- sensor_msgs/PointCloud2 ------------------------------------------------------------------

void putStr(Bytes& b, const std::string& s) {
  put32(b, uint32_t(s.size()));
  b.insert(b.end(), s.begin(), s.end());
}

struct PcField {
  std::string name;
  uint32_t offset;
  uint8_t type;
};

/// A PointCloud2 as ROS 1 serializes it; `point` writes one point's point_step bytes.
template <class F>
Bytes pointCloud2(uint32_t width, uint32_t height, const std::vector<PcField>& fields, uint32_t step, bool big, F point,
                  int32_t data_len_delta = 0) {
  Bytes b;
  put32(b, 7);  // seq
  put32(b, 1581624663);
  put32(b, 250000000);
  putStr(b, "os1_lidar");
  put32(b, height);
  put32(b, width);
  put32(b, uint32_t(fields.size()));
  for (const PcField& f : fields) {
    putStr(b, f.name);
    put32(b, f.offset);
    b.push_back(f.type);
    put32(b, 1);
  }
  b.push_back(big ? 1 : 0);
  put32(b, step);
  put32(b, step * width);
  Bytes data;
  for (uint32_t i = 0; i < width * height; ++i) {
    Bytes p(step, 0xEE);  // padding bytes of another value
    point(i, p);
    data.insert(data.end(), p.begin(), p.end());
  }
  put32(b, uint32_t(int64_t(data.size()) + data_len_delta));
  b.insert(b.end(), data.begin(), data.end());
  b.push_back(0);  // is_dense false
  return b;
}

template <class T>
void putValue(Bytes& p, uint32_t at, T v, bool big) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big) std::reverse(b, b + sizeof(T));
  std::memcpy(p.data() + at, b, sizeof(T));
}

TEST(PointCloud2, OrganisedFloat32WithIntensityEitherEndianness) {
  // An Ouster-like layout: x y z float32 at 0 4 8, 4 bytes of padding, intensity float32 at 16,
  // ring uint16 at 20; point_step 24; 2 rows of 3; one NaN point.
  const std::vector<PcField> f = {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}, {"intensity", 16, 7}, {"ring", 20, 4}};
  for (const bool big : {false, true}) {
    const Bytes msg = pointCloud2(3, 2, f, 24, big, [&](uint32_t i, Bytes& p) {
      putValue<float>(p, 0, i == 4 ? std::nanf("") : float(i), big);
      putValue<float>(p, 4, -float(i), big);
      putValue<float>(p, 8, 0.5f * float(i), big);
      putValue<float>(p, 16, 100.f + float(i), big);
      putValue<uint16_t>(p, 20, uint16_t(i % 2), big);
    });
    // TERRAMAP_WRITE_PC2_SEED=DIR writes the messages there (tests/fuzz/seeds/pointcloud2 was made so).
    if (const char* dir = std::getenv("TERRAMAP_WRITE_PC2_SEED"); dir && *dir)
      writeFile(std::string(dir) + (big ? "/ouster_big.msg" : "/ouster.msg"), msg);
    PointCloud2Info info;
    const Scan s = decodePointCloud2(msg.data(), msg.size(), &info);
    ASSERT_EQ(s.size(), 6u) << big;
    EXPECT_EQ(s.rows, 2u);
    EXPECT_TRUE(s.has_intensity);
    EXPECT_EQ(info.intensity_field, "intensity");
    EXPECT_EQ(info.frame_id, "os1_lidar");
    EXPECT_EQ(info.stamp_ns, 1581624663250000000ull);
    EXPECT_EQ(info.big_endian, big);
    EXPECT_FLOAT_EQ(s.points[5].x, 5.f);
    EXPECT_FLOAT_EQ(s.points[5].y, -5.f);
    EXPECT_FLOAT_EQ(s.points[5].z, 2.5f);
    EXPECT_FLOAT_EQ(s.points[5].intensity, 105.f);
    EXPECT_TRUE(std::isnan(s.points[4].x));  // kept as an invalid point
  }
}

TEST(PointCloud2, Float64UtmIsShiftedAsTheFileReadersShift) {
  const std::vector<PcField> f = {{"x", 0, 8}, {"y", 8, 8}, {"z", 16, 8}, {"reflectivity", 24, 4}};
  const Bytes msg = pointCloud2(4, 1, f, 26, false, [&](uint32_t i, Bytes& p) {
    putValue<double>(p, 0, 512000.25 + i, false);
    putValue<double>(p, 8, 5404000.75, false);
    putValue<double>(p, 16, 300.0 + i, false);
    putValue<uint16_t>(p, 24, uint16_t(7 * i), false);
  });
  const Scan s = decodePointCloud2(msg.data(), msg.size());
  ASSERT_EQ(s.size(), 4u);
  EXPECT_EQ(s.rows, 1u);
  EXPECT_GT(s.origin.norm(), 1e5);  // shifted: float32 keeps the centimetres
  for (uint32_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(double(s.points[i].x) + s.origin.x(), 512000.25 + i, 1e-3);
    EXPECT_NEAR(double(s.points[i].y) + s.origin.y(), 5404000.75, 1e-3);
    EXPECT_FLOAT_EQ(s.points[i].intensity, float(7 * i));
  }
}

TEST(PointCloud2Hostile, LiesAndCutsAreErrors) {
  const std::vector<PcField> f = {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}};
  const auto fill = [](uint32_t i, Bytes& p) { putValue<float>(p, 0, float(i), false); };
  const Bytes good = pointCloud2(5, 1, f, 12, false, fill);
  EXPECT_EQ(decodePointCloud2(good.data(), good.size()).size(), 5u);
  for (size_t n = 0; n + 1 < good.size(); ++n)  // every cut
    EXPECT_NE(testing::errorOf([&] { decodePointCloud2(good.data(), n); }), "") << n;
  const auto err = [](const Bytes& b) { return testing::errorOf([&] { decodePointCloud2(b.data(), b.size()); }); };
  // point_step x width x height not matching the data (the data's length lies).
  const Bytes short_data = pointCloud2(5, 1, f, 12, false, fill, -12);
  EXPECT_NE(err(short_data), "");
  const std::vector<PcField> outside = {{"x", 0, 7}, {"y", 4, 7}, {"z", 10, 7}};
  EXPECT_NE(err(pointCloud2(5, 1, outside, 12, false, fill)).find("lies outside point_step 12"), std::string::npos);
  const std::vector<PcField> no_z = {{"x", 0, 7}, {"y", 4, 7}};
  EXPECT_NE(err(pointCloud2(5, 1, no_z, 12, false, fill)).find("no field 'z'"), std::string::npos);
  const std::vector<PcField> int_x = {{"x", 0, 5}, {"y", 4, 7}, {"z", 8, 7}};
  EXPECT_NE(err(pointCloud2(5, 1, int_x, 12, false, fill)).find("'x' is not float32 or float64"), std::string::npos);
  const std::vector<PcField> bad_type = {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 9}};
  EXPECT_NE(err(pointCloud2(5, 1, bad_type, 12, false, fill)).find("unknown datatype 9"), std::string::npos);
}

}  // namespace
}  // namespace terramap::io
