#pragma once
// Every command (command_list.hpp): its run function, its flag table (the key table `terramap
// run` pipeline stages share with the command line), and the registry main() and `terramap
// run` read.
#include <string>
#include <vector>

#include "cli.hpp"

namespace terramap::app {

#define TERRAMAP_COMMAND(NAME, RUN, ARGS, STAGE, SUMMARY, ...) \
  int RUN(int argc, char** argv);                              \
  cli::Args ARGS();
#define TERRAMAP_CAMERA_COMMAND(NAME, RUN, BODY, ARGS, STAGE, SUMMARY, ...) \
  int RUN(int argc, char** argv);                                           \
  cli::Args ARGS();
#include "command_list.hpp"
#undef TERRAMAP_COMMAND
#undef TERRAMAP_CAMERA_COMMAND

/// The files selfsup writes in its --output-dir (also checked by `terramap run` against the
/// other items' files).
const std::vector<std::string>& selfSupOutputNames();
/// The same as suffixes of --output-dir ("/mask.png", ...).
std::vector<std::string> selfSupOutputSuffixes();

/// A flag naming what a command writes: the flag's value followed by each suffix; `tree`: a
/// folder that is wholly the command's.
struct CommandOutput {
  const char* flag;
  bool tree;
  std::vector<std::string> suffixes;
};

/// One command of the registry.
struct CommandSpec {
  const char* name;
  int (*run)(int, char**);  ///< in the executable (a camera command's forwards to the module)
  cli::Args (*args)();      ///< its flag table
  bool stage;               ///< usable as a `terramap run` stage
  const char* summary;      ///< one line for `terramap --help`
  bool camera;              ///< its body is in the camera module
  std::vector<CommandOutput> outputs;
};

/// Every command, in command_list.hpp's order.
const std::vector<CommandSpec>& commands();
/// The command of that name, or nullptr.
const CommandSpec* findCommand(const std::string& name);

}  // namespace terramap::app
