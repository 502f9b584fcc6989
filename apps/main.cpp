// terramap: one executable, one file a command.
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <new>
#include <string>

#include "cli.hpp"
#include "commands.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"

namespace {

void usage(std::FILE* f) {
  std::fprintf(f, "usage: terramap <command> [options]   (terramap <command> --help)\n\ncommands:\n");
  for (const auto& c : terramap::app::commands()) std::fprintf(f, "  %-14s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    usage(stdout);
    return 0;
  }
  if (cmd == "--version") {
    // The data folder in use (shipped models, calibrations): $TERRAMAP_DATA, the installed
    // share/terramap beside bin/, or the source tree's data/ (see cli::dataDir()).
    const std::string data = terramap::cli::dataDir();
    std::error_code ec;
    const bool present = std::filesystem::is_directory(data, ec);
    std::printf("terramap %s\ndata: %s%s\n", TERRAMAP_VERSION, data.c_str(), present ? "" : " (missing)");
    return 0;
  }
  if (const terramap::app::CommandSpec* found = terramap::app::findCommand(cmd)) {
    const terramap::app::CommandSpec& c = *found;
    // SIGINT / SIGTERM / SIGHUP: the command stops at its next checkpoint and unwinds, which
    // removes every temporary; outputs are left as they were.
    terramap::installInterruptHandlers();
    // A file-size limit (ulimit -f): without this SIGXFSZ kills the process in the middle of a
    // write, leaving temporaries and no message. Ignored, the write fails with EFBIG and takes the
    // path a full disk takes: one line naming the file, temporaries removed, outputs unchanged.
    std::signal(SIGXFSZ, SIG_IGN);
    try {
      return c.run(argc - 2, argv + 2);
    } catch (const terramap::cli::UsageError& e) {
      std::fprintf(stderr, "terramap %s: %s\n", c.name, e.what());
      return 2;
    } catch (const terramap::Interrupted& e) {
      std::fprintf(stderr, "terramap %s: %s\n", c.name, e.what());
      return 128 + e.signal();
    } catch (const std::bad_alloc&) {
      std::fprintf(stderr, "terramap %s: out of memory (an input declares more data than this machine can hold)\n", c.name);
      return 1;
    } catch (const std::filesystem::filesystem_error& e) {
      // Library text like "filesystem error: cannot create directories: Permission denied [a/b]"
      // becomes "a/b: cannot create directories: Permission denied".
      std::string what = e.code().message();
      std::fprintf(stderr, "terramap %s: %s: %s\n", c.name,
                   e.path1().empty() ? "(file system)" : e.path1().string().c_str(), what.c_str());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "terramap %s: %s\n", c.name, e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "terramap: unknown command '%s'\n", cmd.c_str());
  usage(stderr);
  return 2;
}
