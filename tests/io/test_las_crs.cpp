// Units of a LAS file's CRS: GeoTIFF keys and OGC WKT (WKT 1 and 2) as writers put them, and a
// LAS file's CRS records read through io::readCloudUnits.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "../../lib/io/src/las.hpp"
#include "../../lib/io/src/las_crs.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

using io::detail::unitsFromGeoKeys;
using io::detail::unitsFromWkt;

/// A GeoKeyDirectoryTag: version 1.1.0 and the keys (id, location 0, count 1, value).
std::vector<uint16_t> keys(const std::vector<std::pair<uint16_t, uint16_t>>& kv) {
  std::vector<uint16_t> k = {1, 1, 0, uint16_t(kv.size())};
  for (const auto& [id, value] : kv) k.insert(k.end(), {id, 0, 1, value});
  return k;
}

TEST(LasCrs, GeoKeysGiveTheLinearAndVerticalUnits) {
  // Autzen (PDAL's tutorial file): NAD83 / Oregon GIC Lambert (ft), international feet.
  io::CloudUnits u = unitsFromGeoKeys(keys({{1024, 1}, {3072, 2992}, {3076, 9002}, {4099, 9002}}), {});
  EXPECT_EQ(u.horizontal.name, "ft");
  EXPECT_DOUBLE_EQ(u.horizontal.metres, 0.3048);
  EXPECT_EQ(u.vertical.name, "ft");
  EXPECT_NE(u.source.find("ProjLinearUnitsGeoKey 9002"), std::string::npos) << u.source;
  EXPECT_TRUE(u.note.empty()) << u.note;

  u = unitsFromGeoKeys(keys({{3076, 9003}, {4099, 9001}}), {});
  EXPECT_EQ(u.horizontal.name, "us-ft");
  EXPECT_NEAR(u.horizontal.metres, 1200.0 / 3937.0, 1e-15);
  EXPECT_EQ(u.vertical.name, "m");

  // User-defined (32767) with its size in GeoDoubleParams.
  std::vector<uint16_t> k = {1, 1, 0, 2, 3076, 0, 1, 32767, 3077, 34736, 1, 1};
  u = unitsFromGeoKeys(k, {7.0, 0.3048});
  EXPECT_EQ(u.horizontal.name, "ft");
  EXPECT_FALSE(u.vertical.known());  // no VerticalUnitsGeoKey

  // A UTM code alone is metres; another projected code alone is unknown, said in the note.
  u = unitsFromGeoKeys(keys({{1024, 1}, {3072, 32617}}), {});
  EXPECT_EQ(u.horizontal.name, "m");
  u = unitsFromGeoKeys(keys({{1024, 1}, {3072, 2992}}), {});
  EXPECT_FALSE(u.horizontal.known());
  EXPECT_NE(u.note.find("EPSG:2992"), std::string::npos) << u.note;
  // A geographic CRS.
  u = unitsFromGeoKeys(keys({{1024, 2}, {2048, 4326}}), {});
  EXPECT_TRUE(u.geographic);
  EXPECT_NE(u.note.find("degrees"), std::string::npos) << u.note;
  // An unknown unit code, a short directory, a count that lies: unknown, never a crash.
  u = unitsFromGeoKeys(keys({{3076, 9999}}), {});
  EXPECT_FALSE(u.horizontal.known());
  EXPECT_NE(u.note.find("9999"), std::string::npos) << u.note;
  EXPECT_FALSE(unitsFromGeoKeys({1, 1}, {}).horizontal.known());
  EXPECT_FALSE(unitsFromGeoKeys({1, 1, 0, 500, 3076, 0, 1}, {}).horizontal.known());
}

