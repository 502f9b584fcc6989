#include "batch.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <algorithm>
#include <map>

#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/io/io.hpp"

namespace terramap::app {

namespace fs = std::filesystem;

void addBatchOptions(cli::Args& a) {
  a.option("jobs", "N", "batch: worker processes", "1");
  a.option("shard", "K/N", "batch: run only the K-th of N deterministic shares of the items (1 <= K <= N)", "1/1");
  a.flag("no-resume", "batch: redo items a previous run finished");
  a.flag("allow-outside", "batch: allow output names that leave the output folder (absolute, '..', or through a symbolic link)");
}

BatchOptions batchOptions(const cli::Args& a) {
  BatchOptions o;
  o.jobs = a.integer("jobs");
  if (o.jobs < 1 || o.jobs > 256) throw cli::UsageError("--jobs must be in 1..256, got " + a.str("jobs"));
  const std::string s = a.str("shard");
  const size_t slash = s.find('/');
  int64_t k = 0, n = 0;
  if (slash == std::string::npos || !parseInt64(s.substr(0, slash), k, 1, 1000000) ||
      !parseInt64(s.substr(slash + 1), n, 1, 1000000) || k > n || s[0] == '+' || s[slash + 1] == '+')
    throw cli::UsageError("--shard takes K/N with 1 <= K <= N, got '" + s + "'");
  o.shard_k = int(k);
  o.shard_n = int(n);
  o.resume = !a.has("no-resume");
  o.allow_outside = a.has("allow-outside");
  return o;
}

std::string fingerprintOf(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char b[20];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

namespace {

/// "dev:inode" of an existing file or folder, "" otherwise.
std::string identityOf(const std::string& p) {
  struct stat st;
  if (::stat(p.c_str(), &st) != 0) return "";
  return std::to_string(static_cast<unsigned long long>(st.st_dev)) + ":" +
         std::to_string(static_cast<unsigned long long>(st.st_ino));
}

}  // namespace

void PathPlan::output(size_t item, const std::string& path, const std::string& what, bool tree, int line) {
  const std::string c = io::resolvedPath(path);
  out_at_[c].push_back(outs_.size());
  outs_.push_back({item, c, what, tree, line});
}

void PathPlan::input(size_t item, const std::string& path, const std::string& what, int line) {
  ins_.push_back({item, io::resolvedPath(path), what, false, line});
}

bool PathPlan::writes(size_t item, const std::string& path) const {
  const fs::path c(io::resolvedPath(path));
  for (fs::path p = c; !p.empty(); p = p.parent_path()) {
    const auto it = out_at_.find(p.string());
    if (it != out_at_.end())
      for (size_t k : it->second)
        if (outs_[k].item == item && (p == c || outs_[k].tree)) return true;
    if (p == p.root_path()) break;
  }
  return false;
}

PathPlan::Clash PathPlan::clash(const std::function<std::string(size_t)>& name) const {
  auto desc = [&](const Use& u) { return u.item == kNone ? u.what : "item " + name(u.item) + "'s " + u.what; };
  // The folder outputs (replaced whole) above `path`, nearest first.
  auto treesOver = [&](const std::string& path, std::vector<size_t>& found) {
    found.clear();
    const fs::path c(path);
    for (fs::path p = c.parent_path(); !p.empty(); p = p.parent_path()) {
      const auto it = out_at_.find(p.string());
      if (it != out_at_.end())
        for (size_t k : it->second)
          if (outs_[k].tree) found.push_back(k);
      if (p == p.root_path()) break;
    }
  };
  std::map<std::string, size_t> out_ids;  // existing outputs by identity
  for (size_t k = 0; k < outs_.size(); ++k) {
    const std::string id = identityOf(outs_[k].path);
    if (!id.empty()) out_ids.emplace(id, k);
  }
  std::vector<size_t> trees;
  // An output that replaces an input.
  for (const Use& in : ins_) {
    const auto at = out_at_.find(in.path);
    if (at != out_at_.end()) {
      const Use& o = outs_[at->second[0]];
      return {desc(o) + " " + o.path + " would replace " + desc(in), o.line};
    }
    treesOver(in.path, trees);
    if (!trees.empty()) {
      const Use& o = outs_[trees[0]];
      if (o.item == kNone) return {desc(in) + " " + in.path + " is inside " + o.what + " " + o.path, in.line};
      return {desc(o) + " " + o.path + " replaces that whole folder, which holds " + desc(in) + " " + in.path, o.line};
    }
    const std::string id = identityOf(in.path);
    const auto same = id.empty() ? out_ids.end() : out_ids.find(id);
    if (same != out_ids.end()) {
      const Use& o = outs_[same->second];
      return {desc(o) + " " + o.path + " is the same file as " + desc(in) + " " + in.path + " (a link)",
              o.line};
    }
  }
  // Two outputs of one file.
  for (size_t k = 0; k < outs_.size(); ++k) {
    const Use& o = outs_[k];
    const std::vector<size_t>& here = out_at_.at(o.path);
    if (here[0] != k) {
      const Use& first = outs_[here[0]];
      return {desc(first) + " and " + desc(o) + " are the same " + (o.tree ? "folder " : "file ") + o.path, o.line};
    }
    treesOver(o.path, trees);
    for (size_t t : trees)
      if (outs_[t].item != o.item || o.item == kNone) {
        const Use& f = outs_[t];
        if (f.item == kNone) return {desc(o) + " " + o.path + " is inside " + f.what + " " + f.path, o.line};
        return {desc(f) + " " + f.path + " replaces that whole folder, which holds " + desc(o) + " " + o.path, f.line};
      }
    const std::string id = identityOf(o.path);
    const auto same = id.empty() ? out_ids.end() : out_ids.find(id);
    if (same != out_ids.end() && same->second != k && outs_[same->second].path != o.path) {
      const Use& f = outs_[same->second];
      return {desc(f) + " " + f.path + " and " + desc(o) + " " + o.path + " are the same file (a link)", o.line};
    }
  }
  return {};
}

std::string outsideReason(const std::string& name, const std::string& base) {
  const fs::path n(name);
  if (n.is_absolute()) return "an absolute name";
  for (const fs::path& part : n)
    if (part == "..") return "a '..' part";
  // A symbolic link on the way (in the folders of the name) that leads outside.
  const fs::path b(io::resolvedPath(base));
  fs::path cur(base);
  const fs::path folders = n.parent_path();
  for (const fs::path& part : folders) {
    if (part == "." || part.empty()) continue;
    cur /= part;
    std::error_code ec;
    if (!fs::is_symlink(cur, ec)) continue;
    const fs::path target(io::resolvedPath(cur.string()));
    const auto rel = target.lexically_relative(b);
    if (rel.empty() || *rel.begin() == "..") return "the symbolic link " + cur.string();
  }
  return "";
}

namespace {

/// One line a file (kind, size, modification time in ns, path), or every file below a folder.
void describeFiles(const std::string& kind, const std::string& path, std::string& out, size_t& budget) {
  if (budget == 0) return;
  --budget;
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    out += kind + " - - " + path + "\n";
    return;
  }
  const long long ns = static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
  if (!S_ISDIR(st.st_mode)) {
    out += kind + " " + std::to_string(static_cast<long long>(st.st_size)) + " " + std::to_string(ns) + " " + path + "\n";
    return;
  }
  out += kind + " dir " + std::to_string(ns) + " " + path + "\n";
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(path, ec), end; !ec && it != end; it.increment(ec)) names.push_back(it->path().string());
  std::sort(names.begin(), names.end());
  for (const std::string& n : names) describeFiles(kind, n, out, budget);
}

/// What the done marker records of the item's files: every input, every output (a folder: each
/// file below it, up to 100000 entries).
std::string filesState(const std::string& kind, const std::vector<std::string>& paths) {
  std::string s;
  size_t budget = 100000;
  for (const std::string& p : paths) describeFiles(kind, p, s, budget);
  return s;
}

std::string lastLine(const std::string& path) {
  std::string text;
  try {
    text = io::readTextFile(path);
  } catch (const Error&) {
    return "(no log)";
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const size_t nl = text.rfind('\n');
  std::string l = nl == std::string::npos ? text : text.substr(nl + 1);
  if (l.size() > 300) l = l.substr(0, 300) + "...";
  return l.empty() ? "(empty log)" : l;
}

std::string fmtDuration(double s) {
  char b[32];
  if (s < 0 || !std::isfinite(s)) return "?";
  if (s < 90) std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 5400) std::snprintf(b, sizeof b, "%.0f min", s / 60);
  else std::snprintf(b, sizeof b, "%.1f h", s / 3600);
  return b;
}

/// Runs one item in this (child) process with stdout and stderr going to `log`; never returns.
[[noreturn]] void childMain(const BatchItem& item, const std::string& log) {
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd >= 0) {
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::close(fd);
  }
  int code = 1;
  try {
    code = item.run();
  } catch (const cli::UsageError& e) {
    std::fprintf(stderr, "terramap: %s: %s\n", item.id.c_str(), e.what());
    code = 2;
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "terramap: %s: %s\n", item.id.c_str(), e.what());
    code = 128 + e.signal();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "terramap: %s: %s\n", item.id.c_str(), e.what());
    code = 1;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  ::_exit(code);
}

}  // namespace

