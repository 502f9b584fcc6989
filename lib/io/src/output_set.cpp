// Outputs that change together or not at all: AtomicFile (one file) and OutputSet (a command's
// whole set of files and folders), with short temporary names and a sweep of stale ones.
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>
#include <set>

#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/io/io.hpp"

namespace terramap::io {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPrefix = ".terramap-";

/// 8 hex digits, different for every call in this process.
std::string uniqueTag() {
  static std::atomic<uint64_t> counter{0};
  static const uint64_t seed = [] {
    std::random_device rd;
    return (uint64_t(rd()) << 32) ^ uint64_t(rd()) ^
           uint64_t(std::chrono::steady_clock::now().time_since_epoch().count());
  }();
  uint64_t x = seed + 0x9E3779B97F4A7C15ull * (counter.fetch_add(1) + 1);
  x ^= x >> 31;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 29;
  char b[16];
  std::snprintf(b, sizeof b, "%08x", unsigned(x & 0xFFFFFFFFu));
  return b;
}

/// ".terramap-PID-TAG" + suffix, in `folder`.
std::string tempName(const fs::path& folder, const std::string& suffix) {
  const std::string name = kPrefix + std::to_string(::getpid()) + "-" + uniqueTag() + suffix;
  return (folder / name).string();
}

fs::path folderOf(const fs::path& p) {
  const fs::path parent = p.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

/// The file system's longest file name in `folder` (NAME_MAX; 255 when unknown).
size_t nameMax(const fs::path& folder) {
  errno = 0;
  const long v = ::pathconf(folder.c_str(), _PC_NAME_MAX);
  return v > 0 ? size_t(v) : size_t(255);
}

/// PID of a name of our temporary naming, 0 when it is not one.
long pidOfTemporary(const std::string& name) {
  const size_t n = std::strlen(kPrefix);
  if (name.compare(0, n, kPrefix) != 0) return 0;
  size_t i = n;
  long pid = 0;
  while (i < name.size() && name[i] >= '0' && name[i] <= '9' && pid < 100000000L)
    pid = pid * 10 + (name[i++] - '0');
  if (i == n || i >= name.size() || name[i] != '-') return 0;
  // then 8 hex digits
  size_t h = 0;
  for (++i; i < name.size() && h < 8 && std::isxdigit(static_cast<unsigned char>(name[i])); ++i) ++h;
  return h == 8 ? pid : 0;
}

std::string sysMessage(const std::error_code& ec) { return ec.message(); }

fs::path resolved(const fs::path& p) { return fs::path(resolvedPath(p.string())); }

/// True when `inner` is `outer` or lies below it (whole components compared).
bool within(const fs::path& inner, const fs::path& outer) {
  auto a = outer.begin(), b = inner.begin();
  for (; a != outer.end() && b != inner.end() && *a == *b; ++a, ++b) {
  }
  return a == outer.end();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// AtomicFile

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  tmp_ = tempName(folderOf(fs::path(path_)), ".tmp");
  slot_ = registerTemporary(tmp_);
}

AtomicFile::~AtomicFile() {
  if (!committed_) std::remove(tmp_.c_str());
  unregisterTemporary(slot_);
}

void AtomicFile::commit() {
  if (committed_) return;
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw FileError(path_, std::string("cannot write: ") + std::strerror(errno));
  committed_ = true;
}

// ---------------------------------------------------------------------------------------------
// Stale temporaries and folder names

size_t sweepStaleTemporaries(const std::string& folder) {
  std::error_code ec;
  size_t removed = 0;
  fs::directory_iterator it(folder, ec), end;
  if (ec) return 0;
  const long self = long(::getpid());
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    const std::string name = it->path().filename().string();
    const long pid = pidOfTemporary(name);
    if (pid <= 0 || pid == self) continue;
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // still running (or not ours)
    std::error_code rec;
    if (fs::remove_all(it->path(), rec) > 0 && !rec) ++removed;
  }
  return removed;
}

std::string normalizeFolder(const std::string& path) {
  if (path.empty()) throw Error("empty folder name");
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(path), ec);
  if (ec) throw FileError(path, "cannot resolve the folder: " + sysMessage(ec));
  p = p.lexically_normal();
  while (p.has_relative_path() && p.filename().empty()) p = p.parent_path();  // "out/" -> "out"
  return p.string();
}

// ---------------------------------------------------------------------------------------------
// OutputSet

