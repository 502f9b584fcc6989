#pragma once
// The one rethrow helper: an error from inside a step, given the context the step knows.
#include <string>

#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"

namespace terramap {

/// Runs f(); an error it throws gets `context` in front of its problem ("frame 000042: "): a
/// FileError keeps its file, any other Error is blamed on `path` (when given). An interrupt
/// passes unchanged.
template <class F>
auto withContext(const std::string& path, const std::string& context, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Interrupted&) {
    throw;
  } catch (const FileError& e) {
    throw FileError(e.path(), context + e.problem());
  } catch (const Error& e) {
    if (path.empty()) throw Error(context + e.what());
    throw FileError(path, context + e.what());
  }
}

}  // namespace terramap
