// Where the terramap executable finds its shipped data (models, calibrations): $TERRAMAP_DATA,
// else <exe>/../share/terramap (an installed or packaged binary), else the source tree's data/
// (a build-tree binary); `terramap --version` names the folder in use, and a missing
// TERRAMAP_DATA folder is named in a one-line error when a shipped model is needed.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "cli_util.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

namespace fs = std::filesystem;
using terramap::testing::TempDir;

const std::string kExe = TERRAMAP_EXE;
const std::string kSourceData = TERRAMAP_SOURCE_DIR "/data";
const std::string kScan = TERRAMAP_SOURCE_DIR "/data/scans/kitti00_000000.bin";

using terramap::testing::CliRun;
using terramap::testing::slurp;

/// Runs `exe ARGS` in `dir` with TERRAMAP_DATA set to `data` ("" = unset).
CliRun run(const TempDir& dir, const std::string& exe, const std::string& data, const std::string& args) {
  const std::string env = data.empty() ? "env -u TERRAMAP_DATA" : "env TERRAMAP_DATA='" + data + "'";
  return terramap::testing::runShell(dir, env + " '" + exe + "' " + args);
}

size_t lineCount(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

/// The version line of `terramap --version`, then "data: " + the folder (+ " (missing)").
void expectVersion(const CliRun& r, const std::string& data_line) {
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(std::regex_match(r.out, std::regex("terramap [0-9]+\\.[0-9]+\\.[0-9]+\ndata: .*\n"))) << r.out;
  const size_t nl = r.out.find('\n');
  ASSERT_NE(nl, std::string::npos) << r.out;
  EXPECT_EQ(r.out.substr(nl + 1), "data: " + data_line + "\n");
  EXPECT_EQ(r.err, "");
}

/// A copy of the executable in an installed layout: ROOT/bin/terramap, ROOT/share/terramap/models.
std::string installCopy(const TempDir& dir, const std::string& model_text) {
  const fs::path root = dir.path() / "prefix";
  fs::create_directories(root / "bin");
  fs::create_directories(root / "share" / "terramap" / "models");
  fs::copy_file(kExe, root / "bin" / "terramap", fs::copy_options::overwrite_existing);
  std::ofstream(root / "share" / "terramap" / "models" / "vehicle.model") << model_text;
  return (root / "bin" / "terramap").string();
}

TEST(CliInstall, VersionNamesTheSourceDataFolderInTheBuildTree) {
  TempDir dir("cli_install_version");
  // A build-tree binary has no <exe>/../share/terramap: the source tree's data/ is used.
  ASSERT_FALSE(fs::exists(fs::path(kExe).parent_path() / ".." / "share" / "terramap"));
  expectVersion(run(dir, kExe, "", "--version"), kSourceData);
}

TEST(CliInstall, VersionNamesTerramapDataAndSaysWhenItIsMissing) {
  TempDir dir("cli_install_version_env");
  fs::create_directories(dir.path() / "mydata");
  expectVersion(run(dir, kExe, dir / "mydata", "--version"), dir / "mydata");
  expectVersion(run(dir, kExe, dir / "nope", "--version"), dir / "nope" + " (missing)");
}

TEST(CliInstall, InstalledBinaryFindsShareTerramapBesideItsBinFolder) {
  TempDir dir("cli_install_layout");
  // A model file that fails to load shows which file the installed binary used.
  const std::string exe = installCopy(dir, "not a model\n");
  const std::string share = (dir.path() / "prefix" / "share" / "terramap").string();
  expectVersion(run(dir, exe, "", "--version"), share);
  const CliRun r = run(dir, exe, "", "ground '" + kScan + "' --output out.label");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(lineCount(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find(share + "/models/vehicle.model: "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.label"));
  // TERRAMAP_DATA still wins over the installed folder.
  expectVersion(run(dir, exe, kSourceData, "--version"), kSourceData);
}

TEST(CliInstall, InstalledBinaryRunsGroundWithTheShippedModel) {
  TempDir dir("cli_install_ground");
  const std::string exe = installCopy(dir, slurp(kSourceData + "/models/vehicle.model"));
  const CliRun r = run(dir, exe, "", "ground '" + kScan + "' --output out.label");
  ASSERT_EQ(r.code, 0) << r.err;
  // One uint32 label a point (16-byte KITTI records).
  EXPECT_EQ(fs::file_size(dir / "out.label") * 4, fs::file_size(kScan));
}

TEST(CliInstall, MissingTerramapDataFolderIsNamedInOneLine) {
  TempDir dir("cli_install_missing");
  const std::string missing = dir / "no-such-data";
  const CliRun r = run(dir, kExe, missing, "ground '" + kScan + "' --output out.label");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_EQ(lineCount(r.err), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("terramap ground: " + missing + ": no such data folder (TERRAMAP_DATA)", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("'vehicle'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.label"));
  // A model given as a file needs no data folder.
  const CliRun f = run(dir, kExe, missing,
                       "ground '" + kScan + "' --model '" + kSourceData + "/models/vehicle.model' --output out.label");
  EXPECT_EQ(f.code, 0) << f.err;
  EXPECT_TRUE(fs::exists(dir / "out.label"));
}

}  // namespace
}  // namespace terramap
