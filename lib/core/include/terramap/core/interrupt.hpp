#pragma once
// SIGINT / SIGTERM / SIGHUP for the command-line tool: a first signal asks the running command to
// stop at its next checkpoint (long loops call throwIfInterrupted(); io::OutputSet refuses to
// commit), so the normal unwinding removes every temporary file and folder and no output
// changes. A second signal removes the registered temporary files at once and exits.
// Library code never installs handlers; the apps do (installInterruptHandlers()).
#include <string>

#include "terramap/core/error.hpp"

namespace terramap {

/// Thrown by throwIfInterrupted(); `signal()` is the signal number (exit status 128 + signal).
class Interrupted : public Error {
 public:
  explicit Interrupted(int sig);  ///< "interrupted by SIGINT; no output was changed"
  /// "interrupted by SIGINT; " + `outcome`, for a command that finished part of its work (a batch).
  Interrupted(int sig, const std::string& outcome);
  int signal() const { return sig_; }

 private:
  int sig_;
};

/// Installs the handlers (idempotent).
void installInterruptHandlers();
/// The first signal received, 0 when none.
int interruptSignal();
/// Throws Interrupted when a signal was received.
void throwIfInterrupted();

/// Temporary paths (files or folders) removed on a second signal: files by unlink(), folders
/// are left to the stale-temporary sweep of the next run (io::OutputSet). Up to 64 at once;
/// returns a slot id (-1 when full) for unregisterTemporary().
int registerTemporary(const std::string& path);
void unregisterTemporary(int slot);

}  // namespace terramap
