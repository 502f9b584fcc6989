#pragma once
// Helpers of the tests that run the terramap executable as a user would (test_cli,
// test_cli_install, test_view): a shell line run in a scratch folder, its exit code and output.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "test_util.hpp"

namespace terramap::testing {

struct CliRun {
  int code = -1;
  std::string out, err;
};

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

}  // namespace terramap::testing
