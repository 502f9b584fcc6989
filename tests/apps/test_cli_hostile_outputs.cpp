// Issue 22 (second hostile-input probe), the findings about where outputs go and how a command
// dies: an output folder that is an input folder, lies inside one or holds one (finding 1), a
// file-valued flag missing from the protected inputs (finding 4), and a file-size limit that
// killed every command by SIGXFSZ (finding 9). Each test reproduces its finding with the
// executable under test (TERRAMAP_TEST_EXE, else the one built here): it fails on the build before
// the fixes and passes after them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_util.hpp"

namespace terramap::testing {
namespace {

namespace fs = std::filesystem;

const std::string kExe = terramapExe();

/// Every regular file below `dir` (relative name -> content): a folder's exact state.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> s;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; it != end; it.increment(ec)) {
    if (ec) break;
    if (it->is_regular_file()) s[fs::relative(it->path(), dir).string()] = slurp(it->path().string());
    else if (it->is_directory()) s[fs::relative(it->path(), dir).string() + "/"] = "";
  }
  return s;
}

/// Names of the entries of `dir` that start with ".terramap-" (temporaries), searched below it.
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> t;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; it != end; it.increment(ec)) {
    if (ec) break;
    if (it->path().filename().string().rfind(".terramap-", 0) == 0) t.push_back(it->path().string());
  }
  return t;
}

/// A refusal: non-zero exit, exactly one `terramap CMD: ` line, the last one, naming every `what`.
void expectRefused(const CliRun& r, const std::string& cmd, const std::vector<std::string>& what) {
  EXPECT_NE(r.code, 0) << r.out << r.err;
  EXPECT_LT(r.code, 128) << "died by a signal: " << r.err;
  const std::string prefix = "terramap " + cmd + ": ";
  EXPECT_EQ(count(r.err, prefix), 1u) << r.err;
  const std::string last = lastLine(r.err);
  EXPECT_EQ(last.rfind(prefix, 0), 0u) << r.err;
  for (const std::string& w : what) EXPECT_NE(last.find(w), std::string::npos) << "no '" << w << "' in: " << r.err;
}

void simulateForest(const TempDir& d, const std::string& dir, int frames = 3) {
  const CliRun r = runShell(d, "'" + kExe + "' simulate forest --frames " + std::to_string(frames) +
                                   " --seed 1 --output-dir " + dir);
  ASSERT_EQ(r.code, 0) << r.err;
}

void simulateRgbd(const TempDir& d, const std::string& dir, int frames = 4) {
  const CliRun r = runShell(d, "'" + kExe + "' simulate rgbd --frames " + std::to_string(frames) +
                                   " --seed 4 --output-dir " + dir);
  ASSERT_EQ(r.code, 0) << r.err;
}

/// `n` small grey PNG frames in d/dir (created).
void writeFrames(const TempDir& d, const std::string& dir, int n) {
  fs::create_directories(d / dir);
  for (int k = 0; k < n; ++k) {
    cv::Mat img(48, 64, CV_8UC3, cv::Scalar(90 + k, 100, 110));
    ASSERT_TRUE(cv::imwrite(d / (dir + "/" + std::to_string(k) + ".png"), img));
  }
}

// Finding 1: "`online --sequence s --output-dir s` exits 0 and replaces the sequence's own
// `params.yaml`."
TEST(Issue22Outputs, Finding1OnlineOutputIsTheSequence) {
  const TempDir d("hostile_outputs_online_same");
  simulateForest(d, "s");
  const auto before = snapshot(d / "s");
  ASSERT_TRUE(before.count("params.yaml"));
  const CliRun r = runShell(d, "'" + kExe + "' online --sequence s --output-dir s");
  expectRefused(r, "online", {"s", "input folder"});
  EXPECT_EQ(snapshot(d / "s"), before) << "the sequence was changed";
  // The same folder spelled differently, and through a link.
  expectRefused(runShell(d, "'" + kExe + "' online --sequence s --output-dir ./s/"), "online", {"input folder"});
  fs::create_directory_symlink("s", d / "link");
  expectRefused(runShell(d, "'" + kExe + "' online --sequence s --output-dir link"), "online", {"link", "input folder"});
  expectRefused(runShell(d, "'" + kExe + "' online --sequence link --output-dir s"), "online", {"input folder"});
  EXPECT_EQ(snapshot(d / "s"), before) << "the sequence was changed";
}

