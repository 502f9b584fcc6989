// The guarded YAML reader of yaml.hpp.
#include "terramap/io/yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"

namespace terramap::io {

namespace {

std::string at(const YAML::Mark& m) { return m.line >= 0 ? "line " + std::to_string(m.line + 1) + ": " : std::string(); }

/// Visits the document as its readers will (an alias once at every use), at most `budget` nodes.
class Guard {
 public:
  Guard(const std::string& path, size_t limit) : path_(path), limit_(limit), budget_(limit) {}

  void visit(const YAML::Node& n, const std::string& ctx, int depth) {
    if (budget_ == 0)
      throw FileError(path_, "YAML aliases (*name) expand the document to more than " + std::to_string(limit_) +
                                 " nodes: refused (nested aliases, a \"billion laughs\")");
    --budget_;
    if (depth > kYamlMaxDepth)
      throw FileError(path_, at(n.Mark()) + "YAML nested more than " + std::to_string(kYamlMaxDepth) + " levels deep");
    if (n.IsMap()) {
      std::set<std::string> seen;
      for (const auto& kv : n) {
        const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
        const std::string name = ctx.empty() ? k : ctx + "." + k;
        if (kv.first.IsScalar() && !seen.insert(k).second)
          throw FileError(path_, at(kv.first.Mark()) + "duplicate key " + cleanText(name) + " (given twice)");
        visit(kv.first, name, depth + 1);
        visit(kv.second, name, depth + 1);
      }
    } else if (n.IsSequence()) {
      size_t i = 0;
      for (const auto& e : n) visit(e, ctx + "[" + std::to_string(i++) + "]", depth + 1);
    }
  }


 private:
  const std::string& path_;
  const size_t limit_;
  size_t budget_;
};

}  // namespace

YAML::Node loadYaml(const std::string& text, const std::string& path) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    throw FileError(path, at(e.mark) + "not valid YAML: " + cleanText(e.msg));
  }
  if (docs.empty()) return YAML::Node();
  if (docs.size() > 1)
    throw FileError(path, at(docs[1].Mark()) + "a second YAML document (after '---' or '...'): one is expected");
  Guard(path, 10000 + 4 * text.size()).visit(docs[0], "", 0);
  return docs[0];
}

}  // namespace terramap::io
