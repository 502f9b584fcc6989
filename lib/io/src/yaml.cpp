// The guarded YAML reader of yaml.hpp.
#include "terramap/io/yaml.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <set>
#include <sstream>
#include <string>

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

struct TooManyEvents {};

/// Counts the documents of the parser's events (the mark of the second), and the events: one a
/// node (an alias is one), so never more than a few per byte; a bound keeps a parser that loops
/// from hanging.
class Events : public YAML::EventHandler {
 public:
  explicit Events(size_t limit) : left_(limit) {}
  YAML::Mark second_document = YAML::Mark::null_mark();

  void OnDocumentStart(const YAML::Mark& m) override {
    if (++documents_ == 2) second_document = m;
    tick();
  }
  void OnDocumentEnd() override { tick(); }
  void OnNull(const YAML::Mark&, YAML::anchor_t) override { tick(); }
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override { tick(); }
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override { tick(); }
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    tick();
  }
  void OnSequenceEnd() override { tick(); }
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    tick();
  }
  void OnMapEnd() override { tick(); }

 private:
  void tick() {
    if (left_-- == 0) throw TooManyEvents{};
  }
  size_t left_;
  int documents_ = 0;
};

}  // namespace

YAML::Node loadYaml(const std::string& text, const std::string& path) {
  const size_t limit = 10000 + 4 * text.size();
  YAML::Node root;
  try {
    // The documents first, from the parser's events: yaml-cpp's Load reads the first and drops
    // the rest unread (trailing garbage would pass), and LoadAll loops on some (a stray ',' after
    // a flow map yields empty documents without end), so at most two are asked for.
    std::istringstream in(text);
    YAML::Parser parser(in);
    Events events(limit);
    if (parser.HandleNextDocument(events) && parser.HandleNextDocument(events))
      throw FileError(path, at(events.second_document) +
                                "text after the end of the document (a second document, or trailing garbage): one document is expected");
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw FileError(path, at(e.mark) + "not valid YAML: " + cleanText(e.msg));
  } catch (const TooManyEvents&) {
    throw FileError(path, "not valid YAML: more than " + std::to_string(limit) + " parser events");
  }
  Guard(path, limit).visit(root, "", 0);
  return root;
}

}  // namespace terramap::io
