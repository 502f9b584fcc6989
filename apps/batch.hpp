#pragma once
// Batch mode shared by `terramap run` and the per-item commands (`terramap ground FOLDER`):
// items run in worker processes (--jobs N), a deterministic share of them with --shard K/N, a
// finished item is skipped on the next run (resume), and a progress line shows rate and time
// left on a terminal (plain lines otherwise).
#include <functional>
#include <string>
#include <vector>

#include "cli.hpp"

namespace terramap::app {

struct BatchItem {
  std::string id;                ///< unique, used in logs and the done marker (e.g. a file stem)
  std::string fingerprint;       ///< what the item's result depends on (its command lines)
  std::function<int()> run;      ///< runs in a worker process; returns the exit status
};

struct BatchOptions {
  int jobs = 1;             ///< worker processes, >= 1
  int shard_k = 1;          ///< this run's share: items i with i % shard_n == shard_k - 1
  int shard_n = 1;
  std::string state_dir;    ///< done markers (OUTPUT/.batch); created
  std::string log_dir;      ///< one log per item (OUTPUT/logs); created
  std::string label = "batch";
  bool resume = true;       ///< skip items whose done marker matches their fingerprint
};

struct BatchSummary {
  size_t total = 0, selected = 0, skipped = 0, ok = 0, failed = 0;
  std::vector<std::string> failures;  ///< "id: last line of its log"
  double ms = 0;
};

/// Declares --jobs, --shard and --no-resume.
void addBatchOptions(cli::Args& a);
/// Reads them (strict; K/N with 1 <= K <= N). Throws UsageError.
BatchOptions batchOptions(const cli::Args& a);

/// Runs the selected items. Throws terramap::Interrupted after the running items stopped when
/// a signal arrived (finished items keep their markers: the next run resumes).
BatchSummary runBatch(const std::vector<BatchItem>& items, const BatchOptions& opt);

/// 64-bit FNV-1a of `s`, as 16 hex digits.
std::string fingerprintOf(const std::string& s);

}  // namespace terramap::app
