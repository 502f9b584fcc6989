// Length units of a LAS file's CRS: GeoTIFF keys (GeoTIFF 1.1 / OGC 19-008 sec. 7.1) and OGC WKT
// (WKT 1, OGC 01-009; WKT 2, ISO 19162). See las_crs.hpp.
#include "las_crs.hpp"

#include <cctype>
#include <cmath>
#include <memory>

#include "terramap/core/error.hpp"

namespace terramap::io::detail {
namespace {

constexpr double kFoot = 0.3048, kUsFoot = 1200.0 / 3937.0;

bool near(double a, double b) { return std::fabs(a - b) <= 1e-9 * b; }

/// A unit from its size in metres: the short names for the three common ones, else `name`.
LengthUnit unitOfSize(double metres, const std::string& name) {
  if (near(metres, 1.0)) return {"m", 1.0};
  if (near(metres, kFoot)) return {"ft", kFoot};
  if (near(metres, kUsFoot)) return {"us-ft", kUsFoot};
  return {name.empty() ? "unit of " + std::to_string(metres) + " m" : name, metres};
}

/// Projected CRS codes whose unit is the metre (UTM zones and national grids in metres), for a
/// file with ProjectedCSTypeGeoKey but no ProjLinearUnitsGeoKey.
bool metreProjectedCrs(int c) {
  return (c >= 32601 && c <= 32660) || (c >= 32701 && c <= 32760) ||  // WGS 84 / UTM
         (c >= 26901 && c <= 26923) || (c >= 6328 && c <= 6348) ||    // NAD83, NAD83(2011) / UTM
         (c >= 25828 && c <= 25838) || (c >= 3154 && c <= 3160) ||    // ETRS89, NAD83(CSRS) / UTM
         (c >= 2943 && c <= 2962) || (c >= 26701 && c <= 26722) ||    // NAD83(CSRS) / MTM, UTM; NAD27 / UTM
         (c >= 28348 && c <= 28358) || (c >= 7846 && c <= 7859) ||    // GDA94, GDA2020 / MGA
         c == 2193 || c == 27700 || c == 2056 || c == 3006 || c == 2154 || c == 31370 || c == 28992 ||
         c == 3035 || c == 5070 || c == 3857 || c == 2180 || c == 3005 || c == 3347;
}

// ---- WKT: a tree of KEYWORD[ ... ] nodes -------------------------------------------------------

struct WktNode {
  std::string keyword;  ///< upper case
  std::vector<std::string> texts;    ///< quoted strings and bare words, in order
  std::vector<double> numbers;       ///< numbers, in order
  std::vector<std::unique_ptr<WktNode>> children;
};

class WktParser {
 public:
  explicit WktParser(const std::string& s) : s_(s) {}
  /// The top-level nodes (a file may hold one, or a few separated by spaces / commas).
  std::vector<std::unique_ptr<WktNode>> parseAll() {
    std::vector<std::unique_ptr<WktNode>> out;
    while (skipSpace(), i_ < s_.size() && s_[i_] != '\0') {
      if (s_[i_] == ',') { ++i_; continue; }
      auto n = node(0);
      if (!n) break;
      out.push_back(std::move(n));
      if (out.size() > 64) break;
    }
    return out;
  }

