#pragma once
// Internal: ASPRS LAS 1.0 - 1.4, point data formats 0 - 10 (las.cpp), uncompressed or LASzip
// compressed (LAZ: formats 0-3 and 6-8, laz.cpp).
// Every function throws terramap::FileError("<path>: <problem>") on failure. The header is
// checked against the file size before anything is allocated: signature, version, header size,
// VLRs (walked, each within the header-to-points gap), point format (0x80 bit: LAZ, which needs
// the LASzip VLR), record length (>= the format's minimum; extra bytes allowed), and the point
// count (legacy or 1.4 64-bit) against (end of point data - offset to point data) / record
// length (LAZ: checked by the decoder against its chunk table). EVLRs and waveform data are
// ignored but for a WKT EVLR.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "laz.hpp"
#include "terramap/io/io.hpp"

namespace terramap::io::detail {

/// The fields of a LAS header that terramap uses (values as stored).
struct LasHeader {
  uint8_t version_major = 1, version_minor = 2;
  uint16_t header_size = 227;
  uint32_t offset_to_points = 227;
  uint32_t vlr_count = 0;
  uint8_t point_format = 0;  ///< 0 - 10 (compression bits refused)
  uint16_t record_length = 20;
  uint64_t point_count = 0;  ///< legacy or 64-bit, checked against the file size
  std::array<double, 3> scale{{0.001, 0.001, 0.001}}, offset{{0, 0, 0}};
  std::array<double, 3> min{{0, 0, 0}}, max{{0, 0, 0}};  ///< the header's bounds (scaled)
  uint16_t global_encoding = 0;
  std::vector<uint16_t> geo_keys;   ///< GeoKeyDirectoryTag (VLR LASF_Projection 34735); empty: none
  std::vector<double> geo_doubles;  ///< GeoDoubleParamsTag (34736)
  std::string wkt;                  ///< OGC WKT (VLR or EVLR LASF_Projection 2112); empty: none
  // LAZ: the point format's compression bit (0x80) with a LASzip VLR.
  bool compressed = false;
  std::vector<uint8_t> laszip_vlr;  ///< payload of VLR "laszip encoded" / 22204 (compressed only)
  uint64_t points_end = 0;          ///< end of the point data (the file's end, or EVLRs / waveform data)
  uint32_t laszip_vlr_index = 0;    ///< which VLR is the LASzip one (compressed only)
};

/// Minimum record length of point format 0 - 10 (0 for an unknown format).
uint16_t lasMinRecordLength(int point_format);

/// True for `.laz` (any case).
bool isLazPath(const std::string& path);


/// Reads and checks the header of `path` (see above). Throws FileError, also for a `.laz` path.
LasHeader readLasHeader(const std::string& path);

/// What the LAZ decoder needs of a compressed file's header.
LazInfo lazInfo(const LasHeader& h);

/// The units of a read header's CRS records (see io::readCloudUnits).
CloudUnits lasUnits(const LasHeader& h);

/// Every standard attribute of one point record (formats lacking a field leave it 0).
struct LasPoint {
  double x = 0, y = 0, z = 0;  ///< scaled: X * scale + offset
  int32_t X = 0, Y = 0, Z = 0;  ///< as stored
  uint16_t intensity = 0;
  uint8_t return_number = 0, number_of_returns = 0;
  uint8_t scan_direction = 0, edge_of_flight_line = 0;
  uint8_t classification = 0;  ///< 0-5: low 5 bits; 6-10: the byte
  uint8_t synthetic = 0, key_point = 0, withheld = 0, overlap = 0;  ///< overlap: 6-10 only
  uint8_t scanner_channel = 0;                                      ///< 6-10 only
  int16_t scan_angle = 0;  ///< 0-5: the int8 rank (degrees); 6-10: int16 (0.006 degrees)
  uint8_t user_data = 0;
  uint16_t point_source_id = 0;
  double gps_time = 0;
  uint16_t red = 0, green = 0, blue = 0, nir = 0;
  uint8_t wave_descriptor = 0;
  uint64_t wave_offset = 0;
  uint32_t wave_size = 0;
  float wave_location = 0, wave_xt = 0, wave_yt = 0, wave_zt = 0;
};

/// Decodes one record of `format` (rec must hold lasMinRecordLength(format) bytes).
LasPoint decodeLasPoint(const uint8_t* rec, int format, const LasHeader& h);
/// Encodes p (its X Y Z, not x y z) into rec (lasMinRecordLength(format) bytes written).
void encodeLasPoint(const LasPoint& p, int format, uint8_t* rec);

/// A whole LAS file: header (checked) and every point decoded.
struct LasCloud {
  LasHeader header;
  std::vector<LasPoint> points;
};
LasCloud readLasFile(const std::string& path);

/// x, y, z (scaled, double) and intensity of every point of a LAS file.
struct LasXyzi {
  LasHeader header;
  std::vector<double> x, y, z;
  std::vector<float> intensity;
};
LasXyzi readLasXyzi(const std::string& path);

/// One standard field of every point as uint32 (names as in LasPoint, case and '_' ignored;
/// PDAL / lidR spellings such as ReturnNumber, GpsTime, Infrared accepted). Throws when the
/// format lacks the field (naming the fields it has) or a value is not a uint32.
std::vector<uint32_t> readLasField(const std::string& path, const std::string& field);

/// What writeLasPoints() writes.
struct LasWriteSpec {
  uint8_t version_minor = 2;  ///< 2, 3 or 4 (header size 227, 235, 375)
  uint8_t point_format = 1;
  uint16_t record_length = 0;  ///< 0: the format's minimum; more: zero extra bytes
  std::array<double, 3> scale{{0.001, 0.001, 0.001}}, offset{{0, 0, 0}};
  uint16_t creation_day = 0, creation_year = 0;  ///< 0, 0: today (UTC)
  std::vector<uint8_t> vlrs;  ///< whole variable length records (header and data), written after the header
  uint32_t vlr_count = 0;
  /// Bytes after each point's record (record_length - the format's minimum a point; empty: zeros).
  const std::vector<uint8_t>* extra = nullptr;
};

/// Writes a LAS file of `points` (their X Y Z are stored; x y z ignored) to `path` as it is (not
/// atomic; callers write a temporary). Counts by return, bounds and counts are filled in.
void writeLasPoints(const std::string& path, const LasWriteSpec& spec, const std::vector<LasPoint>& points);

}  // namespace terramap::io::detail
