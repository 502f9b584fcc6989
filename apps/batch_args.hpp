#pragma once
// Helpers for commands that accept a folder and run over its files (batch mode).
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "cli.hpp"

namespace terramap::app {

/// Files of `folder` (not recursive) whose lowercase extension is one of `exts` (".bin", ...),
/// sorted by name. Throws FileError when the folder is unreadable or holds none.
std::vector<std::string> filesIn(const std::string& folder, const std::vector<std::string>& exts);

/// `tmpl` with every "{stem}" replaced.
std::string expandStem(const std::string& tmpl, const std::string& stem);
/// `tmpl` with every "{NAME}" of `vars` replaced by its value.
std::string expandVars(const std::string& tmpl, const std::map<std::string, std::string>& vars);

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

/// One message of a bag's batch: its rank in the topic and (when {stamp} is wanted: else 0) its
/// header stamp in ns.
struct BagBatchMessage {
  size_t index = 0;
  uint64_t stamp_ns = 0;
};

/// Batch mode over the messages of one bag topic (`terramap ground BAG --topic T --output
/// 'out/{index}.label'`): each message run through `cmd` in a worker process as `BAG --topic=T
/// --message=N` plus every other flag of `a`, "{index}" (the rank, 6 digits) and "{stamp}" (the
/// header stamp in ns, when the messages carry one) expanded. The rest as runFolderBatch.
int runBagBatch(const cli::Args& a, const std::string& bag, const std::string& topic, const std::vector<BagBatchMessage>& messages,
                const std::vector<std::string>& stem_flags, int (*cmd)(int, char**));

/// Throws UsageError when a batch-only flag (--jobs, --shard, --no-resume) is given without a
/// folder input.
void refuseBatchFlags(const cli::Args& a);

}  // namespace terramap::app
