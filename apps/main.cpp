// terramap: one executable, one file a command.
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

#include "cli.hpp"
#include "commands.hpp"
#include "terramap/core/error.hpp"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
};

const Command kCommands[] = {
    {"ground", terramap::app::cmdGround, "label every point of a LIDAR scan ground / non-ground"},
    {"ground-train", terramap::app::cmdGroundTrain, "train a ground model from labelled scans"},
    {"ground-eval", terramap::app::cmdGroundEval, "score ground labels against truth (precision, recall, Type I/II, Table I)"},
    {"selfsup", terramap::app::cmdSelfSup, "LIDAR labels train a camera classifier; classify every pixel"},
    {"visual-classify", terramap::app::cmdVisualClassify, "apply a visual model to an image (ground mask)"},
    {"visual-eval", terramap::app::cmdVisualEval, "score a ground mask against pixel labels; ROC curves"},
    {"simulate", terramap::app::cmdSimulate, "write a synthetic recording with exact truth (forest, street, rgbd)"},
};

void usage(std::FILE* f) {
  std::fprintf(f, "usage: terramap <command> [options]   (terramap <command> --help)\n\ncommands:\n");
  for (const auto& c : kCommands) std::fprintf(f, "  %-14s %s\n", c.name, c.summary);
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
    std::printf("terramap 0.1.0\n");
    return 0;
  }
  for (const auto& c : kCommands) {
    if (cmd != c.name) continue;
    try {
      return c.run(argc - 2, argv + 2);
    } catch (const terramap::cli::UsageError& e) {
      std::fprintf(stderr, "terramap %s: %s\n", c.name, e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "terramap %s: %s\n", c.name, e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "terramap: unknown command '%s'\n", cmd.c_str());
  usage(stderr);
  return 2;
}