TEST(LasCrs, Wkt1ProjectedAndCompoundUnits) {
  const std::string ft =
      "PROJCS[\"NAD83 / Oregon GIC Lambert (ft)\",GEOGCS[\"NAD83\",DATUM[\"North_American_Datum_1983\","
      "SPHEROID[\"GRS 1980\",6378137,298.257222101]],PRIMEM[\"Greenwich\",0],UNIT[\"degree\",0.0174532925199433]],"
      "PROJECTION[\"Lambert_Conformal_Conic_2SP\"],PARAMETER[\"standard_parallel_1\",43],"
      "PARAMETER[\"false_easting\",1312335.958],UNIT[\"foot\",0.3048,AUTHORITY[\"EPSG\",\"9002\"]],"
      "AXIS[\"X\",EAST],AXIS[\"Y\",NORTH],AUTHORITY[\"EPSG\",\"2992\"]]";
  io::CloudUnits u = unitsFromWkt(ft);
  EXPECT_EQ(u.horizontal.name, "ft");
  EXPECT_FALSE(u.vertical.known());
  EXPECT_FALSE(u.geographic);

  const std::string compound = "COMPD_CS[\"NAD83(2011) / UTM 10N + NAVD88 height (ftUS)\"," +
                               std::string("PROJCS[\"UTM 10N\",GEOGCS[\"NAD83\",UNIT[\"degree\",0.0174532925199433]],"
                                           "UNIT[\"metre\",1]],VERT_CS[\"NAVD88 height (ftUS)\",VERT_DATUM[\"NAVD88\",2005],"
                                           "UNIT[\"US survey foot\",0.304800609601219],AXIS[\"Up\",UP]]]");
  u = unitsFromWkt(compound);
  EXPECT_EQ(u.horizontal.name, "m");
  EXPECT_EQ(u.vertical.name, "us-ft");
  EXPECT_NE(u.source.find("VERT_CS"), std::string::npos) << u.source;

  u = unitsFromWkt("GEOGCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS 84\",6378137,298.257223563]],"
                   "UNIT[\"degree\",0.0174532925199433]]");
  EXPECT_TRUE(u.geographic);
  EXPECT_FALSE(u.horizontal.known());
}

TEST(LasCrs, Wkt2UnitsComeFromTheCsNotFromTheConversionParameters) {
  // The conversion's false easting is in metres; the CRS's axes are in US survey feet.
  const std::string wkt2 =
      "PROJCRS[\"NAD83 / Texas Central (ftUS)\",BASEGEOGCRS[\"NAD83\",DATUM[\"North American Datum 1983\","
      "ELLIPSOID[\"GRS 1980\",6378137,298.257222101,LENGTHUNIT[\"metre\",1]]],ANGLEUNIT[\"degree\",0.0174532925199433]],"
      "CONVERSION[\"SPCS83 Texas Central zone\",METHOD[\"Lambert Conic Conformal (2SP)\"],"
      "PARAMETER[\"Easting at false origin\",700000,LENGTHUNIT[\"metre\",1]]],"
      "CS[Cartesian,2],AXIS[\"easting (X)\",east,ORDER[1],LENGTHUNIT[\"US survey foot\",0.304800609601219]],"
      "AXIS[\"northing (Y)\",north,ORDER[2],LENGTHUNIT[\"US survey foot\",0.304800609601219]],ID[\"EPSG\",2277]]";
  io::CloudUnits u = unitsFromWkt(wkt2);
  EXPECT_EQ(u.horizontal.name, "us-ft");
  // A CS-wide unit after the axes (WKT 2 allows either).
  u = unitsFromWkt("PROJCRS[\"x\",BASEGEOGCRS[\"y\",ANGLEUNIT[\"degree\",0.01745]],CONVERSION[\"c\","
                   "PARAMETER[\"k\",1,SCALEUNIT[\"unity\",1]]],CS[Cartesian,2],AXIS[\"E\",east],AXIS[\"N\",north],"
                   "LENGTHUNIT[\"metre\",1]]");
  EXPECT_EQ(u.horizontal.name, "m");
}

TEST(LasCrs, MalformedWktIsANoteNotACrash) {
  for (const std::string& bad : {std::string(""), std::string("PROJCS[\"a\",UNIT[\"foot\",0.3048]"),
                                 std::string("PROJCS[\"a"), std::string(5000, '['), std::string("PROJCS[\"a\",UNIT[\"x\",-1]]"),
                                 std::string("]]]]"), std::string("PROJCS(\"a\",UNIT(\"foot\",0.3048))")}) {
    const io::CloudUnits u = unitsFromWkt(bad);
    if (bad.rfind("PROJCS(", 0) == 0) {  // round brackets are allowed by WKT 1
      EXPECT_EQ(u.horizontal.name, "ft");
      continue;
    }
    EXPECT_FALSE(u.horizontal.known()) << bad.substr(0, 40);
    EXPECT_FALSE(u.note.empty()) << bad.substr(0, 40);
  }
}

