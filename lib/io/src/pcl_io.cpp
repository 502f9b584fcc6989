// PCD / PLY reading through PCL. The only translation unit of terramap that includes PCL headers.
#include "pcl_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "terramap/core/error.hpp"

namespace terramap::io::detail {
namespace {

/// PCL prints its own warnings and errors to the console; we report through FileError instead.
void silencePcl() {
  static const bool done = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)done;
}

/// Reads `n` bytes at `offset` of the file; false when the file is shorter.
bool readBytesAt(const std::string& path, uint64_t offset, void* out, size_t n) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  bool ok = std::fseek(f, static_cast<long>(offset), SEEK_SET) == 0 &&
            std::fread(out, 1, n, f) == n;
  std::fclose(f);
  return ok;
}

const char* dataTypeName(int data_type) {
  switch (data_type) {
    case 0: return "ascii";
    case 1: return "binary";
    case 2: return "binary_compressed";
  }
  return "unknown";
}

size_t typeSize(uint8_t t) {
  using F = pcl::PCLPointField;
  switch (t) {
    case F::BOOL:
    case F::INT8:
    case F::UINT8: return 1;
    case F::INT16:
    case F::UINT16: return 2;
    case F::INT32:
    case F::UINT32:
    case F::FLOAT32: return 4;
    case F::INT64:
    case F::UINT64:
    case F::FLOAT64: return 8;
  }
  return 0;
}

