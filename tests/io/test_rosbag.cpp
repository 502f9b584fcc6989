// ROS 1 bags (format 2.0): a bag written here from the format's description (a writer apart from
// the reader: records, chunks in none / bz2 / lz4, index data after each chunk, the summary at
// index_pos), read back message for message; and every kind of lie the reader must refuse.
#include "terramap/io/rosbag.hpp"
#include "terramap/io/ros_messages.hpp"
#include "terramap/io/bag_frames.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/ros_tf.hpp"

#include <bzlib.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <lz4frame.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <fstream>
#include <map>
#include <string>
#include <tuple>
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

// ---- CDR (ROS 2) and the image messages ----------------------------------------------------

/// CDR as rmw writes it (XCDR1, little-endian unless `big`): the encapsulation header, then each
/// primitive aligned to its size from the end of that header, strings with their NUL counted.
class Cdr {
 public:
  explicit Cdr(bool big = false) : big_(big) { b_ = {0, uint8_t(big ? 0 : 1), 0, 0}; }
  void align(size_t k) { while ((b_.size() - 4) % k) b_.push_back(0); }
  void u8(uint8_t v) { b_.push_back(v); }
  void u32(uint32_t v) { align(4); put(&v, 4); }
  void f64(double v) { align(8); put(&v, 8); }
  void str(const std::string& s) { u32(uint32_t(s.size() + 1)); b_.insert(b_.end(), s.begin(), s.end()); b_.push_back(0); }
  void bytes(const Bytes& d) { u32(uint32_t(d.size())); b_.insert(b_.end(), d.begin(), d.end()); }
  void header(uint32_t sec, uint32_t nsec, const std::string& frame) { u32(sec); u32(nsec); str(frame); }
  const Bytes& data() const { return b_; }

 private:
  void put(const void* v, size_t k) {
    uint8_t t[8];
    std::memcpy(t, v, k);
    if (big_) std::reverse(t, t + k);
    b_.insert(b_.end(), t, t + k);
  }
  Bytes b_;
  bool big_;
};

TEST(RosMessages, CdrPointCloud2EqualsTheRos1OneInEitherByteOrder) {
  // The same organised cloud (x y z float32, intensity float32 at 16; point_step 20, 2 x 3 points)
  // as ROS 1 and as CDR of either byte order (with the fields' name strings forcing padding).
  const std::vector<PcField> f = {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}, {"intensity", 16, 7}};
  const auto point = [](uint32_t i, Bytes& p, bool big) {
    putValue<float>(p, 0, 1.5f * float(i), big);
    putValue<float>(p, 4, -2.0f, big);
    putValue<float>(p, 8, i == 4 ? NAN : 0.25f * float(i), big);
    putValue<float>(p, 16, float(10 * i), big);
  };
  const Bytes ros1 = pointCloud2(3, 2, f, 20, false, [&](uint32_t i, Bytes& p) { point(i, p, false); });
  for (const bool big : {false, true}) {
    Cdr c(big);
    c.header(1581624663, 250000000, "os1_lidar");
    c.u32(2);
    c.u32(3);
    c.u32(uint32_t(f.size()));
    for (const PcField& x : f) {
      c.str(x.name);
      c.u32(x.offset);
      c.u8(x.type);
      c.u32(1);
    }
    c.u8(big ? 1 : 0);  // the data's byte order follows the message's here
    c.u32(20);
    c.u32(60);
    Bytes d;
    for (uint32_t i = 0; i < 6; ++i) {
      Bytes p(20, 0xEE);
      point(i, p, big);
      d.insert(d.end(), p.begin(), p.end());
    }
    c.bytes(d);
    c.u8(0);
    PointCloud2Info a, b;
    const Scan s1 = decodePointCloud2(ros1.data(), ros1.size(), &a);
    const Scan s2 = decodePointCloud2(c.data().data(), c.data().size(), &b, MessageEncoding::Cdr);
    ASSERT_EQ(s2.size(), 6u) << big;
    EXPECT_EQ(s2.rows, 2u);
    EXPECT_EQ(b.stamp_ns, a.stamp_ns);
    EXPECT_EQ(b.stamp_ns, 1581624663250000000ull);
    EXPECT_EQ(b.frame_id, "os1_lidar");
    EXPECT_EQ(b.big_endian, big);
    for (size_t i = 0; i < 6; ++i) {
      EXPECT_EQ(isInvalid(s1.points[i]), isInvalid(s2.points[i])) << i;
      if (isInvalid(s1.points[i])) continue;
      EXPECT_EQ(s1.points[i].x, s2.points[i].x) << i;
      EXPECT_EQ(s1.points[i].z, s2.points[i].z) << i;
      EXPECT_EQ(s1.points[i].intensity, s2.points[i].intensity) << i;
    }
    EXPECT_TRUE(isInvalid(s2.points[4]));
    EXPECT_EQ(headerStampNs(c.data().data(), c.data().size(), MessageEncoding::Cdr), 1581624663250000000ull);
    // Every cut of the CDR message is an error, never a read past its end.
    for (size_t n = 0; n + 1 < c.data().size(); ++n)
      EXPECT_NE(testing::errorOf([&] { decodePointCloud2(c.data().data(), n, nullptr, MessageEncoding::Cdr); }), "") << n;
  }
  // A string without its NUL, and a header that is not CDR's.
  Cdr bad;
  bad.u32(3);
  bad.u32(0);
  bad.u32(3);
  bad.u8('a'), bad.u8('b'), bad.u8('c');
  EXPECT_NE(testing::errorOf([&] { headerStampNs(bad.data().data(), bad.data().size(), MessageEncoding::Cdr); })
                .find("lacks its terminating NUL"), std::string::npos);
  const Bytes notcdr = {7, 7, 0, 0, 1, 2, 3, 4};
  EXPECT_NE(testing::errorOf([&] { headerStampNs(notcdr.data(), notcdr.size(), MessageEncoding::Cdr); }).find("not a CDR message"),
            std::string::npos);
}

