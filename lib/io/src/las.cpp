// ASPRS LAS 1.0 - 1.4, point data formats 0 - 10; LAZ (LASzip) records come through laz.cpp's
// decoder in forEachRecordBlock. Layouts from the ASPRS LAS 1.4 R15 specification:
//   header: "LASF", ..., version 24/25, header size 94, offset to point data 96, VLR count 100,
//   point format 104, record length 105, legacy count 107, legacy counts by return 111,
//   scale 131, offset 155, max/min x y z 179 (227 bytes, 1.0 - 1.2); 1.3: start of waveform
//   data 227 (235 bytes); 1.4: start of first EVLR 235, EVLR count 243, 64-bit count 247,
//   64-bit counts by return 255 (375 bytes).
//   formats 0-5: X Y Z int32, intensity u16, returns byte (3+3+1+1 bits), classification byte
//   (5 bits class, synthetic, key point, withheld), scan angle rank int8, user data, point
//   source id u16 (20 bytes); + GPS time double (1, 3, 4, 5), + RGB u16 (2, 3, 5), + wave packet
//   (4, 5: 29 bytes).
//   formats 6-10: X Y Z, intensity, returns byte (4+4 bits), flags byte (4 classification flags,
//   2 bits scanner channel, scan direction, edge), classification byte, user data, scan angle
//   int16, point source id, GPS time (30 bytes); + RGB (7, 8, 10), + NIR (8, 10), + wave packet
//   (9, 10).
#include "las.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <limits>

#include "cloud_io.hpp"
#include "las_crs.hpp"
#include "laz.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "las.cpp assumes a little-endian host"
#endif