// Finding 1: "`online --sequence s --output-dir s/image_2` writes `accuracy.png` among the frames,
// so the next run on `s` fails."
TEST(Issue22Outputs, Finding1OnlineOutputInsideTheSequence) {
  const TempDir d("hostile_outputs_online_inside");
  simulateForest(d, "s");
  const auto before = snapshot(d / "s");
  for (const char* out : {"s/image_2", "s/velodyne", "s/new_folder", "s/image_2/deeper"}) {
    expectRefused(runShell(d, "'" + kExe + "' online --sequence s --output-dir " + out), "online",
                  {out, "inside the input folder"});
    EXPECT_EQ(snapshot(d / "s"), before) << "the sequence was changed by --output-dir " << out;
  }
  // The sequence still runs.
  const CliRun ok = runShell(d, "'" + kExe + "' online --sequence s --output-dir out");
  EXPECT_EQ(ok.code, 0) << ok.err;
}

// Finding 1: "Refuse an output folder that is an input folder, lies inside one, or contains one."
TEST(Issue22Outputs, Finding1OnlineOutputHoldsTheSequence) {
  const TempDir d("hostile_outputs_online_holds");
  simulateForest(d, "o/s");
  const auto before = snapshot(d / "o");
  expectRefused(runShell(d, "'" + kExe + "' online --sequence o/s --output-dir o"), "online",
                {"holds the input folder"});
  EXPECT_EQ(snapshot(d / "o"), before) << "the folder holding the sequence was changed";
  // A masks/ folder of the output that would replace the sequence: o/masks is the input.
  fs::rename(d / "o/s", d / "o/masks");
  const auto before2 = snapshot(d / "o");
  expectRefused(runShell(d, "'" + kExe + "' online --sequence o/masks --output-dir o"), "online",
                {"holds the input folder"});
  EXPECT_EQ(snapshot(d / "o"), before2);
}

// Finding 1: "`rgbd-map --sequence r --output-dir r` (or `r/rgb`) does the same."
TEST(Issue22Outputs, Finding1RgbdMapOutputIsOrInsideTheSequence) {
  const TempDir d("hostile_outputs_rgbd");
  simulateRgbd(d, "r");
  const auto before = snapshot(d / "r");
  expectRefused(runShell(d, "'" + kExe + "' rgbd-map --sequence r --output-dir r"), "rgbd-map", {"input folder"});
  expectRefused(runShell(d, "'" + kExe + "' rgbd-map --sequence r --output-dir r/rgb"), "rgbd-map",
                {"r/rgb", "inside the input folder"});
  expectRefused(runShell(d, "'" + kExe + "' rgbd-map --sequence r --output-dir ."), "rgbd-map",
                {"holds the input folder"});
  EXPECT_EQ(snapshot(d / "r"), before) << "the sequence was changed";
}

// Finding 1: "`observe --frames st/frames --output-dir st/frames` adds 4 PNGs that the next run
// reads as frames."
TEST(Issue22Outputs, Finding1ObserveOutputIsTheFrames) {
  const TempDir d("hostile_outputs_observe");
  writeFrames(d, "st/frames", 4);
  const auto before = snapshot(d / "st");
  expectRefused(runShell(d, "'" + kExe + "' observe --frames st/frames --output-dir st/frames"), "observe",
                {"st/frames", "input folder"});
  expectRefused(runShell(d, "'" + kExe + "' observe --frames st/frames --output-dir st/frames/out"), "observe",
                {"inside the input folder"});
  expectRefused(runShell(d, "'" + kExe + "' observe --frames st/frames --output-dir st"), "observe",
                {"holds the input folder"});
  EXPECT_EQ(snapshot(d / "st"), before) << "the frames folder was changed";
}

// Finding 4: "`rgbd-map --intrinsics FILE` is not among the checked inputs. `--intrinsics o/map.png
// --output-dir o` overwrites the intrinsics file with the map picture."
TEST(Issue22Outputs, Finding4RgbdMapIntrinsicsIsAnOutput) {
  const TempDir d("hostile_outputs_intrinsics");
  simulateRgbd(d, "r");
  ASSERT_TRUE(fs::exists(d / "r/rgb"));
  // Open3D camera.json text for the simulated 640x480 frames, kept under the map's name.
  fs::create_directories(d / "o");
  const std::string json =
      "{\"width\": 640, \"height\": 480, \"intrinsic_matrix\": [525, 0, 0, 0, 525, 0, 319.5, 239.5, 1]}\n";
  for (const char* name : {"map.png", "trajectory.txt", "summary.json", "params.yaml"}) {
    std::ofstream(d / (std::string("o/") + name)) << json;
    const CliRun r = runShell(d, "'" + kExe + "' rgbd-map --sequence r --intrinsics o/" + name + " --output-dir o");
    expectRefused(r, "rgbd-map", {std::string("o/") + name, "input"});
    EXPECT_EQ(slurp(d / (std::string("o/") + name)), json) << "the intrinsics file " << name << " was overwritten";
    fs::remove(d / (std::string("o/") + name));
  }
}

