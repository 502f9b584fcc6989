// The lean load path of the terramap executable (issue 11, part 2): the commands that never touch
// an image (--version, ground, ground-eval, run over ground stages, a camera command's --help or
// usage error) load no OpenCV; the camera commands load the camera module libterramap_camera.so
// with dlopen() from the build tree (<exe>/../lib) or an installed prefix (<prefix>/lib/terramap),
// and a module that is missing, not a shared object or not terramap's is one line, exit 1, and
// no output. Libraries loaded are read from the dynamic loader (LD_DEBUG=files).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_util.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

namespace fs = std::filesystem;
using terramap::testing::CliRun;
using terramap::testing::TempDir;

const std::string kExe = TERRAMAP_EXE;
const std::string kModule = TERRAMAP_CAMERA_MODULE_FILE;
const std::string kData = TERRAMAP_SOURCE_DIR "/data";
const std::string kScan = TERRAMAP_SOURCE_DIR "/data/scans/kitti00_000000.bin";

/// Runs `env ENV exe ARGS` in `dir` (the shipped data of the source tree).
CliRun run(const TempDir& dir, const std::string& env, const std::string& args, const std::string& exe = kExe) {
  return terramap::testing::runShell(dir, "env -u TERRAMAP_CAMERA_MODULE TERRAMAP_DATA='" + kData + "' " + env +
                                              " '" + exe + "' " + args);
}

/// Libraries the dynamic loader opened, from LD_DEBUG=files lines ("file=libX.so.1 [0];  ...").
std::string loaded(const CliRun& r) {
  std::string libs;
  size_t p = 0;
  while ((p = r.err.find("file=", p)) != std::string::npos) {
    const size_t e = r.err.find_first_of(" \t\n[", p);
    libs += r.err.substr(p + 5, e - p - 5) + "\n";
    p = e;
  }
  return libs;
}

/// Lines of the output that are not the loader's (LD_DEBUG lines start with "  PID:").
std::string ownLines(const std::string& err) {
  std::string own, line;
  for (size_t p = 0; p < err.size();) {
    size_t e = err.find('\n', p);
    if (e == std::string::npos) e = err.size();
    line = err.substr(p, e - p);
    const size_t c = line.find(':');
    const bool loader = c != std::string::npos && line.find_first_not_of(" 0123456789") == c;
    if (!loader && !line.empty()) own += line + "\n";
    p = e + 1;
  }
  return own;
}

size_t lineCount(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

TEST(CliModules, VersionAndGroundLoadNoOpenCv) {
  TempDir dir("cli_modules_lean");
  const CliRun v = run(dir, "LD_DEBUG=files", "--version");
  ASSERT_EQ(v.code, 0) << v.err;
  EXPECT_NE(loaded(v).find("libstdc++"), std::string::npos) << "LD_DEBUG=files gave no file= lines:\n" << v.err;
  EXPECT_EQ(loaded(v).find("opencv"), std::string::npos) << loaded(v);
  EXPECT_EQ(loaded(v).find("libterramap_camera"), std::string::npos) << loaded(v);

  const CliRun g = run(dir, "LD_DEBUG=files", "ground '" + kScan + "' --output g.label");
  ASSERT_EQ(g.code, 0) << ownLines(g.err);
  EXPECT_TRUE(fs::exists(dir / "g.label"));
  for (const char* lib : {"opencv", "libterramap_camera", "libtbb", "libX11", "liblapack", "libpcl", "libvtk"})
    EXPECT_EQ(loaded(g).find(lib), std::string::npos) << lib << " loaded by ground:\n" << loaded(g);

  const CliRun e = run(dir, "LD_DEBUG=files", "ground-eval --pred g.label --truth '" + kScan + "'");
  EXPECT_EQ(loaded(e).find("opencv"), std::string::npos) << loaded(e);
}

TEST(CliModules, CameraHelpAndUsageErrorsNeedNoModule) {
  TempDir dir("cli_modules_help");
  const std::string none = "TERRAMAP_CAMERA_MODULE=/nonexistent/libterramap_camera.so";
  for (const char* cmd : {"selfsup", "visual-classify", "visual-eval", "simulate"}) {
    const CliRun h = run(dir, none + " LD_DEBUG=files", std::string(cmd) + " --help");
    EXPECT_EQ(h.code, 0) << cmd << ": " << ownLines(h.err);
    EXPECT_NE(h.out.find(std::string("usage: terramap ") + cmd), std::string::npos) << h.out;
    EXPECT_EQ(loaded(h).find("opencv"), std::string::npos) << cmd << ":\n" << loaded(h);
    const CliRun u = run(dir, none, std::string(cmd) + " --no-such-flag");
    EXPECT_EQ(u.code, 2) << cmd << ": " << u.err;
    EXPECT_EQ(lineCount(u.err), 1u) << u.err;
  }
}

TEST(CliModules, CameraCommandLoadsTheModuleAndOpenCv) {
  TempDir dir("cli_modules_camera");
  const CliRun r = run(dir, "LD_DEBUG=files", "simulate forest --frames 1 --output-dir sim");
  ASSERT_EQ(r.code, 0) << ownLines(r.err);
  EXPECT_NE(loaded(r).find("libterramap_camera.so"), std::string::npos) << loaded(r);
  EXPECT_NE(loaded(r).find("libopencv_core"), std::string::npos) << loaded(r);
  EXPECT_TRUE(fs::exists(dir.path() / "sim" / "image_2" / "000000.png"));
}

TEST(CliModules, MissingModuleIsOneLineAndNoOutput) {
  TempDir dir("cli_modules_missing");
  const CliRun r = run(dir, "TERRAMAP_CAMERA_MODULE=/nonexistent/libterramap_camera.so",
                       "simulate forest --frames 1 --output-dir sim");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err,
            "terramap simulate: the camera module libterramap_camera.so was not found (looked for "
            "/nonexistent/libterramap_camera.so); build the terramap_camera target (OpenCV is needed)\n");
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(dir.path() / "sim"));
}

