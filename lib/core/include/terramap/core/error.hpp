#pragma once
// Errors: preconditions and bad input throw terramap::Error with a one-line message.
#include <stdexcept>
#include <string>

namespace terramap {

/// A precondition or input failure. `what()` is one line, naming the file when there is one.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Error about a file: message becomes "<path>: <problem>".
class FileError : public Error {
 public:
  FileError(const std::string& path, const std::string& problem)
      : Error(path + ": " + problem), path_(path), problem_(problem) {}
  const std::string& path() const { return path_; }
  /// The message without the path ("<problem>").
  const std::string& problem() const { return problem_; }

 private:
  std::string path_, problem_;
};

/// Throws Error(msg) when cond is false. For Params::validate() and preconditions.
inline void require(bool cond, const std::string& msg) {
  if (!cond) throw Error(msg);
}

}  // namespace terramap