 private:
  void skipSpace() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  std::string word() {
    const size_t b = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_' || s_[i_] == '.' ||
                              s_[i_] == '-' || s_[i_] == '+'))
      ++i_;
    return s_.substr(b, i_ - b);
  }
  std::unique_ptr<WktNode> node(int depth) {
    if (depth > 32) throw Error("OGC WKT nested deeper than 32 levels");
    skipSpace();
    std::string kw = word();
    if (kw.empty()) throw Error("OGC WKT: expected a keyword at byte " + std::to_string(i_));
    skipSpace();
    if (i_ >= s_.size() || (s_[i_] != '[' && s_[i_] != '('))
      throw Error("OGC WKT: expected '[' after " + kw.substr(0, 40));
    const char close = s_[i_] == '[' ? ']' : ')';
    ++i_;
    auto n = std::make_unique<WktNode>();
    for (char& c : kw) c = char(std::toupper(static_cast<unsigned char>(c)));
    n->keyword = kw;
    for (;;) {
      skipSpace();
      if (i_ >= s_.size()) throw Error("OGC WKT: " + kw.substr(0, 40) + "[ is not closed");
      const char c = s_[i_];
      if (c == close) { ++i_; return n; }
      if (c == ',') { ++i_; continue; }
      if (c == '"') {
        std::string t;
        for (++i_;; ++i_) {
          if (i_ >= s_.size()) throw Error("OGC WKT: a quoted string is not closed");
          if (s_[i_] == '"') {
            if (i_ + 1 < s_.size() && s_[i_ + 1] == '"') { t += '"'; ++i_; continue; }
            ++i_;
            break;
          }
          t += s_[i_];
        }
        n->texts.push_back(t);
        continue;
      }
      const size_t at = i_;
      std::string w = word();
      if (w.empty()) throw Error("OGC WKT: unexpected character at byte " + std::to_string(at));
      skipSpace();
      if (i_ < s_.size() && (s_[i_] == '[' || s_[i_] == '(')) {
        i_ = at;
        n->children.push_back(node(depth + 1));
        continue;
      }
      char* end = nullptr;
      const double v = std::strtod(w.c_str(), &end);
      if (end && *end == '\0') n->numbers.push_back(v);
      else n->texts.push_back(w);
    }
  }

  const std::string& s_;
  size_t i_ = 0;
};

bool isOneOf(const std::string& k, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (k == n) return true;
  return false;
}

/// The first node (depth first, `n` itself included) whose keyword is one of `names`, not
/// descending into nodes named in `skip`.
const WktNode* find(const WktNode& n, std::initializer_list<const char*> names,
                    std::initializer_list<const char*> skip = {}) {
  if (isOneOf(n.keyword, names)) return &n;
  for (const auto& c : n.children) {
    if (isOneOf(c->keyword, skip)) continue;
    if (const WktNode* f = find(*c, names, skip)) return f;
  }
  return nullptr;
}

/// The length unit of a CRS node: a direct UNIT / LENGTHUNIT child (WKT 1, and WKT 2's CS-wide
/// unit), else the first axis's LENGTHUNIT (WKT 2). The base CRS and the conversion (whose
/// parameters carry their own units) are not searched.
LengthUnit crsUnit(const WktNode& crs) {
  auto unitOf = [](const WktNode& u) -> LengthUnit {
    if (u.numbers.empty() || !(u.numbers[0] > 0) || !std::isfinite(u.numbers[0])) return {};
    return unitOfSize(u.numbers[0], u.texts.empty() ? "" : u.texts[0]);
  };
  for (const auto& c : crs.children)
    if (isOneOf(c->keyword, {"UNIT", "LENGTHUNIT"})) return unitOf(*c);
  for (const auto& c : crs.children)
    if (c->keyword == "AXIS")
      for (const auto& u : c->children)
        if (isOneOf(u->keyword, {"UNIT", "LENGTHUNIT"})) return unitOf(*u);
  return {};
}

}  // namespace

LengthUnit unitFromEpsg(int code) {
  switch (code) {
    case 9001: return {"m", 1.0};
    case 9002: return {"ft", kFoot};
    case 9003: return {"us-ft", kUsFoot};
    case 9005: return {"Clarke's foot", 0.3047972654};
    case 9031: return {"German legal metre", 1.0000135965};
    case 9036: return {"km", 1000.0};
    case 9070: return {"British foot (1865)", 0.30480083333333};
    case 9080: return {"Indian foot", 0.30479951024815};
    case 9095: return {"British foot (1936)", 0.3048007491};
    default: return {};
  }
}