BatchSummary runBatch(const std::vector<BatchItem>& items, const BatchOptions& opt) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  BatchSummary sum;
  sum.total = items.size();
  for (const std::string& d : {opt.state_dir, opt.log_dir}) {
    std::error_code ec;
    fs::create_directories(d, ec);
    if (ec) throw FileError(d, "cannot create the folder: " + ec.message());
  }
  // The share of this run, then the items a previous run finished.
  // A marker holds the item's fingerprint, then the sizes and times of its inputs (as they were
  // when it started) and outputs (as it left them): an item is done while all of them hold.
  std::vector<const BatchItem*> todo;
  std::map<const BatchItem*, std::string> inputs_at_start;
  for (size_t i = 0; i < items.size(); ++i) {
    if (int(i % size_t(opt.shard_n)) != opt.shard_k - 1) continue;
    ++sum.selected;
    const BatchItem& it = items[i];
    const std::string marker = (fs::path(opt.state_dir) / (it.id + ".done")).string();
    const std::string in_state = filesState("in", it.inputs);
    if (opt.resume && fs::exists(marker)) {
      std::string m;
      try {
        m = io::readTextFile(marker);
      } catch (const Error&) {
      }
      if (m == it.fingerprint + "\n" + in_state + filesState("out", it.outputs)) {
        ++sum.skipped;
        continue;
      }
    }
    std::error_code ec;
    fs::remove(marker, ec);  // redone: not finished until it finishes again
    todo.push_back(&it);
    inputs_at_start[&it] = in_state;
  }
  const bool tty = ::isatty(2) == 1;
  std::fprintf(stderr, "%s: %zu items, shard %d/%d: %zu selected, %zu already done, %zu to run on %d worker%s\n",
               opt.label.c_str(), sum.total, opt.shard_k, opt.shard_n, sum.selected, sum.skipped, todo.size(),
               opt.jobs, opt.jobs == 1 ? "" : "s");
  std::fflush(stderr);

  std::map<pid_t, const BatchItem*> running;
  size_t next = 0, finished = 0;
  bool stopping = false;
  int forwarded = 0;
  auto progress = [&](const BatchItem* last, bool ok) {
    const double el = std::chrono::duration<double>(Clock::now() - t0).count();
    const double rate = el > 0 ? double(finished) / el : 0;
    const double left = rate > 0 ? double(todo.size() - finished) / rate : -1;
    char line[512];
    if (tty) {
      const int width = 24;
      const int filled = todo.empty() ? width : int(double(width) * double(finished) / double(todo.size()));
      std::string bar(size_t(filled), '#');
      bar += std::string(size_t(width - filled), '.');
      std::snprintf(line, sizeof line, "\r%s [%s] %zu/%zu, %.2f items/s, %s left, %zu failed   ", opt.label.c_str(),
                    bar.c_str(), finished, todo.size(), rate, fmtDuration(left).c_str(), sum.failed);
    } else {
      // A plain line an item: which, and how far; rate and time left are the terminal bar's.
      std::snprintf(line, sizeof line, "%s: %zu/%zu %s %s\n", opt.label.c_str(), finished, todo.size(),
                    last ? last->id.c_str() : "", ok ? "done" : stopping ? "interrupted" : "FAILED");
    }
    std::fputs(line, stderr);
    std::fflush(stderr);
  };
  while ((!stopping && next < todo.size()) || !running.empty()) {
    if (interruptSignal() != 0 && !stopping) {
      stopping = true;
      forwarded = interruptSignal();
      for (const auto& r : running) ::kill(r.first, forwarded);  // children stop and clean up
    }
    while (!stopping && next < todo.size() && int(running.size()) < opt.jobs) {
      const BatchItem* it = todo[next++];
      const std::string log = (fs::path(opt.log_dir) / (it->id + ".log")).string();
      std::fflush(stdout);
      std::fflush(stderr);
      const pid_t pid = ::fork();
      if (pid < 0) throw Error(std::string("cannot start a worker: ") + std::strerror(errno));
      if (pid == 0) childMain(*it, log);
      running[pid] = it;
    }
    int st = 0;
    const pid_t pid = ::waitpid(-1, &st, WNOHANG);
    if (pid <= 0) {
      struct timespec ts = {0, 20 * 1000 * 1000};
      ::nanosleep(&ts, nullptr);
      continue;
    }
    auto r = running.find(pid);
    if (r == running.end()) continue;
    const BatchItem* it = r->second;
    running.erase(r);
    ++finished;
    const bool ok = WIFEXITED(st) && WEXITSTATUS(st) == 0;
    const std::string log = (fs::path(opt.log_dir) / (it->id + ".log")).string();
    if (ok) {
      ++sum.ok;
      io::writeTextFile((fs::path(opt.state_dir) / (it->id + ".done")).string(),
                        it->fingerprint + "\n" + inputs_at_start[it] + filesState("out", it->outputs));
    } else if (!stopping) {
      ++sum.failed;
      sum.failures.push_back(it->id + ": " +
                             (WIFSIGNALED(st) ? "killed by signal " + std::to_string(WTERMSIG(st)) : lastLine(log)));
    }
    progress(it, ok);
  }
  if (tty) std::fputs("\n", stderr);
  sum.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  if (stopping) {
    // Finished items keep their outputs (and markers); the stopped ones changed nothing.
    if (sum.ok == 0) throw Interrupted(forwarded, "no item finished in this run, no output was changed");
    throw Interrupted(forwarded, std::to_string(sum.ok) + " of " + std::to_string(todo.size()) + " item" +
                                     (todo.size() == 1 ? "" : "s") + " finished and keep their outputs (run again to do the rest); the " +
                                     "interrupted items changed no output");
  }
  return sum;
}

}  // namespace terramap::app

