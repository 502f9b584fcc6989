// terramap rgbd-map as a user runs it: a short simulated street sequence end to end (trajectory,
// map, picture, summary; ATE against the sequence's own truth), the ICL-NUIM layout when the
// shared data is there, and bad input: missing depth images, colour / depth size mismatch,
// timestamps out of order, an empty folder, unreadable intrinsics; each a one-line error naming
// the file, a non-zero exit and no output folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <algorithm>
#include <vector>

#include <opencv2/core.hpp>

#include "cli_util.hpp"
#include "terramap/io/image.hpp"

namespace fs = std::filesystem;
using terramap::testing::CliRun;
using terramap::testing::runShell;
using terramap::testing::slurp;
using terramap::testing::TempDir;

namespace {

const std::string kExe = TERRAMAP_EXE;

/// A simulated TUM-layout sequence of `frames` frames in dir/name (simulate rgbd).
void simulate(const TempDir& dir, const std::string& name, int frames, int seed = 4) {
  const CliRun r = runShell(dir, kExe + " simulate rgbd --frames " + std::to_string(frames) + " --seed " +
                                     std::to_string(seed) + " --output-dir " + name);
  ASSERT_EQ(r.code, 0) << r.err;
}

int lines(const std::string& text, bool skip_comments = true) {
  std::istringstream in(text);
  std::string l;
  int n = 0;
  while (std::getline(in, l))
    if (!l.empty() && !(skip_comments && l[0] == '#')) ++n;
  return n;
}

/// The error line is one line, names `what`, and the output folder was not made.
void expectCleanFailure(const TempDir& dir, const CliRun& r, const std::string& what, const std::string& out = "out") {
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / out)) << "partial output folder left behind";
  // One error line (progress lines, if any, go before it).
  const size_t nl = r.err.find("terramap rgbd-map: ");
  ASSERT_NE(nl, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n', nl), r.err.size() - 1) << r.err;
}

}  // namespace

TEST(CliRgbdMap, SimulatedStreetEndToEnd) {
  TempDir dir("cli_rgbd_map_sim");
  simulate(dir, "seq", 30);
  const CliRun r = runShell(dir, kExe + " rgbd-map --sequence seq --output-dir out");
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  for (const char* f : {"trajectory.txt", "map.ply", "map.png", "frames.csv", "summary.json", "params.yaml"})
    EXPECT_TRUE(fs::exists(dir / (std::string("out/") + f))) << f;
  // One pose a frame, the first the identity (TUM: stamp tx ty tz qx qy qz qw).
  const std::string traj = slurp(dir / "out/trajectory.txt");
  EXPECT_EQ(lines(traj), 30);
  std::istringstream in(traj);
  std::string l;
  while (std::getline(in, l) && (l.empty() || l[0] == '#')) {}
  std::istringstream ls(l);
  double v[8];
  for (double& x : v) ASSERT_TRUE(ls >> x) << l;
  for (int i = 1; i <= 6; ++i) EXPECT_NEAR(v[i], 0.0, 1e-6) << l;
  EXPECT_NEAR(std::abs(v[7]), 1.0, 1e-6) << l;
  // The sequence's groundtruth.txt: the ATE is printed, and small (1 m/s, 30 frames = 1 m).
  ASSERT_NE(r.out.find("ATE RMSE"), std::string::npos) << r.out;
  const std::string s = slurp(dir / "out/summary.json");
  const size_t at = s.find("\"ate_rmse_m\":");
  ASSERT_NE(at, std::string::npos) << s;
  EXPECT_LT(std::stod(s.substr(at + 13)), 0.05) << s;
  // The map has ground and obstacles (ground plane by V-disparity, no terrain model).
  EXPECT_NE(s.find("\"ground\":"), std::string::npos) << s;
  EXPECT_EQ(s.find("\"voxels\": 0,"), std::string::npos) << s;
  // The PLY header: colour and label per vertex.
  const std::string ply = slurp(dir / "out/map.ply").substr(0, 400);
  EXPECT_EQ(ply.rfind("ply\n", 0), 0u);
  EXPECT_NE(ply.find("property uchar red"), std::string::npos) << ply;
  EXPECT_NE(ply.find("label"), std::string::npos) << ply;
}

TEST(CliRgbdMap, IclNuimLayout) {
  const std::string seq = terramap::testing::sharedData("icl_livingroom1/sequence");
  if (seq.empty()) GTEST_SKIP() << "../shared/data/icl_livingroom1 is absent";
  TempDir dir("cli_rgbd_map_icl");
  const CliRun r = runShell(dir, kExe + " rgbd-map --sequence '" + seq +
                                     "' --intrinsics 525,525,319.5,239.5 --max-frames 20 --output-dir out");
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("redwood"), std::string::npos) << r.out;
  EXPECT_EQ(lines(slurp(dir / "out/trajectory.txt")), 20);
  EXPECT_NE(slurp(dir / "out/params.yaml").find("fx: 525"), std::string::npos);
}

