#pragma once
// Internal: the one PLY header parser of terramap, shared by the cloud reader (cloud_io.cpp) and
// the mesh reader (mesh.cpp), and the value types both PCD and PLY use.
//
// PLY 1.0 headers: "ply", one "format ascii|binary_little_endian|binary_big_endian 1.0" line,
// "element NAME COUNT" lines each followed by its "property TYPE NAME" / "property list CTYPE
// TYPE NAME" lines, "comment" and "obj_info" lines (PCL's num_cols / num_rows kept), and
// "end_header". Refused: anything else, an element before the format line, two elements or two
// properties of one element with the same name, a float list count type, a header without its
// end_header line. Every message is one line: FileError(path, "not a valid PLY file (<why>)").
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace terramap::io::detail {

/// The value types of PCD fields and PLY properties (PLY has no bool, int64 or uint64).
enum class Ty : uint8_t { Bool, I8, U8, I16, U16, I32, U32, I64, U64, F32, F64 };

inline size_t tySize(Ty t) {
  switch (t) {
    case Ty::Bool:
    case Ty::I8:
    case Ty::U8:
      return 1;
    case Ty::I16:
    case Ty::U16:
      return 2;
    case Ty::I32:
    case Ty::U32:
    case Ty::F32:
      return 4;
    case Ty::I64:
    case Ty::U64:
    case Ty::F64:
      return 8;
  }
  return 0;
}

inline const char* tyName(Ty t) {
  switch (t) {
    case Ty::Bool:
      return "bool";
    case Ty::I8:
      return "int8";
    case Ty::U8:
      return "uint8";
    case Ty::I16:
      return "int16";
    case Ty::U16:
      return "uint16";
    case Ty::I32:
      return "int32";
    case Ty::U32:
      return "uint32";
    case Ty::I64:
      return "int64";
    case Ty::U64:
      return "uint64";
    case Ty::F32:
      return "float32";
    case Ty::F64:
      return "float64";
  }
  return "?";
}

inline bool isFloatTy(Ty t) { return t == Ty::F32 || t == Ty::F64; }

/// A token or line quoted for a one-line error message: cut at 40 characters, control and
/// non-ASCII bytes shown as '?'.
inline std::string quote(std::string_view s) {
  std::string t = "'";
  for (size_t i = 0; i < s.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    t += (c < 0x20 || c >= 0x7f) ? '?' : char(c);
  }
  if (s.size() > 40) t += "...";
  return t + "'";
}

/// A name from the file for a message, unquoted: as quote() without the quotes.
inline std::string printable(std::string_view s) {
  const std::string q = quote(s);
  return q.substr(1, q.size() - 2);
}


enum class PlyFormat { Ascii, BinaryLE, BinaryBE };

struct PlyProperty {
  std::string name;
  Ty type = Ty::F32;
  bool list = false;
  Ty count_type = Ty::U8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
  bool have_cols = false, have_rows = false;
  uint64_t cols = 0, rows = 0;  ///< obj_info num_cols / num_rows (PCL's organized clouds)
  std::vector<std::string> comments;  ///< the text after "comment " of each comment line
  size_t data_idx = 0;      ///< offset of the first byte after "end_header\n"
  size_t header_lines = 0;  ///< lines up to and including end_header
};

/// Throws FileError(path, "not a valid PLY file (<why>)").
[[noreturn]] void badPly(const std::string& path, const std::string& why);

/// Parses the header at the start of `file`; throws FileError(path, "not a valid PLY file (...)").
PlyHeader parsePlyHeader(const std::string& path, std::string_view file);

}  // namespace terramap::io::detail
