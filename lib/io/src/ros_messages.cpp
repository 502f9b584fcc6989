#include "terramap/io/ros_messages.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"

namespace terramap::io {

namespace {

/// Reads ROS 1 serialized fields in order; every read checked against the end.
class Reader {
 public:
  Reader(const uint8_t* d, size_t n) : d_(d), n_(n) {}
  const uint8_t* take(size_t k, const char* what) {
    if (k > n_ - at_) throw Error(std::string("PointCloud2: the message ends inside its ") + what);
    const uint8_t* p = d_ + at_;
    at_ += k;
    return p;
  }
  uint32_t u32(const char* what) {
    uint32_t v;
    std::memcpy(&v, take(4, what), 4);
    return v;
  }
  uint8_t u8(const char* what) { return *take(1, what); }
  std::string str(const char* what) {
    const uint32_t k = u32(what);
    const uint8_t* p = take(k, what);
    return std::string(reinterpret_cast<const char*>(p), k);
  }
  size_t left() const { return n_ - at_; }

 private:
  const uint8_t* d_;
  size_t n_, at_ = 0;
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

Scan decodePointCloud2(const uint8_t* data, size_t size, PointCloud2Info* out_info) {
  Reader r(data, size);
  PointCloud2Info info;
  r.u32("header");  // seq
  const uint32_t sec = r.u32("header"), nsec = r.u32("header");
  info.stamp_ns = uint64_t(sec) * 1000000000ull + nsec;
  info.frame_id = r.str("header");
  info.height = r.u32("height");
  info.width = r.u32("width");
  const uint32_t nfields = r.u32("fields");
  if (uint64_t(nfields) * 13 > r.left()) throw Error("PointCloud2: " + std::to_string(nfields) + " fields do not fit in the message");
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
  const uint32_t len = r.u32("data");
  const uint8_t* bytes = r.take(len, "data");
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

}  // namespace terramap::io
