#pragma once
// Internal: LASzip (LAZ) point decompression, written from the LASzip format description
// (compressor types 2 "pointwise chunked" and 3 "layered chunked"; items POINT10 / GPSTIME11 /
// RGB12 / BYTE version 2 for point formats 0-3, POINT14 / RGB14 / RGBNIR14 / BYTE14 version 3
// for point formats 6-8). The LAS header reader supplies LazInfo; the decoder reads the file
// itself, one chunk at a time. Every failure throws terramap::FileError("<path>: <problem>").
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace terramap::io::detail {

/// What the LAS header reader already knows about a compressed file.
struct LazInfo {
  int point_format = 0;        ///< 0-10 with the compression bits (0x80 / 0x40) cleared
  uint16_t record_length = 0;  ///< bytes per uncompressed record (extra bytes included)
  uint64_t point_count = 0;
  uint64_t offset_to_points = 0;  ///< start of the compressed data (the 8-byte chunk-table offset first)
  uint64_t end = 0;               ///< end of the point data (file size, or start of EVLRs)
  std::vector<uint8_t> laszip_vlr;  ///< payload of VLR "laszip encoded" / 22204
};

struct LazState;  // decoder internals (laz.cpp)

/// Streams the points of a LAZ file out as uncompressed LAS records.
class LazDecoder {
 public:
  /// Parses the LASzip VLR and the chunk table; throws FileError on bad input.
  LazDecoder(const std::string& path, const LazInfo& info);
  ~LazDecoder();
  LazDecoder(const LazDecoder&) = delete;
  LazDecoder& operator=(const LazDecoder&) = delete;

  /// Decodes the next n points as uncompressed LAS records (record_length bytes each) into out.
  /// Returns the number decoded (less than n only at the end of the points).
  size_t readPoints(uint8_t* out, size_t n);

 private:
  std::unique_ptr<LazState> s_;
};

/// Spec for writeLazPoints (laz_write.cpp, a test-side encoder).
struct LazWriteSpec {
  int point_format = 1;  ///< 0-3 or 6-8
  uint16_t record_length = 28;
  int las_minor = 2;  ///< 2 or 4 (formats 6-8 need 4)
  int compressor = 2;  ///< 2 pointwise chunked (formats 0-3), 3 layered chunked (formats 6-8)
  uint32_t chunk_size = 50000;  ///< 0xFFFFFFFF: variable, sizes from chunk_points
  std::vector<uint32_t> chunk_points;  ///< variable chunking: points per chunk (cycled)
  double scale[3] = {0.01, 0.01, 0.01};
  double offset[3] = {0, 0, 0};
};
/// Writes a complete LAZ file (header, LASzip VLR, chunks, chunk table) holding `count` records.
void writeLazPoints(const std::string& path, const LazWriteSpec& spec, const uint8_t* records, size_t count);

}  // namespace terramap::io::detail
