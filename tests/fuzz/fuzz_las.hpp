#pragma once
// The LAS / LAZ harness body (fuzz_las.cpp, fuzz_laz.cpp): the input as a file of extension
// `ext` through terramap::io::readScan, readCloudUnits and readScanField, and the classification rewrite
// (io::writeLasClassified: for a LAZ input, the decompressed LAS) of every accepted input.
#include "fuzz_util.hpp"
#include "terramap/io/io.hpp"

namespace terramap::fuzz {

inline int lasLikeInput(const uint8_t* data, size_t size, const char* ext) {
  const std::string path = fuzz::writeInput(data, size, ext);
  size_t points = 0;
  fuzz::run([&] {
    const Scan scan = io::readScan(path);
    fuzz::expect(!scan.empty(), "readScan returned zero points");
    points = scan.size();
  });
  // The CRS records' units (GeoTIFF keys, OGC WKT): a note for what they do not say, never a crash.
  fuzz::run(
      [&] {
        const io::CloudUnits u = io::readCloudUnits(path);
        fuzz::expect(u.geographic || (u.horizontal.metres > 0 && u.vertical.metres > 0), "units without a size");
      },
      false);
  // One field a run, chosen from the input: present in every format, in some, or absent.
  static const char* const kFields[] = {"classification", "intensity", "gps_time", "nir", "scan_angle", "label"};
  const char* field = kFields[fuzz::pick(data, size, 6)];
  fuzz::run(
      [&] {
        const std::vector<uint32_t> values = io::readScanField(path, field);
        fuzz::expect(points == 0 || values.size() == points, "readScanField count differs from readScan's");
      },
      false);
  if (points > 0) {
    const std::string out = fuzz::workDir() + "/classified.las";
    fuzz::run(
        [&] {
          std::vector<uint32_t> labels(points);
          for (size_t i = 0; i < points; ++i) labels[i] = uint32_t(i % 3);
          io::writeLasClassified(out, path, labels);
          const std::vector<uint32_t> cls = io::readScanField(out, "classification");
          fuzz::expect(cls.size() == points, "the classified copy has another point count");
          for (size_t i = 0; i < points; ++i)
            fuzz::expect(cls[i] == (labels[i] == 1 ? 2u : 1u), "the classified copy has another classification");
        },
        false);
  }
  return 0;
}

}  // namespace terramap::fuzz
