// Large airborne inputs for scripts/bench (issue 26 parts 3 and 4), made from the 7 shared ISPRS
// samples (../shared/data/isprs_filter_test/samp*1-utm.pcd):
//   make_tiles --write OUT.las --points N   the samples copied side by side, in rows of about
//       a square's width (each by its own extent; the samples taken in turn), each place holding
//       8 copies shifted by under a metre (so ~0.2-0.4 points/m^2 becomes ~2-3, the density of
//       today's airborne surveys, and 20 M points cover ~8 km^2, not 70), until N points; as
//       LAS 1.2 point format 1 with a UTM 17N GeoTIFF key (metres);
//   make_tiles --split IN.las --grid G --out DIR   IN cut into G x G tiles by its bounds, each a
//       LAS with IN's scale, offset and CRS records, DIR/tile_I_J.las.
// Prints one line of what it wrote.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "../lib/io/src/las.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"

namespace {

namespace fs = std::filesystem;
using terramap::io::detail::LasPoint;

std::vector<uint8_t> utmVlr() {
  const uint16_t k[] = {1, 1, 0, 2, 1024, 0, 1, 1, 3072, 0, 1, 32617};
  std::vector<uint8_t> v(54 + sizeof(k), 0);
  std::memcpy(&v[2], "LASF_Projection", 15);
  const uint16_t rid = 34735, len = sizeof(k);
  std::memcpy(&v[18], &rid, 2);
  std::memcpy(&v[20], &len, 2);
  std::memcpy(&v[54], k, sizeof(k));
  return v;
}

int write(const std::string& out, size_t target) {
  const std::string dir = std::string(TERRAMAP_SOURCE_DIR) + "/../shared/data/isprs_filter_test/";
  std::vector<terramap::Scan> samples;
  std::vector<double> w, h;  // each sample's extent (m)
  double area = 0;
  size_t per_copy = 0;
  for (int s : {11, 21, 31, 41, 51, 61, 71}) {
    samples.push_back(terramap::io::readScan(dir + "samp" + std::to_string(s) + "-utm.pcd"));
    float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
    for (const terramap::Point& p : samples.back().points)
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    // Local to its own corner (the copies are placed by their corners).
    for (terramap::Point& p : samples.back().points) p.x -= x0, p.y -= y0;
    w.push_back(std::ceil(x1 - x0) + 1), h.push_back(std::ceil(y1 - y0) + 1);
    area += w.back() * h.back();
    per_copy += samples.back().size();
  }
  // Rows as wide as the square the places' area makes.
  constexpr int kLayers = 8;
  const double places = double(target) * double(samples.size()) / double(per_copy) / kLayers;
  const double row_width = std::sqrt(area / double(samples.size()) * places);
  terramap::io::detail::LasWriteSpec spec;
  spec.point_format = 1;
  spec.scale = {{0.01, 0.01, 0.01}};
  spec.offset = {{500000, 4000000, 0}};
  spec.creation_day = 1, spec.creation_year = 2026;
  spec.vlrs = utmVlr();
  spec.vlr_count = 1;
  std::vector<LasPoint> pts;
  pts.reserve(target);
  double ox = 0, oy = 0, row_h = 0, x_max = 0;
  size_t c = 0;
  for (; pts.size() < target; ++c) {
    const size_t k = (c / kLayers) % samples.size();
    const int layer = int(c % kLayers);
    const terramap::Scan& s = samples[k];
    if (layer == 0 && ox > 0 && ox + w[k] > row_width) ox = 0, oy += row_h, row_h = 0;
    // The layer's shift: a low-discrepancy step in [0, 1) m along x and y.
    const double jx = std::fmod(0.618034 * layer, 1.0), jy = std::fmod(0.381966 * layer + 0.5 * (layer % 2), 1.0);
    for (size_t i = 0; i < s.size() && pts.size() < target; ++i) {
      LasPoint p;
      p.X = int32_t(std::lround((double(s.points[i].x) + ox + jx) * 100));
      p.Y = int32_t(std::lround((double(s.points[i].y) + oy + jy) * 100));
      p.Z = int32_t(std::lround(double(s.points[i].z) * 100));
      p.intensity = uint16_t(i % 1000);
      p.return_number = p.number_of_returns = 1;
      p.gps_time = double(pts.size()) * 1e-5;
      pts.push_back(p);
    }
    if (layer == kLayers - 1) {
      ox += w[k];
      x_max = std::max(x_max, ox);
      row_h = std::max(row_h, h[k]);
    }
  }
  if (c % kLayers) x_max = std::max(x_max, ox + w[(c / kLayers) % samples.size()]), row_h = std::max(row_h, 1.0);
  terramap::io::detail::writeLasPoints(out, spec, pts);
  std::printf("make_tiles: %s: %zu points, %zu copies of the 7 ISPRS samples (%d a place) over %.0f x %.0f m\n",
              out.c_str(), pts.size(), c, kLayers, x_max, oy + row_h);
  return 0;
}

int split(const std::string& in, int grid, const std::string& dir) {
  const terramap::io::detail::LasCloud c = terramap::io::detail::readLasFile(in);
  const auto& h = c.header;
  fs::create_directories(dir);
  std::vector<std::vector<LasPoint>> tiles(size_t(grid) * size_t(grid));
  const double wx = (h.max[0] - h.min[0]) / grid, wy = (h.max[1] - h.min[1]) / grid;
  for (const LasPoint& p : c.points) {
    const int i = std::min(grid - 1, std::max(0, int((p.x - h.min[0]) / wx)));
    const int j = std::min(grid - 1, std::max(0, int((p.y - h.min[1]) / wy)));
    tiles[size_t(i) + size_t(j) * size_t(grid)].push_back(p);
  }
  terramap::io::detail::LasWriteSpec spec;
  spec.version_minor = h.version_minor;
  spec.point_format = h.point_format;
  spec.scale = h.scale;
  spec.offset = h.offset;
  spec.creation_day = 1, spec.creation_year = 2026;
  spec.vlrs = utmVlr();
  spec.vlr_count = 1;
  size_t written = 0;
  for (int j = 0; j < grid; ++j)
    for (int i = 0; i < grid; ++i) {
      const auto& t = tiles[size_t(i) + size_t(j) * size_t(grid)];
      if (t.empty()) continue;
      char name[64];
      std::snprintf(name, sizeof name, "tile_%d_%d.las", i, j);
      terramap::io::detail::writeLasPoints((fs::path(dir) / name).string(), spec, t);
      ++written;
    }
  std::printf("make_tiles: %s cut into %zu tiles of %.0f x %.0f m in %s\n", in.c_str(), written, wx, wy, dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 5 && std::string(argv[1]) == "--write" && std::string(argv[3]) == "--points")
      return write(argv[2], size_t(std::atoll(argv[4])));
    if (argc == 7 && std::string(argv[1]) == "--split" && std::string(argv[3]) == "--grid" && std::string(argv[5]) == "--out")
      return split(argv[2], std::atoi(argv[4]), argv[6]);
    std::fprintf(stderr, "usage: make_tiles --write OUT.las --points N | --split IN.las --grid G --out DIR\n");
    return 2;
  } catch (const terramap::Error& e) {
    std::fprintf(stderr, "make_tiles: %s\n", e.what());
    return 1;
  }
}
