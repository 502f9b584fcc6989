#pragma once
// Helpers of the tests that run the terramap executable as a user would (test_cli,
// test_cli_install, test_view): a shell line run in a scratch folder, its exit code and output.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.hpp"

namespace terramap::testing {

struct CliRun {
  int code = -1;
  std::string out, err;
};

#ifdef TERRAMAP_EXE
/// The terramap executable under test: the one TERRAMAP_TEST_EXE names when set (to run today's
/// tests against an earlier build), else the one built beside the tests.
inline std::string terramapExe() {
  const char* e = std::getenv("TERRAMAP_TEST_EXE");
  return e != nullptr && *e != '\0' ? std::string(e) : std::string(TERRAMAP_EXE);
}
#endif

/// The whole content of a file ("" when unreadable).
inline std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

/// Runs `script` with sh in `dir` (stdin /dev/null), stdout and stderr captured to files there.
inline CliRun runShell(const TempDir& dir, const std::string& script) {
  const std::string out = dir / "cli.stdout", err = dir / "cli.stderr";
  const std::string cmd = "cd '" + dir.path().string() + "' && ( " + script + " ) > '" + out + "' 2> '" + err +
                          "' < /dev/null";
  const int st = std::system(cmd.c_str());
  CliRun r;
  r.code = (st != -1 && WIFEXITED(st)) ? WEXITSTATUS(st) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::error_code ec;
  std::filesystem::remove(out, ec);
  std::filesystem::remove(err, ec);
  return r;
}

/// The last line of a text (without its newline): a command's error line comes last on stderr.
inline std::string lastLine(const std::string& s) {
  const size_t end = s.empty() || s.back() != '\n' ? s.size() : s.size() - 1;
  const size_t at = s.rfind('\n', end == 0 ? 0 : end - 1);
  return s.substr(at == std::string::npos ? 0 : at + 1, end - (at == std::string::npos ? 0 : at + 1));
}

/// How often `what` occurs in `s` (overlapping occurrences counted).
inline size_t count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

/// `s` split at `sep` (a trailing separator gives a last empty field).
inline std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  if (!s.empty() && s.back() == sep) out.emplace_back();
  return out;
}

}  // namespace terramap::testing
