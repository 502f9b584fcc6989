// Airborne LAS as its users have it (issue 26): units from the file's CRS (a file in feet labels
// as the same file in metres; --units overrides; params.yaml records them) and tiles with
// buffers (4 tiles cut from an ISPRS sample, run with their neighbours' points, label as one run
// over the merged cloud).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "../../lib/io/src/las.hpp"
#include "cli_util.hpp"
#include "terramap/io/io.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

namespace fs = std::filesystem;
using terramap::testing::CliRun;
using terramap::testing::slurp;
using terramap::testing::TempDir;

const std::string kPcd = TERRAMAP_SOURCE_DIR "/data/scans/samp11-utm.pcd";

CliRun run(const TempDir& dir, const std::string& args) {
  return terramap::testing::runShell(dir, "'" TERRAMAP_EXE "' " + args);
}

/// A GeoKeyDirectoryTag VLR (LASF_Projection 34735) with the keys (id, value) given.
std::vector<uint8_t> geoKeysVlr(const std::vector<std::pair<uint16_t, uint16_t>>& kv) {
  std::vector<uint16_t> k = {1, 1, 0, uint16_t(kv.size())};
  for (const auto& [id, value] : kv) k.insert(k.end(), {id, 0, 1, value});
  std::vector<uint8_t> v(54 + k.size() * 2, 0);
  std::memcpy(&v[2], "LASF_Projection", 15);
  const uint16_t rid = 34735, len = uint16_t(k.size() * 2);
  std::memcpy(&v[18], &rid, 2);
  std::memcpy(&v[20], &len, 2);
  std::memcpy(&v[54], k.data(), k.size() * 2);
  return v;
}

/// Points `idx` of the scan as a LAS 1.2 format 1 file: the same stored integers whatever the
/// unit (scale and offset divided by its size in metres), with `vlr` as its only VLR.
void writeLas(const std::string& path, const Scan& s, const std::vector<size_t>& idx, double unit_m,
              const std::vector<uint8_t>& vlr) {
  io::detail::LasWriteSpec spec;
  spec.point_format = 1;
  const double sc = 0.001 / unit_m;
  spec.scale = {{sc, sc, sc}};
  spec.offset = {{s.origin.x() / unit_m, s.origin.y() / unit_m, s.origin.z() / unit_m}};
  spec.creation_day = 1, spec.creation_year = 2026;
  spec.vlrs = vlr;
  spec.vlr_count = vlr.empty() ? 0 : 1;
  std::vector<io::detail::LasPoint> pts(idx.size());
  for (size_t k = 0; k < idx.size(); ++k) {
    const Point& q = s.points[idx[k]];
    pts[k].X = int32_t(std::lround(double(q.x) * 1000));
    pts[k].Y = int32_t(std::lround(double(q.y) * 1000));
    pts[k].Z = int32_t(std::lround(double(q.z) * 1000));
    pts[k].return_number = pts[k].number_of_returns = 1;
  }
  io::detail::writeLasPoints(path, spec, pts);
}

std::vector<size_t> allIndices(size_t n) {
  std::vector<size_t> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = i;
  return v;
}

size_t differing(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  size_t d = 0;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) d += a[i] != b[i];
  return d + (a.size() > b.size() ? a.size() - b.size() : b.size() - a.size());
}

TEST(CliTiles, AFileInFeetLabelsAsTheSameFileInMetres) {
  TempDir dir("cli_tiles_units");
  const Scan s = io::readScan(kPcd);
  const std::vector<size_t> all = allIndices(s.size());
  writeLas(dir / "m.las", s, all, 1.0, geoKeysVlr({{1024, 1}, {3072, 32617}}));  // UTM 17N: metres
  writeLas(dir / "ft.las", s, all, 0.3048, geoKeysVlr({{1024, 1}, {3076, 9002}, {4099, 9002}}));
  writeLas(dir / "nocrs.las", s, all, 1.0, {});
  CliRun r = run(dir, "ground m.las --model airborne --output m.label");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run(dir, "ground ft.las --model airborne --output ft.label");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("note"), std::string::npos) << r.err;
  const std::vector<uint32_t> m = io::readLabelFile(dir / "m.label"), ft = io::readLabelFile(dir / "ft.label");
  ASSERT_EQ(m.size(), s.size());
  const size_t same_d = differing(m, ft);
  EXPECT_LE(double(same_d), 1e-3 * double(s.size())) << same_d << " of " << s.size() << " points differ";
  const std::string y = slurp(dir / "ft.label.params.yaml");
  EXPECT_NE(y.find("units: ft"), std::string::npos) << y;
  EXPECT_NE(y.find("vertical_units: ft"), std::string::npos) << y;
  EXPECT_NE(y.find("units_source: GeoTIFF ProjLinearUnitsGeoKey 9002, VerticalUnitsGeoKey 9002"), std::string::npos) << y;
  EXPECT_NE(slurp(dir / "m.label.params.yaml").find("units_source: GeoTIFF ProjectedCSTypeGeoKey EPSG:32617"),
            std::string::npos);

  // Feet taken as metres (--units m): the 18 m SMRF window becomes 18 ft, and the labels move.
  r = run(dir, "ground ft.las --model airborne --units m --output ftm.label");
  ASSERT_EQ(r.code, 0) << r.err;
  const size_t wrong_d = differing(m, io::readLabelFile(dir / "ftm.label"));
  EXPECT_GT(double(wrong_d), 0.01 * double(s.size())) << wrong_d;
  EXPECT_NE(slurp(dir / "ftm.label.params.yaml").find("units_source: --units"), std::string::npos);
  // A file that names no CRS: metres, said on stderr and in params.yaml.
  r = run(dir, "ground nocrs.las --model airborne --output nocrs.label");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("nocrs.las: note: units: the file names no CRS: metres assumed (--units sets them)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(io::readLabelFile(dir / "nocrs.label"), m);
  EXPECT_NE(slurp(dir / "nocrs.label.params.yaml").find("units_note: \"the file names no CRS: metres assumed"),
            std::string::npos);
  std::printf("units: %zu points; feet file vs metres file: %zu labels differ; feet taken as metres: %zu differ\n",
              s.size(), same_d, wrong_d);
}