/// A sensor_msgs/Image, ROS 1 or CDR.
Bytes imageMessage(bool cdr, uint32_t w, uint32_t h, const std::string& enc, uint32_t step, const Bytes& data, uint64_t ns = 5000000000ull) {
  if (cdr) {
    Cdr c;
    c.header(uint32_t(ns / 1000000000ull), uint32_t(ns % 1000000000ull), "cam");
    c.u32(h);
    c.u32(w);
    c.str(enc);
    c.u8(0);
    c.u32(step);
    c.bytes(data);
    return c.data();
  }
  Bytes b;
  put32(b, 0);
  put32(b, uint32_t(ns / 1000000000ull));
  put32(b, uint32_t(ns % 1000000000ull));
  putStr(b, "cam");
  put32(b, h);
  put32(b, w);
  putStr(b, enc);
  b.push_back(0);
  put32(b, step);
  put32(b, uint32_t(data.size()));
  b.insert(b.end(), data.begin(), data.end());
  return b;
}

BagMessage asMessage(const Bytes& b, bool cdr) {
  BagMessage m;
  m.data = b;
  m.encoding = cdr ? MessageEncoding::Cdr : MessageEncoding::Ros1;
  return m;
}

TEST(RosMessages, ImagesAsColourAndDepthInBothEncodings) {
  for (const bool cdr : {false, true}) {
    // rgb8 2 x 2 with a padded step of 8: BGR out.
    Bytes rgb = {10, 20, 30, 40, 50, 60, 0, 0, 70, 80, 90, 100, 110, 120, 0, 0};
    cv::Mat c = colorImageFromMessage(asMessage(imageMessage(cdr, 2, 2, "rgb8", 8, rgb), cdr), "sensor_msgs/Image");
    ASSERT_EQ(c.type(), CV_8UC3);
    ASSERT_EQ(c.cols, 2);
    EXPECT_EQ(c.at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));
    EXPECT_EQ(c.at<cv::Vec3b>(1, 1), cv::Vec3b(120, 110, 100));
    // mono8 becomes grey BGR.
    c = colorImageFromMessage(asMessage(imageMessage(cdr, 2, 1, "mono8", 2, {7, 9}), cdr), "sensor_msgs/Image");
    EXPECT_EQ(c.at<cv::Vec3b>(0, 1), cv::Vec3b(9, 9, 9));
    // 16UC1 in mm, with a depth scale of 1000: metres; 32FC1 with NaN and a negative value: 0.
    Bytes d16;
    for (uint16_t v : {uint16_t(1500), uint16_t(0), uint16_t(65535)}) d16.push_back(uint8_t(v)), d16.push_back(uint8_t(v >> 8));
    cv::Mat z = depthImageFromMessage(asMessage(imageMessage(cdr, 3, 1, "16UC1", 6, d16), cdr), "sensor_msgs/Image", 1000);
    ASSERT_EQ(z.type(), CV_32FC1);
    EXPECT_FLOAT_EQ(z.at<float>(0, 0), 1.5f);
    EXPECT_FLOAT_EQ(z.at<float>(0, 1), 0.f);
    EXPECT_FLOAT_EQ(z.at<float>(0, 2), 65.535f);
    Bytes d32(12);
    const float fv[3] = {2.25f, NAN, -1.f};
    std::memcpy(d32.data(), fv, 12);
    z = depthImageFromMessage(asMessage(imageMessage(cdr, 3, 1, "32FC1", 12, d32), cdr), "sensor_msgs/Image", 1000);
    EXPECT_FLOAT_EQ(z.at<float>(0, 0), 2.25f);
    EXPECT_FLOAT_EQ(z.at<float>(0, 1), 0.f);
    EXPECT_FLOAT_EQ(z.at<float>(0, 2), 0.f);
    // What is not read, or lies, is an error naming it.
    const auto err = [&](const Bytes& b, bool depth) {
      return testing::errorOf([&] {
        if (depth) depthImageFromMessage(asMessage(b, cdr), "sensor_msgs/Image", 1000);
        else colorImageFromMessage(asMessage(b, cdr), "sensor_msgs/Image");
      });
    };
    EXPECT_NE(err(imageMessage(cdr, 3, 1, "16UC1", 6, d16), false).find("encoding '16UC1' is not a colour image"), std::string::npos);
    EXPECT_NE(err(imageMessage(cdr, 2, 2, "rgb8", 8, rgb), true).find("encoding 'rgb8' is not a depth image"), std::string::npos);
    EXPECT_NE(err(imageMessage(cdr, 2, 2, "rgb8", 8, Bytes(15)), false).find("step 8 x height 2 does not match its 15 data bytes"),
              std::string::npos);
    EXPECT_NE(err(imageMessage(cdr, 3, 2, "rgb8", 8, Bytes(16)), false).find("step 8 is less than width 3 x 3 bytes of rgb8"),
              std::string::npos);
    EXPECT_NE(err(imageMessage(cdr, 2, 2, "yuv422", 4, Bytes(8)), false).find("encoding 'yuv422'"), std::string::npos);
    ImageReadOptions small;
    small.max_pixels = 3;
    EXPECT_NE(testing::errorOf([&] { colorImageFromMessage(asMessage(imageMessage(cdr, 2, 2, "rgb8", 8, rgb), cdr), "sensor_msgs/Image", small); })
                  .find("more than the limit of 3 pixels"), std::string::npos);
  }
}

