#include "terramap/io/ros_messages.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <set>
#include <cstring>
#include <limits>
#include <vector>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"

namespace terramap::io {

namespace {

/// Reads serialized fields in order, ROS 1 or CDR; every read checked against the end. `what`
/// names the message type in errors ("PointCloud2").
class Reader {
 public:
  Reader(const uint8_t* d, size_t n, MessageEncoding enc, const char* type) : d_(d), n_(n), type_(type) {
    if (enc == MessageEncoding::Cdr) {
      cdr_ = true;
      if (n < 4) fail("its CDR encapsulation header");
      // 0x00 0x00: CDR big-endian, 0x00 0x01: little-endian (PL_CDR 0x02 / 0x03 the same byte order).
      if (d[0] != 0 || d[1] > 3) throw Error(std::string(type_) + ": not a CDR message (encapsulation " +
                                             std::to_string(d[0]) + " " + std::to_string(d[1]) + ")");
      swap_ = (d[1] & 1) == 0;
      at_ = origin_ = 4;
    }
  }
  [[noreturn]] void fail(const char* what) const { throw Error(std::string(type_) + ": the message ends inside its " + what); }
  void align(size_t k) {
    if (!cdr_) return;
    const size_t pad = (k - (at_ - origin_) % k) % k;
    if (pad > n_ - at_) at_ = n_;  // a later read fails
    else at_ += pad;
  }
  const uint8_t* take(size_t k, const char* what) {
    if (k > n_ - at_) fail(what);
    const uint8_t* p = d_ + at_;
    at_ += k;
    return p;
  }
  uint32_t u32(const char* what) {
    align(4);
    uint8_t b[4];
    std::memcpy(b, take(4, what), 4);
    if (swap_) std::swap(b[0], b[3]), std::swap(b[1], b[2]);
    uint32_t v;
    std::memcpy(&v, b, 4);
    return v;
  }
  double f64(const char* what) {
    align(8);
    uint8_t b[8];
    std::memcpy(b, take(8, what), 8);
    if (swap_)
      for (int i = 0; i < 4; ++i) std::swap(b[i], b[7 - i]);
    double v;
    std::memcpy(&v, b, 8);
    return v;
  }
  uint8_t u8(const char* what) { return *take(1, what); }
  std::string str(const char* what) {
    const uint32_t k = u32(what);
    const uint8_t* p = take(k, what);
    size_t len = k;
    if (cdr_) {  // the count includes the terminating NUL
      if (k == 0 || p[k - 1] != 0) throw Error(std::string(type_) + ": a string of its " + what + " lacks its terminating NUL");
      --len;
    }
    return std::string(reinterpret_cast<const char*>(p), len);
  }
  /// A uint8[] (a count, then the bytes).
  const uint8_t* bytes(uint32_t& len, const char* what) {
    len = u32(what);
    return take(len, what);
  }
  /// std_msgs/Header: (ROS 1: uint32 seq), time stamp, string frame_id.
  uint64_t header(std::string& frame_id) {
    if (!cdr_) u32("header");  // seq
    const uint32_t sec = u32("header"), nsec = u32("header");
    if (cdr_ && int32_t(sec) < 0) throw Error(std::string(type_) + ": header.stamp is before 1970 (" + std::to_string(int32_t(sec)) + " s)");
    frame_id = str("header");
    return uint64_t(sec) * 1000000000ull + nsec;
  }
  size_t left() const { return n_ - at_; }