OutputSet::~OutputSet() {
  if (!committed_) {
    std::error_code ec;
    for (const Entry& e : entries_) {
      if (e.folder) fs::remove_all(e.tmp, ec);
      else fs::remove(e.tmp, ec);
    }
    // Folders stage() created: innermost first, only while empty.
    for (auto it = created_dirs_.rbegin(); it != created_dirs_.rend(); ++it) fs::remove(*it, ec);
  }
  for (const Entry& e : entries_) unregisterTemporary(e.slot);
}

void OutputSet::protect(const std::string& input_path) {
  if (input_path.empty()) return;
  inputs_.push_back(input_path);
  std::error_code ec;
  if (fs::is_directory(input_path, ec)) input_dirs_.emplace_back(input_path, resolved(input_path));
}

void OutputSet::outputFolder(const std::string& dir) const {
  if (dir.empty()) return;
  const fs::path d = resolved(dir);
  for (const auto& [given, in] : input_dirs_) {
    if (d == in)
      throw FileError(dir, "is the input folder " + given + "; refusing to write into it (choose another output folder)");
    if (within(d, in))
      throw FileError(dir, "lies inside the input folder " + given +
                               "; refusing to write into it (choose an output folder outside it)");
    if (within(in, d))
      throw FileError(dir, "holds the input folder " + given +
                               "; refusing to write there (choose an output folder that does not hold an input)");
  }
}

void OutputSet::prepareFolderOf(const std::string& target) {
  const fs::path folder = folderOf(fs::path(target));
  std::error_code ec;
  const fs::file_status st = fs::status(folder, ec);
  if (st.type() == fs::file_type::not_found) {
    // Create it, remembering each level created so a failed run leaves none behind.
    std::vector<fs::path> missing;
    for (fs::path f = folder; !f.empty(); f = f.parent_path()) {
      std::error_code e2;
      if (fs::exists(f, e2)) break;
      missing.push_back(f);
      if (f == f.parent_path()) break;
    }
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
      std::error_code e3;
      if (!fs::create_directory(*it, e3) && e3)
        throw FileError(it->string(), "cannot create the folder: " + sysMessage(e3));
      created_dirs_.push_back(it->string());
    }
  } else if (ec) {
    throw FileError(folder.string(), "cannot use the folder: " + sysMessage(ec));
  } else if (!fs::is_directory(st)) {
    throw FileError(folder.string(), "is not a folder (needed for " + target + ")");
  }
  static std::set<std::string> swept;
  if (swept.insert(fs::absolute(folder, ec).lexically_normal().string()).second)
    sweepStaleTemporaries(folder.string());
}

std::string OutputSet::stage(const std::string& path) {
  if (committed_) throw Error("OutputSet: stage() after commit()");
  if (path.empty()) throw Error("empty output file name");
  const fs::path p(path);
  const std::string name = p.filename().string();
  if (name.empty() || name == "." || name == "..")
    throw FileError(path, "is a folder name, expected an output file name");
  std::error_code ec;
  const fs::file_status st = fs::status(p, ec);
  if (fs::is_directory(st)) throw FileError(path, "is a folder, expected an output file name");
  for (const std::string& in : inputs_) {
    std::error_code e1;
    if (fs::exists(st) && fs::exists(in, e1) && fs::equivalent(p, in, e1))
      throw FileError(path, "is the input " + in + "; refusing to overwrite it (choose another output name)");
  }
  if (!input_dirs_.empty()) {
    const fs::path rp = resolved(p);
    for (const auto& [given, in] : input_dirs_)
      if (within(rp, in))
        throw FileError(path, "lies inside the input folder " + given +
                                  "; refusing to write into it (choose an output outside it)");
  }
  for (const Entry& e : entries_) {
    std::error_code e1;
    if (fs::absolute(e.target, e1).lexically_normal() == fs::absolute(p, e1).lexically_normal())
      throw FileError(path, "is written twice by this command (two outputs with one name)");
  }
  // The name itself must fit the file system, before anything is written.
  const fs::path folder = folderOf(p);
  const size_t limit = nameMax(fs::exists(folder, ec) ? folder : fs::path("."));
  if (name.size() > limit)
    throw FileError(path, "file name is " + std::to_string(name.size()) +
                              " characters, more than the file system allows (" +
                              std::to_string(limit) + ")");
  prepareFolderOf(path);
  std::string ext = p.extension().string();
  if (ext.size() > 16) ext.clear();
  Entry e;
  e.target = path;
  e.tmp = tempName(folder, ext.empty() ? ".tmp" : ext);
  e.slot = registerTemporary(e.tmp);
  entries_.push_back(e);
  return e.tmp;
}

