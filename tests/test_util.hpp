#pragma once
// Helpers shared by the tests: paths to shared data and scratch directories.
#include <gtest/gtest.h>

#include <exception>
#include <filesystem>
#include <string>

namespace terramap::testing {

/// Path inside ../shared/data; empty when that file is absent.
inline std::string sharedData(const std::string& rel) {
  const std::filesystem::path p = std::filesystem::path(TERRAMAP_SHARED_DATA) / rel;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

/// A fresh scratch directory under the build tree, removed on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& name) {
    path_ = std::filesystem::path(TERRAMAP_BINARY_DIR) / "test_tmp" / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::error_code ec; std::filesystem::remove_all(path_, ec); }
  std::string operator/(const std::string& f) const { return (path_ / f).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The message of the exception f() throws ("" when it throws none).
template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace terramap::testing

/// Skips the test with a reason when a shared data file is absent.
#define TERRAMAP_REQUIRE_SHARED(var, rel)                                        \
  const std::string var = terramap::testing::sharedData(rel);                   \
  if (var.empty()) GTEST_SKIP() << "shared data " << (rel) << " is absent"
