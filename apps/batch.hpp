#pragma once
// Batch mode shared by `terramap run` and the per-item commands (`terramap ground FOLDER`):
// items run in worker processes (--jobs N), a deterministic share of them with --shard K/N, a
// finished item is skipped on the next run (resume), and a progress line shows rate and time
// left on a terminal (plain lines otherwise).
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "cli.hpp"

namespace terramap::app {

struct BatchItem {
  std::string id;                ///< unique, used in logs and the done marker (e.g. a file stem)
  std::string fingerprint;       ///< what the item's result depends on (its command lines)
  std::function<int()> run;      ///< runs in a worker process; returns the exit status
  /// Files (or folders) the item reads and writes: their sizes and modification times are kept
  /// in the done marker, and an item whose input or output changed (or went) since is redone.
  std::vector<std::string> inputs, outputs;
};

struct BatchOptions {
  int jobs = 1;             ///< worker processes, >= 1
  int shard_k = 1;          ///< this run's share: items i with i % shard_n == shard_k - 1
  int shard_n = 1;
  std::string state_dir;    ///< done markers (OUTPUT/.batch); created
  std::string log_dir;      ///< one log per item (OUTPUT/logs); created
  std::string label = "batch";
  bool resume = true;       ///< skip items whose done marker matches their fingerprint (and files)
  bool allow_outside = false;  ///< --allow-outside: outputs may leave the output folder
};

struct BatchSummary {
  size_t total = 0, selected = 0, skipped = 0, ok = 0, failed = 0;
  std::vector<std::string> failures;  ///< "id: last line of its log"
  double ms = 0;
};

/// Declares --jobs, --shard, --no-resume and --allow-outside.
void addBatchOptions(cli::Args& a);
/// Reads them (strict; K/N with 1 <= K <= N). Throws UsageError.
BatchOptions batchOptions(const cli::Args& a);

/// Runs the selected items. Throws terramap::Interrupted after the running items stopped when
/// a signal arrived (finished items keep their markers: the next run resumes).
BatchSummary runBatch(const std::vector<BatchItem>& items, const BatchOptions& opt);

/// 64-bit FNV-1a of `s`, as 16 hex digits.
std::string fingerprintOf(const std::string& s);

/// What the items of a batch read and write, checked before anything runs: no item may write
/// what any item reads (a lost input), nor what another item, or another output of its own,
/// writes (a lost output). A folder output (`tree`, replaced whole) holds everything below it.
/// Paths are compared absolute and normalised, symbolic links of their existing part resolved,
/// and existing files also by identity (hard links). Item kNone is the batch itself (its logs,
/// markers, run.yaml, the pipeline file).
class PathPlan {
 public:
  static constexpr size_t kNone = size_t(-1);
  /// `what` names the use, e.g. "stage 1 ground: output"; `line` is passed back with a clash.
  void output(size_t item, const std::string& path, const std::string& what, bool tree = false, int line = 0);
  void input(size_t item, const std::string& path, const std::string& what, int line = 0);
  /// True when `path` is, or is below a folder that is, an output of `item` added so far (an
  /// earlier stage's result that a later stage reads).
  bool writes(size_t item, const std::string& path) const;
  struct Clash {
    std::string message;  ///< one sentence naming both uses and the path
    int line = 0;         ///< of the output that clashes
  };
  /// The first clash ("" message when none); `name(i)` names item i.
  Clash clash(const std::function<std::string(size_t)>& name) const;

 private:
  struct Use {
    size_t item;
    std::string path, what;
    bool tree;
    int line;
  };
  std::vector<Use> outs_, ins_;
  std::map<std::string, std::vector<size_t>> out_at_;  ///< canonical path -> outputs there
};

/// Why the output name `name` (relative to the folder `base`) leaves that folder: "an absolute
/// name", "a '..' part", "the symbolic link L" (a link below `base` that leads outside); "" when
/// it stays inside. Outputs that leave it are refused unless --allow-outside.
std::string outsideReason(const std::string& name, const std::string& base);

}  // namespace terramap::app
