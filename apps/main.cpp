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
    {"run", terramap::app::cmdRun, "run a pipeline file: stages over a set of items (batch, --jobs, --shard, resume)"},
    {"simulate", terramap::app::cmdSimulate, "write a synthetic recording with exact truth (forest, street, rgbd)"},
    {"rgbd-map", terramap::app::cmdRgbdMap, "RGB-D frames to a trajectory and a 3D semantic voxel map (ICP, V-disparity ground)"},
    {"terrain-train", terramap::app::cmdTerrainTrain, "train the terrain classifier (background / sidewalk / road) from a truth image"},
    {"terrain-eval", terramap::app::cmdTerrainEval, "classify an image's terrain with a model; error rate and confusion against truth"},
    {"object-train", terramap::app::cmdObjectTrain, "train the human / vehicle classifier of terrain-by-watching from image crops"},
    {"object-eval", terramap::app::cmdObjectEval, "score a human / vehicle classifier on folders of crops: accuracy a folder, confusion"},
    {"observe", terramap::app::cmdObserve, "learn sidewalk / road / background from people and vehicles seen by a still camera"},
    {"online", terramap::app::cmdOnline, "online learning along a traverse: self-evaluated, retrained visual ground classifier"},
    {"traj-eval", terramap::app::cmdTrajEval, "ATE (Horn/Umeyama) and RPE of a camera trajectory against a reference (TUM, Redwood .log)"},
    {"view", terramap::app::cmdView, "show clouds, TIN meshes, trajectories in a PCL viewer (or --screenshot a PNG)"},
    {"report", terramap::app::cmdReport, "one self-contained HTML page (plots, tables, pictures) from a run folder's outputs"},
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
    // The data folder in use (shipped models, calibrations): $TERRAMAP_DATA, the installed
    // share/terramap beside bin/, or the source tree's data/ (see cli::dataDir()).
    const std::string data = terramap::cli::dataDir();
    std::error_code ec;
    const bool present = std::filesystem::is_directory(data, ec);
    std::printf("terramap %s\ndata: %s%s\n", TERRAMAP_VERSION, data.c_str(), present ? "" : " (missing)");
    return 0;
  }
  for (const auto& c : kCommands) {
    if (cmd != c.name) continue;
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
