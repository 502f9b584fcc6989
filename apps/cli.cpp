#include "cli.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"

#ifndef TERRAMAP_DEFAULT_DATA_DIR
#define TERRAMAP_DEFAULT_DATA_DIR "data"
#endif

namespace terramap::cli {

Args::Args(std::string command, std::string synopsis, std::string description)
    : command_(std::move(command)), synopsis_(std::move(synopsis)), description_(std::move(description)) {
  flag("help", "print this help and exit");
}

void Args::option(const std::string& name, const std::string& metavar, const std::string& help,
                  const std::string& def, bool repeat) {
  opts_[name] = Opt{metavar, help, def, repeat, false};
  order_.push_back(name);
}

void Args::flag(const std::string& name, const std::string& help) {
  opts_[name] = Opt{"", help, "", false, true};
  order_.push_back(name);
}

void Args::positional(const std::string& name, const std::string& help) { pos_.emplace_back(name, help); }

bool Args::parse(int argc, char** argv) {
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    if (a.size() > 2 && a.compare(0, 2, "--") == 0) {
      std::string name = a.substr(2), value;
      bool inline_value = false;
      const auto eq = name.find('=');
      if (eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        inline_value = true;
      }
      auto it = opts_.find(name);
      if (it == opts_.end()) throw UsageError("unknown flag --" + name + " (see terramap " + command_ + " --help)");
      if (name == "help") {
        if (inline_value) throw UsageError("--help takes no value");
        std::cout << help();
        return false;
      }
      if (it->second.is_flag) {
        if (inline_value) throw UsageError("--" + name + " takes no value");
        values_[name].push_back("1");
        continue;
      }
      if (!inline_value) {
        if (i + 1 >= argc) throw UsageError("--" + name + " needs a value (" + it->second.metavar + ")");
        value = argv[++i];
      }
      if (!it->second.repeat && values_.count(name))
        throw UsageError("--" + name + " given twice");
      values_[name].push_back(value);
    } else if (a == "-h") {
      std::cout << help();
      return false;
    } else if (a.size() > 1 && a[0] == '-' && !(std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.')) {
      throw UsageError("unknown flag " + a + " (flags are --name; see terramap " + command_ + " --help)");
    } else {
      pos_values_.push_back(a);
    }
  }
  if (pos_values_.size() != pos_.size()) {
    std::string names;
    for (auto& p : pos_) names += (names.empty() ? "" : " ") + p.first;
    throw UsageError("expected " + std::to_string(pos_.size()) + " positional argument(s)" +
                     (names.empty() ? "" : " (" + names + ")") + ", got " +
                     std::to_string(pos_values_.size()));
  }
  return true;
}

bool Args::has(const std::string& name) const { return values_.count(name) > 0; }

std::string Args::str(const std::string& name) const {
  auto it = values_.find(name);
  if (it != values_.end()) return it->second.back();
  auto o = opts_.find(name);
  return o == opts_.end() ? std::string() : o->second.def;
}

std::vector<std::string> Args::all(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

double Args::num(const std::string& name) const {
  const std::string s = str(name);
  double v = 0;
  if (!parseDouble(s, v))
    throw UsageError("--" + name + " must be a decimal number, got '" + s + "'");
  return v;
}

int Args::integer(const std::string& name) const {
  const std::string s = str(name);
  int64_t v = 0;
  if (!parseInt64(s, v, -2147483647LL, 2147483647LL))
    throw UsageError("--" + name + " must be an integer, got '" + s + "'");
  return int(v);
}

std::string Args::help() const {
  std::ostringstream o;
  o << "usage: terramap " << command_ << " " << synopsis_ << "\n\n" << description_ << "\n";
  if (!pos_.empty()) {
    o << "\narguments:\n";
    for (auto& p : pos_) o << "  " << p.first << "\n      " << p.second << "\n";
  }
  o << "\noptions:\n";
  for (const auto& n : order_) {
    const Opt& op = opts_.at(n);
    o << "  --" << n << (op.is_flag ? "" : " " + op.metavar) << "\n      " << op.help;
    if (!op.def.empty()) o << " (default " << op.def << ")";
    if (op.repeat) o << " [repeatable]";
    o << "\n";
  }
  return o.str();
}


std::vector<uint32_t> parseUintList(const std::string& flag, const std::string& s) {
  std::vector<uint32_t> v;
  if (s.empty()) throw UsageError("--" + flag + " needs at least one id, got ''");
  for (const std::string& item : splitCommas(s)) {
    uint64_t x = 0;
    if (!parseUint64(item, x, 0xFFFFFFFFull) || item[0] == '+')
      throw UsageError("--" + flag + " takes comma-separated non-negative integers, got '" + s + "'");
    v.push_back(uint32_t(x));
  }
  return v;
}

std::vector<double> parseDoubleList(const std::string& flag, const std::string& s) {
  std::vector<double> v;
  if (s.empty()) throw UsageError("--" + flag + " needs at least one number, got ''");
  for (const std::string& item : splitCommas(s)) {
    double x = 0;
    if (!parseDouble(item, x))
      throw UsageError("--" + flag + " takes comma-separated decimal numbers, got '" + s + "'");
    v.push_back(x);
  }
  return v;
}

std::vector<double> parseDoubles(const std::string& flag, const std::string& s, size_t count) {
  std::vector<double> v;
  for (const std::string& item : splitCommas(s)) {
    double x = 0;
    if (!parseDouble(item, x))
      throw UsageError("--" + flag + " takes " + std::to_string(count) + " comma-separated numbers, got '" + s + "'");
    v.push_back(x);
  }
  if (v.size() != count)
    throw UsageError("--" + flag + " takes " + std::to_string(count) + " comma-separated numbers, got '" + s + "'");
  return v;
}

#ifndef TERRAMAP_EXE_TO_DATA_DIR
#define TERRAMAP_EXE_TO_DATA_DIR "../share/terramap"
#endif

std::string exeDir() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : p.parent_path().string();
}

std::string dataDir() {
  // 1. $TERRAMAP_DATA (set and not empty), whether or not it exists (resolveModelPath() says so).
  if (const char* e = std::getenv("TERRAMAP_DATA"); e && *e) return e;
  // 2. Installed: <prefix>/bin/terramap -> <prefix>/share/terramap, found from the executable's
  //    own location, so a moved or packaged install needs no source checkout.
  namespace fs = std::filesystem;
  if (const std::string dir = exeDir(); !dir.empty()) {
    std::error_code ec;
    const fs::path installed = (fs::path(dir) / TERRAMAP_EXE_TO_DATA_DIR).lexically_normal();
    if (fs::is_directory(installed, ec)) return installed.string();
  }
  // 3. A build-tree binary: the source tree's data/ (compiled in).
  return TERRAMAP_DEFAULT_DATA_DIR;
}

}  // namespace terramap::cli
