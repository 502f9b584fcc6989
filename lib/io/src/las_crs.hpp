#pragma once
// Internal: the length units of a LAS file's coordinate reference system, from its GeoTIFF keys
// (VLR LASF_Projection 34735 / 34736, GeoTIFF 1.1 sec. 7.1: ProjLinearUnitsGeoKey 3076,
// ProjLinearUnitSizeGeoKey 3077, VerticalUnitsGeoKey 4099, GTModelTypeGeoKey 1024,
// ProjectedCSTypeGeoKey 3072) or its OGC WKT (VLR / EVLR LASF_Projection 2112; WKT 1 UNIT[...]
// and WKT 2 LENGTHUNIT[...]). Pure functions over the records' bytes, so that tests and the fuzz
// harness reach them without files.
#include <cstdint>
#include <string>
#include <vector>

#include "terramap/io/io.hpp"

namespace terramap::io::detail {

/// The units a GeoKeyDirectoryTag (uint16 words) and GeoDoubleParamsTag say. Fields not named
/// stay unknown (name empty); `source` says which keys were used, `note` what is missing.
CloudUnits unitsFromGeoKeys(const std::vector<uint16_t>& keys, const std::vector<double>& doubles);

/// The units an OGC WKT 1 or WKT 2 string says: the projected CRS's linear unit (also inside a
/// compound CRS) and the vertical CRS's unit. A geographic CRS (degrees) is named in `note`.
CloudUnits unitsFromWkt(const std::string& wkt);

/// A length unit from an EPSG unit code (9001 metre, 9002 foot, 9003 US survey foot, ...); an
/// empty name for a code this table lacks.
LengthUnit unitFromEpsg(int code);

}  // namespace terramap::io::detail