CloudUnits unitsFromGeoKeys(const std::vector<uint16_t>& keys, const std::vector<double>& doubles) {
  CloudUnits u;
  if (keys.size() < 4) {
    u.note = "GeoTIFF key directory of " + std::to_string(keys.size()) + " words (at least 4)";
    return u;
  }
  const size_t n = std::min<size_t>(keys[3], (keys.size() - 4) / 4);
  int model = 0, projected = 0, linear = 0, vertical = 0;
  double linear_size = 0;
  for (size_t k = 0; k < n; ++k) {
    const uint16_t* e = &keys[4 + 4 * k];
    const uint16_t id = e[0], loc = e[1], value = e[3];
    auto shortValue = [&]() { return loc == 0 ? int(value) : -1; };
    switch (id) {
      case 1024: model = shortValue(); break;
      case 3072: projected = shortValue(); break;
      case 3076: linear = shortValue(); break;
      case 4099: vertical = shortValue(); break;
      case 3077:
        if (loc == 34736 && value < doubles.size()) linear_size = doubles[value];
        break;
      default: break;
    }
  }
  std::string src;
  if (linear == 32767 && linear_size > 0 && std::isfinite(linear_size)) {
    u.horizontal = unitOfSize(linear_size, "");
    src = "GeoTIFF ProjLinearUnitSizeGeoKey " + std::to_string(linear_size) + " m";
  } else if (linear > 0) {
    u.horizontal = unitFromEpsg(linear);
    if (u.horizontal.known()) src = "GeoTIFF ProjLinearUnitsGeoKey " + std::to_string(linear);
    else u.note = "GeoTIFF ProjLinearUnitsGeoKey " + std::to_string(linear) + " is not a length unit terramap knows";
  } else if (projected > 0 && projected < 32767 && metreProjectedCrs(projected)) {
    u.horizontal = {"m", 1.0};
    src = "GeoTIFF ProjectedCSTypeGeoKey EPSG:" + std::to_string(projected) + " (a CRS in metres)";
  } else if (projected > 0 && projected < 32767) {
    u.note = "GeoTIFF ProjectedCSTypeGeoKey EPSG:" + std::to_string(projected) +
             " without ProjLinearUnitsGeoKey: its unit is not in terramap's table";
  } else if (model == 2) {
    u.geographic = true;
    u.note = "GeoTIFF GTModelTypeGeoKey 2: a geographic CRS, x y are degrees";
  }
  if (vertical > 0) {
    u.vertical = unitFromEpsg(vertical);
    if (u.vertical.known()) src += (src.empty() ? "" : ", ") + std::string("VerticalUnitsGeoKey ") + std::to_string(vertical);
    else if (u.note.empty()) u.note = "GeoTIFF VerticalUnitsGeoKey " + std::to_string(vertical) + " is not a length unit terramap knows";
  }
  u.source = src;
  return u;
}

CloudUnits unitsFromWkt(const std::string& wkt) {
  CloudUnits u;
  std::vector<std::unique_ptr<WktNode>> roots;
  try {
    roots = WktParser(wkt).parseAll();
  } catch (const Error& e) {
    u.note = e.what();
    return u;
  }
  const WktNode* projected = nullptr;
  const WktNode* vertical = nullptr;
  const WktNode* geographic = nullptr;
  for (const auto& r : roots) {
    if (!projected) projected = find(*r, {"PROJCS", "PROJCRS", "PROJECTEDCRS"});
    if (!vertical) vertical = find(*r, {"VERT_CS", "VERTCRS", "VERTICALCRS"}, {"PROJCS", "PROJCRS", "PROJECTEDCRS"});
    if (!geographic) geographic = find(*r, {"GEOGCS", "GEOGCRS", "GEOGRAPHICCRS", "GEODCRS", "GEODETICCRS"});
  }
  std::string src;
  if (projected) {
    u.horizontal = crsUnit(*projected);
    if (u.horizontal.known()) src = "OGC WKT " + projected->keyword + " unit";
    else u.note = "OGC WKT " + projected->keyword + " has no length unit";
  } else if (geographic) {
    u.geographic = true;
    u.note = "OGC WKT " + geographic->keyword + ": a geographic CRS, x y are degrees";
  } else {
    u.note = "OGC WKT names no projected CRS";
  }
  if (vertical) {
    u.vertical = crsUnit(*vertical);
    if (u.vertical.known()) src += (src.empty() ? "OGC WKT " : ", ") + vertical->keyword + " unit";
  }
  u.source = src;
  return u;
}

}  // namespace terramap::io::detail