 private:
  const uint8_t* d_;
  size_t n_, at_ = 0, origin_ = 0;
  const char* type_;
  bool cdr_ = false, swap_ = false;
};

// sensor_msgs/PointField datatypes.
enum : uint8_t { kInt8 = 1, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

size_t typeSize(uint8_t t) {
  switch (t) {
    case kInt8: case kUint8: return 1;
    case kInt16: case kUint16: return 2;
    case kInt32: case kUint32: case kFloat32: return 4;
    case kFloat64: return 8;
    default: return 0;
  }
}

struct Field {
  std::string name;
  uint32_t offset = 0;
  uint8_t type = 0;
  uint32_t count = 0;
};

double valueAt(const uint8_t* p, uint8_t type, bool swap) {
  uint8_t b[8];
  const size_t k = typeSize(type);
  std::memcpy(b, p, k);
  if (swap)
    for (size_t i = 0; i < k / 2; ++i) std::swap(b[i], b[k - 1 - i]);
  switch (type) {
    case kInt8: { int8_t v; std::memcpy(&v, b, 1); return v; }
    case kUint8: return b[0];
    case kInt16: { int16_t v; std::memcpy(&v, b, 2); return v; }
    case kUint16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
    case kInt32: { int32_t v; std::memcpy(&v, b, 4); return v; }
    case kUint32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
    case kFloat32: { float v; std::memcpy(&v, b, 4); return v; }
    default: { double v; std::memcpy(&v, b, 8); return v; }
  }
}

}  // namespace

Scan decodePointCloud2(const uint8_t* data, size_t size, PointCloud2Info* out_info, MessageEncoding encoding,
                       std::vector<uint8_t>* point_data) {
  Reader r(data, size, encoding, "PointCloud2");
  PointCloud2Info info;
  info.stamp_ns = r.header(info.frame_id);
  info.height = r.u32("height");
  info.width = r.u32("width");
  const uint32_t nfields = r.u32("fields");
  if (uint64_t(nfields) * 13 > r.left())  // 13: the least a field takes
    throw Error("PointCloud2: " + std::to_string(nfields) + " fields do not fit in the message");
  std::vector<Field> fields(nfields);
  for (Field& f : fields) {
    f.name = r.str("fields");
    f.offset = r.u32("fields");
    f.type = r.u8("fields");
    f.count = r.u32("fields");
  }
  info.big_endian = r.u8("is_bigendian") != 0;
  info.point_step = r.u32("point_step");
  info.row_step = r.u32("row_step");
  uint32_t len = 0;
  const uint8_t* bytes = r.bytes(len, "data");
  info.dense = r.u8("is_dense") != 0;
  const uint64_t n = uint64_t(info.width) * info.height;
  if (uint64_t(info.point_step) * n != len || uint64_t(info.row_step) * info.height != len ||
      (info.height && uint64_t(info.point_step) * info.width != info.row_step))
    throw Error("PointCloud2: point_step " + std::to_string(info.point_step) + " x width " + std::to_string(info.width) +
                " x height " + std::to_string(info.height) + " (row_step " + std::to_string(info.row_step) +
                ") does not match its " + std::to_string(len) + " data bytes");
  const Field* xyz[3] = {nullptr, nullptr, nullptr};
  const Field* intensity = nullptr;
  for (const Field& f : fields) {
    const size_t k = typeSize(f.type);
    if (k == 0) throw Error("PointCloud2: field '" + cleanText(f.name) + "' has an unknown datatype " + std::to_string(f.type));
    if (f.count == 0 || uint64_t(f.offset) + k * f.count > info.point_step)
      throw Error("PointCloud2: field '" + cleanText(f.name) + "' lies outside point_step " + std::to_string(info.point_step));
    for (int c = 0; c < 3; ++c)
      if (f.name == std::string(1, char('x' + c)) && !xyz[c]) xyz[c] = &f;
    if (!intensity && (f.name == "intensity" || f.name == "i" || f.name == "reflectivity")) intensity = &f;
  }
  for (int c = 0; c < 3; ++c) {
    if (!xyz[c]) throw Error(std::string("PointCloud2: no field '") + char('x' + c) + "'");
    if (xyz[c]->type != kFloat32 && xyz[c]->type != kFloat64)
      throw Error(std::string("PointCloud2: field '") + char('x' + c) + "' is not float32 or float64");
  }
  if (intensity) info.intensity_field = intensity->name;
  for (const Field& f : fields) info.fields.push_back({f.name, f.offset, f.type, f.count});
  if (point_data) point_data->assign(bytes, bytes + len);
  const bool swap = info.big_endian;  // the machine is little-endian (static_assert in io.cpp's readers)
  const bool f64 = xyz[0]->type == kFloat64 || xyz[1]->type == kFloat64 || xyz[2]->type == kFloat64;
  const size_t cols = intensity ? 4 : 3;
  Scan scan;
  if (f64) {
    std::vector<double> v(size_t(n) * cols);
    for (uint64_t i = 0; i < n; ++i) {
      const uint8_t* p = bytes + i * info.point_step;
      for (int c = 0; c < 3; ++c) v[cols * i + size_t(c)] = valueAt(p + xyz[c]->offset, xyz[c]->type, swap);
      if (intensity) v[cols * i + 3] = valueAt(p + intensity->offset, intensity->type, swap);
    }
    scan = scanFromDoubles(v.data(), size_t(n), cols);
  } else {
    scan.points.resize(size_t(n));
    scan.has_intensity = intensity != nullptr;
    for (uint64_t i = 0; i < n; ++i) {
      const uint8_t* p = bytes + i * info.point_step;
      Point& q = scan.points[size_t(i)];
      q.x = float(valueAt(p + xyz[0]->offset, kFloat32, swap));
      q.y = float(valueAt(p + xyz[1]->offset, kFloat32, swap));
      q.z = float(valueAt(p + xyz[2]->offset, kFloat32, swap));
      q.intensity = intensity ? float(valueAt(p + intensity->offset, intensity->type, swap)) : 0.f;
    }
  }
  scan.rows = info.height > 1 ? info.height : 1;
  if (out_info) *out_info = info;
  return scan;
}

size_t imageEncodingPixelBytes(const std::string& e) {
  if (e == "mono8" || e == "8UC1") return 1;
  if (e == "rgb8" || e == "bgr8" || e == "8UC3") return 3;
  if (e == "rgba8" || e == "bgra8" || e == "8UC4") return 4;
  if (e == "mono16" || e == "16UC1") return 2;
  if (e == "32FC1") return 4;
  return 0;
}

ImageMessage decodeImageMessage(const uint8_t* data, size_t size, MessageEncoding encoding) {
  Reader r(data, size, encoding, "Image");
  ImageMessage m;
  m.stamp_ns = r.header(m.frame_id);
  m.height = r.u32("height");
  m.width = r.u32("width");
  m.encoding = r.str("encoding");
  m.big_endian = r.u8("is_bigendian") != 0;
  m.step = r.u32("step");
  uint32_t len = 0;
  const uint8_t* p = r.bytes(len, "data");
  if (uint64_t(m.step) * m.height != len)
    throw Error("Image: step " + std::to_string(m.step) + " x height " + std::to_string(m.height) + " does not match its " +
                std::to_string(len) + " data bytes");
  const size_t px = imageEncodingPixelBytes(m.encoding);
  if (px && uint64_t(m.width) * px > m.step)
    throw Error("Image: step " + std::to_string(m.step) + " is less than width " + std::to_string(m.width) + " x " +
                std::to_string(px) + " bytes of " + m.encoding);
  m.data.assign(p, p + len);
  return m;
}

CompressedImageMessage decodeCompressedImage(const uint8_t* data, size_t size, MessageEncoding encoding) {
  Reader r(data, size, encoding, "CompressedImage");
  CompressedImageMessage m;
  m.stamp_ns = r.header(m.frame_id);
  m.format = r.str("format");
  uint32_t len = 0;
  const uint8_t* p = r.bytes(len, "data");
  m.data.assign(p, p + len);
  return m;
}

CameraInfoMessage decodeCameraInfo(const uint8_t* data, size_t size, MessageEncoding encoding) {
  Reader r(data, size, encoding, "CameraInfo");
  CameraInfoMessage m;
  m.stamp_ns = r.header(m.frame_id);
  m.height = r.u32("height");
  m.width = r.u32("width");
  m.distortion_model = r.str("distortion_model");
  const uint32_t nd = r.u32("D");
  if (nd > 64) throw Error("CameraInfo: " + std::to_string(nd) + " distortion terms (at most 64)");
  m.D.resize(nd);
  for (double& v : m.D) v = r.f64("D");
  for (double& v : m.K) v = r.f64("K");
  for (double& v : m.R) v = r.f64("R");
  for (double& v : m.P) v = r.f64("P");
  return m;  // binning and roi follow: not used
}

uint64_t headerStampNs(const uint8_t* data, size_t size, MessageEncoding encoding) {
  Reader r(data, size, encoding, "message");
  std::string frame;
  return r.header(frame);
}

void writeLabeledPointCloud2(const std::string& path, const PointCloud2Info& info, const std::vector<uint8_t>& point_data,
                             const std::vector<uint32_t>& labels) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".pcd" && ext != ".ply") throw FileError(path, "a PointCloud2 is written as .pcd or .ply, not '" + ext + "'");
  const uint64_t n = uint64_t(info.width) * info.height;
  if (labels.size() != n)
    throw FileError(path, std::to_string(labels.size()) + " labels for a cloud of " + std::to_string(n) + " points");
  if (uint64_t(info.point_step) * n != point_data.size())
    throw FileError(path, "the point data is not point_step x width x height bytes");
  // The fields in offset order, names kept to [A-Za-z0-9_] and made unique.
  std::vector<PointCloud2Field> f = info.fields;
  std::stable_sort(f.begin(), f.end(), [](const PointCloud2Field& a, const PointCloud2Field& b) { return a.offset < b.offset; });
  std::set<std::string> used;
  for (PointCloud2Field& x : f) {
    if (typeSize(x.datatype) == 0 || x.count == 0 || uint64_t(x.offset) + typeSize(x.datatype) * x.count > info.point_step)
      throw FileError(path, "field '" + cleanText(x.name) + "' is not a PointField of the cloud");
    for (char& c : x.name)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') c = '_';
    if (x.name.empty()) x.name = "field";
    const std::string base = x.name;
    for (int k = 2; used.count(x.name); ++k) x.name = base + "_" + std::to_string(k);
    used.insert(x.name);
  }
  const std::string label = used.count("label") ? "ground_label" : "label";
  static const char* kPcdType = "IUIUIUFF";
  static const char* kPly[] = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double"};
  std::string header;
  size_t record = 4;  // the label
  for (const PointCloud2Field& x : f) record += typeSize(x.datatype) * x.count;
  if (ext == ".pcd") {
    std::string names, sizes, types, counts;
    for (const PointCloud2Field& x : f) {
      names += " " + x.name;
      sizes += " " + std::to_string(typeSize(x.datatype));
      types += std::string(" ") + kPcdType[x.datatype - 1];
      counts += " " + std::to_string(x.count);
    }
    header = "# .PCD v0.7 - Point Cloud Data file format\n# sensor_msgs/PointCloud2 frame_id " + cleanText(info.frame_id) +
             " stamp_ns " + std::to_string(info.stamp_ns) + "\nVERSION 0.7\nFIELDS" + names + " " + label + "\nSIZE" + sizes +
             " 4\nTYPE" + types + " U\nCOUNT" + counts + " 1\nWIDTH " + std::to_string(info.width) + "\nHEIGHT " +
             std::to_string(info.height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA binary\n";
  } else {
    header = "ply\nformat binary_little_endian 1.0\ncomment sensor_msgs/PointCloud2 frame_id " + cleanText(info.frame_id) +
             " stamp_ns " + std::to_string(info.stamp_ns) + " width " + std::to_string(info.width) + " height " +
             std::to_string(info.height) + "\nelement vertex " + std::to_string(n) + "\n";
    for (const PointCloud2Field& x : f)
      for (uint32_t c = 0; c < x.count; ++c)
        header += std::string("property ") + kPly[x.datatype - 1] + " " + (x.count == 1 ? x.name : x.name + "_" + std::to_string(c)) + "\n";
    header += "property uint " + label + "\nend_header\n";
  }
  std::string buf = header;  // the whole file: one scan (a few MB), written atomically
  buf.reserve(header.size() + size_t(n) * record);
  for (uint64_t i = 0; i < n; ++i) {
    const uint8_t* p = point_data.data() + i * info.point_step;
    for (const PointCloud2Field& x : f) {
      const size_t k = typeSize(x.datatype);
      for (uint32_t c = 0; c < x.count; ++c) {
        const uint8_t* v = p + x.offset + c * k;
        const size_t at = buf.size();
        buf.append(reinterpret_cast<const char*>(v), k);
        if (info.big_endian) std::reverse(buf.begin() + std::ptrdiff_t(at), buf.end());
      }
    }
    const uint32_t l = labels[size_t(i)];
    buf.append(reinterpret_cast<const char*>(&l), 4);
  }
  writeTextFile(path, buf);
}

void writeLasPointCloud2(const std::string& path, const Scan& scan, const PointCloud2Info& info,
                         const std::vector<uint8_t>& point_data, const std::vector<uint32_t>& labels) {
  static const uint8_t kLasType[] = {2, 1, 4, 3, 6, 5, 9, 10};  // PointField int8 .. float64 -> LAS data type
  struct Part {
    uint32_t offset;
    size_t size;
  };
  std::vector<LasExtraBytesField> fields;
  std::vector<Part> parts;
  for (const PointCloud2Field& f : info.fields) {
    if (f.name == "x" || f.name == "y" || f.name == "z" || f.name == info.intensity_field) continue;
    const size_t k = typeSize(f.datatype);
    if (k == 0) throw FileError(path, "field '" + cleanText(f.name) + "' is not a PointField of the cloud");
    for (uint32_t c = 0; c < f.count; ++c) {
      std::string name = f.count == 1 ? f.name : f.name + "_" + std::to_string(c);
      if (name.size() > 32) name.resize(32);
      fields.push_back({cleanText(name), kLasType[f.datatype - 1], "sensor_msgs/PointCloud2 field"});
      parts.push_back({f.offset + uint32_t(c * k), k});
    }
  }
  const uint64_t n = scan.size();
  if (uint64_t(info.point_step) * n != point_data.size())
    throw FileError(path, "the point data is not point_step x width x height bytes");
  std::vector<uint8_t> extra;
  size_t per = 0;
  for (const Part& q : parts) per += q.size;
  extra.reserve(size_t(n) * per);
  for (uint64_t i = 0; i < n; ++i) {
    const uint8_t* p = point_data.data() + i * info.point_step;
    for (const Part& q : parts) {
      const size_t at = extra.size();
      extra.insert(extra.end(), p + q.offset, p + q.offset + q.size);
      if (info.big_endian) std::reverse(extra.begin() + std::ptrdiff_t(at), extra.end());
    }
  }
  writeLasWithExtraBytes(path, scan, labels, fields, extra);
}

Scan readBagScan(Bag& bag, const std::string& topic, size_t rank, PointCloud2Info* info, const std::string& flag,
                 std::vector<uint8_t>* point_data) {
  requireTopic(bag, topic, {"sensor_msgs/PointCloud2"}, flag);
  const size_t n = bag.messageCount(topic);
  if (rank >= n)
    throw FileError(bag.path(), "topic " + cleanText(topic) + " has " + std::to_string(n) + " messages, no message " + std::to_string(rank));
  bag.select({topic});
  bag.skip(rank);
  BagMessage m;
  if (!bag.next(m)) throw FileError(bag.path(), "topic " + cleanText(topic) + " message " + std::to_string(rank) + ": not in the bag");
  try {
    return decodePointCloud2(m.data.data(), m.data.size(), info, m.encoding, point_data);
  } catch (const FileError&) {
    throw;
  } catch (const Error& e) {
    throw FileError(bag.path(), "topic " + cleanText(topic) + " message " + std::to_string(rank) + ": " + e.what());
  }
}

std::vector<uint64_t> topicHeaderStamps(Bag& bag, const std::string& topic) {
  bag.select({topic});
  std::vector<uint64_t> out;
  BagMessage m;
  while (bag.next(m)) {
    try {
      out.push_back(headerStampNs(m.data.data(), m.data.size(), m.encoding));
    } catch (const Error& e) {
      throw FileError(bag.path(), "topic " + cleanText(topic) + " message " + std::to_string(m.index) + ": " + e.what());
    }
  }
  return out;
}

}  // namespace terramap::io
