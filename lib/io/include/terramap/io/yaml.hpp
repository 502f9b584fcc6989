#pragma once
// The one YAML reader of terramap (calibration YAML, RELLIS transforms.yaml, pipeline files):
// yaml-cpp's parser plus what it lacks against hostile input. yaml-cpp is not included here:
// callers that walk the YAML::Node include <yaml-cpp/yaml.h> themselves.
#include <cstddef>
#include <string>

namespace YAML {
class Node;
}

namespace terramap::io {

/// Nesting limit of loadYaml (maps and lists inside each other).
constexpr int kYamlMaxDepth = 64;

/// Parses `text`, the contents of `path`, as one YAML document (an empty text gives a null node).
/// Refused with FileError(path, "line L: problem") (the line when one is known):
///  - not valid YAML ("not valid YAML: ...");
///  - more than one document, or text after the first that is not one (yaml-cpp would read the
///    first and silently drop the rest: trailing garbage after a JSON object passed);
///  - aliases that expand the document to more nodes than 10000 + 4 per byte of text: a "billion
///    laughs" (nested *alias lists) is a few hundred bytes that every walk of the tree would take
///    billions of steps to visit. Without aliases a document never comes near the bound;
///  - nesting deeper than kYamlMaxDepth;
///  - a map key given twice anywhere ("duplicate key intrinsics.fx (given twice)"): yaml-cpp
///    keeps both entries and node[key] silently returns one of them.
/// The walks callers make of the returned tree are bounded by the same node count. A scalar's
/// Tag() is "?" when it was written plain (a number), "!" when quoted (a string: "640").
YAML::Node loadYaml(const std::string& text, const std::string& path);

}  // namespace terramap::io
