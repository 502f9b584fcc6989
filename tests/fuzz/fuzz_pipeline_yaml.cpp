// libFuzzer harness: pipeline files (terramap_pipeline: 1, items, vars, output_dir, stages) read
// and checked as `terramap run FILE --dry-run` does before it runs anything: the YAML, its keys,
// placeholders, each stage's flags against the command's key table, the items' globs and the
// plan of every item's inputs and outputs. --dry-run writes nothing; its listing goes to
// /dev/null. A usage error (a stage flag the command refuses) is a rejection like a FileError.
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  // The listing goes to /dev/null while the command runs (stdout is restored after: the
  // regression driver prints its report there).
  static const int devnull = ::open("/dev/null", O_WRONLY);
  struct Quiet {
    int saved = -1;
    Quiet() {
      std::fflush(stdout);
      if (devnull >= 0) saved = ::dup(1), ::dup2(devnull, 1);
    }
    ~Quiet() {
      std::fflush(stdout);
      if (saved >= 0) ::dup2(saved, 1), ::close(saved);
    }
  };
  const std::string path = fuzz::writeInput(data, size, ".yaml", "pipeline");
  fuzz::run([&] {
    std::vector<std::string> words = {path, "--dry-run"};
    std::vector<char*> argv;
    for (std::string& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    int code = 0;
    const Quiet quiet;
    try {
      code = app::cmdRun(int(words.size()), argv.data());
    } catch (const cli::UsageError& e) {
      throw Error(e.what());
    }
    fuzz::expect(code == 0, "run --dry-run returned non-zero without an error");
  });
  return 0;
}
