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

/// Batch mode of a per-item command (`terramap ground FOLDER --output 'out/{stem}.label'`):
/// every file of `folder` with one of `exts`, each run through `cmd` in a worker process with
/// the file as `input_flag` ("" = the positional argument) and every other flag of `a` as given,
/// "{stem}" expanded. The flags in `stem_flags` must hold {stem} when given (one output a file);
/// the first of them (required; its OUT.params.yaml too) places the batch state (.batch/, logs/).
/// Refused before anything runs (PathPlan): two files of one stem, an output that is an input or
/// another output, a '{' / '}' that is not {stem}, an output outside the current folder (unless
/// --allow-outside). --jobs / --shard / --no-resume as in `terramap run`. Returns the exit
/// status (1 when an item failed).
int runFolderBatch(const cli::Args& a, const std::string& folder, const std::vector<std::string>& exts,
                   const std::string& input_flag, const std::vector<std::string>& stem_flags,
                   int (*cmd)(int, char**));

/// Throws UsageError when a batch-only flag (--jobs, --shard, --no-resume) is given without a
/// folder input.
void refuseBatchFlags(const cli::Args& a);

}  // namespace terramap::app
