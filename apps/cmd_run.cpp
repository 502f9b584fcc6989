// terramap run PIPELINE.yaml: a chain of commands over a set of items (scans, frames), declared
// in a file. A stage is a command; its keys are the command's own flags (the same key tables:
// `ground_above` in a stage is `--ground-above`), so a key means one thing everywhere.
#include <glob.h>
#include <unistd.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "batch.hpp"
#include "batch_args.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/bag.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/ros_messages.hpp"
#include "terramap/io/yaml.hpp"

namespace terramap::app {

namespace {

namespace fs = std::filesystem;

/// Keys of a stage that belong to the run, not to one item's command (a pipeline file cannot
/// give itself --allow-outside).
const std::set<std::string> kRunOnly = {"jobs", "shard", "no-resume", "allow-outside", "help"};

/// The output flag `key` of a stage's command (command_list.hpp), or nullptr: an input.
const CommandOutput* outputKey(const CommandSpec& stage, const std::string& key) {
  for (const CommandOutput& k : stage.outputs)
    if (key == k.flag) return &k;
  return nullptr;
}

/// A `model` key may name a shipped model as well as a file (resolveModelPath).
bool isModelNameKey(const std::string& key) { return key == "model"; }

struct Value {
  std::vector<std::string> values;  ///< one, or several for a repeatable option
  int line = 0;
};

struct Stage {
  const CommandSpec* cmd = nullptr;
  int line = 0;
  std::vector<std::pair<std::string, Value>> keys;  ///< flag name (with '-') -> value, in file order
  std::vector<std::string> positional_keys;          ///< key names of the command's positionals
};

struct Pipeline {
  std::string path, folder;    ///< the file, and its folder (absolute)
  std::string item_name;       ///< e.g. "scan"
  std::string item_pattern;    ///< absolute (a bag item: the bag)
  std::string item_topic;      ///< a bag item's topic ("" for files): one item a message
  int item_line = 0;
  std::vector<std::pair<std::string, Value>> vars;  ///< absolute templates
  std::string output_dir;      ///< absolute
  std::vector<Stage> stages;
};

[[noreturn]] void fail(const std::string& path, int line, const std::string& what) {
  throw FileError(path, (line > 0 ? "line " + std::to_string(line) + ": " : std::string()) + cleanText(what));
}

int lineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

std::string scalar(const Pipeline& P, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar()) fail(P.path, lineOf(n), what + " must be a single value");
  return n.Scalar();
}

/// Map entries in file order; duplicate keys are errors.
std::vector<std::pair<YAML::Node, YAML::Node>> entries(const Pipeline& P, const YAML::Node& map,
                                                       const std::string& what) {
  if (!map.IsMap()) fail(P.path, lineOf(map), what + " must be a mapping (key: value lines)");
  std::vector<std::pair<YAML::Node, YAML::Node>> v;
  std::set<std::string> seen;
  for (auto it = map.begin(); it != map.end(); ++it) {
    const std::string k = scalar(P, it->first, "a key");
    if (!seen.insert(k).second) fail(P.path, lineOf(it->first), what + ": key '" + k + "' given twice");
    v.emplace_back(it->first, it->second);
  }
  return v;
}

/// Names used as {name} in `s`; an unclosed '{' or a lone '}' is an error (it would be taken
/// literally: one name for every item).
std::vector<std::string> placeholders(const Pipeline& P, int line, const std::string& s) {
  std::vector<std::string> v;
  size_t from = 0;
  for (size_t a = s.find_first_of("{}"); a != std::string::npos; a = s.find_first_of("{}", from)) {
    if (s[a] == '}') fail(P.path, line, "'" + s + "': a '}' without '{'");
    const size_t b = s.find_first_of("{}", a + 1);
    if (b == std::string::npos || s[b] == '{') fail(P.path, line, "'" + s + "': a '{' without '}'");
    v.push_back(s.substr(a + 1, b - a - 1));
    from = b + 1;
  }
  return v;
}

std::string substitute(std::string s, const std::map<std::string, std::string>& vars) {
  for (const auto& kv : vars) {
    const std::string key = "{" + kv.first + "}";
    for (size_t p = s.find(key); p != std::string::npos; p = s.find(key, p + kv.second.size()))
      s.replace(p, key.size(), kv.second);
  }
  return s;
}

std::string absoluteFrom(const std::string& folder, const std::string& p) {
  if (p.empty() || fs::path(p).is_absolute()) return p;
  return (fs::path(folder) / p).lexically_normal().string();
}

std::string stageNames() {
  std::string s;
  for (const auto& c : commands())
    if (c.stage) s += (s.empty() ? "" : ", ") + std::string(c.name);
  return s;
}

Pipeline parsePipeline(const std::string& path, const std::string& output_override) {
  Pipeline P;
  P.path = path;
  const std::string text = io::readTextFile(path);
  P.folder = fs::absolute(fs::path(path)).parent_path().lexically_normal().string();
  const YAML::Node root = io::loadYaml(text, path);  // refuses duplicate keys, alias bombs, deep nesting
  if (!root.IsMap()) fail(path, 0, "a pipeline file is a mapping with terramap_pipeline, items, stages");
  std::set<std::string> defined = {"stem", "name", "item"};
  bool have_version = false, have_items = false, have_stages = false;
  for (const auto& kv : entries(P, root, "the pipeline")) {
    const std::string key = kv.first.Scalar();
    const int line = lineOf(kv.first);
    if (key == "terramap_pipeline") {
      if (scalar(P, kv.second, key) != "1")
        fail(path, line, "terramap_pipeline " + kv.second.Scalar() + ", this build reads version 1");
      have_version = true;
    } else if (key == "items") {
      const auto e = entries(P, kv.second, "items");
      if (e.size() != 1) fail(path, line, "items takes one NAME: PATTERN line (e.g. scan: scans/*.bin)");
      P.item_name = e[0].first.Scalar();
      P.item_line = lineOf(e[0].first);
      if (e[0].second.IsMap()) {
        // A bag topic: items: {scan: {bag: drive.bag, topic: /velodyne_points}}, one item a message.
        std::string bag, topic;
        for (const auto& b : entries(P, e[0].second, "items: " + P.item_name)) {
          const std::string k = b.first.Scalar();
          if (k == "bag") bag = scalar(P, b.second, "items: " + P.item_name + ": bag");
          else if (k == "topic") topic = scalar(P, b.second, "items: " + P.item_name + ": topic");
          else fail(path, lineOf(b.first), "unknown key '" + k + "' in items: " + P.item_name + " (a bag item: {bag: FILE, topic: T})");
        }
        if (bag.empty() || topic.empty()) fail(path, P.item_line, "items: " + P.item_name + ": a bag item needs bag: and topic:");
        P.item_pattern = absoluteFrom(P.folder, bag);
        P.item_topic = topic;
        for (const char* v : {"bag", "topic", "message", "index", "stamp"}) defined.insert(v);
      } else {
        P.item_pattern = absoluteFrom(P.folder, scalar(P, e[0].second, "items: " + P.item_name));
      }
      defined.insert(P.item_name);
      have_items = true;
    } else if (key == "vars") {
      for (const auto& v : entries(P, kv.second, "vars")) {
        Value val;
        val.line = lineOf(v.first);
        val.values.push_back(absoluteFrom(P.folder, scalar(P, v.second, "vars: " + v.first.Scalar())));
        P.vars.emplace_back(v.first.Scalar(), val);
      }
    } else if (key == "output_dir") {
      P.output_dir = scalar(P, kv.second, key);
      if (P.output_dir.empty()) fail(path, line, "output_dir is empty");
    } else if (key == "stages") {
      if (!kv.second.IsSequence() || kv.second.size() == 0)
        fail(path, line, "stages must be a list of '- COMMAND: {key: value, ...}' entries");
      for (const YAML::Node& sn : kv.second) {
        const auto se = entries(P, sn, "a stage");
        if (se.size() != 1) fail(path, lineOf(sn), "a stage is one 'COMMAND:' with its keys below it");
        Stage st;
        st.line = lineOf(se[0].first);
        const std::string name = se[0].first.Scalar();
        st.cmd = findCommand(name);
        if (st.cmd && !st.cmd->stage) st.cmd = nullptr;
        if (!st.cmd) fail(path, st.line, "unknown stage '" + name + "' (stages: " + stageNames() + ")");
        const cli::Args args = st.cmd->args();
        for (const auto& p : args.positionalNames()) {
          std::string k = p;
          for (char& c : k) c = char(std::tolower(static_cast<unsigned char>(c)));
          st.positional_keys.push_back(k);
        }
        if (!se[0].second.IsNull()) {
          for (const auto& kv2 : entries(P, se[0].second, "stage " + name)) {
            std::string k = kv2.first.Scalar();
            const int kline = lineOf(kv2.first);
            std::string flag = k;
            for (char& c : flag)
              if (c == '_') c = '-';
            const bool positional =
                std::find(st.positional_keys.begin(), st.positional_keys.end(), k) != st.positional_keys.end();
            if (!positional && (!args.knows(flag) || kRunOnly.count(flag))) {
              std::string keys;
              for (const auto& p : st.positional_keys) keys += (keys.empty() ? "" : ", ") + p;
              for (const auto& n : args.names())
                if (!kRunOnly.count(n)) {
                  std::string u = n;
                  for (char& c : u)
                    if (c == '-') c = '_';
                  keys += (keys.empty() ? "" : ", ") + u;
                }
              fail(path, kline, "stage " + name + " has no key '" + k + "' (keys: " + keys + ")");
            }
            Value val;
            val.line = kline;
            if (kv2.second.IsSequence()) {
              if (positional || !args.isRepeatable(flag))
                fail(path, kline, "stage " + name + ": '" + k + "' takes one value, not a list");
              for (const YAML::Node& x : kv2.second) val.values.push_back(scalar(P, x, k));
            } else {
              const std::string v = scalar(P, kv2.second, k);
              if (!positional && args.isFlag(flag) && v != "true" && v != "false")
                fail(path, kline, "stage " + name + ": '" + k + "' is a switch: true or false, got '" + v + "'");
              val.values.push_back(v);
            }
            st.keys.emplace_back(positional ? k : flag, val);
          }
        }
        P.stages.push_back(st);
      }
      have_stages = true;
    } else {
      fail(path, line, "unknown key '" + key + "' (keys: terramap_pipeline, items, vars, output_dir, stages)");
    }
  }
  if (!have_version) fail(path, 0, "missing 'terramap_pipeline: 1'");
  if (!have_items) fail(path, 0, "missing 'items:' (e.g. items: {scan: scans/*.bin})");
  if (!have_stages) fail(path, 0, "missing 'stages:'");
  // Placeholders: vars may use the item names and earlier vars; stages any of them.
  for (const auto& v : P.vars) {
    for (const auto& n : placeholders(P, v.second.line, v.second.values[0]))
      if (!defined.count(n)) fail(path, v.second.line, "vars: {" + n + "} is not defined above it");
    if (!defined.insert(v.first).second) fail(path, v.second.line, "vars: '" + v.first + "' is already defined");
  }
  for (const auto& st : P.stages)
    for (const auto& kv : st.keys)
      for (const auto& x : kv.second.values)
        for (const auto& n : placeholders(P, kv.second.line, x))
          if (!defined.count(n)) fail(path, kv.second.line, "{" + n + "} is not defined (items, vars, stem, name)");
  if (!output_override.empty()) P.output_dir = output_override;
  if (P.output_dir.empty()) P.output_dir = "out/" + fs::path(path).stem().string();
  P.output_dir = io::normalizeFolder(P.output_dir);
  return P;
}

/// One item: its input file, its id and the variables it defines beyond {NAME}, {stem}, {name}.
struct ItemSource {
  std::string file, id;
  std::map<std::string, std::string> vars;
};

/// The messages of a bag item's topic: {NAME} and {bag} the bag, {topic}, {message} the rank,
/// {index} and {stem} the rank in 6 digits, {stamp} the header stamp in ns (read only when a stage
/// or var uses it).
std::vector<ItemSource> bagItems(const Pipeline& P, bool want_stamps) {
  std::unique_ptr<io::Bag> bag;
  try {
    bag = io::openBag(P.item_pattern);
  } catch (const FileError& e) {
    fail(P.path, P.item_line, "items: " + P.item_name + ": " + e.what());
  }
  io::requireTopic(*bag, P.item_topic, {}, "items: " + P.item_name);  // any type: the stage reads it
  const size_t n = bag->messageCount(P.item_topic);
  const std::vector<uint64_t> stamps = want_stamps ? io::topicHeaderStamps(*bag, P.item_topic) : std::vector<uint64_t>();
  std::vector<ItemSource> out;
  for (size_t i = 0; i < n; ++i) {
    char id[32];
    std::snprintf(id, sizeof id, "%06zu", i);
    ItemSource s;
    s.file = P.item_pattern;
    s.id = id;
    s.vars = {{"bag", P.item_pattern}, {"topic", P.item_topic}, {"message", std::to_string(i)}, {"index", id}, {"stem", id},
              {"name", id}, {"item", id}};
    if (want_stamps && i < stamps.size()) s.vars["stamp"] = std::to_string(stamps[i]);
    out.push_back(std::move(s));
  }
  return out;
}

/// Files matching an absolute pattern (glob in the file-name part, or a folder: its files).
std::vector<std::string> matchItems(const Pipeline& P) {
  std::vector<std::string> out;
  std::error_code ec;
  if (fs::is_directory(P.item_pattern, ec)) {
    // Every file of the folder, in io::listFiles' order (natural, hidden files left out).
    for (const std::string& name : io::listFiles(P.item_pattern, {})) out.push_back((fs::path(P.item_pattern) / name).string());
  } else {
    glob_t g;
    if (::glob(P.item_pattern.c_str(), 0, nullptr, &g) == 0)
      for (size_t i = 0; i < g.gl_pathc; ++i)
        if (fs::is_regular_file(g.gl_pathv[i], ec)) out.push_back(g.gl_pathv[i]);
    ::globfree(&g);
    // The glob is in the file-name part: one folder, so the same order as a folder's.
    std::sort(out.begin(), out.end(), [](const std::string& a, const std::string& b) {
      return io::naturalLess(fs::path(a).filename().string(), fs::path(b).filename().string());
    });
  }
  if (out.empty()) fail(P.path, P.item_line, "items: '" + P.item_pattern + "' matches no file");
  return out;
}

/// The command words of every stage of one item.
std::vector<std::vector<std::string>> itemWords(const Pipeline& P, const std::map<std::string, std::string>& vars) {
  std::vector<std::vector<std::string>> all;
  for (const Stage& st : P.stages) {
    std::vector<std::string> w;
    for (const auto& pk : st.positional_keys)
      for (const auto& kv : st.keys)
        if (kv.first == pk) w.push_back(substitute(kv.second.values[0], vars));
    for (const auto& kv : st.keys) {
      if (std::find(st.positional_keys.begin(), st.positional_keys.end(), kv.first) != st.positional_keys.end())
        continue;
      const cli::Args args = st.cmd->args();
      if (args.isFlag(kv.first)) {
        if (kv.second.values[0] == "true") w.push_back("--" + kv.first);
        continue;
      }
      for (const auto& v : kv.second.values) w.push_back("--" + kv.first + "=" + substitute(v, vars));
    }
    all.push_back(w);
  }
  return all;
}

std::string effectiveYaml(const Pipeline& P) {
  std::ostringstream o;
  o << "# effective configuration of terramap run " << P.path << "\n";
  o << "terramap_pipeline: 1\n";
  o << "source: " << fs::absolute(P.path).lexically_normal().string() << "\n";
  o << "output_dir: " << P.output_dir << "\n";
  if (P.item_topic.empty()) o << "items:\n  " << P.item_name << ": " << P.item_pattern << "\n";
  else o << "items:\n  " << P.item_name << ": {bag: " << P.item_pattern << ", topic: " << P.item_topic << "}\n";
  if (!P.vars.empty()) {
    o << "vars:\n";
    for (const auto& v : P.vars) o << "  " << v.first << ": " << v.second.values[0] << "\n";
  }
  o << "stages:\n";
  for (const Stage& st : P.stages) {
    o << "  - " << st.cmd->name << ":\n";
    for (const auto& kv : st.keys) {
      std::string k = kv.first;
      for (char& c : k)
        if (c == '-') c = '_';
      if (kv.second.values.size() == 1) {
        o << "      " << k << ": \"" << kv.second.values[0] << "\"\n";
      } else {
        o << "      " << k << ":\n";
        for (const auto& v : kv.second.values) o << "        - \"" << v << "\"\n";
      }
    }
  }
  return o.str();
}

}  // namespace

