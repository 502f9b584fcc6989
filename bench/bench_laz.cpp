// LAZ decoding speed (issue 26: at least 5 M points/s on one thread), run by scripts/bench:
//   bench_laz IN.las OUT_DIR [--reps N]
// IN's points (make_tiles' 1 M point ISPRS tiling) are written as LAZ of point formats 1, 3, 6
// and 7 (50 000-point chunks, our encoder, lib/io/src/laz_write.cpp) into OUT_DIR; then each
// file is decoded N times (default 5) from its first byte to its last point by
// io::detail::LazDecoder, one thread, from the page cache; and once through io::readScan (the
// whole read of `terramap ground`: header, decoding, coordinates). Prints the median and best.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "../lib/io/src/las.hpp"
#include "../lib/io/src/laz.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"

namespace {

using namespace terramap::io::detail;

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_laz IN.las OUT_DIR [--reps N]\n");
    return 2;
  }
  const std::string in = argv[1], dir = argv[2];
  const int reps = argc >= 5 && std::string(argv[3]) == "--reps" ? std::max(1, std::atoi(argv[4])) : 5;
  std::filesystem::create_directories(dir);
  const LasCloud src = readLasFile(in);
  for (int format : {1, 3, 6, 7}) {
    const uint16_t len = lasMinRecordLength(format);
    std::vector<uint8_t> recs(src.points.size() * len);
    for (size_t i = 0; i < src.points.size(); ++i) {
      LasPoint p = src.points[i];
      p.red = uint16_t(p.X * 7), p.green = uint16_t(p.Y * 3), p.blue = uint16_t(p.Z);  // colour that varies
      p.gps_time = double(i) * 1e-5;
      encodeLasPoint(p, format, &recs[i * len]);
    }
    LazWriteSpec spec;
    spec.point_format = format;
    spec.record_length = len;
    spec.las_minor = format >= 6 ? 4 : 2;
    spec.compressor = format >= 6 ? 3 : 2;
    spec.chunk_size = 50000;
    for (int k = 0; k < 3; ++k) spec.scale[k] = src.header.scale[size_t(k)], spec.offset[k] = src.header.offset[size_t(k)];
    const std::string laz = dir + "/isprs_f" + std::to_string(format) + ".laz";
    writeLazPoints(laz, spec, recs.data(), src.points.size());
    const LasHeader h = readLasHeader(laz);
    const LazInfo info = lazInfo(h);
    std::vector<uint8_t> out(size_t(1) << 16 << 4);
    const size_t block = out.size() / h.record_length;
    std::vector<double> secs;
    for (int r = 0; r < reps; ++r) {
      const double t0 = now();
      LazDecoder dec(laz, info);
      size_t n = 0, got;
      while ((got = dec.readPoints(out.data(), block)) > 0) n += got;
      secs.push_back(now() - t0);
      if (n != h.point_count) throw terramap::Error(laz + ": decoded " + std::to_string(n) + " points");
    }
    const double t0 = now();
    const terramap::Scan s = terramap::io::readScan(laz);
    const double read_s = now() - t0;
    const double m = median(secs), best = *std::min_element(secs.begin(), secs.end());
    std::printf("laz: %s (point format %d, %llu points, %.1f MB, %.2f bytes/point): decode median %.3f s (best %.3f s) of %d: "
                "%.2f M points/s on one thread; readScan (decode + coordinates) %.3f s, %.2f M points/s\n",
                std::filesystem::path(laz).filename().c_str(), format, (unsigned long long)h.point_count,
                double(std::filesystem::file_size(laz)) / 1e6, double(std::filesystem::file_size(laz)) / double(h.point_count),
                m, best, reps, double(h.point_count) / m / 1e6, read_s, double(s.size()) / read_s / 1e6);
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_laz: %s\n", e.what());
  return 1;
}