// ---------------------------------------------------------------------------------------------
#include "batch_args.hpp"

namespace terramap::app {

std::vector<std::string> filesIn(const std::string& folder, const std::vector<std::string>& exts) {
  std::vector<std::string> out;  // io::listFiles: natural order, hidden files left out
  for (const std::string& name : io::listFiles(folder, exts)) out.push_back((fs::path(folder) / name).string());
  if (out.empty()) {
    std::string l;
    for (const auto& x : exts) l += (l.empty() ? "" : ", ") + x;
    throw FileError(folder, "holds no " + l + " file");
  }
  return out;
}

std::string expandStem(const std::string& tmpl, const std::string& stem) { return expandVars(tmpl, {{"stem", stem}}); }

std::vector<std::string> argsWithout(const cli::Args& a, const std::vector<std::string>& skip) {
  std::vector<std::string> w;
  for (const std::string& n : a.names()) {
    if (!a.has(n) || std::find(skip.begin(), skip.end(), n) != skip.end()) continue;
    if (a.isFlag(n)) {
      w.push_back("--" + n);
      continue;
    }
    for (const std::string& v : a.all(n)) w.push_back("--" + n + "=" + v);
  }
  return w;
}

int runWords(int (*fn)(int, char**), const std::vector<std::string>& words) {
  std::vector<std::string> copy = words;
  std::vector<char*> argv;
  for (auto& s : copy) argv.push_back(&s[0]);
  argv.push_back(nullptr);
  return fn(int(copy.size()), argv.data());
}

std::string expandVars(const std::string& tmpl, const std::map<std::string, std::string>& vars) {
  std::string s = tmpl;
  for (const auto& [name, value] : vars) {
    const std::string key = "{" + name + "}";
    for (size_t p = s.find(key); p != std::string::npos; p = s.find(key, p + value.size())) s.replace(p, key.size(), value);
  }
  return s;
}

namespace {

/// One unit of a batch: a file of a folder, a message of a bag.
struct BatchUnit {
  std::string id;                           ///< unique: logs, markers
  std::vector<std::string> words;           ///< what selects it on the command line
  std::map<std::string, std::string> vars;  ///< its placeholders' values
  std::string name;                         ///< for a clash message
};

/// The batch over `units` (see runFolderBatch): `where` names the folder or the bag, `input`
/// the file every unit reads (or "" when each reads its own, given in the unit's words),
/// `placeholders` those the stem flags may hold (at least one of them), `what` "files" /
/// "messages of topic T".
int runUnitBatch(const cli::Args& a, const std::string& where, const std::vector<BatchUnit>& units,
                 const std::vector<std::string>& placeholders, const std::vector<std::string>& skip_flags,
                 const std::vector<std::string>& stem_flags, const std::vector<std::string>& unit_inputs,
                 const std::string& what, int (*cmd)(int, char**)) {
  const std::string& label = a.command();
  std::string names;  // "{stem}" / "{index} or {stamp}"
  std::map<std::string, std::string> blank;
  for (size_t k = 0; k < placeholders.size(); ++k) {
    names += (k == 0 ? "" : k + 1 == placeholders.size() ? " or " : ", ") + ("{" + placeholders[k] + "}");
    blank[placeholders[k]] = "";
  }
  std::vector<std::string> given;  // the output flags given
  for (size_t k = 0; k < stem_flags.size(); ++k) {
    const std::string& f = stem_flags[k];
    if (!a.has(f)) {
      if (k == 0) throw cli::UsageError("--" + f + " is required");
      continue;
    }
    bool holds = false;
    for (const std::string& ph : placeholders) holds |= a.str(f).find("{" + ph + "}") != std::string::npos;
    if (!holds)
      throw cli::UsageError("the input is " + std::string(placeholders[0] == "stem" ? "a folder" : "a bag topic") + ": --" + f +
                            " must hold " + names + ", e.g. 'out/{" + placeholders[0] + "}" +
                            fs::path(a.str(f)).extension().string() + "', got '" + a.str(f) + "'");
    // An unclosed or unknown placeholder would be taken literally: one name for every item.
    if (expandVars(a.str(f), blank).find_first_of("{}") != std::string::npos)
      throw cli::UsageError("--" + f + " '" + a.str(f) + "' has a '{' or '}' that is not part of " + names +
                            " (the placeholders of this batch)");
    given.push_back(f);
  }
  BatchOptions bo = batchOptions(a);
  std::map<std::string, std::string> x_vars;
  for (const std::string& ph : placeholders) x_vars[ph] = "x";
  const fs::path first = fs::path(expandVars(a.str(stem_flags[0]), x_vars)).parent_path();
  const fs::path base = first.empty() ? fs::path(".") : first;
  bo.state_dir = (base / ".batch").string();
  bo.log_dir = (base / "logs").string();
  bo.label = label;
  std::vector<std::string> skip = {"jobs", "shard", "no-resume", "allow-outside"};
  skip.insert(skip.end(), skip_flags.begin(), skip_flags.end());
  const std::vector<std::string> words = argsWithout(a, skip);
  // What every item reads and writes, checked before anything runs. Outputs stay below the
  // current folder unless --allow-outside.
  PathPlan plan;
  plan.output(PathPlan::kNone, bo.state_dir, "the batch's marker folder", true);
  plan.output(PathPlan::kNone, bo.log_dir, "the batch's log folder", true);
  std::vector<BatchItem> items;
  for (size_t i = 0; i < units.size(); ++i) {
    const BatchUnit& u = units[i];
    BatchItem item;
    item.id = u.id;
    for (const std::string& f : unit_inputs.empty() ? std::vector<std::string>{u.name} : unit_inputs) {
      item.inputs.push_back(f);
      plan.input(i, f, unit_inputs.empty() ? "input file" : "input bag");
    }
    for (const std::string& flag : given) {
      const std::string out = expandVars(a.str(flag), u.vars);
      const std::string why = outsideReason(out, ".");
      if (!why.empty() && !bo.allow_outside)
        throw cli::UsageError("--" + flag + " '" + a.str(flag) + "' is " + out + ", outside the current folder (" + why +
                              "); give --allow-outside to write there");
      plan.output(i, out, "--" + flag);
      item.outputs.push_back(out);
      if (flag == stem_flags[0]) {
        plan.output(i, out + ".params.yaml", "--" + flag + " .params.yaml");
        item.outputs.push_back(out + ".params.yaml");
      }
    }
    // Other flags that name an existing file (a model) are inputs too.
    for (const std::string& n : a.names()) {
      if (!a.has(n) || a.isFlag(n) || std::find(skip.begin(), skip.end(), n) != skip.end() ||
          std::find(stem_flags.begin(), stem_flags.end(), n) != stem_flags.end())
        continue;
      for (const std::string& v : a.all(n)) {
        const std::string x = expandVars(v, u.vars);
        std::error_code ec;
        if (!fs::is_regular_file(x, ec)) continue;
        plan.input(i, x, "--" + n);
        item.inputs.push_back(x);
      }
    }
    std::vector<std::string> w = u.words;
    for (const std::string& x : words) w.push_back(expandVars(x, u.vars));
    std::string fp = label;
    for (const auto& x : w) fp += '\0' + x;
    item.fingerprint = fingerprintOf(fp);
    item.run = [cmd, w] { return runWords(cmd, w); };
    items.push_back(std::move(item));
  }
  const PathPlan::Clash c = plan.clash([&](size_t i) { return unit_inputs.empty() ? fs::path(units[i].name).filename().string() : units[i].name; });
  if (!c.message.empty()) throw FileError(where, c.message);
  const BatchSummary s = runBatch(items, bo);
  std::printf("%s: batch of %zu %s in %s: %zu run (%zu ok, %zu failed), %zu already done, shard %d/%d; %.0f ms\n",
              label.c_str(), s.selected, what.c_str(), where.c_str(), s.ok + s.failed, s.ok, s.failed, s.skipped, bo.shard_k,
              bo.shard_n, s.ms);
  for (const std::string& f : s.failures) std::fprintf(stderr, "terramap %s: %s\n", label.c_str(), f.c_str());
  return s.failed ? 1 : 0;
}

}  // namespace

int runFolderBatch(const cli::Args& a, const std::string& folder, const std::vector<std::string>& exts,
                   const std::string& input_flag, const std::vector<std::string>& stem_flags,
                   int (*cmd)(int, char**)) {
  if (!a.has(stem_flags[0])) throw cli::UsageError("--" + stem_flags[0] + " is required");  // before the folder is listed
  const std::vector<std::string> files = filesIn(folder, exts);
  // Two inputs of one stem would write the same outputs: one result would be lost.
  std::map<std::string, std::string> by_stem;
  std::vector<BatchUnit> units;
  for (const std::string& f : files) {
    const std::string stem = fs::path(f).stem().string();
    const auto ins = by_stem.emplace(stem, f);
    if (!ins.second)
      throw FileError(folder, "two inputs have the name stem '" + stem + "' (" + fs::path(ins.first->second).filename().string() +
                                  ", " + fs::path(f).filename().string() + "): their outputs would be the same files");
    BatchUnit u;
    u.id = stem;
    u.words = {input_flag.empty() ? f : "--" + input_flag + "=" + f};
    u.vars = {{"stem", stem}};
    u.name = f;
    units.push_back(std::move(u));
  }
  std::vector<std::string> skip;
  if (!input_flag.empty()) skip.push_back(input_flag);
  return runUnitBatch(a, folder, units, {"stem"}, skip, stem_flags, {}, "files", cmd);
}

int runBagBatch(const cli::Args& a, const std::string& bag, const std::string& topic, const std::vector<BagBatchMessage>& messages,
                const std::vector<std::string>& stem_flags, int (*cmd)(int, char**)) {
  std::vector<BatchUnit> units;
  for (const BagBatchMessage& m : messages) {
    char id[32];
    std::snprintf(id, sizeof id, "%06zu", m.index);
    BatchUnit u;
    u.id = id;
    u.words = {bag, "--topic=" + topic, "--message=" + std::to_string(m.index)};
    u.vars = {{"index", id}};
    if (m.stamp_ns) u.vars["stamp"] = std::to_string(m.stamp_ns);
    u.name = "message " + std::to_string(m.index);
    units.push_back(std::move(u));
  }
  std::vector<std::string> ph = {"index"};
  if (!messages.empty() && messages[0].stamp_ns) ph.push_back("stamp");
  return runUnitBatch(a, bag, units, ph, {"topic", "message"}, stem_flags, {bag},
                      "messages of topic " + topic, cmd);
}

void refuseBatchFlags(const cli::Args& a) {
  for (const char* b : {"jobs", "shard", "no-resume", "allow-outside"})
    if (a.has(b)) throw cli::UsageError(std::string("--") + b + " needs a folder or a bag topic as input (batch mode)");
}

}  // namespace terramap::app