TEST(CliTiles, BadUnitsBufferAndLazOutputAreOneLineWithNoOutput) {
  TempDir dir("cli_tiles_bad");
  const Scan s = io::readScan(kPcd);
  const std::vector<size_t> all = allIndices(s.size());
  writeLas(dir / "deg.las", s, all, 1.0, geoKeysVlr({{1024, 2}, {2048, 4326}}));
  writeLas(dir / "m.las", s, all, 1.0, {});
  CliRun r = run(dir, "ground m.las --units feet --output a.label");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--units: unknown unit 'feet' (expected m, ft or us-ft)"), std::string::npos) << r.err;
  r = run(dir, "ground deg.las --output b.label");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("deg.las: GeoTIFF GTModelTypeGeoKey 2: a geographic CRS, x y are degrees; the ground filter "
                       "needs a projected CRS"),
            std::string::npos)
      << r.err;
  r = run(dir, "ground '" + kPcd + "' --buffer 10 --output c.label");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--buffer needs LAS / LAZ tiles"), std::string::npos) << r.err;
  r = run(dir, "ground m.las --buffer -3 --output d.label");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--buffer must be a length"), std::string::npos) << r.err;
  r = run(dir, "ground '" + kPcd + "' --output e.laz");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--output .laz needs a LAS / LAZ input"), std::string::npos) << r.err;
  for (const char* f : {"a.label", "b.label", "c.label", "d.label", "b.label.params.yaml", "e.laz"})
    EXPECT_FALSE(fs::exists(dir / f)) << f;
}

TEST(CliTiles, FourTilesWithBuffersLabelAsTheMergedCloud) {
  TempDir dir("cli_tiles_seam");
  const Scan s = io::readScan(kPcd);
  std::vector<float> xs, ys;
  for (const Point& p : s.points) xs.push_back(p.x), ys.push_back(p.y);
  std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
  std::nth_element(ys.begin(), ys.begin() + ys.size() / 2, ys.end());
  const float mx = xs[xs.size() / 2], my = ys[ys.size() / 2];
  std::vector<std::vector<size_t>> quad(4);
  for (size_t i = 0; i < s.size(); ++i) quad[size_t(s.points[i].x >= mx) + 2 * size_t(s.points[i].y >= my)].push_back(i);
  const std::vector<uint8_t> utm = geoKeysVlr({{1024, 1}, {3072, 32617}});
  fs::create_directories(dir / "tiles");
  fs::create_directories(dir / "all");
  for (int q = 0; q < 4; ++q) writeLas(dir / ("tiles/q" + std::to_string(q) + ".las"), s, quad[size_t(q)], 1.0, utm);
  writeLas(dir / "all/merged.las", s, allIndices(s.size()), 1.0, utm);

  CliRun r = run(dir, "ground all/merged.las --model airborne --output merged.label");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run(dir, "ground tiles --model airborne --buffer 30 --jobs 2 --output 'out/{stem}.label'");
  ASSERT_EQ(r.code, 0) << r.err;
  r = run(dir, "ground tiles --model airborne --output 'alone/{stem}.label'");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<uint32_t> merged = io::readLabelFile(dir / "merged.label");
  size_t d_buf = 0, d_alone = 0;
  for (int q = 0; q < 4; ++q) {
    const std::string name = "q" + std::to_string(q);
    const std::vector<uint32_t> b = io::readLabelFile(dir / ("out/" + name + ".label"));
    const std::vector<uint32_t> a = io::readLabelFile(dir / ("alone/" + name + ".label"));
    ASSERT_EQ(b.size(), quad[size_t(q)].size()) << name << ": only the tile's own points are written";
    ASSERT_EQ(a.size(), quad[size_t(q)].size());
    for (size_t k = 0; k < b.size(); ++k) {
      d_buf += b[k] != merged[quad[size_t(q)][k]];
      d_alone += a[k] != merged[quad[size_t(q)][k]];
    }
    const std::string y = slurp(dir / ("out/" + name + ".label.params.yaml"));
    EXPECT_NE(y.find("buffer_m: 30"), std::string::npos) << y;
    // Each quadrant touches the 3 others (the corner one by its corner).
    size_t neighbours = 0;
    for (int o = 0; o < 4; ++o) neighbours += o != q && y.find("q" + std::to_string(o) + ".las:") != std::string::npos;
    EXPECT_EQ(neighbours, 3u) << y;
  }
  const double agree_buf = 1.0 - double(d_buf) / double(s.size()), agree_alone = 1.0 - double(d_alone) / double(s.size());
  std::printf("seam: 4 tiles of %s (%zu points): with a 30 m buffer %.4f%% of labels equal the merged run's (%zu differ); "
              "each tile alone %.4f%% (%zu differ)\n",
              fs::path(kPcd).filename().c_str(), s.size(), 100 * agree_buf, d_buf, 100 * agree_alone, d_alone);
  EXPECT_GE(agree_buf, 0.999);
  EXPECT_LE(d_buf, d_alone);
}

}  // namespace
}  // namespace terramap
