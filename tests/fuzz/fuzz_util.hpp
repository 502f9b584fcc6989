#pragma once
// Shared by the libFuzzer harnesses (tests/fuzz/fuzz_*.cpp) and their regression driver
// (regress_main.cpp, test_fuzz_regress). terramap's readers take paths, so a harness writes the
// input bytes to a file with the reader's extension in a per-process folder (under /dev/shm, else
// $TMPDIR, else /tmp; reused for every input, removed at exit) and calls the reader.
//
// Outcomes: a terramap::Error (or subclass) with a one-line message is the expected rejection of
// bad input. ANY other exception escapes LLVMFuzzerTestOneInput on purpose: libFuzzer reports it
// (std::terminate -> abort -> "deadly signal") with the stack of the throw. A terramap::Error
// whose message is not one clean line (empty, a line break or another control character: the
// project promises one-line errors) is turned into a std::logic_error that escapes too; the
// environment variable TERRAMAP_FUZZ_ONE_LINE=0 turns that check off.
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

#include "terramap/core/error.hpp"

namespace terramap::fuzz {

/// What the last run() saw: kAccepted (the reader returned) or kRejected (terramap::Error).
/// The regression driver reads it to check that the committed seeds are valid inputs.
enum class Outcome { kNone, kAccepted, kRejected };
inline Outcome g_last_outcome = Outcome::kNone;
inline std::string g_last_error;  ///< message of the last rejection

namespace detail {

inline std::string& workDirStorage() {
  static std::string dir;
  return dir;
}

inline void removeWorkDir() {
  std::error_code ec;
  if (!workDirStorage().empty()) std::filesystem::remove_all(workDirStorage(), ec);
}

[[noreturn]] inline void fatal(const std::string& what) {
  std::fprintf(stderr, "fuzz harness set-up failed: %s\n", what.c_str());
  std::abort();
}

}  // namespace detail

/// The per-process folder, created on first use.
inline const std::string& workDir() {
  std::string& dir = detail::workDirStorage();
  if (!dir.empty()) return dir;
  std::string base;
  if (::access("/dev/shm", W_OK) == 0) base = "/dev/shm";
  else if (const char* t = std::getenv("TMPDIR"); t && *t) base = t;
  else base = "/tmp";
  const std::string d = base + "/terramap-fuzz-" + std::to_string(::getpid());
  std::error_code ec;
  std::filesystem::create_directories(d, ec);
  if (ec) detail::fatal("cannot create " + d + ": " + ec.message());
  dir = d;
  std::atexit(detail::removeWorkDir);
  return dir;
}

/// Writes the input to <workDir>/<stem><ext> (ext with its dot, e.g. ".pcd") and returns the path.
/// The same path is reused for every input of that stem and extension.
inline std::string writeInput(const uint8_t* data, size_t size, const std::string& ext,
                              const std::string& stem = "input") {
  const std::string path = workDir() + "/" + stem + ext;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) detail::fatal("cannot create " + path + ": " + std::strerror(errno));
  if (size > 0 && std::fwrite(data, 1, size, f) != size) {
    std::fclose(f);
    detail::fatal("cannot write " + path + ": " + std::strerror(errno));
  }
  if (std::fclose(f) != 0) detail::fatal("cannot write " + path + ": " + std::strerror(errno));
  return path;
}

/// The message check of run(): on unless the environment has TERRAMAP_FUZZ_ONE_LINE=0 (to fuzz
/// past readers that quote raw input bytes in their errors).
inline bool checkMessages() {
  static const bool on = [] {
    const char* v = std::getenv("TERRAMAP_FUZZ_ONE_LINE");
    return !(v && std::string(v) == "0");
  }();
  return on;
}

/// One non-empty line without control characters (tab allowed; bytes >= 0x80 allowed: UTF-8).
/// (An embedded NUL cannot be seen: what() ends there, and so does the printed message.)
inline bool isOneCleanLine(const std::string& msg) {
  if (msg.empty()) return false;
  for (unsigned char c : msg)
    if ((c < 0x20 && c != '\t') || c == 0x7f) return false;
  return true;
}

/// msg with control characters as \xNN, for reports.
inline std::string escaped(const std::string& msg) {
  std::string out;
  for (unsigned char c : msg) {
    if ((c < 0x20 && c != '\t') || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += char(c);
    }
  }
  return out;
}

/// Runs one reader call. terramap::Error -> rejected (its message must be one clean line);
/// the reader returning -> accepted; anything else propagates. Only a primary call (the
/// harness's main reader; secondary calls may be rejected on valid files, e.g. an absent field)
/// sets g_last_outcome.
template <class F>
Outcome run(F&& reader, bool primary = true) {
  Outcome o = Outcome::kAccepted;
  std::string msg;
  try {
    reader();
  } catch (const terramap::Error& e) {
    msg = e.what();
    if (checkMessages() && !isOneCleanLine(msg))
      throw std::logic_error("terramap::Error message is not one clean line: [" + escaped(msg) + "]");
    o = Outcome::kRejected;
  }
  if (primary) {
    g_last_outcome = o;
    g_last_error = msg;
  }
  return o;
}

/// Records the outcome of a harness whose readers all ran as secondary calls.
inline void record(bool accepted) {
  g_last_outcome = accepted ? Outcome::kAccepted : Outcome::kRejected;
  if (accepted) g_last_error.clear();
}

/// A documented property of a reader's result; a violation escapes as std::logic_error.
inline void expect(bool cond, const char* what) {
  if (!cond) throw std::logic_error(std::string("reader result violates its contract: ") + what);
}

/// Deterministic small choice from the input (which field / variant a harness exercises).
inline size_t pick(const uint8_t* data, size_t size, size_t n) {
  uint32_t h = 2166136261u;
  for (size_t i = 0; i < size && i < 64; ++i) h = (h ^ data[i]) * 16777619u;
  return (h ^ uint32_t(size)) % n;
}

}  // namespace terramap::fuzz
