#pragma once
// Helpers for commands that accept a folder and run over its files (batch mode).
#include <string>
#include <vector>

#include "cli.hpp"

namespace terramap::app {

/// Files of `folder` (not recursive) whose lowercase extension is one of `exts` (".bin", ...),
/// sorted by name. Throws FileError when the folder is unreadable or holds none.
std::vector<std::string> filesIn(const std::string& folder, const std::vector<std::string>& exts);

/// `tmpl` with every "{stem}" replaced.
std::string expandStem(const std::string& tmpl, const std::string& stem);

/// Command-line words that reproduce the given flags of `a` (every declared option that was
/// given, except `skip`), as "--name=value" / "--name".
std::vector<std::string> argsWithout(const cli::Args& a, const std::vector<std::string>& skip);

/// Runs a command function on words (argv without the command name).
int runWords(int (*fn)(int, char**), const std::vector<std::string>& words);

}  // namespace terramap::app