namespace terramap::io::detail {
namespace {

using u64 = uint64_t;

template <typename T>
T get(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}
template <typename T>
void put(uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

std::string num(u64 v) { return std::to_string(v); }

std::string fmtG(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

std::string lowerExt(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

/// RAII FILE*.
struct File {
  std::FILE* f = nullptr;
  File(const std::string& path, const char* mode) : f(std::fopen(path.c_str(), mode)) {}
  ~File() {
    if (f) std::fclose(f);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
};

void readAt(const std::string& path, std::FILE* f, u64 pos, void* out, size_t n) {
  if (fseeko(f, off_t(pos), SEEK_SET) != 0 || std::fread(out, 1, n, f) != n)
    throw FileError(path, std::string("read error: ") +
                              (std::ferror(f) ? std::strerror(errno) : "file shrank while reading"));
}

bool hasGps(int f) { return f == 1 || f >= 3; }
bool hasRgb(int f) { return f == 2 || f == 3 || f == 5 || f == 7 || f == 8 || f == 10; }
bool hasNir(int f) { return f == 8 || f == 10; }
bool hasWave(int f) { return f == 4 || f == 5 || f == 9 || f == 10; }

/// Byte offsets of the optional parts of a record of format f.
struct Layout {
  int gps = -1, rgb = -1, nir = -1, wave = -1;
};
Layout layoutOf(int f) {
  Layout l;
  if (f <= 5) {
    int pos = 20;
    if (hasGps(f)) l.gps = pos, pos += 8;
    if (hasRgb(f)) l.rgb = pos, pos += 6;
    if (hasWave(f)) l.wave = pos;
  } else {
    l.gps = 22;
    int pos = 30;
    if (hasRgb(f)) l.rgb = pos, pos += 6;
    if (hasNir(f)) l.nir = pos, pos += 2;
    if (hasWave(f)) l.wave = pos;
  }
  return l;
}

/// Streams the point records of a checked LAS file in blocks: fn(first index, records, count).
template <typename Fn>
void forEachRecordBlock(const std::string& path, const LasHeader& h, Fn fn) {
  if (h.compressed) {  // LAZ: decoded a block at a time
    LazDecoder dec(path, lazInfo(h));
    const size_t kBlock = std::max<size_t>(1, (size_t(1) << 20) / h.record_length);
    std::vector<uint8_t> buf(size_t(std::min<u64>(h.point_count, kBlock)) * h.record_length);
    for (u64 start = 0; start < h.point_count; start += kBlock) {
      const size_t m = size_t(std::min<u64>(kBlock, h.point_count - start));
      const size_t got = dec.readPoints(buf.data(), m);
      if (got != m)
        throw FileError(path, "LAZ point data ends after " + num(start + got) + " of " + num(h.point_count) + " points");
      fn(start, buf.data(), m);
    }
    return;
  }
  File in(path, "rb");
  if (!in.f) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
  if (fseeko(in.f, off_t(h.offset_to_points), SEEK_SET) != 0)
    throw FileError(path, std::string("read error: ") + std::strerror(errno));
  const size_t kBlock = std::max<size_t>(1, (size_t(1) << 22) / h.record_length);  // records of <= 4 MiB
  std::vector<uint8_t> buf(size_t(std::min<u64>(h.point_count, kBlock)) * h.record_length);
  for (u64 start = 0; start < h.point_count; start += kBlock) {
    const size_t m = size_t(std::min<u64>(kBlock, h.point_count - start));
    if (std::fread(buf.data(), h.record_length, m, in.f) != m)
      throw FileError(path, std::string("read error: ") +
                                (std::ferror(in.f) ? std::strerror(errno) : "file shrank while reading"));
    fn(start, buf.data(), m);
  }
}

// ---- fields of readLasField ---------------------------------------------------------------------

struct FieldDef {
  const char* name;                 ///< canonical (reported) name
  std::vector<const char*> aliases;  ///< normalised spellings (lowercase, no '_')
  bool (*has)(int format);
  double (*value)(const LasPoint& p);
};

bool all(int) { return true; }
bool legacyOnly(int f) { return f <= 5; }
bool extendedOnly(int f) { return f >= 6; }

const std::vector<FieldDef>& fieldDefs() {
  static const std::vector<FieldDef> defs = {
      {"x", {"x"}, all, [](const LasPoint& p) { return p.x; }},
      {"y", {"y"}, all, [](const LasPoint& p) { return p.y; }},
      {"z", {"z"}, all, [](const LasPoint& p) { return p.z; }},
      {"intensity", {"intensity"}, all, [](const LasPoint& p) { return double(p.intensity); }},
      {"return_number", {"returnnumber"}, all, [](const LasPoint& p) { return double(p.return_number); }},
      {"number_of_returns", {"numberofreturns"}, all, [](const LasPoint& p) { return double(p.number_of_returns); }},
      {"scan_direction_flag", {"scandirectionflag", "scandirection"}, all,
       [](const LasPoint& p) { return double(p.scan_direction); }},
      {"edge_of_flight_line", {"edgeofflightline"}, all, [](const LasPoint& p) { return double(p.edge_of_flight_line); }},
      {"classification", {"classification"}, all, [](const LasPoint& p) { return double(p.classification); }},
      {"synthetic", {"synthetic", "syntheticflag"}, all, [](const LasPoint& p) { return double(p.synthetic); }},
      {"key_point", {"keypoint", "keypointflag"}, all, [](const LasPoint& p) { return double(p.key_point); }},
      {"withheld", {"withheld", "withheldflag"}, all, [](const LasPoint& p) { return double(p.withheld); }},
      {"overlap", {"overlap", "overlapflag"}, extendedOnly, [](const LasPoint& p) { return double(p.overlap); }},
      {"scanner_channel", {"scannerchannel"}, extendedOnly, [](const LasPoint& p) { return double(p.scanner_channel); }},
      {"scan_angle_rank", {"scananglerank"}, legacyOnly, [](const LasPoint& p) { return double(p.scan_angle); }},
      {"scan_angle", {"scanangle"}, all, [](const LasPoint& p) { return double(p.scan_angle); }},
      {"user_data", {"userdata"}, all, [](const LasPoint& p) { return double(p.user_data); }},
      {"point_source_id", {"pointsourceid"}, all, [](const LasPoint& p) { return double(p.point_source_id); }},
      {"gps_time", {"gpstime"}, hasGps, [](const LasPoint& p) { return p.gps_time; }},
      {"red", {"red", "r"}, hasRgb, [](const LasPoint& p) { return double(p.red); }},
      {"green", {"green", "g"}, hasRgb, [](const LasPoint& p) { return double(p.green); }},
      {"blue", {"blue", "b"}, hasRgb, [](const LasPoint& p) { return double(p.blue); }},
      {"nir", {"nir", "infrared"}, hasNir, [](const LasPoint& p) { return double(p.nir); }},
  };
  return defs;
}

std::string normalised(const std::string& s) {
  std::string n;
  for (unsigned char c : s)
    if (c != '_' && c != ' ') n += char(std::tolower(c));
  return n;
}

/// A field name from the command line for a message: printable ASCII, at most 40 characters.
std::string printable(const std::string& s) {
  std::string t;
  for (size_t i = 0; i < s.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    t += (c < 0x20 || c >= 0x7f) ? '?' : char(c);
  }
  return s.size() > 40 ? t + "..." : t;
}

void todayUtc(uint16_t& day, uint16_t& year) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  day = uint16_t(tm.tm_yday + 1);
  year = uint16_t(tm.tm_year + 1900);
}

}  // namespace

uint16_t lasMinRecordLength(int f) {
  static const uint16_t kLen[11] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
  return (f >= 0 && f <= 10) ? kLen[f] : 0;
}

bool isLazPath(const std::string& path) { return lowerExt(path) == ".laz"; }

/// Keeps the CRS records of the VLR or EVLR `user` (16 bytes) / `record_id` with `length` bytes at `pos`.
static void readCrsRecord(const std::string& path, std::FILE* f, const uint8_t* user, uint16_t record_id, u64 pos,
                          u64 length, LasHeader& h) {
  if (std::memcmp(user, "LASF_Projection", 15) != 0 || user[15] != 0) return;
  if (record_id != 34735 && record_id != 34736 && record_id != 2112) return;
  std::vector<uint8_t> data(static_cast<size_t>(length));
  if (length > 0) readAt(path, f, pos, data.data(), data.size());
  if (record_id == 34735) {
    h.geo_keys.resize(data.size() / 2);
    if (!h.geo_keys.empty()) std::memcpy(h.geo_keys.data(), data.data(), h.geo_keys.size() * 2);
  } else if (record_id == 34736) {
    h.geo_doubles.resize(data.size() / 8);
    if (!h.geo_doubles.empty()) std::memcpy(h.geo_doubles.data(), data.data(), h.geo_doubles.size() * 8);
  } else {
    h.wkt.assign(data.begin(), data.end());
    const size_t nul = h.wkt.find('\0');
    if (nul != std::string::npos) h.wkt.resize(nul);
  }
}

LasHeader readLasHeader(const std::string& path) {
  const u64 size = checkReadable(path);
  File in(path, "rb");
  if (!in.f) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
  uint8_t b[375] = {};
  const size_t got = size_t(std::min<u64>(size, sizeof(b)));
  readAt(path, in.f, 0, b, got);
  if (got < 4 || std::memcmp(b, "LASF", 4) != 0) throw FileError(path, "not a LAS file (no \"LASF\" signature)");
  if (got < 227)
    throw FileError(path, "truncated LAS header: " + num(size) + " bytes, a header has at least 227");
  LasHeader h;
  h.version_major = b[24];
  h.version_minor = b[25];
  if (h.version_major != 1 || h.version_minor > 4)
    throw FileError(path, "LAS version " + num(h.version_major) + "." + num(h.version_minor) +
                              " is not supported (expected 1.0 - 1.4)");
  const uint16_t min_header = h.version_minor >= 4 ? 375 : h.version_minor == 3 ? 235 : 227;
  h.header_size = get<uint16_t>(b + 94);
  if (h.header_size < min_header)
    throw FileError(path, "LAS header size " + num(h.header_size) + " is below the " + num(min_header) +
                              " bytes of LAS 1." + num(h.version_minor));
  if (h.header_size > size)
    throw FileError(path, "truncated LAS header: header size " + num(h.header_size) + ", file has " + num(size) +
                              " bytes");
  h.offset_to_points = get<uint32_t>(b + 96);
  if (h.offset_to_points < h.header_size)
    throw FileError(path, "offset to point data " + num(h.offset_to_points) + " is inside the " +
                              num(h.header_size) + "-byte header");
  if (h.offset_to_points > size)
    throw FileError(path, "truncated LAS file: offset to point data " + num(h.offset_to_points) +
                              " is beyond its end (" + num(size) + " bytes)");
  h.vlr_count = get<uint32_t>(b + 100);
  h.global_encoding = get<uint16_t>(b + 6);
  uint8_t raw_format = b[104];
  // LASzip sets bit 7 (and bit 6 in some writers) of the point format.
  h.compressed = (raw_format & 0xC0) != 0;
  raw_format &= 0x3F;
  if (raw_format > 10)
    throw FileError(path, "LAS point data format " + num(raw_format) + " is not supported (expected 0 - 10)");
  h.point_format = raw_format;
  h.record_length = get<uint16_t>(b + 105);
  const uint16_t min_len = lasMinRecordLength(h.point_format);
  if (h.record_length < min_len)
    throw FileError(path, "LAS point data record length " + num(h.record_length) + " is below the " +
                              num(min_len) + " bytes of point format " + num(h.point_format));
  const char* axis[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    h.scale[k] = get<double>(b + 131 + 8 * k);
    h.offset[k] = get<double>(b + 155 + 8 * k);
    // A negative scale mirrors the cloud (no writer does that on purpose); zero collapses it.
    if (!std::isfinite(h.scale[k]) || h.scale[k] == 0.0)
      throw FileError(path, std::string("LAS ") + axis[k] + " scale factor " + fmtG(h.scale[k]) +
                                " is not a finite non-zero number");
    if (h.scale[k] < 0)
      throw FileError(path, std::string("LAS ") + axis[k] + " scale factor " + fmtG(h.scale[k]) +
                                " is negative (a mirrored axis): a scale factor is > 0");
    if (!std::isfinite(h.offset[k]))
      throw FileError(path, std::string("LAS ") + axis[k] + " offset " + fmtG(h.offset[k]) + " is not finite");
    // The bounds (max then min of each axis): NaN or infinity is a damaged header.
    const double hi = get<double>(b + 179 + 16 * k), lo = get<double>(b + 187 + 16 * k);
    h.min[k] = lo;
    h.max[k] = hi;
    if (!std::isfinite(hi) || !std::isfinite(lo))
      throw FileError(path, std::string("LAS ") + axis[k] + " bounds (min " + fmtG(lo) + ", max " + fmtG(hi) +
                                ") are not finite numbers");
    if (lo > hi)
      throw FileError(path, std::string("LAS ") + axis[k] + " bounds: min " + fmtG(lo) + " is above max " + fmtG(hi));
  }
  const uint32_t legacy = get<uint32_t>(b + 107);
  h.point_count = legacy;
  u64 end = size;  // end of the point data
  if (h.version_minor >= 4) {
    const u64 count64 = get<u64>(b + 247);
    if (count64 != 0) {
      if (legacy != 0 && legacy != count64)
        throw FileError(path, "LAS legacy point count " + num(legacy) + " disagrees with the 64-bit point count " +
                                  num(count64));
      h.point_count = count64;
    }
    const u64 evlr_start = get<u64>(b + 235);
    const uint32_t evlr_count = get<uint32_t>(b + 243);
    if (evlr_count > 0) {
      if (evlr_start < h.offset_to_points || evlr_start > size)
        throw FileError(path, "start of the first EVLR " + num(evlr_start) + " is outside the point data (" +
                                  num(h.offset_to_points) + " - " + num(size) + ")");
      end = evlr_start;
      // EVLRs (60-byte headers, 64-bit lengths): only an OGC WKT one is read.
      u64 at = evlr_start;
      for (uint32_t k = 0; k < evlr_count && at + 60 <= size; ++k) {
        uint8_t v[60];
        readAt(path, in.f, at, v, sizeof(v));
        const uint16_t record_id = get<uint16_t>(v + 18);
        const u64 length = get<u64>(v + 20);
        if (length > size - at - 60) break;  // runs past the file's end: not read
        if (length <= (1u << 20)) readCrsRecord(path, in.f, v + 2, record_id, at + 60, length, h);
        at += 60 + length;
      }
    }
  }
  if (h.version_minor >= 3 && (get<uint16_t>(b + 6) & 0x2)) {  // waveform data packets inside the file
    const u64 wf = get<u64>(b + 227);
    if (wf >= h.offset_to_points && wf < end) end = wf;
  }
  // VLRs: walked (a LASzip VLR means compressed points), each within the header-to-points gap.
  const u64 gap = u64(h.offset_to_points) - h.header_size;
  if (u64(h.vlr_count) > gap / 54)
    throw FileError(path, num(h.vlr_count) + " VLRs cannot fit in the " + num(gap) +
                              " bytes between the LAS header and the point data");
  u64 pos = h.header_size;
  for (uint32_t k = 0; k < h.vlr_count; ++k) {
    uint8_t v[54];
    if (pos + 54 > h.offset_to_points)
      throw FileError(path, "VLR " + num(k) + " runs past the offset to point data " + num(h.offset_to_points));
    readAt(path, in.f, pos, v, sizeof(v));
    const uint16_t record_id = get<uint16_t>(v + 18), length = get<uint16_t>(v + 20);
    if (std::memcmp(v + 2, "laszip encoded", 14) == 0 && v[16] == 0 && record_id == 22204 && h.compressed &&
        pos + 54 + u64(length) <= h.offset_to_points) {
      h.laszip_vlr.resize(length);
      if (length > 0) readAt(path, in.f, pos + 54, h.laszip_vlr.data(), length);
      h.laszip_vlr_index = k;
    }
    if (pos + 54 + u64(length) <= h.offset_to_points) readCrsRecord(path, in.f, v + 2, record_id, pos + 54, length, h);
    pos += 54 + u64(length);
    if (pos > h.offset_to_points)
      throw FileError(path, "VLR " + num(k) + " (record id " + num(record_id) + ", " + num(length) +
                                " bytes) runs past the offset to point data " + num(h.offset_to_points));
  }
  h.points_end = end;
  if (h.compressed) {
    if (h.laszip_vlr.empty())
      throw FileError(path, "point format " + num(raw_format) +
                                " has the compression bit but the file has no LASzip VLR (\"laszip encoded\", 22204)");
    if (h.point_count == 0) throw FileError(path, "no points");
    if (lasMinRecordLength(h.point_format) == 0 || h.point_format == 4 || h.point_format == 5 || h.point_format >= 9)
      throw FileError(path, "LAZ of point format " + num(h.point_format) + " (waveform) is not supported (LAZ formats 0-3, 6-8)");
    return h;  // the decoder checks the count against its chunk table
  }
  if (isLazPath(path))
    throw FileError(path, "a .laz file whose point format " + num(raw_format) + " has no compression bit: rename it .las if it is one");
  const u64 avail = end - h.offset_to_points;
  u64 need = 0;
  if (__builtin_mul_overflow(h.point_count, u64(h.record_length), &need) || need > avail) {
    throw FileError(path, "truncated LAS file: the header says " + num(h.point_count) + " points of " +
                              num(h.record_length) + " bytes, the file has " + num(avail) +
                              " bytes of point data");
  }
  if (need < avail)
    throw FileError(path, "LAS point count " + num(h.point_count) + " disagrees with the file size: " +
                              num(avail) + " bytes of point data hold " + num(avail / h.record_length) +
                              " records of " + num(h.record_length) + " bytes" +
                              (avail % h.record_length ? " and " + num(avail % h.record_length) + " bytes more" : ""));
  if (h.point_count == 0) throw FileError(path, "no points");
  return h;
}

LazInfo lazInfo(const LasHeader& h) {
  LazInfo info;
  info.point_format = h.point_format;
  info.record_length = h.record_length;
  info.point_count = h.point_count;
  info.offset_to_points = h.offset_to_points;
  info.end = h.points_end;
  info.laszip_vlr = h.laszip_vlr;
  return info;
}

CloudUnits lasUnits(const LasHeader& h) {
  const bool wkt_first = !h.wkt.empty() && ((h.global_encoding & 0x10) || h.geo_keys.empty());
  CloudUnits u = wkt_first ? unitsFromWkt(h.wkt) : !h.geo_keys.empty() ? unitsFromGeoKeys(h.geo_keys, h.geo_doubles)
                                                                         : CloudUnits{};
  if (!u.horizontal.known() && !u.geographic) {
    const std::string why = !u.note.empty() ? u.note : "the file names no CRS";
    u.horizontal = {"m", 1.0};
    u.note = why + ": metres assumed (--units sets them)";
  }
  if (!u.vertical.known()) {
    u.vertical = u.horizontal;
    if (!u.geographic && u.note.empty()) u.note = "no vertical unit: z taken in the horizontal unit (" + u.horizontal.name + ")";
  }
  return u;
}

LasPoint decodeLasPoint(const uint8_t* r, int f, const LasHeader& h) {
  LasPoint p;
  p.X = get<int32_t>(r);
  p.Y = get<int32_t>(r + 4);
  p.Z = get<int32_t>(r + 8);
  p.x = double(p.X) * h.scale[0] + h.offset[0];
  p.y = double(p.Y) * h.scale[1] + h.offset[1];
  p.z = double(p.Z) * h.scale[2] + h.offset[2];
  p.intensity = get<uint16_t>(r + 12);
  const uint8_t b14 = r[14];
  if (f <= 5) {
    p.return_number = b14 & 7;
    p.number_of_returns = (b14 >> 3) & 7;
    p.scan_direction = (b14 >> 6) & 1;
    p.edge_of_flight_line = (b14 >> 7) & 1;
    p.classification = r[15] & 31;
    p.synthetic = (r[15] >> 5) & 1;
    p.key_point = (r[15] >> 6) & 1;
    p.withheld = (r[15] >> 7) & 1;
    p.scan_angle = int8_t(r[16]);
    p.user_data = r[17];
    p.point_source_id = get<uint16_t>(r + 18);
  } else {
    p.return_number = b14 & 15;
    p.number_of_returns = b14 >> 4;
    const uint8_t b15 = r[15];
    p.synthetic = b15 & 1;
    p.key_point = (b15 >> 1) & 1;
    p.withheld = (b15 >> 2) & 1;
    p.overlap = (b15 >> 3) & 1;
    p.scanner_channel = (b15 >> 4) & 3;
    p.scan_direction = (b15 >> 6) & 1;
    p.edge_of_flight_line = (b15 >> 7) & 1;
    p.classification = r[16];
    p.user_data = r[17];
    p.scan_angle = get<int16_t>(r + 18);
    p.point_source_id = get<uint16_t>(r + 20);
  }
  const Layout l = layoutOf(f);
  if (l.gps >= 0) p.gps_time = get<double>(r + l.gps);
  if (l.rgb >= 0) {
    p.red = get<uint16_t>(r + l.rgb);
    p.green = get<uint16_t>(r + l.rgb + 2);
    p.blue = get<uint16_t>(r + l.rgb + 4);
  }
  if (l.nir >= 0) p.nir = get<uint16_t>(r + l.nir);
  if (l.wave >= 0) {
    const uint8_t* w = r + l.wave;
    p.wave_descriptor = w[0];
    p.wave_offset = get<u64>(w + 1);
    p.wave_size = get<uint32_t>(w + 9);
    p.wave_location = get<float>(w + 13);
    p.wave_xt = get<float>(w + 17);
    p.wave_yt = get<float>(w + 21);
    p.wave_zt = get<float>(w + 25);
  }
  return p;
}

void encodeLasPoint(const LasPoint& p, int f, uint8_t* r) {
  std::memset(r, 0, lasMinRecordLength(f));
  put<int32_t>(r, p.X);
  put<int32_t>(r + 4, p.Y);
  put<int32_t>(r + 8, p.Z);
  put<uint16_t>(r + 12, p.intensity);
  if (f <= 5) {
    r[14] = uint8_t((p.return_number & 7) | ((p.number_of_returns & 7) << 3) | ((p.scan_direction & 1) << 6) |
                    ((p.edge_of_flight_line & 1) << 7));
    r[15] = uint8_t((p.classification & 31) | ((p.synthetic & 1) << 5) | ((p.key_point & 1) << 6) |
                    ((p.withheld & 1) << 7));
    r[16] = uint8_t(int8_t(p.scan_angle));
    r[17] = p.user_data;
    put<uint16_t>(r + 18, p.point_source_id);
  } else {
    r[14] = uint8_t((p.return_number & 15) | ((p.number_of_returns & 15) << 4));
    r[15] = uint8_t((p.synthetic & 1) | ((p.key_point & 1) << 1) | ((p.withheld & 1) << 2) | ((p.overlap & 1) << 3) |
                    ((p.scanner_channel & 3) << 4) | ((p.scan_direction & 1) << 6) |
                    ((p.edge_of_flight_line & 1) << 7));
    r[16] = p.classification;
    r[17] = p.user_data;
    put<int16_t>(r + 18, p.scan_angle);
    put<uint16_t>(r + 20, p.point_source_id);
  }
  const Layout l = layoutOf(f);
  if (l.gps >= 0) put<double>(r + l.gps, p.gps_time);
  if (l.rgb >= 0) {
    put<uint16_t>(r + l.rgb, p.red);
    put<uint16_t>(r + l.rgb + 2, p.green);
    put<uint16_t>(r + l.rgb + 4, p.blue);
  }
  if (l.nir >= 0) put<uint16_t>(r + l.nir, p.nir);
  if (l.wave >= 0) {
    uint8_t* w = r + l.wave;
    w[0] = p.wave_descriptor;
    put<u64>(w + 1, p.wave_offset);
    put<uint32_t>(w + 9, p.wave_size);
    put<float>(w + 13, p.wave_location);
    put<float>(w + 17, p.wave_xt);
    put<float>(w + 21, p.wave_yt);
    put<float>(w + 25, p.wave_zt);
  }
}

/// How many points to reserve for a LAZ file before decoding: the header's count, but at most
/// 4 a byte of compressed data (real LAZ takes 2 - 10 bytes a point; a header that claims more
/// is believed only as far as the points decode).
static size_t lazReserve(const LasHeader& h) {
  const u64 bytes = h.points_end > h.offset_to_points ? h.points_end - h.offset_to_points : 0;
  return size_t(std::min<u64>(h.point_count, bytes * 4));
}

LasCloud readLasFile(const std::string& path) {
  LasCloud c;
  c.header = readLasHeader(path);
  // LAZ: the count is the header's word until the points are decoded: the vectors grow with them.
  if (!c.header.compressed) c.points.resize(c.header.point_count);
  else c.points.reserve(lazReserve(c.header));
  forEachRecordBlock(path, c.header, [&](u64 start, const uint8_t* recs, size_t m) {
    if (c.points.size() < start + m) c.points.resize(size_t(start + m));
    for (size_t i = 0; i < m; ++i)
      c.points[start + i] = decodeLasPoint(recs + i * c.header.record_length, c.header.point_format, c.header);
  });
  return c;
}

LasXyzi readLasXyzi(const std::string& path) {
  LasXyzi c;
  c.header = readLasHeader(path);
  const LasHeader& h = c.header;
  auto grow = [&](size_t n) {
    c.x.resize(n);
    c.y.resize(n);
    c.z.resize(n);
    c.intensity.resize(n);
  };
  if (!h.compressed) grow(size_t(h.point_count));  // LAZ: grown as decoded (see readLasFile)
  else {
    const size_t n = lazReserve(h);
    c.x.reserve(n), c.y.reserve(n), c.z.reserve(n), c.intensity.reserve(n);
  }
  forEachRecordBlock(path, h, [&](u64 start, const uint8_t* recs, size_t m) {
    if (c.x.size() < start + m) grow(size_t(start + m));
    for (size_t i = 0; i < m; ++i) {
      const uint8_t* r = recs + i * h.record_length;
      const size_t j = size_t(start) + i;
      c.x[j] = double(get<int32_t>(r)) * h.scale[0] + h.offset[0];
      c.y[j] = double(get<int32_t>(r + 4)) * h.scale[1] + h.offset[1];
      c.z[j] = double(get<int32_t>(r + 8)) * h.scale[2] + h.offset[2];
      c.intensity[j] = float(get<uint16_t>(r + 12));
    }
  });
  return c;
}

std::vector<uint32_t> readLasField(const std::string& path, const std::string& field) {
  const LasHeader h = readLasHeader(path);
  const std::string want = normalised(field);
  const FieldDef* def = nullptr;
  std::string names;
  for (const FieldDef& d : fieldDefs()) {
    if (!d.has(h.point_format)) continue;
    names += names.empty() ? "" : " ";
    names += d.name;
    for (const char* a : d.aliases)
      if (want == a) def = &d;
  }
  if (!def)
    throw FileError(path, "no field '" + printable(field) + "' (LAS point format " + num(h.point_format) +
                              " has: " + names + ")");
  std::vector<uint32_t> out(h.compressed ? 0 : size_t(h.point_count));  // LAZ: grown as decoded
  forEachRecordBlock(path, h, [&](u64 start, const uint8_t* recs, size_t m) {
    if (out.size() < start + m) out.resize(size_t(start + m));
    for (size_t i = 0; i < m; ++i) {
      const double v = def->value(decodeLasPoint(recs + i * h.record_length, h.point_format, h));
      if (!(v >= 0.0 && v <= 4294967295.0 && v == std::floor(v)))
        throw FileError(path, std::string("field '") + def->name + "' of point " + num(start + i) + " is " +
                                  fmtG(v) + ", not a uint32");
      out[size_t(start) + i] = uint32_t(v);
    }
  });
  return out;
}

void writeLasPoints(const std::string& path, const LasWriteSpec& s, const std::vector<LasPoint>& points) {
  if (s.version_minor < 2 || s.version_minor > 4)
    throw FileError(path, "LAS version 1." + num(s.version_minor) + " cannot be written (expected 1.2 - 1.4)");
  const uint16_t min_len = lasMinRecordLength(s.point_format);
  if (min_len == 0) throw FileError(path, "LAS point format " + num(s.point_format) + " cannot be written");
  const uint16_t reclen = s.record_length == 0 ? min_len : s.record_length;
  if (reclen < min_len) throw FileError(path, "LAS record length " + num(reclen) + " is too short");
  const uint16_t header_size = s.version_minor == 4 ? 375 : s.version_minor == 3 ? 235 : 227;
  const u64 n = points.size();
  uint8_t b[375] = {};
  std::memcpy(b, "LASF", 4);
  b[24] = 1;
  b[25] = s.version_minor;
  std::memcpy(b + 26, "terramap", 8);
  std::memcpy(b + 58, "terramap", 8);
  uint16_t day = s.creation_day, year = s.creation_year;
  if (day == 0 && year == 0) todayUtc(day, year);
  put<uint16_t>(b + 90, day);
  put<uint16_t>(b + 92, year);
  put<uint16_t>(b + 94, header_size);
  put<uint32_t>(b + 96, uint32_t(header_size + s.vlrs.size()));
  put<uint32_t>(b + 100, s.vlr_count);
  b[104] = s.point_format;
  put<uint16_t>(b + 105, reclen);
  const bool legacy_ok = s.point_format <= 5 && n <= 0xFFFFFFFFull;
  if (!legacy_ok && s.version_minor < 4)
    throw FileError(path, num(n) + " points of format " + num(s.point_format) + " need LAS 1.4");
  u64 by_return[15] = {};
  double mn[3] = {0, 0, 0}, mx[3] = {0, 0, 0};
  for (size_t i = 0; i < points.size(); ++i) {
    const LasPoint& p = points[i];
    if (p.return_number >= 1 && p.return_number <= 15) ++by_return[p.return_number - 1];
    const double v[3] = {double(p.X) * s.scale[0] + s.offset[0], double(p.Y) * s.scale[1] + s.offset[1],
                         double(p.Z) * s.scale[2] + s.offset[2]};
    for (int k = 0; k < 3; ++k) {
      if (i == 0 || v[k] < mn[k]) mn[k] = v[k];
      if (i == 0 || v[k] > mx[k]) mx[k] = v[k];
    }
  }
  if (legacy_ok) {
    put<uint32_t>(b + 107, uint32_t(n));
    for (int k = 0; k < 5; ++k) put<uint32_t>(b + 111 + 4 * k, uint32_t(std::min<u64>(by_return[k], 0xFFFFFFFFu)));
  }
  for (int k = 0; k < 3; ++k) {
    put<double>(b + 131 + 8 * k, s.scale[k]);
    put<double>(b + 155 + 8 * k, s.offset[k]);
    put<double>(b + 179 + 16 * k, mx[k]);
    put<double>(b + 187 + 16 * k, mn[k]);
  }
  if (s.version_minor == 4) {
    put<u64>(b + 247, n);
    for (int k = 0; k < 15; ++k) put<u64>(b + 255 + 8 * k, by_return[k]);
  }
  File out(path, "wb");
  if (!out.f) throw FileError(path, std::string("cannot create: ") + std::strerror(errno));
  auto write = [&](const void* data, size_t len) {
    if (len > 0 && std::fwrite(data, 1, len, out.f) != len)
      throw FileError(path, std::string("write error: ") + std::strerror(errno));
  };
  const size_t extra_len = size_t(reclen - min_len);
  if (s.extra && s.extra->size() != points.size() * extra_len)
    throw FileError(path, "the extra bytes are not " + num(extra_len) + " a point");
  write(b, header_size);
  write(s.vlrs.data(), s.vlrs.size());
  const size_t kBlock = 1 << 14;
  std::vector<uint8_t> buf(std::min<size_t>(points.size(), kBlock) * reclen);
  for (size_t start = 0; start < points.size(); start += kBlock) {
    const size_t m = std::min(kBlock, points.size() - start);
    std::fill(buf.begin(), buf.end(), uint8_t(0));
    for (size_t i = 0; i < m; ++i) {
      encodeLasPoint(points[start + i], s.point_format, &buf[i * reclen]);
      if (s.extra && extra_len)
        std::memcpy(&buf[i * reclen + min_len], s.extra->data() + (start + i) * extra_len, extra_len);
    }
    write(buf.data(), m * reclen);
  }
  std::FILE* f = out.f;
  out.f = nullptr;
  if (std::fclose(f) != 0) throw FileError(path, std::string("write error: ") + std::strerror(errno));
}

}  // namespace terramap::io::detail

// ---- public functions (io.hpp) ------------------------------------------------------------------

namespace terramap::io {

namespace {

/// ASPRS class of a terramap label: 2 ground, 1 unclassified (non-ground and not classified).
uint8_t asprsClass(uint32_t label) { return label == kGround ? 2 : 1; }

/// Sets the ASPRS class of `m` records (the first is point `start`) from terramap labels:
/// formats 0-5 the low 5 bits of byte 15 (the flag bits kept), 6-10 the whole byte 16.
void setClasses(uint8_t* recs, size_t m, uint64_t start, const detail::LasHeader& h, const std::vector<uint32_t>& labels) {
  const bool legacy = h.point_format <= 5;
  const size_t cls_byte = legacy ? 15 : 16;
  for (size_t i = 0; i < m; ++i) {
    uint8_t& c = recs[i * h.record_length + cls_byte];
    const uint8_t cls = asprsClass(labels[size_t(start) + i]);
    c = legacy ? uint8_t((c & 0xE0) | cls) : cls;
  }
}

/// Moves the header's offsets of what follows the point data (1.3 waveform data, 1.4 EVLRs)
/// from after `h.points_end` to after `new_end`.
void moveTailOffsets(std::vector<uint8_t>& head, const detail::LasHeader& h, uint64_t new_end) {
  for (const auto& [minor, at] : {std::pair<int, size_t>{3, 227}, std::pair<int, size_t>{4, 235}}) {
    if (h.version_minor < minor) continue;
    uint64_t v = 0;
    std::memcpy(&v, &head[at], 8);
    if (v >= h.points_end) v = v - h.points_end + new_end, std::memcpy(&head[at], &v, 8);
  }
}

/// Copies the bytes of `in` after its point data (EVLRs, waveform data) through write.
template <class Write>
void copyTail(const std::string& path, std::FILE* in, const detail::LasHeader& h, uint64_t size, Write write) {
  const uint64_t tail = size - h.points_end;
  std::vector<uint8_t> rest(size_t(std::min<uint64_t>(tail, 1 << 20)));
  for (uint64_t done = 0; done < tail;) {
    const size_t m = size_t(std::min<uint64_t>(tail - done, rest.size()));
    detail::readAt(path, in, h.points_end + done, rest.data(), m);
    write(rest.data(), m);
    done += m;
  }
}

}  // namespace

bool isLasPath(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e == ".las" || e == ".laz";
}

CloudUnits readCloudUnits(const std::string& path) {
  if (isLasPath(path)) return detail::lasUnits(detail::readLasHeader(path));
  CloudUnits u;
  u.horizontal = u.vertical = {"m", 1.0};
  u.source = "the format's convention (metres)";
  return u;
}

BufferedTile readBufferedTile(const std::string& path, double buffer, const ReadOptions& opt) {
  if (!(buffer >= 0) || !std::isfinite(buffer)) throw Error("tile buffer must be a finite length >= 0");
  const detail::LasHeader h = detail::readLasHeader(path);
  const CloudUnits units = detail::lasUnits(h);
  BufferedTile t;
  t.scan = readScan(path, opt);
  t.own = t.scan.size();
  const double lo_x = h.min[0] - buffer, hi_x = h.max[0] + buffer;
  const double lo_y = h.min[1] - buffer, hi_y = h.max[1] + buffer;
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::weakly_canonical(path, ec);
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (!e.is_regular_file(ec)) continue;
    const std::string f = e.path().string();
    if (!isLasPath(f)) continue;
    if (std::filesystem::weakly_canonical(e.path(), ec) == self) continue;
    files.push_back(f);
  }
  if (ec) throw FileError(dir.string(), "cannot list the tile's folder: " + ec.message());
  std::sort(files.begin(), files.end());
  const Eigen::Vector3d o = t.scan.origin;
  for (const std::string& f : files) {
    const detail::LasHeader n = detail::readLasHeader(f);
    if (n.max[0] < lo_x || n.min[0] > hi_x || n.max[1] < lo_y || n.min[1] > hi_y) continue;
    if (n.min == h.min && n.max == h.max && n.point_count == h.point_count) {
      t.copies.push_back(f);
      continue;
    }
    const CloudUnits nu = detail::lasUnits(n);
    if (nu.horizontal.metres != units.horizontal.metres || nu.vertical.metres != units.vertical.metres)
      throw FileError(f, "a neighbour of tile " + path + " in other units (" + nu.horizontal.name + ", " +
                             nu.vertical.name + ") than the tile (" + units.horizontal.name + ", " + units.vertical.name + ")");
    BufferedTile::Neighbour nb;
    nb.path = f;
    nb.points = n.point_count;
    detail::forEachRecordBlock(f, n, [&](uint64_t, const uint8_t* recs, size_t m) {
      for (size_t i = 0; i < m; ++i) {
        const uint8_t* r = recs + i * n.record_length;
        const double x = double(detail::get<int32_t>(r)) * n.scale[0] + n.offset[0];
        const double y = double(detail::get<int32_t>(r + 4)) * n.scale[1] + n.offset[1];
        if (!(x >= lo_x && x <= hi_x && y >= lo_y && y <= hi_y)) continue;
        Point p;  // as readScan makes the tile's own: units scaled in double, then the origin
        p.x = float(x * opt.scale_xy - o.x());
        p.y = float(y * opt.scale_xy - o.y());
        p.z = float((double(detail::get<int32_t>(r + 8)) * n.scale[2] + n.offset[2]) * opt.scale_z - o.z());
        p.intensity = float(detail::get<uint16_t>(r + 12));
        t.scan.points.push_back(p);
        ++nb.taken;
      }
    });
    t.neighbours.push_back(nb);
  }
  return t;
}

LengthUnit parseLengthUnit(const std::string& s) {
  if (s == "m") return {"m", 1.0};
  if (s == "ft") return {"ft", 0.3048};
  if (s == "us-ft") return {"us-ft", 1200.0 / 3937.0};
  throw Error("unknown unit '" + s + "' (expected m, ft or us-ft)");
}

namespace {

/// writeLasClassified of a LAZ input: a LAS file with the input's header (the compression bit
/// cleared, offsets moved), its VLRs but the LASzip one, the decoded records with the
/// classification set, and the bytes after the point data (EVLRs) as they are.
void writeDecompressedClassified(const std::string& path, const std::string& laz, const detail::LasHeader& h,
                                 const std::vector<uint32_t>& labels, uint64_t size) {
  AtomicFile file(path);
  {
    detail::File in(laz, "rb");
    if (!in.f) throw FileError(laz, std::string("cannot open: ") + std::strerror(errno));
    detail::File out(file.tmpPath(), "wb");
    if (!out.f) throw FileError(path, "cannot create temporary file " + file.tmpPath() + ": " + std::strerror(errno));
    auto write = [&](const uint8_t* data, size_t n) {
      if (n > 0 && std::fwrite(data, 1, n, out.f) != n)
        throw FileError(path, std::string("write error: ") + std::strerror(errno));
    };
    std::vector<uint8_t> head(h.offset_to_points);
    detail::readAt(laz, in.f, 0, head.data(), head.size());
    // Drop the LASzip VLR.
    uint64_t pos = h.header_size, cut_at = 0, cut_len = 0;
    for (uint32_t k = 0; k < h.vlr_count; ++k) {
      uint16_t len = 0;
      std::memcpy(&len, &head[pos + 20], 2);
      if (k == h.laszip_vlr_index) cut_at = pos, cut_len = 54 + uint64_t(len);
      pos += 54 + uint64_t(len);
    }
    head.erase(head.begin() + std::ptrdiff_t(cut_at), head.begin() + std::ptrdiff_t(cut_at + cut_len));
    const uint32_t offset = uint32_t(h.offset_to_points - cut_len), vlrs = h.vlr_count - 1;
    std::memcpy(&head[96], &offset, 4);
    std::memcpy(&head[100], &vlrs, 4);
    head[104] = h.point_format;
    const uint64_t points_bytes = h.point_count * h.record_length;
    const uint64_t new_end = offset + points_bytes;
    // What follows the points (EVLRs; waveform data) keeps its place after them.
    moveTailOffsets(head, h, new_end);
    write(head.data(), head.size());
    detail::forEachRecordBlock(laz, h, [&](uint64_t start, const uint8_t* recs, size_t m) {
      std::vector<uint8_t> buf(recs, recs + m * h.record_length);
      setClasses(buf.data(), m, start, h, labels);
      write(buf.data(), buf.size());
    });
    copyTail(laz, in.f, h, size, write);
    std::FILE* f = out.f;
    out.f = nullptr;
    if (std::fclose(f) != 0) throw FileError(path, std::string("write error: ") + std::strerror(errno));
  }
  file.commit();
}

}  // namespace

void writeLazClassified(const std::string& path, const std::string& las_input, const std::vector<uint32_t>& labels) {
  const detail::LasHeader h = detail::readLasHeader(las_input);
  if (labels.size() != h.point_count)
    throw FileError(path, std::to_string(labels.size()) + " labels, " + las_input + " has " +
                              std::to_string(h.point_count) + " points");
  const int f = h.point_format;
  if (!((f >= 0 && f <= 3) || (f >= 6 && f <= 8)))
    throw FileError(path, "LAZ of point format " + std::to_string(f) + " cannot be written (LAZ formats 0-3, 6-8): write .las");
  const uint64_t size = detail::checkReadable(las_input);
  // The records with the classification set, compressed by our encoder into a temporary file
  // whose point data (chunks and chunk table) and LASzip VLR are then put under the input's own
  // header and VLRs.
  std::vector<uint8_t> recs(size_t(h.point_count) * h.record_length);
  detail::forEachRecordBlock(las_input, h, [&](uint64_t start, const uint8_t* r, size_t m) {
    uint8_t* out = recs.data() + size_t(start) * h.record_length;
    std::memcpy(out, r, m * h.record_length);
    setClasses(out, m, start, h, labels);
  });
  AtomicFile file(path);
  const std::string packed = file.tmpPath() + ".points";
  struct Remove {
    std::string p;
    ~Remove() { std::remove(p.c_str()); }
  } remove_packed{packed};
  detail::LazWriteSpec spec;
  spec.point_format = f;
  spec.record_length = h.record_length;
  spec.las_minor = f >= 6 ? 4 : 2;
  spec.compressor = f >= 6 ? 3 : 2;
  spec.chunk_size = 50000;
  for (int k = 0; k < 3; ++k) spec.scale[k] = h.scale[size_t(k)], spec.offset[k] = h.offset[size_t(k)];
  detail::writeLazPoints(packed, spec, recs.data(), size_t(h.point_count));
  recs = {};
  const detail::LasHeader ph = detail::readLasHeader(packed);
  {
    detail::File in(las_input, "rb"), pk(packed, "rb");
    if (!in.f) throw FileError(las_input, std::string("cannot open: ") + std::strerror(errno));
    if (!pk.f) throw FileError(packed, std::string("cannot open: ") + std::strerror(errno));
    detail::File out(file.tmpPath(), "wb");
    if (!out.f) throw FileError(path, "cannot create temporary file " + file.tmpPath() + ": " + std::strerror(errno));
    auto write = [&](const uint8_t* data, size_t n) {
      if (n > 0 && std::fwrite(data, 1, n, out.f) != n)
        throw FileError(path, std::string("write error: ") + std::strerror(errno));
    };
    // Header and VLRs of the input, but its LASzip VLR (when it is LAZ), then ours.
    std::vector<uint8_t> head(h.header_size);
    detail::readAt(las_input, in.f, 0, head.data(), head.size());
    std::vector<uint8_t> vlrs;
    uint64_t pos = h.header_size;
    uint32_t nvlr = 0;
    for (uint32_t k = 0; k < h.vlr_count; ++k) {
      uint8_t v[54];
      detail::readAt(las_input, in.f, pos, v, 54);
      uint16_t len = 0;
      std::memcpy(&len, v + 20, 2);
      if (!(h.compressed && k == h.laszip_vlr_index)) {
        const size_t at = vlrs.size();
        vlrs.resize(at + 54 + len);
        detail::readAt(las_input, in.f, pos, &vlrs[at], 54 + size_t(len));
        ++nvlr;
      }
      pos += 54 + uint64_t(len);
    }
    uint8_t lz[54] = {};
    std::memcpy(lz + 2, "laszip encoded", 14);
    const uint16_t rid = 22204, lz_len = uint16_t(ph.laszip_vlr.size());
    std::memcpy(lz + 18, &rid, 2);
    std::memcpy(lz + 20, &lz_len, 2);
    std::memcpy(lz + 22, "terramap LAZ", 12);
    vlrs.insert(vlrs.end(), lz, lz + 54);
    vlrs.insert(vlrs.end(), ph.laszip_vlr.begin(), ph.laszip_vlr.end());
    ++nvlr;
    // The gap between the VLRs and the points (kept by some writers) is dropped.
    const uint64_t offset = h.header_size + vlrs.size();
    if (offset > 0xFFFFFFFFull) throw FileError(path, "the VLRs do not fit a LAS header's 32-bit offset");
    const uint32_t off32 = uint32_t(offset);
    std::memcpy(&head[96], &off32, 4);
    std::memcpy(&head[100], &nvlr, 4);
    head[104] = uint8_t(f | 0x80);
    // The point data of the temporary file, its chunk table offset moved to the new place.
    const uint64_t data_len = ph.points_end - ph.offset_to_points;
    std::vector<uint8_t> data(static_cast<size_t>(data_len));
    detail::readAt(packed, pk.f, ph.offset_to_points, data.data(), data.size());
    if (data.size() >= 8) {
      int64_t table = 0;
      std::memcpy(&table, data.data(), 8);
      if (table > 0) table = table - int64_t(ph.offset_to_points) + int64_t(offset);
      std::memcpy(data.data(), &table, 8);
    }
    moveTailOffsets(head, h, offset + data_len);
    write(head.data(), head.size());
    write(vlrs.data(), vlrs.size());
    write(data.data(), data.size());
    copyTail(las_input, in.f, h, size, write);
    std::FILE* fp = out.f;
    out.f = nullptr;
    if (std::fclose(fp) != 0) throw FileError(path, std::string("write error: ") + std::strerror(errno));
  }
  file.commit();
}

void writeLasClassified(const std::string& path, const std::string& las_input, const std::vector<uint32_t>& labels) {
  const detail::LasHeader h = detail::readLasHeader(las_input);
  if (labels.size() != h.point_count)
    throw FileError(path, std::to_string(labels.size()) + " labels, " + las_input + " has " +
                              std::to_string(h.point_count) + " points");
  const uint64_t size = detail::checkReadable(las_input);
  if (h.compressed) return writeDecompressedClassified(path, las_input, h, labels, size);
  AtomicFile file(path);
  {
    detail::File in(las_input, "rb");
    if (!in.f) throw FileError(las_input, std::string("cannot open: ") + std::strerror(errno));
    detail::File out(file.tmpPath(), "wb");
    if (!out.f) throw FileError(path, "cannot create temporary file " + file.tmpPath() + ": " + std::strerror(errno));
    auto read = [&](uint8_t* data, size_t n) {
      if (n > 0 && std::fread(data, 1, n, in.f) != n)
        throw FileError(las_input, std::string("read error: ") +
                                       (std::ferror(in.f) ? std::strerror(errno) : "file shrank while reading"));
    };
    auto write = [&](const uint8_t* data, size_t n) {
      if (n > 0 && std::fwrite(data, 1, n, out.f) != n)
        throw FileError(path, std::string("write error: ") + std::strerror(errno));
    };
    std::vector<uint8_t> buf(1 << 20);
    auto copy = [&](uint64_t n) {
      while (n > 0) {
        const size_t m = size_t(std::min<uint64_t>(n, buf.size()));
        read(buf.data(), m);
        write(buf.data(), m);
        n -= m;
      }
    };
    copy(h.offset_to_points);  // header and VLRs as they are
    const size_t block = std::max<size_t>(1, buf.size() / h.record_length);
    for (uint64_t start = 0; start < h.point_count; start += block) {
      const size_t m = size_t(std::min<uint64_t>(block, h.point_count - start));
      read(buf.data(), m * h.record_length);
      setClasses(buf.data(), m, start, h, labels);
      write(buf.data(), m * h.record_length);
    }
    copy(size - h.offset_to_points - h.point_count * h.record_length);  // EVLRs, waveform data
    std::FILE* f = out.f;
    out.f = nullptr;
    if (std::fclose(f) != 0) throw FileError(path, std::string("write error: ") + std::strerror(errno));
  }
  file.commit();
}

void writeLas(const std::string& path, const Scan& scan, const std::vector<uint32_t>& labels) {
  writeLasWithExtraBytes(path, scan, labels, {}, {});
}

void writeLasWithExtraBytes(const std::string& path, const Scan& scan, const std::vector<uint32_t>& labels,
                            const std::vector<LasExtraBytesField>& fields, const std::vector<uint8_t>& extra) {
  if (!labels.empty() && labels.size() != scan.size())
    throw FileError(path, std::to_string(labels.size()) + " labels, scan has " + std::to_string(scan.size()) +
                              " points");
  detail::LasWriteSpec spec;
  spec.version_minor = 2;
  spec.point_format = 1;
  spec.scale = {{0.001, 0.001, 0.001}};
  spec.offset = {{scan.origin.x(), scan.origin.y(), scan.origin.z()}};
  std::vector<detail::LasPoint> pts(scan.size());
  for (size_t i = 0; i < scan.size(); ++i) {
    const Point& s = scan.points[i];
    detail::LasPoint& p = pts[i];
    if (std::isfinite(s.x) && std::isfinite(s.y) && std::isfinite(s.z)) {
      const double v[3] = {double(s.x) / spec.scale[0], double(s.y) / spec.scale[1], double(s.z) / spec.scale[2]};
      int32_t* raw[3] = {&p.X, &p.Y, &p.Z};
      for (int k = 0; k < 3; ++k) {
        const double r = std::nearbyint(v[k]);
        if (!(r >= -2147483648.0 && r <= 2147483647.0))
          throw FileError(path, "point " + std::to_string(i) + " is beyond the LAS int32 range at scale 0.001 m (" +
                                    detail::fmtG(double(k == 0 ? s.x : k == 1 ? s.y : s.z)) + " m from the origin)");
        *raw[k] = int32_t(r);
      }
    }  // NaN / infinite points are written at the offset (the scan origin)
    const float in = s.intensity;
    p.intensity = std::isfinite(in) ? uint16_t(std::min(65535.f, std::max(0.f, std::nearbyint(in)))) : 0;
    p.return_number = 1;
    p.number_of_returns = 1;
    p.classification = labels.empty() ? 0 : asprsClass(labels[i]);
  }
  // The extra bytes (LAS 1.4 R15 sec. 2.6, VLR LASF_Spec 4): a 192-byte descriptor a field.
  size_t extra_len = 0;
  for (const LasExtraBytesField& f : fields) {
    const size_t k = lasExtraBytesSize(f.data_type);
    if (k == 0) throw FileError(path, "extra bytes field '" + f.name + "' has LAS data type " + std::to_string(f.data_type));
    extra_len += k;
  }
  if (extra_len) {
    if (extra.size() != scan.size() * extra_len)
      throw FileError(path, "the extra bytes are not " + std::to_string(extra_len) + " a point");
    if (detail::lasMinRecordLength(spec.point_format) + extra_len > 0xFFFF)
      throw FileError(path, "extra bytes of " + std::to_string(extra_len) + " a point do not fit in a LAS record");
    std::vector<uint8_t> vlr(54 + 192 * fields.size(), 0);
    std::memcpy(vlr.data() + 2, "LASF_Spec", 9);
    const uint16_t record_id = 4, vlr_len = uint16_t(192 * fields.size());
    std::memcpy(vlr.data() + 18, &record_id, 2);
    std::memcpy(vlr.data() + 20, &vlr_len, 2);
    std::memcpy(vlr.data() + 22, "extra bytes", 11);
    for (size_t i = 0; i < fields.size(); ++i) {
      uint8_t* d = vlr.data() + 54 + 192 * i;
      d[2] = fields[i].data_type;
      std::memcpy(d + 4, fields[i].name.data(), std::min<size_t>(fields[i].name.size(), 32));
      std::memcpy(d + 160, fields[i].description.data(), std::min<size_t>(fields[i].description.size(), 32));
    }
    if (fields.size() * 192 > 0xFFFF) throw FileError(path, std::to_string(fields.size()) + " extra bytes fields are too many for one VLR");
    spec.vlrs = std::move(vlr);
    spec.vlr_count = 1;
    spec.record_length = uint16_t(detail::lasMinRecordLength(spec.point_format) + extra_len);
    spec.extra = &extra;
  }
  AtomicFile file(path);
  detail::writeLasPoints(file.tmpPath(), spec, pts);
  file.commit();
}

size_t lasExtraBytesSize(uint8_t data_type) {
  switch (data_type) {
    case 1: case 2: return 1;
    case 3: case 4: return 2;
    case 5: case 6: case 9: return 4;
    case 7: case 8: case 10: return 8;
    default: return 0;
  }
}

}  // namespace terramap::io