cli::Args runArgs() {
  cli::Args a("run", "PIPELINE.yaml [--jobs N] [--shard K/N] [--output-dir D] [--allow-outside]",
              "Runs a chain of commands (stages) over a set of items, as declared in PIPELINE.yaml:\n"
              "  terramap_pipeline: 1\n"
              "  items: {scan: ../scans/*.bin}         # one item per matching file (or every file of a folder)\n"
              "  # or a bag topic, one item a message: items: {scan: {bag: drive.bag, topic: /velodyne_points}},\n"
              "  # defining {bag}, {topic}, {message} (its rank), {index} = {stem} (6 digits), {stamp} (ns):\n"
              "  #   - ground: {input: \"{bag}\", topic: \"{topic}\", message: \"{message}\", output: \"{index}.label\"}\n"
              "  vars: {image: ../images/{stem}.jpg}   # more input paths per item ({stem}, {name}, items, vars)\n"
              "  output_dir: out/run                   # the stages run in this folder\n"
              "  stages:\n"
              "    - ground: {input: \"{scan}\", output: \"{stem}.label\", ground_above: 0.3}\n"
              "A stage's keys are its command's flags ('_' or '-'), its positional argument by name\n"
              "(ground: input; simulate: scene), switches take true / false, repeatable flags a list.\n"
              "Relative paths of items and vars are relative to the pipeline file; everything a stage\n"
              "names is relative to output_dir. Unknown stages and keys, undefined {names} and items\n"
              "that match nothing are errors naming the file and line, found before anything runs; so\n"
              "are an item's output that is an input of any item or another output (of any item), and\n"
              "an output outside output_dir (absolute, '..', a symbolic link out), unless --allow-outside.\n"
              "Every item runs in a worker process (--jobs), its output in OUTPUT_DIR/logs/ITEM.log;\n"
              "a finished item is skipped by the next run while its stages and the sizes and times of\n"
              "its inputs and outputs are the same (resume); --shard K/N runs a deterministic share.\n"
              "Writes OUTPUT_DIR/run.yaml (the effective configuration).");
  a.positional("PIPELINE", "pipeline file (.yaml)");
  a.option("output-dir", "D", "overrides the file's output_dir");
  a.flag("dry-run", "check the file and list the items' command lines; run nothing");
  addBatchOptions(a);
  return a;
}