std::string OutputSet::stageFolder(const std::string& path) {
  if (committed_) throw Error("OutputSet: stageFolder() after commit()");
  const std::string abs = normalizeFolder(path);
  const fs::path p(abs);
  if (!p.has_relative_path()) throw FileError(path, "refusing to replace the root folder");
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec).lexically_normal();
  if (!ec) {
    // p is cwd or one of its parents when cwd starts with p's components.
    auto a = p.begin(), b = cwd.begin();
    for (; a != p.end() && b != cwd.end() && *a == *b; ++a, ++b) {
    }
    if (a == p.end())
      throw FileError(path, "is the current folder or one of its parents; refusing to replace it");
  }
  const fs::file_status st = fs::status(p, ec);
  if (fs::exists(st) && !fs::is_directory(st)) throw FileError(path, "exists and is not a folder");
  const fs::path pp = resolved(p);
  for (const std::string& in : inputs_)
    if (within(resolved(in), pp)) throw FileError(path, "holds the input " + in + "; refusing to replace it");
  for (const auto& [given, in] : input_dirs_)
    if (within(pp, in))
      throw FileError(path, "lies inside the input folder " + given + "; refusing to write into it (choose an output outside it)");
  prepareFolderOf(abs);
  Entry e;
  e.target = abs;
  e.folder = true;
  e.tmp = tempName(folderOf(p), ".d");
  if (!fs::create_directory(e.tmp, ec) || ec)
    throw FileError(path, "cannot create a temporary folder " + e.tmp + ": " + sysMessage(ec));
  e.slot = registerTemporary(e.tmp);
  entries_.push_back(e);
  return e.tmp;
}

const std::string& OutputSet::tmpOf(const std::string& path) const {
  for (const Entry& e : entries_)
    if (e.target == path) return e.tmp;
  throw Error("OutputSet: " + path + " was not staged");
}

void OutputSet::write(const std::string& path, const std::function<void(const std::string&)>& fn) {
  const std::string& tmp = tmpOf(path);
  try {
    fn(tmp);
  } catch (const FileError& e) {
    if (e.path() != tmp) throw;
    const std::string msg = e.what();
    throw FileError(path, msg.size() > tmp.size() + 2 ? msg.substr(tmp.size() + 2) : "cannot write");
  }
}

void OutputSet::commit() {
  if (committed_) return;
  throwIfInterrupted();
  // 1. Move existing targets aside (so a failure can put them back).
  size_t moved = 0, placed = 0;
  auto rollback = [&]() {
    std::error_code ec;
    for (size_t k = placed; k-- > 0;) {  // take the new ones out again
      Entry& e = entries_[k];
      fs::rename(e.target, e.tmp, ec);
    }
    for (size_t k = moved; k-- > 0;) {
      Entry& e = entries_[k];
      if (!e.backup.empty()) fs::rename(e.backup, e.target, ec);
      e.backup.clear();
    }
  };
  for (; moved < entries_.size(); ++moved) {
    Entry& e = entries_[moved];
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(e.target, ec);
    if (!fs::exists(st)) continue;
    if (!e.folder && fs::is_directory(fs::status(e.target, ec))) {
      rollback();
      throw FileError(e.target, "is a folder, expected an output file name");
    }
    e.backup = tempName(folderOf(fs::path(e.target)), ".old");
    fs::rename(e.target, e.backup, ec);
    if (ec) {
      e.backup.clear();
      rollback();
      throw FileError(e.target, "cannot replace it: " + sysMessage(ec));
    }
  }
  // 2. Put the new outputs in place.
  for (; placed < entries_.size(); ++placed) {
    Entry& e = entries_[placed];
    std::error_code ec;
    fs::rename(e.tmp, e.target, ec);
    if (ec) {
      rollback();
      throw FileError(e.target, "cannot write: " + sysMessage(ec));
    }
  }
  committed_ = true;
  // 3. The old versions go.
  for (Entry& e : entries_) {
    std::error_code ec;
    if (!e.backup.empty()) fs::remove_all(e.backup, ec);
  }
}

}  // namespace terramap::io