/// Reads bytes [offset, EOF) of the file.
std::string readTail(const std::string& path, uint64_t offset) {
  std::string out;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
  if (std::fseek(f, static_cast<long>(offset), SEEK_SET) == 0) {
    char buf[1 << 16];
    size_t k;
    while ((k = std::fread(buf, 1, sizeof(buf), f)) > 0) out.append(buf, k);
  }
  std::fclose(f);
  return out;
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// The DATA keyword of a PCD header (the text before data_idx), lowercased.
std::string pcdDataKeyword(const std::string& header) {
  std::string kw;
  size_t pos = 0;
  while (pos < header.size()) {
    size_t nl = header.find('\n', pos);
    if (nl == std::string::npos) nl = header.size();
    if (header.compare(pos, 4, "DATA") == 0) {
      size_t a = pos + 4;
      while (a < nl && isSpace(header[a])) ++a;
      size_t b = a;
      while (b < nl && !isSpace(header[b])) ++b;
      kw = header.substr(a, b - a);
    }
    pos = nl + 1;
  }
  for (char& c : kw) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return kw;
}

/// PCL's ascii PCD reader turns unparsable values into 0 and short lines into zeros with only a
/// console warning: check every line of the body ourselves.
void validateAsciiPcdBody(const std::string& path, const std::string& body, size_t per_point,
                          uint64_t n_points) {
  uint64_t line_no = 0, points = 0;
  size_t pos = 0;
  std::string token;
  while (pos < body.size()) {
    size_t nl = body.find('\n', pos);
    if (nl == std::string::npos) nl = body.size();
    ++line_no;
    size_t tokens = 0, i = pos;
    while (i < nl) {
      while (i < nl && isSpace(body[i])) ++i;
      if (i >= nl) break;
      size_t j = i;
      while (j < nl && !isSpace(body[j])) ++j;
      token.assign(body, i, j - i);
      char* end = nullptr;
      (void)std::strtod(token.c_str(), &end);
      if (end != token.c_str() + token.size())
        throw FileError(path, "ascii PCD data line " + std::to_string(line_no) + ": '" + token +
                                  "' is not a number");
      ++tokens;
      i = j;
    }
    if (nl > pos) {  // PCL skips only truly empty lines; "  " or "\r" alone would be a point
      if (tokens != per_point)
        throw FileError(path, "ascii PCD data line " + std::to_string(line_no) + " has " +
                                  std::to_string(tokens) + " values, the header needs " +
                                  std::to_string(per_point));
      ++points;
    }
    pos = nl + 1;
  }
  if (points != n_points)
    throw FileError(path, (points < n_points ? "truncated: " : "") + std::string("ascii PCD has ") +
                              std::to_string(points) + " data lines, header says " +
                              std::to_string(n_points) + " points");
}

void loadPcd(const std::string& path, uint64_t file_size, pcl::PCLPointCloud2& cloud) {
  pcl::PCDReader reader;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0, data_type = 0;
  unsigned int data_idx = 0;
  if (reader.readHeader(path, cloud, origin, orientation, version, data_type, data_idx) < 0)
    throw FileError(path, "not a valid PCD file (bad or incomplete header)");
  // PCL accepts headers without FIELDS or DATA (and then crashes or reads the header as data).
  if (cloud.fields.empty() || cloud.point_step == 0)
    throw FileError(path, "not a valid PCD file (no FIELDS in the header)");
  if (data_idx == 0 || data_idx > file_size)
    throw FileError(path, "not a valid PCD file (no DATA line in the header)");
  std::string header(data_idx, '\0');
  {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    const bool ok = f && std::fread(&header[0], 1, data_idx, f) == data_idx;
    if (f) std::fclose(f);
    if (!ok) throw FileError(path, "cannot read the PCD header");
  }
  const std::string kw = pcdDataKeyword(header);
  const int expect_type = kw == "ascii" ? 0 : kw == "binary" ? 1 : kw == "binary_compressed" ? 2 : -1;
  if (expect_type < 0 || expect_type != data_type)
    throw FileError(path, "unknown PCD DATA type '" + kw +
                              "' (expected ascii, binary or binary_compressed)");
  for (const auto& f : cloud.fields)
    if (typeSize(f.datatype) == 0)
      throw FileError(path, "field '" + f.name + "' has an unknown SIZE/TYPE combination");

  const uint64_t n_points = uint64_t(cloud.width) * cloud.height;
  const uint64_t body = n_points * cloud.point_step;
  if (n_points == 0) {  // nothing to read (PCL's body readers are not needed)
    cloud.data.clear();
    return;
  }
  // PCL's own size checks vary by version; check the body against the file size ourselves.
  if (data_type == 1) {
    if (file_size < uint64_t(data_idx) + body)
      throw FileError(path, "truncated: binary PCD data needs " + std::to_string(body) +
                                " bytes for " + std::to_string(n_points) + " points, file has " +
                                std::to_string(file_size - data_idx));
  } else if (data_type == 2) {
    uint32_t sizes[2] = {0, 0};  // compressed, uncompressed
    if (!readBytesAt(path, data_idx, sizes, sizeof(sizes)))
      throw FileError(path, "truncated: binary_compressed PCD has no data block");
    if (file_size < uint64_t(data_idx) + 8 + sizes[0])
      throw FileError(path, "truncated: binary_compressed PCD data needs " +
                                std::to_string(sizes[0]) + " compressed bytes, file has " +
                                std::to_string(file_size - data_idx - 8));
    if (sizes[1] != body)
      throw FileError(path, "corrupt: binary_compressed PCD unpacks to " +
                                std::to_string(sizes[1]) + " bytes, header needs " +
                                std::to_string(body));
  } else {
    size_t per_point = 0;
    for (const auto& f : cloud.fields) per_point += f.count;
    validateAsciiPcdBody(path, readTail(path, data_idx), per_point, n_points);
  }
  if (reader.read(path, cloud, origin, orientation, version) < 0)
    throw FileError(path, std::string("cannot read the ") + dataTypeName(data_type) +
                              " PCD data (corrupt or truncated)");
}

void loadPly(const std::string& path, pcl::PCLPointCloud2& cloud) {
  pcl::PLYReader reader;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  if (reader.read(path, cloud, origin, orientation, version) < 0)
    throw FileError(path, "cannot read the PLY file (bad header, corrupt or truncated data)");
}

/// Loads the file into `cloud` and checks that the data block matches the layout.
void load(const std::string& path, const std::string& ext, pcl::PCLPointCloud2& cloud) {
  const uint64_t file_size = checkReadable(path);
  silencePcl();
  if (ext == "pcd")
    loadPcd(path, file_size, cloud);
  else if (ext == "ply")
    loadPly(path, cloud);
  else
    throw FileError(path, "unknown point file extension '." + ext + "' (PCL reads .pcd, .ply)");
  for (const auto& f : cloud.fields)
    if (typeSize(f.datatype) == 0)
      throw FileError(path, "field '" + f.name + "' has an unsupported datatype " +
                                std::to_string(int(f.datatype)));
  const uint64_t n = uint64_t(cloud.width) * cloud.height;
  if (n > 0) {
    const uint64_t need = uint64_t(cloud.height - 1) * cloud.row_step +
                          uint64_t(cloud.width) * cloud.point_step;
    if (cloud.data.size() < need)
      throw FileError(path, "truncated: " + std::to_string(n) + " points need " +
                                std::to_string(need) + " bytes of data, got " +
                                std::to_string(cloud.data.size()));
  }
}

template <typename T>
T loadAs(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

double toDouble(uint8_t t, const uint8_t* p) {
  using F = pcl::PCLPointField;
  switch (t) {
    case F::BOOL:
    case F::UINT8: return loadAs<uint8_t>(p);
    case F::INT8: return loadAs<int8_t>(p);
    case F::INT16: return loadAs<int16_t>(p);
    case F::UINT16: return loadAs<uint16_t>(p);
    case F::INT32: return loadAs<int32_t>(p);
    case F::UINT32: return loadAs<uint32_t>(p);
    case F::INT64: return static_cast<double>(loadAs<int64_t>(p));
    case F::UINT64: return static_cast<double>(loadAs<uint64_t>(p));
    case F::FLOAT32: return loadAs<float>(p);
    case F::FLOAT64: return loadAs<double>(p);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::string fieldList(const pcl::PCLPointCloud2& c) {
  std::string s;
  for (const auto& f : c.fields) s += (s.empty() ? "" : " ") + f.name;
  return s.empty() ? "none" : s;
}

/// Accessor to one scalar field of a loaded cloud.
class Field {
 public:
  /// nullptr-like (valid() false) when absent; throws when present but unusable.
  Field(const std::string& path, const pcl::PCLPointCloud2& c, const std::string& name)
      : c_(c) {
    for (const auto& f : c.fields)
      if (f.name == name) {
        f_ = &f;
        break;
      }
    if (!f_) return;
    size_ = typeSize(f_->datatype);
    if (size_ == 0)
      throw FileError(path, "field '" + name + "' has unsupported datatype " +
                                std::to_string(int(f_->datatype)));
    if (f_->count != 1)
      throw FileError(path, "field '" + name + "' has count " + std::to_string(f_->count) +
                                " (only count 1 is supported)");
    if (uint64_t(f_->offset) + size_ > c.point_step)
      throw FileError(path, "field '" + name + "' lies outside the point record");
  }
  bool valid() const { return f_ != nullptr; }
  uint8_t type() const { return f_->datatype; }
  const uint8_t* at(size_t i) const {
    const size_t row = i / c_.width, col = i % c_.width;
    return c_.data.data() + row * size_t(c_.row_step) + col * size_t(c_.point_step) + f_->offset;
  }
  double value(size_t i) const { return toDouble(f_->datatype, at(i)); }

 private:
  const pcl::PCLPointCloud2& c_;
  const pcl::PCLPointField* f_ = nullptr;
  size_t size_ = 0;
};

void requireXyz(const std::string& path, const pcl::PCLPointCloud2& c, const Field& x,
                const Field& y, const Field& z) {
  if (!x.valid() || !y.valid() || !z.valid())
    throw FileError(path, "missing x/y/z fields (fields present: " + fieldList(c) + ")");
}

size_t pointCount(const pcl::PCLPointCloud2& c) { return size_t(c.width) * c.height; }

}  // namespace

RawCloud readPclFile(const std::string& path, const std::string& ext) {
  pcl::PCLPointCloud2 c;
  load(path, ext, c);
  const Field fx(path, c, "x"), fy(path, c, "y"), fz(path, c, "z");
  requireXyz(path, c, fx, fy, fz);
  const Field fi(path, c, "intensity");
  RawCloud r;
  for (const auto& f : c.fields) r.field_names.push_back(f.name);
  const size_t n = pointCount(c);
  r.x.resize(n);
  r.y.resize(n);
  r.z.resize(n);
  for (size_t i = 0; i < n; ++i) {
    r.x[i] = fx.value(i);
    r.y[i] = fy.value(i);
    r.z[i] = fz.value(i);
  }
  r.has_intensity = fi.valid();
  if (r.has_intensity) {
    r.intensity.resize(n);
    for (size_t i = 0; i < n; ++i) r.intensity[i] = static_cast<float>(fi.value(i));
  }
  return r;
}

std::vector<uint32_t> readPclField(const std::string& path, const std::string& ext,
                                   const std::string& field) {
  pcl::PCLPointCloud2 c;
  load(path, ext, c);
  const Field f(path, c, field);
  if (!f.valid())
    throw FileError(path, "no field '" + field + "' (fields present: " + fieldList(c) + ")");
  const size_t n = pointCount(c);
  std::vector<uint32_t> out(n);
  using F = pcl::PCLPointField;
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* p = f.at(i);
    switch (f.type()) {  // exact integer paths; floats must hold a uint32 value
      case F::BOOL:
      case F::UINT8: out[i] = loadAs<uint8_t>(p); continue;
      case F::UINT16: out[i] = loadAs<uint16_t>(p); continue;
      case F::UINT32: out[i] = loadAs<uint32_t>(p); continue;
      default: break;
    }
    const double v = f.value(i);
    if (!(v >= 0.0 && v <= 4294967295.0 && v == std::floor(v))) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%.17g", v);
      throw FileError(path, "field '" + field + "' value " + buf + " at point " +
                                std::to_string(i) + " is not a uint32");
    }
    out[i] = static_cast<uint32_t>(v);
  }
  return out;
}

std::vector<float> readPclXyzFloat(const std::string& path, const std::string& ext) {
  pcl::PCLPointCloud2 c;
  load(path, ext, c);
  const Field fx(path, c, "x"), fy(path, c, "y"), fz(path, c, "z");
  requireXyz(path, c, fx, fy, fz);
  const size_t n = pointCount(c);
  std::vector<float> out(3 * n);
  const Field* f[3] = {&fx, &fy, &fz};
  for (int k = 0; k < 3; ++k) {
    if (f[k]->type() == pcl::PCLPointField::FLOAT32) {
      for (size_t i = 0; i < n; ++i) out[3 * i + k] = loadAs<float>(f[k]->at(i));
    } else {
      for (size_t i = 0; i < n; ++i) out[3 * i + k] = static_cast<float>(f[k]->value(i));
    }
  }
  return out;
}

}  // namespace terramap::io::detail