TEST(RosMessages, CompressedImageAndCameraInfo) {
  testing::TempDir dir("ros_compressed");
  cv::Mat img(3, 4, CV_8UC3, cv::Scalar(1, 2, 3));
  img.at<cv::Vec3b>(2, 3) = cv::Vec3b(200, 100, 50);
  writeImage(dir / "c.png", img);
  std::ifstream in(dir / "c.png", std::ios::binary);
  const Bytes png((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Bytes ros1;
  put32(ros1, 0), put32(ros1, 9), put32(ros1, 0);
  putStr(ros1, "cam");
  putStr(ros1, "png");
  put32(ros1, uint32_t(png.size()));
  ros1.insert(ros1.end(), png.begin(), png.end());
  const cv::Mat c = colorImageFromMessage(asMessage(ros1, false), "sensor_msgs/CompressedImage");
  ASSERT_EQ(c.size(), img.size());
  EXPECT_EQ(c.at<cv::Vec3b>(2, 3), cv::Vec3b(200, 100, 50));
  // Damaged bytes: the decoder's problem, no file name (the bag is named by the caller).
  Bytes lie = ros1;
  lie[lie.size() - 30] ^= 0xFF;
  EXPECT_NE(testing::errorOf([&] { colorImageFromMessage(asMessage(lie, false), "sensor_msgs/CompressedImage"); }), "");
  // CameraInfo in CDR: D of 5, then K R P aligned to 8.
  Cdr ci;
  ci.header(10, 0, "cam");
  ci.u32(480);
  ci.u32(640);
  ci.str("plumb_bob");
  ci.u32(5);
  for (int i = 0; i < 5; ++i) ci.f64(0.01 * i);
  const double K[9] = {525, 0, 319.5, 0, 526, 239.5, 0, 0, 1};
  for (double v : K) ci.f64(v);
  for (int i = 0; i < 9; ++i) ci.f64(i % 4 == 0 ? 1 : 0);
  for (int i = 0; i < 12; ++i) ci.f64(0);
  ci.u32(0), ci.u32(0);
  const CameraInfoMessage m = decodeCameraInfo(ci.data().data(), ci.data().size(), MessageEncoding::Cdr);
  EXPECT_EQ(m.width, 640u);
  EXPECT_EQ(m.distortion_model, "plumb_bob");
  ASSERT_EQ(m.D.size(), 5u);
  EXPECT_DOUBLE_EQ(m.D[4], 0.04);
  const PinholeIntrinsics k = intrinsicsFromCameraInfo(m);
  EXPECT_EQ(k.fx, 525);
  EXPECT_EQ(k.fy, 526);
  EXPECT_EQ(k.cx, 319.5);
  EXPECT_EQ(k.width, 640);
  CameraInfoMessage zero = m;
  zero.K[0] = 0;
  EXPECT_NE(testing::errorOf([&] { intrinsicsFromCameraInfo(zero); }).find("CameraInfo: "), std::string::npos);
  for (size_t n = 0; n + 8 < ci.data().size(); n += 3)  // cut inside K, R or P
    EXPECT_NE(testing::errorOf([&] { decodeCameraInfo(ci.data().data(), n, MessageEncoding::Cdr); }), "") << n;
}

// ---- bags as frame sources: pairing by header stamp ------------------------------------------

/// A PointCloud2 of one point stamped `ns`.
Bytes scanAt(uint64_t ns) {
  Bytes b = pointCloud2(1, 1, {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}}, 12, false,
                        [&](uint32_t, Bytes& p) { putValue<float>(p, 0, float(ns % 1000000000ull) * 1e-6f, false); });
  std::memcpy(b.data() + 4, rosTime(ns).data(), 8);
  return b;
}

std::string str(const Bytes& b) { return std::string(b.begin(), b.end()); }

TEST(BagFrameSource, EachImageTakesTheNearestScanNoLaterImageIsNearerTo) {
  testing::TempDir dir("bag_frames_pairing");
  const uint64_t t0 = 1700000000000000000ull, ms = 1000000ull;
  const Bytes px = {1, 2, 3, 4, 5, 6};
  BagSpec s;
  s.conns = {{0, "/cam", "sensor_msgs/Image"}, {1, "/scan", "sensor_msgs/PointCloud2"}, {2, "/info", "sensor_msgs/CameraInfo"}};
  // Images at 0, 40, 100, 200, 300 ms; scans at 30 (nearer to 40 than to 0), 101, 250 (40 ms from
  // 200, 50 from 300: 200's), 420 (no image within 50 ms). Record times are late and out of order
  // against the header stamps, as a recorder's are.
  std::vector<Msg> m;
  for (uint64_t t : {0, 40, 100, 200, 300}) m.push_back({0, t0 + (t + 15) * ms, str(imageMessage(false, 2, 1, "rgb8", 6, px, t0 + t * ms))});
  for (uint64_t t : {30, 101, 250, 420}) m.push_back({1, t0 + (t + 5) * ms, str(scanAt(t0 + t * ms))});
  std::sort(m.begin(), m.end(), [](const Msg& a, const Msg& b) { return a.ns < b.ns; });
  s.chunks = {{"lz4", m}};
  writeFile(dir / "p.bag", writeBag(s));
  BagSourceOptions o;
  o.image_topic = "/cam";
  o.scan_topic = "/scan";
  BagFrameSource src(dir / "p.bag", o);
  EXPECT_EQ(src.size(), 5u);
  ASSERT_TRUE(src.imageSize());
  EXPECT_EQ(src.imageSize()->width, 2);
  std::vector<std::string> got;
  Frame f;
  while (src.next(f)) {
    char b[64];
    std::snprintf(b, sizeof b, "%s@%.0f:%s", f.name.c_str(), (f.stamp - 1.7e9) * 1000,
                  f.scan ? std::to_string(int(std::lround(double(f.scan->points[0].x)))).c_str() : "-");
    got.push_back(b);
    EXPECT_EQ(f.image.at<cv::Vec3b>(0, 1), cv::Vec3b(6, 5, 4));
  }
  // The scan's x is its stamp's ms part.
  EXPECT_EQ(got, (std::vector<std::string>{"000000@0:-", "000001@40:30", "000002@100:101", "000003@200:250", "000004@300:-"}));
  EXPECT_EQ(src.unpaired(), 2u);
  EXPECT_EQ(src.unusedPartners(), 1u);
  // With require_partner the unpaired images are skipped; --max-dt 0.005 pairs only 100 with 101.
  o.require_partner = true;
  o.sync.max_dt = 0.005;
  BagFrameSource tight(dir / "p.bag", o);
  got.clear();
  while (tight.next(f)) got.push_back(f.name);
  EXPECT_EQ(got, (std::vector<std::string>{"000002"}));
  // Topics absent or of the wrong type, a camera info of another size: one line naming the bag.
  const auto err = [&](BagSourceOptions x) { return testing::errorOf([&] { BagFrameSource b(dir / "p.bag", x); }); };
  BagSourceOptions w = o;
  w.scan_topic = "/lidar";
  EXPECT_EQ(err(w), dir / "p.bag" + ": no topic '/lidar' (the scan topic) in the bag; its topics: /cam /info /scan");
  w.scan_topic = "/cam";
  EXPECT_NE(err(w).find("topic /cam given as the image topic and as its partner"), std::string::npos) << err(w);
  w.scan_topic = "";
  w.image_topic = "/scan";
  EXPECT_EQ(err(w), dir / "p.bag" + ": topic /scan (the image topic) is sensor_msgs/PointCloud2, not sensor_msgs/Image or sensor_msgs/CompressedImage");
  w = o;
  w.camera_info_topic = "/info";
  EXPECT_EQ(err(w), dir / "p.bag" + ": topic /info (the camera info topic) has no message");
  w = o;
  w.sync.max_dt = 0;
  EXPECT_NE(err(w).find("max_dt must be in (0, 10] s"), std::string::npos) << err(w);
}

TEST(BagFrameSource, AMessageThatLiesIsNamedByTopicAndRank) {
  testing::TempDir dir("bag_frames_lies");
  const uint64_t t0 = 1700000000000000000ull, ms = 1000000ull;
  BagSpec s;
  s.conns = {{0, "/cam", "sensor_msgs/Image"}, {1, "/depth", "sensor_msgs/Image"}};
  std::vector<Msg> m;
  for (uint64_t k = 0; k < 3; ++k) {
    m.push_back({0, t0 + k * 33 * ms, str(imageMessage(false, 2, 1, "bgr8", 6, Bytes(6, 9), t0 + k * 33 * ms))});
    Bytes d(4, 0);
    // The third depth image's data is 3 bytes for a step of 4.
    m.push_back({1, t0 + k * 33 * ms + 1, str(imageMessage(false, 2, 1, "16UC1", 4, k == 2 ? Bytes(3) : d, t0 + k * 33 * ms))});
  }
  s.chunks = {{"none", m}};
  writeFile(dir / "d.bag", writeBag(s));
  BagSourceOptions o;
  o.image_topic = "/cam";
  o.depth_topic = "/depth";
  BagFrameSource src(dir / "d.bag", o);
  Frame f;
  ASSERT_TRUE(src.next(f));
  ASSERT_EQ(f.depth.type(), CV_32FC1);
  EXPECT_EQ(f.depth_path, dir / "d.bag");
  ASSERT_TRUE(src.next(f));
  EXPECT_EQ(testing::errorOf([&] { src.next(f); }),
            dir / "d.bag" + ": topic /depth message 2: Image: step 4 x height 1 does not match its 3 data bytes");
}

TEST(PointCloud2, WrittenAsPcdAndPlyWithEveryFieldKept) {
  // An Ouster-like organised cloud (2 x 3): x y z float32, 4 bytes of padding, intensity float32,
  // ring uint16, a field named "label" (uint8) and a float64 pair (count 2); point_step 40; either
  // byte order. PCL reads back what terramap wrote: the message's fields, their values, our label.
  testing::TempDir dir("pc2_write");
  const std::vector<PcField> f = {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}, {"intensity", 16, 7}, {"ring", 20, 4}, {"label", 22, 2},
                                  {"t", 24, 8}};
  for (const bool big : {false, true}) {
    Bytes msg = pointCloud2(3, 2, f, 40, big, [&](uint32_t i, Bytes& p) {
      putValue<float>(p, 0, 1.0f + float(i), big);
      putValue<float>(p, 4, 2.0f, big);
      putValue<float>(p, 8, -0.5f * float(i), big);
      putValue<float>(p, 16, 100.f + float(i), big);
      putValue<uint16_t>(p, 20, uint16_t(i % 2 ? 7 : 300), big);
      p[22] = uint8_t(40 + i);
      putValue<double>(p, 24, 1e9 + 0.25 * i, big);
      putValue<double>(p, 32, -3.5 * i, big);
    });
    // The t field holds 2 float64: count 2 (the builder writes count 1).
    const size_t count_at = [&] {  // the count after the "t" field's name, offset and datatype
      const std::string needle = std::string("\x01\x00\x00\x00t", 5);
      const auto it = std::search(msg.begin(), msg.end(), needle.begin(), needle.end());
      return size_t(it - msg.begin()) + 5 + 4 + 1;
    }();
    msg[count_at] = 2;
    PointCloud2Info info;
    std::vector<uint8_t> points;
    const Scan s = decodePointCloud2(msg.data(), msg.size(), &info, MessageEncoding::Ros1, &points);
    ASSERT_EQ(s.size(), 6u);
    ASSERT_EQ(info.fields.size(), 7u);
    EXPECT_EQ(info.fields[6].count, 2u);
    std::vector<uint32_t> labels = {1, 0, 2, 1, 1, 0};
    const std::string pcd = dir / (big ? "b.pcd" : "l.pcd"), ply = dir / (big ? "b.ply" : "l.ply");
    writeLabeledPointCloud2(pcd, info, points, labels);
    writeLabeledPointCloud2(ply, info, points, labels);
    pcl::PCLPointCloud2 c;
    ASSERT_EQ(pcl::io::loadPCDFile(pcd, c), 0) << pcd;
    EXPECT_EQ(c.width, 3u);
    EXPECT_EQ(c.height, 2u);
    std::string names;
    for (const auto& x : c.fields) names += x.name + ":" + std::to_string(x.count) + " ";
    EXPECT_EQ(names, "x:1 y:1 z:1 intensity:1 ring:1 label:1 t:2 ground_label:1 ");
    const auto at = [&](size_t point, const std::string& name) {
      for (const auto& x : c.fields)
        if (x.name == name) return c.data.data() + point * c.point_step + x.offset;
      ADD_FAILURE() << "no field " << name;
      return c.data.data();
    };
    float fx;
    uint16_t ring;
    double t1;
    uint32_t gl;
    std::memcpy(&fx, at(4, "x"), 4);
    std::memcpy(&ring, at(4, "ring"), 2);
    std::memcpy(&t1, at(5, "t") + 8, 8);
    std::memcpy(&gl, at(2, "ground_label"), 4);
    EXPECT_EQ(fx, 5.0f) << big;
    EXPECT_EQ(ring, 300) << big;
    EXPECT_EQ(*at(3, "label"), 43) << big;
    EXPECT_EQ(t1, -17.5) << big;
    EXPECT_EQ(gl, 2u) << big;
    pcl::PCLPointCloud2 y;
    pcl::PLYReader reader;
    ASSERT_EQ(reader.read(ply, y), 0) << ply;
    names.clear();
    for (const auto& x : y.fields) names += x.name + " ";
    EXPECT_EQ(names, "x y z intensity ring label t_0 t_1 ground_label ");
    EXPECT_EQ(y.width * y.height, 6u);
    // LAS: x y z, intensity and the classification in the record, the other fields as extra bytes
    // (an extra bytes VLR of 4 descriptors: ring ushort, label uchar, t_0 t_1 double).
    const std::string las = dir / (big ? "b.las" : "l.las");
    writeLasPointCloud2(las, s, info, points, labels);
    const Scan back = readScan(las);
    ASSERT_EQ(back.size(), 6u);
    EXPECT_NEAR(double(back.points[4].x) + back.origin.x(), 5.0, 1e-3);
    EXPECT_NEAR(double(back.points[4].z) + back.origin.z(), -2.0, 1e-3);
    EXPECT_EQ(back.points[4].intensity, 104.f);
    std::ifstream in(las, std::ios::binary);
    const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    uint32_t data_at, vlrs;
    uint16_t header, reclen;
    std::memcpy(&header, b.data() + 94, 2);
    std::memcpy(&data_at, b.data() + 96, 4);
    std::memcpy(&vlrs, b.data() + 100, 4);
    std::memcpy(&reclen, b.data() + 105, 2);
    EXPECT_EQ(vlrs, 1u);
    EXPECT_EQ(reclen, 28 + 2 + 1 + 16);
    EXPECT_EQ(b.substr(header + 2, 9), "LASF_Spec");
    uint16_t rid, rlen;
    std::memcpy(&rid, b.data() + header + 18, 2);
    std::memcpy(&rlen, b.data() + header + 20, 2);
    EXPECT_EQ(rid, 4);
    ASSERT_EQ(rlen, 4 * 192);
    std::string ext;
    for (int k = 0; k < 4; ++k) {
      const char* d = b.data() + header + 54 + 192 * k;
      ext += std::string(d + 4, strnlen(d + 4, 32)) + ":" + std::to_string(int(uint8_t(d[2]))) + " ";
    }
    EXPECT_EQ(ext, "ring:3 label:1 t_0:10 t_1:10 ");
    EXPECT_EQ(data_at, uint32_t(header) + 54 + 4 * 192);
    const char* p4 = b.data() + data_at + 4 * reclen;
    uint16_t r4;
    double t41;
    std::memcpy(&r4, p4 + 28, 2);
    std::memcpy(&t41, p4 + 28 + 2 + 1 + 8, 8);
    EXPECT_EQ(r4, 300) << big;
    EXPECT_EQ(uint8_t(p4[30]), 44) << big;
    EXPECT_EQ(t41, -14.0) << big;
    EXPECT_EQ(uint8_t(p4[15]), 2);  // classification of label 1 (ground): ASPRS 2
  }
  // Labels of another count, another extension: one line naming the file, nothing written.
  PointCloud2Info info;
  std::vector<uint8_t> points;
  const Bytes msg = pointCloud2(2, 1, {{"x", 0, 7}, {"y", 4, 7}, {"z", 8, 7}}, 12, false, [](uint32_t, Bytes&) {});
  decodePointCloud2(msg.data(), msg.size(), &info, MessageEncoding::Ros1, &points);
  EXPECT_EQ(testing::errorOf([&] { writeLabeledPointCloud2(dir / "x.pcd", info, points, {1}); }),
            dir / "x.pcd" + ": 1 labels for a cloud of 2 points");
  EXPECT_NE(testing::errorOf([&] { writeLabeledPointCloud2(dir / "x.las", info, points, {1, 1}); }).find("written as .pcd or .ply"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.pcd"));
}

// ---- transforms (/tf_static) and the camera a bag records ------------------------------------

/// A TFMessage of (parent, child, translation, quaternion x y z w), ROS 1 or CDR.
Bytes tfMessage(bool cdr, const std::vector<std::tuple<std::string, std::string, Eigen::Vector3d, Eigen::Vector4d>>& tfs) {
  if (cdr) {
    Cdr c;
    c.u32(uint32_t(tfs.size()));
    for (const auto& [p, ch, t, q] : tfs) {
      c.header(5, 0, p);
      c.str(ch);
      for (int i = 0; i < 3; ++i) c.f64(t[i]);
      for (int i = 0; i < 4; ++i) c.f64(q[i]);
    }
    return c.data();
  }
  Bytes b;
  put32(b, uint32_t(tfs.size()));
  for (const auto& [p, ch, t, q] : tfs) {
    put32(b, 0), put32(b, 5), put32(b, 0);
    putStr(b, p);
    putStr(b, ch);
    for (int i = 0; i < 7; ++i) {
      const double v = i < 3 ? t[i] : q[i - 3];
      uint64_t u;
      std::memcpy(&u, &v, 8);
      put64(b, u);
    }
  }
  return b;
}

TEST(RosTransforms, DecodedInBothEncodingsAndComposedAlongTheTree) {
  // base -> lidar: 1.7 m up, 90 degrees about z; base -> cam: 0.5 m forward; odom -> base.
  const double h = std::sqrt(0.5);
  const std::vector<std::tuple<std::string, std::string, Eigen::Vector3d, Eigen::Vector4d>> tfs = {
      {"base_link", "lidar", {0, 0, 1.7}, {0, 0, h, h}}, {"/base_link", "cam", {0.5, 0, 0}, {0, 0, 0, 1}},
      {"odom", "base_link", {10, 0, 0}, {0, 0, 0, 1}}};
  for (const bool cdr : {false, true}) {
    const Bytes b = tfMessage(cdr, tfs);
    const std::vector<RosTransform> t = decodeTfMessage(b.data(), b.size(), cdr ? MessageEncoding::Cdr : MessageEncoding::Ros1);
    ASSERT_EQ(t.size(), 3u);
    EXPECT_EQ(t[1].parent, "base_link");  // the leading '/' of tf (ROS 1) dropped
    EXPECT_EQ(t[0].stamp_ns, 5000000000ull);
    // A point 1 m ahead of the LIDAR (its x) is 1 m to the base's left (y), 1.7 m up; seen from
    // the camera 0.5 m behind that.
    const std::optional<Eigen::Isometry3d> cam_lidar = lookupTransform(t, "cam", "lidar");
    ASSERT_TRUE(cam_lidar);
    const Eigen::Vector3d p = *cam_lidar * Eigen::Vector3d(1, 0, 0);
    EXPECT_NEAR(p.x(), -0.5, 1e-12);
    EXPECT_NEAR(p.y(), 1.0, 1e-12);
    EXPECT_NEAR(p.z(), 1.7, 1e-12);
    EXPECT_TRUE((*lookupTransform(t, "lidar", "cam") * *cam_lidar).isApprox(Eigen::Isometry3d::Identity()));
    EXPECT_NEAR((*lookupTransform(t, "odom", "lidar")).translation().x(), 10, 1e-12);
    EXPECT_FALSE(lookupTransform(t, "cam", "map"));
    for (size_t n = 0; n + 1 < b.size(); n += 7)
      EXPECT_NE(testing::errorOf([&] { decodeTfMessage(b.data(), n, cdr ? MessageEncoding::Cdr : MessageEncoding::Ros1); }), "") << n;
  }
  const Bytes bad = tfMessage(false, {{"a", "b", {0, 0, 0}, {0, 0, 0, 2}}});
  EXPECT_NE(testing::errorOf([&] { decodeTfMessage(bad.data(), bad.size()); }).find("not a unit quaternion"), std::string::npos);
}

TEST(RosTransforms, CameraFromCameraInfoProjectsAsTheKittiMatrix) {
  // A rectified camera (no distortion): P R T, as KITTI's P2 R0_rect Tr_velo_to_cam.
  CameraInfoMessage info;
  info.width = 1242, info.height = 375;
  info.D = {0, 0, 0, 0, 0};
  info.K = {721.5, 0, 609.6, 0, 721.5, 172.9, 0, 0, 1};
  info.R = {0.9999, 0.0098, -0.0074, -0.0099, 0.9999, -0.0043, 0.0074, 0.0044, 1.0};
  info.P = {721.5, 0, 609.6, 44.9, 0, 721.5, 172.9, 0.2, 0, 0, 1, 0.003};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;  // LIDAR x forward -> camera z forward
  T.translation() << -0.004, -0.076, -0.27;
  const CameraModel c = cameraFromCameraInfo(info, T);
  ASSERT_TRUE(c.P);
  Eigen::Matrix<double, 3, 4> P;
  Eigen::Matrix4d R = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 12; ++i) P(i / 4, i % 4) = info.P[size_t(i)];
  for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = info.R[size_t(i)];
  const Eigen::Vector4d x(12, 1.5, -1.2, 1);
  const Eigen::Vector3d want = P * R * T.matrix() * x;
  Eigen::Vector2d px;
  double depth = 0;
  ASSERT_TRUE(c.project(x.head<3>(), px, depth));
  EXPECT_NEAR(px.x(), want.x() / want.z(), 1e-9);
  EXPECT_NEAR(px.y(), want.y() / want.z(), 1e-9);
  // A raw (distorted) camera: K, D and the pose, no P.
  info.D = {-0.3, 0.1, 0.001, -0.002, 0};
  const CameraModel d = cameraFromCameraInfo(info, T);
  EXPECT_FALSE(d.P);
  EXPECT_EQ(d.k1, -0.3);
  EXPECT_EQ(d.p2, -0.002);
  EXPECT_EQ(d.fx, 721.5);
  EXPECT_TRUE(d.R_cam_lidar.isApprox(T.linear()));
  info.K[0] = 0;
  EXPECT_NE(testing::errorOf([&] { cameraFromCameraInfo(info, T); }).find("CameraInfo with the LIDAR pose: "), std::string::npos);
}

}  // namespace
}  // namespace terramap::io