/// A VLR of user LASF_Projection, `record_id`, `data`.
std::vector<uint8_t> projectionVlr(uint16_t record_id, const void* data, size_t n) {
  std::vector<uint8_t> v(54 + n, 0);
  std::memcpy(&v[2], "LASF_Projection", 15);
  std::memcpy(&v[18], &record_id, 2);
  const uint16_t len = uint16_t(n);
  std::memcpy(&v[20], &len, 2);
  std::memcpy(&v[54], data, n);
  return v;
}

std::string writeLasWithVlrs(const testing::TempDir& dir, const std::string& name, const std::vector<uint8_t>& vlrs,
                             uint32_t vlr_count, uint8_t minor = 2, uint16_t global_encoding = 0) {
  io::detail::LasWriteSpec spec;
  spec.version_minor = minor;
  spec.vlrs = vlrs;
  spec.vlr_count = vlr_count;
  std::vector<io::detail::LasPoint> pts(3);
  for (int i = 0; i < 3; ++i) pts[size_t(i)].X = 1000 * i, pts[size_t(i)].Z = 5;
  const std::string path = dir / name;
  io::detail::writeLasPoints(path, spec, pts);
  if (global_encoding) {
    std::FILE* f = std::fopen(path.c_str(), "r+b");
    std::fseek(f, 6, SEEK_SET);
    std::fwrite(&global_encoding, 2, 1, f);
    std::fclose(f);
  }
  return path;
}

TEST(LasCrs, ReadCloudUnitsFromTheFilesRecords) {
  testing::TempDir dir("las_crs");
  const std::vector<uint16_t> k = keys({{1024, 1}, {3072, 2992}, {3076, 9002}, {4099, 9002}});
  const std::string ft = writeLasWithVlrs(dir, "ft.las", projectionVlr(34735, k.data(), k.size() * 2), 1);
  io::CloudUnits u = io::readCloudUnits(ft);
  EXPECT_EQ(u.horizontal.name, "ft");
  EXPECT_EQ(u.vertical.name, "ft");
  EXPECT_TRUE(u.note.empty()) << u.note;

  // No CRS: metres, and the note says it was assumed.
  u = io::readCloudUnits(writeLasWithVlrs(dir, "none.las", {}, 0));
  EXPECT_EQ(u.horizontal.name, "m");
  EXPECT_NE(u.note.find("metres assumed"), std::string::npos) << u.note;

  // GeoTIFF keys in metres and a WKT in US feet: the WKT wins when the global encoding says WKT.
  const std::vector<uint16_t> km = keys({{3076, 9001}});
  const std::string wkt = "PROJCS[\"p\",UNIT[\"US survey foot\",0.304800609601219]]";
  std::vector<uint8_t> both = projectionVlr(34735, km.data(), km.size() * 2);
  const std::vector<uint8_t> w = projectionVlr(2112, wkt.c_str(), wkt.size() + 1);
  both.insert(both.end(), w.begin(), w.end());
  EXPECT_EQ(io::readCloudUnits(writeLasWithVlrs(dir, "keys.las", both, 2, 4)).horizontal.name, "m");
  EXPECT_EQ(io::readCloudUnits(writeLasWithVlrs(dir, "wkt.las", both, 2, 4, 0x10)).horizontal.name, "us-ft");
  // Other formats: metres by their convention.
  EXPECT_EQ(io::readCloudUnits(TERRAMAP_SOURCE_DIR "/data/scans/kitti00_000000.bin").horizontal.name, "m");
}

TEST(LasCrs, ParseLengthUnit) {
  EXPECT_DOUBLE_EQ(io::parseLengthUnit("ft").metres, 0.3048);
  EXPECT_DOUBLE_EQ(io::parseLengthUnit("m").metres, 1.0);
  EXPECT_NEAR(io::parseLengthUnit("us-ft").metres, 0.3048006096, 1e-10);
  EXPECT_THROW(io::parseLengthUnit("feet"), Error);
}

}  // namespace
}  // namespace terramap