// Finding 9: "`ulimit -f` (SIGXFSZ) kills every command. `ground`, `online` and `rgbd-map` die by
// signal 25 (exit 153), with no message and `.terramap-*` temporaries left."
TEST(Issue22Outputs, Finding9FileSizeLimitGround) {
  const TempDir d("hostile_outputs_xfsz_ground");
  const std::string scan = std::string(TERRAMAP_SOURCE_DIR) + "/data/scans/kitti00_000000.bin";
  // sh's ulimit -f counts 512-byte blocks: 16 KiB, far below the labels of a 120 000-point scan.
  const CliRun r = runShell(d, "ulimit -f 32; '" + kExe + "' ground '" + scan + "' --output out/x.label");
  expectRefused(r, "ground", {"File too large"});
  EXPECT_FALSE(fs::exists(d / "out/x.label"));
  EXPECT_TRUE(temporaries(d.path()).empty()) << temporaries(d.path()).front();
  EXPECT_FALSE(fs::exists(d / "out")) << "the output folder it created was left behind";
}

TEST(Issue22Outputs, Finding9FileSizeLimitOnline) {
  const TempDir d("hostile_outputs_xfsz_online");
  simulateForest(d, "s", 2);
  const CliRun r = runShell(d, "ulimit -f 32; '" + kExe + "' online --sequence s --output-dir out");
  expectRefused(r, "online", {"File too large"});
  EXPECT_FALSE(fs::exists(d / "out"));
  EXPECT_TRUE(temporaries(d.path()).empty()) << temporaries(d.path()).front();
}

TEST(Issue22Outputs, Finding9FileSizeLimitRgbdMap) {
  const TempDir d("hostile_outputs_xfsz_rgbd");
  simulateRgbd(d, "r");
  const CliRun r = runShell(d, "ulimit -f 32; '" + kExe + "' rgbd-map --sequence r --output-dir out");
  expectRefused(r, "rgbd-map", {"File too large"});
  EXPECT_FALSE(fs::exists(d / "out"));
  EXPECT_TRUE(temporaries(d.path()).empty()) << temporaries(d.path()).front();
}

/// No progress content in a log: no carriage return, bar, rate or time left.
void expectPlainLines(const std::string& err, const std::string& label) {
  EXPECT_EQ(err.find('\r'), std::string::npos) << err;
  EXPECT_EQ(err.find('\x1b'), std::string::npos) << err;
  for (const std::string& line : split(err, '\n')) {
    if (line.empty()) continue;
    EXPECT_EQ(line.rfind(label + ": ", 0), 0u) << "not a plain line: " << line;
    for (const char* p : {"#", "/s", " left"}) EXPECT_EQ(line.find(p), std::string::npos) << "progress off a terminal: " << line;
  }
}

// Finding 16: "Progress lines are printed to a non-terminal stderr (README: only on a terminal;
// plain lines elsewhere)." Off a terminal: plain lines only (how far, no carriage return, bar,
// rate or time left), for a sequence and for a batch; on a terminal (script(1) gives the command
// a pseudo-terminal) the redrawn bar.
TEST(Issue22Outputs, Finding16ProgressPlainOffATerminal) {
  const TempDir d("hostile_outputs_progress");
  simulateForest(d, "s", 3);
  const CliRun r = runShell(d, "'" + kExe + "' online --sequence s --output-dir out");
  ASSERT_EQ(r.code, 0) << r.err;
  expectPlainLines(r.err, "online");
  EXPECT_NE(r.err.find("online: 3/3 frames"), std::string::npos) << r.err;
  // A batch: one plain line an item.
  fs::create_directories(d / "in");
  const std::string scan = std::string(TERRAMAP_SOURCE_DIR) + "/data/scans/kitti00_000000.bin";
  for (const char* n : {"a.bin", "b.bin"}) fs::copy_file(scan, d / (std::string("in/") + n));
  const CliRun b = runShell(d, "'" + kExe + "' ground in --output 'lab/{stem}.label'");
  ASSERT_EQ(b.code, 0) << b.err;
  std::string progress;  // the item lines (the batch's first line is its plan)
  for (const std::string& line : split(b.err, '\n'))
    if ((line.size() > 5 && line.compare(line.size() - 5, 5, " done") == 0) || line.find("FAILED") != std::string::npos)
      progress += line + "\n";
  EXPECT_EQ(count(progress, "\n"), 2u) << b.err;
  expectPlainLines(b.err, "ground");
  if (std::system("command -v script >/dev/null 2>&1") != 0) GTEST_SKIP() << "script(1) is absent";
  const CliRun t = runShell(d, "script -qec \"'" + kExe + "' online --sequence s --output-dir out2\" /dev/null");
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("\ronline ["), std::string::npos) << "no progress bar on a terminal: " << t.out;
}

}  // namespace
}  // namespace terramap::testing
