// The command registry, expanded from command_list.hpp.
#include "commands.hpp"

namespace terramap::app {

std::vector<std::string> selfSupOutputSuffixes() {
  std::vector<std::string> v;
  for (const std::string& n : selfSupOutputNames()) v.push_back("/" + n);
  return v;
}

const std::vector<CommandSpec>& commands() {
  static const std::vector<CommandSpec> all = {
#define TERRAMAP_COMMAND(NAME, RUN, ARGS, STAGE, SUMMARY, ...) {NAME, RUN, ARGS, STAGE, SUMMARY, false, {__VA_ARGS__}},
#define TERRAMAP_CAMERA_COMMAND(NAME, RUN, BODY, ARGS, STAGE, SUMMARY, ...) \
  {NAME, RUN, ARGS, STAGE, SUMMARY, true, {__VA_ARGS__}},
#include "command_list.hpp"
#undef TERRAMAP_COMMAND
#undef TERRAMAP_CAMERA_COMMAND
  };
  return all;
}

const CommandSpec* findCommand(const std::string& name) {
  for (const CommandSpec& c : commands())
    if (name == c.name) return &c;
  return nullptr;
}

}  // namespace terramap::app