int cmdRun(int argc, char** argv) {
  cli::Args a = runArgs();
  if (!a.parse(argc, argv)) return 0;
  BatchOptions bo = batchOptions(a);
  const std::string path = a.positionals()[0];
  if (a.has("output-dir") && a.str("output-dir").empty()) throw cli::UsageError("--output-dir is empty");
  const Pipeline P = parsePipeline(path, a.str("output-dir"));
  std::vector<ItemSource> sources;
  if (!P.item_topic.empty()) {
    bool stamps = false;  // {stamp} anywhere in the stages or vars: each message's header is read
    for (const Stage& st : P.stages)
      for (const auto& kv : st.keys)
        for (const std::string& v : kv.second.values) stamps |= v.find("{stamp}") != std::string::npos;
    for (const auto& v : P.vars) stamps |= v.second.values[0].find("{stamp}") != std::string::npos;
    sources = bagItems(P, stamps);
  } else {
    for (const std::string& f : matchItems(P)) {
      ItemSource s;
      s.file = f;
      s.id = fs::path(f).stem().string();
      sources.push_back(std::move(s));
    }
  }

  // Every item's variables and command lines, checked before anything runs; and what every item
  // reads and writes (PathPlan): no item's output may replace an input or another output.
  std::vector<BatchItem> items;
  std::set<std::string> ids;
  std::vector<std::vector<std::vector<std::string>>> words_of;
  PathPlan plan;
  plan.input(PathPlan::kNone, path, "the pipeline file");
  plan.output(PathPlan::kNone, (fs::path(P.output_dir) / "run.yaml").string(), "the run's run.yaml (effective configuration)");
  plan.output(PathPlan::kNone, (fs::path(P.output_dir) / ".batch").string(), "the run's marker folder", true);
  plan.output(PathPlan::kNone, (fs::path(P.output_dir) / "logs").string(), "the run's log folder", true);
  std::vector<cli::Args> stage_args;  // each stage's flag table, built once
  for (const Stage& st : P.stages) stage_args.push_back(st.cmd->args());
  /// An output key's value, placed once the stage's inputs are known.
  struct PendingOutput {
    const CommandOutput* key;
    std::string what, value;
    int line;
  };
  for (const ItemSource& src : sources) {
    const std::string& f = src.file;
    const size_t item = items.size();
    std::map<std::string, std::string> vars = {{P.item_name, f},
                                               {"stem", fs::path(f).stem().string()},
                                               {"name", fs::path(f).filename().string()},
                                               {"item", fs::path(f).stem().string()}};
    for (const auto& [k, v] : src.vars) vars[k] = v;
    for (const auto& v : P.vars) {
      const std::string value = substitute(v.second.values[0], vars);
      std::error_code ec;
      if (!fs::exists(value, ec))
        fail(P.path, v.second.line, "vars: " + v.first + " of item " + vars["stem"] + ": " + value + " does not exist");
      vars[v.first] = value;
    }
    const std::string id = src.id;
    if (!ids.insert(id).second) fail(P.path, P.item_line, "items: two files have the name stem '" + id + "'");
    std::vector<std::string> inputs = {f}, outputs;
    plan.input(item, f, "input file (items: " + P.item_name + ")", P.item_line);
    for (const auto& v : P.vars) {
      plan.input(item, vars[v.first], "input (vars: " + v.first + ")", v.second.line);
      if (std::find(inputs.begin(), inputs.end(), vars[v.first]) == inputs.end()) inputs.push_back(vars[v.first]);
    }
    for (size_t k = 0; k < P.stages.size(); ++k) {
      const Stage& st = P.stages[k];
      const cli::Args& args = stage_args[k];
      std::vector<PendingOutput> outs;
      for (const auto& kv : st.keys) {
        std::string yaml_key = kv.first;
        for (char& c : yaml_key)
          if (c == '-') c = '_';
        const std::string what = "stage " + std::to_string(k + 1) + " " + st.cmd->name + " " + yaml_key;
        const bool positional =
            std::find(st.positional_keys.begin(), st.positional_keys.end(), kv.first) != st.positional_keys.end();
        if (!positional && args.isFlag(kv.first)) continue;
        const CommandOutput* ok = positional ? nullptr : outputKey(*st.cmd, kv.first);
        for (const std::string& raw : kv.second.values) {
          const std::string v = substitute(raw, vars);
          if (ok) {
            outs.push_back({ok, what, v, kv.second.line});
            continue;
          }
          // An input: what an earlier stage of this item wrote is its result, not an input.
          std::string in = absoluteFrom(P.output_dir, v);
          if (isModelNameKey(kv.first) && v.find('/') == std::string::npos && !fs::exists(in))
            in = (fs::path(cli::dataDir()) / "models" / (v + ".model")).string();
          if (v.empty() || plan.writes(item, in)) continue;
          plan.input(item, in, what, kv.second.line);
          std::error_code ec;
          if (fs::exists(in, ec) && std::find(inputs.begin(), inputs.end(), in) == inputs.end()) inputs.push_back(in);
        }
      }
      for (const PendingOutput& o : outs) {
        const CommandOutput* ok = o.key;
        const std::string& what = o.what;
        const std::string& v = o.value;
        const int line = o.line;
        if (v.empty()) continue;  // the command says so
        const std::string at = absoluteFrom(P.output_dir, v);
        const std::string why = outsideReason(v, P.output_dir);
        if (!why.empty() && !bo.allow_outside)
          fail(P.path, line, "item " + id + ": " + what + " '" + v + "' is " + at + ", outside output_dir " + P.output_dir +
                                 " (" + why + "); give --allow-outside to write there");
        for (const std::string& suffix : ok->suffixes) {
          plan.output(item, at + suffix, what + (suffix.empty() ? "" : " (" + suffix.substr(suffix[0] == '/') + ")"),
                      ok->tree, line);
          outputs.push_back(at + suffix);
        }
      }
    }
    const auto words = itemWords(P, vars);
    std::string fp = effectiveYaml(P);
    for (const auto& w : words)
      for (const auto& x : w) fp += '\0' + x;
    words_of.push_back(words);
    const std::vector<const CommandSpec*> cmds = [&] {
      std::vector<const CommandSpec*> c;
      for (const Stage& st : P.stages) c.push_back(st.cmd);
      return c;
    }();
    const std::string out_dir = P.output_dir;
    items.push_back({id, fingerprintOf(fp), [cmds, words, out_dir]() {
                       if (::chdir(out_dir.c_str()) != 0) throw FileError(out_dir, "cannot enter the output folder");
                       for (size_t k = 0; k < cmds.size(); ++k) {
                         std::printf("$ terramap %s", cmds[k]->name);
                         for (const auto& w : words[k]) std::printf(" '%s'", w.c_str());
                         std::printf("\n");
                         std::fflush(stdout);
                         int code = 1;
                         try {
                           code = runWords(cmds[k]->run, words[k]);
                         } catch (const cli::UsageError& e) {
                           std::fprintf(stderr, "terramap %s: %s\n", cmds[k]->name, e.what());
                           return 2;
                         } catch (const std::exception& e) {
                           std::fprintf(stderr, "terramap %s: %s\n", cmds[k]->name, e.what());
                           return 1;
                         }
                         if (code != 0) return code;
                       }
                       return 0;
                     },
                     inputs, outputs});
  }
  const PathPlan::Clash clash = plan.clash([&](size_t i) { return items[i].id; });
  if (!clash.message.empty()) fail(P.path, clash.line, clash.message);
  if (a.has("dry-run")) {
    for (size_t i = 0; i < items.size(); ++i)
      for (size_t k = 0; k < P.stages.size(); ++k) {
        std::printf("%s: terramap %s", items[i].id.c_str(), P.stages[k].cmd->name);
        for (const auto& w : words_of[i][k]) std::printf(" '%s'", w.c_str());
        std::printf("\n");
      }
    return 0;
  }
  std::error_code ec;
  fs::create_directories(P.output_dir, ec);
  if (ec) throw FileError(P.output_dir, "cannot create the output folder: " + ec.message());
  io::OutputSet eff;
  const std::string run_yaml = (fs::path(P.output_dir) / "run.yaml").string();
  eff.stage(run_yaml);
  eff.write(run_yaml, [&](const std::string& f) { io::writeTextFile(f, effectiveYaml(P)); });
  eff.commit();
  bo.state_dir = (fs::path(P.output_dir) / ".batch").string();
  bo.log_dir = (fs::path(P.output_dir) / "logs").string();
  bo.label = "run " + fs::path(path).filename().string();
  const BatchSummary s = runBatch(items, bo);
  std::printf("run: %zu items (%s), %zu stages each: %zu run (%zu ok, %zu failed), %zu already done, shard %d/%d, "
              "%d worker%s; %.0f ms -> %s\n",
              s.selected, P.item_name.c_str(), P.stages.size(), s.ok + s.failed, s.ok, s.failed, s.skipped, bo.shard_k,
              bo.shard_n, bo.jobs, bo.jobs == 1 ? "" : "s", s.ms, P.output_dir.c_str());
  for (const std::string& f : s.failures) std::fprintf(stderr, "terramap run: %s (see %s/logs)\n", f.c_str(), P.output_dir.c_str());
  return s.failed ? 1 : 0;
}

}  // namespace terramap::app