TEST(CliModules, ModuleThatIsNotASharedObjectOrNotTerramapsIsNamed) {
  TempDir dir("cli_modules_bad");
  std::ofstream(dir / "libterramap_camera.so") << "not a shared object\n";
  const CliRun r = run(dir, "TERRAMAP_CAMERA_MODULE=libterramap_camera.so",
                       "visual-classify --model m --image i.png --output mask.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(lineCount(r.err), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("terramap visual-classify: libterramap_camera.so: cannot load the camera module: ", 0), 0u)
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "mask.png"));

  // A real shared object without the camera entry points: the libstdc++ this test runs with.
  std::string other;
  {
    std::ifstream maps("/proc/self/maps");
    for (std::string line; other.empty() && std::getline(maps, line);)
      if (line.find("libstdc++.so") != std::string::npos) other = line.substr(line.find('/'));
  }
  ASSERT_FALSE(other.empty());
  const CliRun n = run(dir, "TERRAMAP_CAMERA_MODULE='" + other + "'", "simulate forest --frames 1 --output-dir sim");
  EXPECT_EQ(n.code, 1);
  EXPECT_EQ(lineCount(n.err), 1u) << n.err;
  EXPECT_NE(n.err.find("not a terramap camera module (terramap_camera_main missing)"), std::string::npos) << n.err;
  EXPECT_FALSE(fs::exists(dir.path() / "sim"));
}

TEST(CliModules, InstalledLayoutFindsTheModuleInLibTerramap) {
  TempDir dir("cli_modules_install");
  const fs::path root = dir.path() / "prefix";
  fs::create_directories(root / "bin");
  fs::copy_file(kExe, root / "bin" / "terramap");
  const std::string exe = (root / "bin" / "terramap").string();
  // Without the module: both places are named.
  const CliRun m = run(dir, "", "simulate forest --frames 1 --output-dir sim", exe);
  EXPECT_EQ(m.code, 1);
  EXPECT_NE(m.err.find("(looked for " + (root / "lib" / "libterramap_camera.so").string() + ", " +
                       (root / "lib" / "terramap" / "libterramap_camera.so").string() + ")"),
            std::string::npos)
      << m.err;
  // <prefix>/lib/terramap/, as cmake --install puts it.
  fs::create_directories(root / "lib" / "terramap");
  fs::copy_file(kModule, root / "lib" / "terramap" / "libterramap_camera.so");
  const CliRun r = run(dir, "LD_DEBUG=files", "simulate forest --frames 1 --output-dir sim", exe);
  ASSERT_EQ(r.code, 0) << ownLines(r.err);
  EXPECT_NE(loaded(r).find((root / "lib" / "terramap" / "libterramap_camera.so").string()), std::string::npos)
      << loaded(r);
}

TEST(CliModules, RunMixesGroundAndCameraStagesInOneWorker) {
  TempDir dir("cli_modules_run");
  fs::create_directories(dir.path() / "scans");
  fs::copy_file(kScan, dir.path() / "scans" / "a.bin");
  std::ofstream(dir / "p.yaml") << "terramap_pipeline: 1\n"
                                   "items: {scan: scans/*.bin}\n"
                                   "output_dir: out\n"
                                   "stages:\n"
                                   "  - ground: {input: \"{scan}\", output: \"{stem}.label\"}\n"
                                   "  - simulate: {scene: forest, frames: 1, output_dir: \"sim_{stem}\"}\n"
                                   "  - ground: {input: \"sim_{stem}/velodyne/000000.bin\", output: \"sim_{stem}.label\"}\n";
  // Stage checks (dry run) need no module.
  const CliRun d = run(dir, "TERRAMAP_CAMERA_MODULE=/nonexistent/libterramap_camera.so", "run p.yaml --dry-run");
  EXPECT_EQ(d.code, 0) << d.err;
  const CliRun r = run(dir, "", "run p.yaml");
  ASSERT_EQ(r.code, 0) << r.err << terramap::testing::slurp(dir / "out/logs/a.log");
  EXPECT_TRUE(fs::exists(dir.path() / "out" / "a.label"));
  EXPECT_TRUE(fs::exists(dir.path() / "out" / "sim_a" / "image_2" / "000000.png"));
  EXPECT_TRUE(fs::exists(dir.path() / "out" / "sim_a.label"));
}

}  // namespace
}  // namespace terramap