TEST(CliRgbdMap, MissingDepthImage) {
  TempDir dir("cli_rgbd_map_nodepth");
  simulate(dir, "seq", 5);
  std::string victim;
  for (const auto& e : fs::directory_iterator(dir.path() / "seq/depth")) victim = e.path().string();
  ASSERT_FALSE(victim.empty());
  fs::remove(victim);
  const CliRun r = runShell(dir, kExe + " rgbd-map --sequence seq --output-dir out");
  expectCleanFailure(dir, r, fs::path(victim).filename().string());
}

TEST(CliRgbdMap, ColourDepthSizeMismatch) {
  TempDir dir("cli_rgbd_map_size");
  simulate(dir, "seq", 5);
  std::vector<std::string> depths;
  for (const auto& e : fs::directory_iterator(dir.path() / "seq/depth")) depths.push_back(e.path().string());
  std::sort(depths.begin(), depths.end());
  ASSERT_EQ(depths.size(), 5u);
  // Frame 3's depth image: a valid 16-bit PNG of 320x240 beside a 640x480 colour image.
  terramap::io::writeImage(depths[3], cv::Mat(240, 320, CV_16UC1, cv::Scalar(5000)));
  CliRun r = runShell(dir, kExe + " rgbd-map --sequence seq --output-dir out");
  expectCleanFailure(dir, r, fs::path(depths[3]).filename().string());
  EXPECT_NE(r.err.find("320x240"), std::string::npos) << r.err;
  // A depth image that is not 16-bit (an 8-bit grey PNG) is refused by name too.
  terramap::io::writeImage(depths[3], cv::Mat(480, 640, CV_8UC1, cv::Scalar(7)));
  r = runShell(dir, kExe + " rgbd-map --sequence seq --output-dir out");
  expectCleanFailure(dir, r, fs::path(depths[3]).filename().string());
}

TEST(CliRgbdMap, TimestampsOutOfOrder) {
  TempDir dir("cli_rgbd_map_order");
  simulate(dir, "seq", 5);
  // Swap two lines of rgb.txt.
  std::istringstream in(slurp(dir / "seq/rgb.txt"));
  std::vector<std::string> ls;
  for (std::string l; std::getline(in, l);) ls.push_back(l);
  ASSERT_GE(ls.size(), 5u);
  std::swap(ls[ls.size() - 1], ls[ls.size() - 2]);
  std::ofstream(dir / "seq/rgb.txt") << [&] {
    std::string s;
    for (const auto& l : ls) s += l + "\n";
    return s;
  }();
  const CliRun r = runShell(dir, kExe + " rgbd-map --sequence seq --output-dir out");
  expectCleanFailure(dir, r, "rgb.txt");
  EXPECT_NE(r.err.find("order"), std::string::npos) << r.err;
}

TEST(CliRgbdMap, EmptyFolderAndBadIntrinsics) {
  TempDir dir("cli_rgbd_map_empty");
  fs::create_directories(dir.path() / "empty");
  CliRun r = runShell(dir, kExe + " rgbd-map --sequence empty --output-dir out");
  expectCleanFailure(dir, r, "empty");
  simulate(dir, "seq", 3);
  r = runShell(dir, kExe + " rgbd-map --sequence seq --intrinsics 525,525,319.5 --output-dir out");
  expectCleanFailure(dir, r, "525,525,319.5");
  r = runShell(dir, kExe + " rgbd-map --sequence seq --intrinsics nosuch.json --output-dir out");
  expectCleanFailure(dir, r, "nosuch.json");
}

TEST(CliRgbdMap, OdometrySettingsAreFlagsAndInParamsYaml) {
  TempDir dir("cli_rgbd_map_settings");
  simulate(dir, "seq", 8);
  // Out of range: a usage error naming the setting, exit 2, nothing written.
  CliRun r = runShell(dir, kExe + " rgbd-map --sequence seq --alpha 2 --output-dir out");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("alpha"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  // Frame to frame (no keyframe policy): every frame becomes the keyframe; the effective
  // values are in params.yaml.
  r = runShell(dir, kExe + " rgbd-map --sequence seq --keyframe-translation-m 0 --alpha 0.01 --output-dir out");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string y = slurp(dir / "out/params.yaml");
  EXPECT_NE(y.find("keyframe_translation_m: 0\n"), std::string::npos) << y;
  EXPECT_NE(y.find("alpha: 0.01\n"), std::string::npos) << y;
  EXPECT_NE(r.out.find(", 8 keyframes"), std::string::npos) << r.out;  // the first frame counts
}
