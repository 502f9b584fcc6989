#include "ply_header.hpp"

#include <string>
#include <unordered_set>

#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"

namespace terramap::io::detail {

void badPly(const std::string& path, const std::string& why) {
  throw FileError(path, "not a valid PLY file (" + why + ")");
}

namespace {

bool plyType(std::string_view s, Ty& t) {
  static const struct {
    const char* name;
    Ty t;
  } kTypes[] = {
      {"char", Ty::I8},   {"uchar", Ty::U8},   {"short", Ty::I16},   {"ushort", Ty::U16},
      {"int", Ty::I32},   {"uint", Ty::U32},   {"float", Ty::F32},   {"double", Ty::F64},
      {"int8", Ty::I8},   {"uint8", Ty::U8},   {"int16", Ty::I16},   {"uint16", Ty::U16},
      {"int32", Ty::I32}, {"uint32", Ty::U32}, {"float32", Ty::F32}, {"float64", Ty::F64}};
  for (const auto& k : kTypes)
    if (s == k.name) {
      t = k.t;
      return true;
    }
  return false;
}

}  // namespace

PlyHeader parsePlyHeader(const std::string& path, std::string_view file) {
  PlyHeader h;
  std::vector<std::string_view> tok;
  size_t pos = 0, line_no = 0;
  bool have_format = false, done = false;
  std::unordered_set<std::string> element_names, prop_names;  // prop_names: of the last element
  while (pos < file.size()) {
    const size_t nl_pos = file.find('\n', pos);
    if (nl_pos == std::string::npos) break;  // every header line ends with '\n'
    const size_t end = nl_pos;
    ++line_no;
    const std::string_view line(file.data() + pos, end - pos);
    pos = nl_pos + 1;
    tok = splitBlankViews(line);
    if (line_no == 1) {
      if (tok.size() != 1 || tok[0] != "ply" || line[0] != 'p')
        badPly(path, "first line is not 'ply'");
      continue;
    }
    if (tok.empty()) continue;
    const std::string_view key = tok[0];
    if (key == "format") {
      if (have_format) badPly(path, "two format lines");
      have_format = true;
      if (tok.size() != 3 || tok[2] != "1.0")
        badPly(path, "format line " + quote(line) + " is not '<type> 1.0'");
      if (tok[1] == "ascii")
        h.format = PlyFormat::Ascii;
      else if (tok[1] == "binary_little_endian")
        h.format = PlyFormat::BinaryLE;
      else if (tok[1] == "binary_big_endian")
        h.format = PlyFormat::BinaryBE;
      else
        badPly(path, "unknown format " + quote(tok[1]));
    } else if (key == "comment") {
      std::string_view text = line.substr(size_t(key.data() + key.size() - line.data()));
      while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
      h.comments.emplace_back(text);
    } else if (key == "obj_info") {
      if (tok.size() >= 2 && (tok[1] == "num_cols" || tok[1] == "num_rows")) {
        const bool c = tok[1] == "num_cols";
        uint64_t v = 0;
        if (tok.size() != 3 || !parseUint64(tok[2], v))
          badPly(path, "obj_info " + std::string(tok[1]) + " needs one non-negative integer");
        if (c ? h.have_cols : h.have_rows)
          badPly(path, "two obj_info " + std::string(tok[1]) + " lines");
        (c ? h.have_cols : h.have_rows) = true;
        (c ? h.cols : h.rows) = v;
      }
    } else if (key == "element") {
      if (!have_format) badPly(path, "element before the format line");
      if (tok.size() != 3)
        badPly(path, "element line " + quote(line) + " is not 'element <name> <count>'");
      PlyElement e;
      e.name = std::string(tok[1]);
      if (!parseUint64(tok[2], e.count))
        badPly(path, "element " + quote(e.name) + " count " + quote(tok[2]) +
                         " is not a non-negative integer");
      if (!element_names.insert(e.name).second) badPly(path, "two elements named " + quote(e.name));
      prop_names.clear();
      h.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (h.elements.empty()) badPly(path, "property before any element");
      PlyProperty p;
      if (tok.size() == 5 && tok[1] == "list") {
        p.list = true;
        if (!plyType(tok[2], p.count_type)) badPly(path, "unknown property type " + quote(tok[2]));
        if (!plyType(tok[3], p.type)) badPly(path, "unknown property type " + quote(tok[3]));
        if (isFloatTy(p.count_type))
          badPly(path, "list " + quote(tok[4]) + " has a float count type " + quote(tok[2]));
        p.name = std::string(tok[4]);
      } else if (tok.size() == 3 && tok[1] != "list") {
        if (!plyType(tok[1], p.type)) badPly(path, "unknown property type " + quote(tok[1]));
        p.name = std::string(tok[2]);
      } else {
        badPly(path,
               "property line " + quote(line) +
                   " is not 'property <type> <name>' or 'property list <type> <type> <name>'");
      }
      PlyElement& e = h.elements.back();
      // Sets, not scans of the names so far: a header of 200 000 properties is refused in
      // linear time.
      if (!prop_names.insert(p.name).second)
        badPly(path, "property " + quote(p.name) + " appears twice in element " + quote(e.name));
      e.props.push_back(std::move(p));
    } else if (key == "end_header") {
      if (tok.size() != 1) badPly(path, "end_header line " + quote(line) + " has more on it");
      done = true;
      break;
    } else {
      badPly(path, "unknown header line " + quote(line));
    }
  }
  if (line_no == 0)
    badPly(path, file.compare(0, 3, "ply") == 0 ? "no end_header line" : "first line is not 'ply'");
  if (!done) badPly(path, "no end_header line");
  if (!have_format) badPly(path, "no format line");
  if (h.have_cols != h.have_rows) badPly(path, "obj_info num_cols and num_rows must come together");
  h.data_idx = pos;
  h.header_lines = line_no;
  return h;
}

}  // namespace terramap::io::detail
