// Issue 22 (second hostile-input probe), the RGB-D / online / ground group: findings 7, 11, 12,
// 14, 15 (part), 16 (part) and 17. Each test reproduces one finding on small files written here
// (simulated sequences, hand-written clouds) and runs the executable TERRAMAP_TEST_EXE names when
// set, so the same tests can be run against the build before the fixes.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cerrno>
#include <cstring>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "camera_test_util.hpp"
#include "cli_util.hpp"
#include "terramap/io/calibration.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/mesh.hpp"

namespace terramap::testing {
namespace {

namespace fs = std::filesystem;

std::string exe() { return "'" + terramapExe() + "'"; }

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

void writeRaw(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

void appendRaw(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::app);
  f << text;
}

/// A refused run: non-zero exit, exactly one error line, the last on stderr, starting
/// "terramap CMD: " and holding every one of `needles`; no output folder `out` left in `d`.
void expectRefused(const CliRun& r, const TempDir& d, const std::string& cmd, const std::vector<std::string>& needles,
                   const std::string& out = "out") {
  EXPECT_NE(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.code, 137) << "killed by timeout (a hang)";
  const std::string prefix = "terramap " + cmd + ": ";
  EXPECT_EQ(count(r.err, prefix), 1u) << r.err;
  const std::string last = lastLine(r.err);
  EXPECT_EQ(last.rfind(prefix, 0), 0u) << r.err;
  for (const std::string& n : needles) EXPECT_TRUE(contains(last, n)) << "no '" << n << "' in: " << r.err;
  if (!out.empty()) {
    EXPECT_FALSE(fs::exists(d / out)) << "an output was left behind";
  }
}

/// A YAML "billion laughs": `levels` anchored lists of nine aliases of the one before (a few
/// hundred bytes; walking it visits 9^levels nodes). Top-level keys lol0..lolN.
std::string yamlBomb(int levels) {
  std::string s = "lol0: &lol0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n";
  for (int i = 1; i <= levels; ++i) {
    s += "lol" + std::to_string(i) + ": &lol" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) s += (k ? ", *lol" : "*lol") + std::to_string(i - 1);
    s += "]\n";
  }
  return s;
}

/// The same bomb as the value of one key, in flow style (valid inside a JSON-looking file too).
std::string flowBomb(int levels) {
  std::string s = "{\"l0\": &l0 [1, 1, 1, 1, 1, 1, 1, 1, 1]";
  for (int i = 1; i <= levels; ++i) {
    s += ", \"l" + std::to_string(i) + "\": &l" + std::to_string(i) + " [";
    for (int k = 0; k < 9; ++k) s += (k ? ", *l" : "*l") + std::to_string(i - 1);
    s += "]";
  }
  return s + "}";
}

void simulateForest(const TempDir& d, int frames, const std::string& out = "seq") {
  const CliRun r = runShell(d, exe() + " simulate forest --frames " + std::to_string(frames) + " --seed 1 --output-dir " + out);
  ASSERT_EQ(r.code, 0) << r.err;
}

void simulateRgbd(const TempDir& d, int frames, const std::string& out = "seq") {
  const CliRun r = runShell(d, exe() + " simulate rgbd --frames " + std::to_string(frames) + " --seed 1 --output-dir " + out);
  ASSERT_EQ(r.code, 0) << r.err;
}

// ---- finding 7 -----------------------------------------------------------------------------

// "Hang: billion-laughs YAML in calib.yaml. 478 appended bytes (10 nested alias levels) make
// online / selfsup run for more than 60 s, and the time grows 9x per level. [...] Refuse aliases
// (or bound the expanded size) in every YAML we read."
TEST(Issue22Rgbd, Finding7AliasBombInCalibrationIsRefusedAtOnce) {
  const TempDir d("h22rgbd_f7_calib");
  simulateForest(d, 2);
  const std::string calib = d / "seq/calib.yaml";
  appendRaw(calib, yamlBomb(10));
  const CliRun r = runShell(d, "timeout -s KILL 20 " + exe() + " online --sequence seq --output-dir out");
  expectRefused(r, d, "online", {"seq/calib.yaml", "aliases"});
  const CliRun s = runShell(d, "timeout -s KILL 20 " + exe() +
                                   " selfsup --scan seq/velodyne/000000.bin --image seq/image_2/000000.png "
                                   "--calib seq/calib.yaml --output-dir out");
  expectRefused(s, d, "selfsup", {"seq/calib.yaml", "aliases"});
}

TEST(Issue22Rgbd, Finding7AliasBombInPipelineAndCameraJsonIsRefusedAtOnce) {
  const TempDir d("h22rgbd_f7_other");
  // A pipeline whose stage keys hold the bomb (walked by the reader, not refused as an unknown key).
  simulateForest(d, 1);
  writeRaw(d / "p.yaml", "terramap_pipeline: 1\nitems:\n  scan: seq/velodyne/*.bin\nvars:\n  x: y\nstages:\n"
                         "  - ground:\n      input: \"{scan}\"\n      output: out/{stem}.label\n" +
                             std::string("extra: ") + flowBomb(10) + "\n");
  const CliRun p = runShell(d, "timeout -s KILL 20 " + exe() + " run p.yaml --output-dir out");
  expectRefused(p, d, "run", {"p.yaml", "aliases"});
  // camera.json of an RGB-D folder.
  simulateRgbd(d, 2, "rgbd");
  writeRaw(d / "rgbd/camera.json", flowBomb(10) + "\n");
  const CliRun c = runShell(d, "timeout -s KILL 20 " + exe() + " rgbd-map --sequence rgbd --output-dir out");
  expectRefused(c, d, "rgbd-map", {"rgbd/camera.json"});
}


// ---- finding 14 ----------------------------------------------------------------------------

/// The simulated sequence of `d`/seq turned into the KITTI object layout: calib/NNNNNN.txt a frame
/// (the simulator's pinhole and pose), calib.yaml removed.
void toKittiFrames(const TempDir& d, int frames) {
  const CameraModel cam = io::readCalibrationYaml(d / "seq/calib.yaml");
  fs::remove(d / "seq/calib.yaml");
  fs::create_directories(d / "seq/calib");
  const std::string text = kittiCalibText(cam);
  for (int i = 0; i < frames; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "seq/calib/%06d.txt", i);
    writeRaw(d / name, text);
  }
}

// "online never validates the per-frame calibrations of frames without a scan (P2: hello is
// accepted with --lidar-every 10). Validate every calibration up front, as the README promises."
TEST(Issue22Rgbd, Finding14EveryFrameCalibrationIsCheckedUpFront) {
  const TempDir d("h22rgbd_f14");
  simulateForest(d, 3);
  toKittiFrames(d, 3);
  {
    const CliRun ok = runShell(d, exe() + " online --sequence seq --output-dir good --lidar-every 10");
    ASSERT_EQ(ok.code, 0) << ok.err;
  }
  // Frame 000001 never trains from the LIDAR: its calibration is still read, and refused.
  const std::string bad = "P2: hello\nR0_rect: 1 0 0 0 1 0 0 0 1\nTr_velo_to_cam: 1 0 0 0 0 1 0 0 0 0 1 0\n";
  writeRaw(d / "seq/calib/000001.txt", bad);
  expectRefused(runShell(d, exe() + " online --sequence seq --output-dir out --lidar-every 10"), d, "online",
                {"seq/calib/000001.txt", "frame 000001", "P2"});
  // The scan of that frame removed too: the frame is never read for the LIDAR at all.
  fs::remove(d / "seq/velodyne/000001.bin");
  expectRefused(runShell(d, exe() + " online --sequence seq --output-dir out --lidar-every 10"), d, "online",
                {"seq/calib/000001.txt", "frame 000001", "P2"});
  // The last frame, an unreadable rotation.
  const std::string good1 = slurp(d / "seq/calib/000000.txt");
  writeRaw(d / "seq/calib/000001.txt", good1);
  writeRaw(d / "seq/calib/000002.txt", "P2: 1 0 0 0 0 1 0 0 0 0 1 0\nR0_rect: 1 0 0 0 1 0 0 0 1\nTr_velo_to_cam: 2 0 0 0 0 2 0 0 0 0 2 0\n");
  expectRefused(runShell(d, exe() + " online --sequence seq --output-dir out --fixed"), d, "online",
                {"seq/calib/000002.txt", "frame 000002"});
}

// ---- finding 12 ----------------------------------------------------------------------------

const std::string kCameraJson =
    "{\"width\": 640, \"height\": 480, \"intrinsic_matrix\": [525, 0, 0, 0, 525, 0, 319.5, 239.5, 1]}\n";

CliRun rgbdMap(const TempDir& d, const std::string& extra = "", const std::string& seq = "seq") {
  return runShell(d, "timeout -s KILL 60 " + exe() + " rgbd-map --sequence " + seq + " --output-dir out " + extra);
}

// "Silent acceptance in rgbd-map. camera.json with a duplicate key, a string "640" or trailing
// garbage is accepted. camera.json as a directory falls back to the default intrinsics with no
// word. groundtruth.txt as a directory is ignored."
TEST(Issue22Rgbd, Finding12BadCameraJsonAndTruthAreRefused) {
  const TempDir d("h22rgbd_f12_json");
  simulateRgbd(d, 2);
  writeRaw(d / "seq/camera.json", kCameraJson);
  {
    const CliRun ok = rgbdMap(d, "--max-frames 1");
    ASSERT_EQ(ok.code, 0) << ok.err;
    fs::remove_all(d / "out");
  }
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"{\"width\": 640, \"height\": 480, \"width\": 320, \"intrinsic_matrix\": [525, 0, 0, 0, 525, 0, 319.5, 239.5, 1]}\n",
       "width"},
      {"{\"width\": 640, \"height\": 480, \"intrinsic_matrix\": [525, 0, 0, 0, 525, 0, 319.5, 239.5, 1], "
       "\"intrinsic_matrix\": [500, 0, 0, 0, 500, 0, 319.5, 239.5, 1]}\n",
       "intrinsic_matrix"},
      {"{\"width\": \"640\", \"height\": 480, \"intrinsic_matrix\": [525, 0, 0, 0, 525, 0, 319.5, 239.5, 1]}\n", "640"},
      {"{\"width\": 640, \"height\": 480, \"intrinsic_matrix\": [\"525\", 0, 0, 0, 525, 0, 319.5, 239.5, 1]}\n", "525"},
      {"{\"width\": 640, \"height\": 480, \"intrinsic_matrix\": [525, 0, 0, 0, 525, 0, 319.5, 239.5, 1]} garbage\n", ""},
      {"{\"width\": 640, \"height\": 480, \"intrinsic_matrix\": [525, 0, 0, 0, 525, 0, 319.5, 239.5, 1]}\n}\n", ""},
      {"{\"width\": 640, \"height\": 480, \"intrinsic_matrix\": [525, 0, 0, 0, 525, 0, 319.5, 239.5, 1]}\n{\"width\": 1}\n", ""},
      {"{\"width\": 640, \"height\": 480, \"intrinsic_matrix\": [525, 0, 0, 0, 525, 0, 319.5, 239.5, 1]} ,\n", ""},
  };
  for (const auto& [text, needle] : bad) {
    SCOPED_TRACE(text);
    writeRaw(d / "seq/camera.json", text);
    std::vector<std::string> needles = {"seq/camera.json"};
    if (!needle.empty()) needles.push_back(needle);
    expectRefused(rgbdMap(d, "--max-frames 1"), d, "rgbd-map", needles);
    EXPECT_EQ(slurp(d / "seq/camera.json"), text);
  }
  fs::remove(d / "seq/camera.json");
  fs::create_directories(d / "seq/camera.json");
  expectRefused(rgbdMap(d, "--max-frames 1"), d, "rgbd-map", {"seq/camera.json", "folder"});
  fs::remove_all(d / "seq/camera.json");
  fs::rename(d / "seq/groundtruth.txt", d / "gt.txt");
  fs::create_directories(d / "seq/groundtruth.txt");
  expectRefused(rgbdMap(d), d, "rgbd-map", {"seq/groundtruth.txt", "folder"});
}

/// The simulated TUM sequence of `d`/seq copied as a Redwood folder `d`/red: color/ (the colour
/// images), depth/, in frame order (its depth in units of 1/5000 m: --depth-scale 5000).
void toRedwood(const TempDir& d, const std::string& color_sub = "color") {
  fs::create_directories(d / ("red/" + color_sub));
  fs::create_directories(d / "red/depth");
  std::vector<fs::path> rgb, depth;
  for (const auto& e : fs::directory_iterator(d / "seq/rgb")) rgb.push_back(e.path());
  for (const auto& e : fs::directory_iterator(d / "seq/depth")) depth.push_back(e.path());
  std::sort(rgb.begin(), rgb.end());
  std::sort(depth.begin(), depth.end());
  for (size_t k = 0; k < rgb.size(); ++k) {
    char n[32];
    std::snprintf(n, sizeof n, "%05zu.png", k);
    fs::copy_file(rgb[k], d / ("red/" + color_sub + "/" + n));
    fs::copy_file(depth[k], d / ("red/depth/" + std::string(n)));
  }
}

// "With two .log files, or both color/ and image/, one is silently chosen."
TEST(Issue22Rgbd, Finding12AmbiguousRedwoodFoldersAreRefused) {
  const TempDir d("h22rgbd_f12_redwood");
  simulateRgbd(d, 2);
  toRedwood(d);
  {
    const CliRun ok = rgbdMap(d, "--depth-scale 5000", "red");
    ASSERT_EQ(ok.code, 0) << ok.err;
    fs::remove_all(d / "out");
  }
  const std::string log = "0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n1 1 2\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
  writeRaw(d / "red/a.log", log);
  writeRaw(d / "red/b.log", log);
  expectRefused(rgbdMap(d, "--depth-scale 5000", "red"), d, "rgbd-map", {"red", "a.log", "b.log"});
  fs::remove(d / "red/b.log");
  {
    const CliRun ok = rgbdMap(d, "--depth-scale 5000", "red");  // one .log: the truth
    ASSERT_EQ(ok.code, 0) << ok.err;
    EXPECT_TRUE(contains(ok.out, "a.log")) << ok.out;
    fs::remove_all(d / "out");
  }
  fs::copy(d / "red/color", d / "red/image");
  expectRefused(rgbdMap(d, "--depth-scale 5000", "red"), d, "rgbd-map", {"red", "color/", "image/"});
}

/// The depth images of `d`/seq/depth in name order.
std::vector<std::string> depthFiles(const TempDir& d) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(d / "seq/depth")) v.push_back(e.path().string());
  std::sort(v.begin(), v.end());
  return v;
}

// "All-zero depth, or --depth-scale 1e-300, exits 0 with an empty map: this must be an error
// naming the frames with no usable depth, or a clear warning if some frames had depth."
TEST(Issue22Rgbd, Finding12NoUsableDepthIsAnErrorOrAWarning) {
  const TempDir d("h22rgbd_f12_depth");
  simulateRgbd(d, 3);
  expectRefused(rgbdMap(d, "--depth-scale 1e-300"), d, "rgbd-map", {"seq", "no usable depth", "frames 0, 1 and 2"});
  const std::vector<std::string> depth = depthFiles(d);
  ASSERT_EQ(depth.size(), 3u);
  const cv::Mat zero(480, 640, CV_16UC1, cv::Scalar(0));
  // One frame without depth: a warning naming it, the map still made.
  io::writeImage(depth[1], zero);
  {
    const CliRun r = rgbdMap(d);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(count(r.err, "terramap rgbd-map: seq: warning: "), 1u) << r.err;
    EXPECT_TRUE(contains(r.err, "no usable depth in 1 of 3 frames (frame 1")) << r.err;
    EXPECT_TRUE(fs::exists(d / "out/summary.json"));
    fs::remove_all(d / "out");
  }
  for (const auto& f : depth) io::writeImage(f, zero);
  expectRefused(rgbdMap(d), d, "rgbd-map", {"seq", "no usable depth", "frames 0, 1 and 2"});
}

// ---- finding 11 ----------------------------------------------------------------------------

/// `text` with field `field` (0-based) of its first pose line after `skip` pose lines replaced.
std::string withField(const std::string& text, size_t skip, size_t field, const std::string& value) {
  std::string out;
  size_t pose = 0;
  for (const std::string& line : split(text, '\n')) {
    std::string l = line;
    if (!l.empty() && l[0] != '#' && pose++ == skip) {
      std::vector<std::string> f = split(l, ' ');
      f[field] = value;
      l.clear();
      for (size_t k = 0; k < f.size(); ++k) l += (k ? " " : "") + f[k];
    }
    out += l + "\n";
  }
  out.pop_back();  // split() gave a last empty field for the final newline
  return out;
}

// "Invalid JSON. traj-eval --json writes inf when a coordinate is 1e200, and report then rejects
// the file. rgbd-map prints "ATE RMSE inf m" with exit 0. Refuse coordinates whose squares
// overflow, or compute in a way that cannot overflow. Never write a non-JSON number."
TEST(Issue22Rgbd, Finding11HugeCoordinatesNeverMakeInfinity) {
  const TempDir d("h22rgbd_f11");
  simulateRgbd(d, 4);
  const std::string truth = slurp(d / "seq/groundtruth.txt");
  writeRaw(d / "ref.txt", truth);
  {
    const CliRun ok = runShell(d, exe() + " traj-eval --est ref.txt --ref ref.txt --json good/te.json && " + exe() +
                                      " report good --output good/r.html");
    ASSERT_EQ(ok.code, 0) << ok.err;
  }
  for (const char* big : {"1e200", "-1e200", "2e154", "1e10"}) {
    SCOPED_TRACE(big);
    const std::string est = withField(truth, 1, 2, big);
    writeRaw(d / "est.txt", est);
    const CliRun r = runShell(d, exe() + " traj-eval --est est.txt --ref ref.txt --json out/te.json");
    expectRefused(r, d, "traj-eval", {"est.txt", "line 4"});
    EXPECT_FALSE(contains(r.out, "inf")) << r.out;
    EXPECT_EQ(slurp(d / "est.txt"), est);
    // The same as the reference: either file.
    const CliRun q = runShell(d, exe() + " traj-eval --est ref.txt --ref est.txt --json out/te.json");
    expectRefused(q, d, "traj-eval", {"est.txt", "line 4"});
  }
  // A Redwood .log with such a translation.
  writeRaw(d / "big.log", "0 0 1\n1 0 0 1e200\n0 1 0 0\n0 0 1 0\n0 0 0 1\n1 1 2\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n"
                          "2 2 3\n1 0 0 1\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  expectRefused(runShell(d, exe() + " traj-eval --est big.log --ref big.log --json out/te.json"), d, "traj-eval",
                {"big.log", "line 1"});
  // rgbd-map: the folder's truth.
  writeRaw(d / "seq/groundtruth.txt", withField(truth, 2, 1, "1e200"));
  const CliRun m = rgbdMap(d);
  expectRefused(m, d, "rgbd-map", {"seq/groundtruth.txt", "line 5"});
  EXPECT_FALSE(contains(m.out, "inf m")) << m.out;
}

// ---- finding 17 ----------------------------------------------------------------------------

/// A depth camera's organised cloud (x right, y down, z forward; W x H points, ASCII PCD with
/// WIDTH / HEIGHT): a floor 1.2 m below the camera out to 12 m, a wall at 12 m, a 2 m box 5 m
/// ahead. `kind` gets per point 'g' floor, 'w' wall, 'b' box. `organised` false writes HEIGHT 1.
void writeCameraCloud(const std::string& path, std::string& kind, bool organised = true) {
  const int W = 320, H = 240;
  const double f = 200, cx = W / 2.0, cy = H / 2.0;
  std::string text = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  text += organised ? "WIDTH " + std::to_string(W) + "\nHEIGHT " + std::to_string(H) + "\n"
                    : "WIDTH " + std::to_string(W * H) + "\nHEIGHT 1\n";
  text += "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(W * H) + "\nDATA ascii\n";
  kind.clear();
  char b[96];
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const double dx = (u - cx) / f, dy = (v - cy) / f;
      double z = 12;
      char k = 'w';
      if (dy > 1e-6 && 1.2 / dy <= 12) z = 1.2 / dy, k = 'g';
      if (z > 5 && std::abs(dx * 5) <= 1 && dy * 5 >= 0 && dy * 5 <= 1.2) z = 5, k = 'b';
      std::snprintf(b, sizeof b, "%.5f %.5f %.5f\n", dx * z, dy * z, z);
      text += b;
      kind += k;
    }
  writeRaw(path, text);
}

std::vector<uint32_t> readLabels(const std::string& path) {
  const std::string bytes = slurp(path);
  std::vector<uint32_t> v(bytes.size() / 4);
  if (!v.empty()) std::memcpy(v.data(), bytes.data(), v.size() * 4);
  return v;
}

/// Share of the points of kind `k` labelled `label`.
double share(const std::vector<uint32_t>& labels, const std::string& kind, char k, uint32_t label) {
  size_t n = 0, hit = 0;
  for (size_t i = 0; i < kind.size() && i < labels.size(); ++i)
    if (kind[i] == k) ++n, hit += labels[i] == label;
  return n ? double(hit) / double(n) : 0;
}

// "The wrong kind of cloud. PCL's tutorial Kinect frame [...] (307 200 points, organised 640x480,
// z forward, 1-2 m deep) gives "12 columns, 6 seeds -> 2084 ground" with no word. When a cloud is
// organised like a camera frame (height > 1), or spans too few columns, or its vertical extent is
// larger than its horizontal one, ground prints terramap ground: FILE: warning: ..., naming the
// likely cause. Add --up x|y|z|-x|-y|-z (default z) [...] so camera frames (--up -y) work."
TEST(Issue22Rgbd, Finding17CameraFrameCloudIsWarnedAboutAndUpMakesItWork) {
  const TempDir d("h22rgbd_f17_camera");
  std::string kind;
  writeCameraCloud(d / "cam.pcd", kind);
  const std::string before = slurp(d / "cam.pcd");
  // As a z-up scan: a warning naming the organisation and the cure, whatever the outcome.
  const CliRun r = runShell(d, exe() + " ground cam.pcd --output z.label");
  EXPECT_EQ(count(r.err, "terramap ground: cam.pcd: warning: "), 1u) << r.err;
  EXPECT_TRUE(contains(r.err, "organised as 320 x 240")) << r.err;
  EXPECT_TRUE(contains(r.err, "--up -y")) << r.err;
  // --up -y: the floor is ground, the wall and most of the box are not; labels in input order.
  const CliRun u = runShell(d, exe() + " ground cam.pcd --output y.label --up -y");
  ASSERT_EQ(u.code, 0) << u.err;
  EXPECT_FALSE(contains(u.err, "warning")) << u.err;
  const std::vector<uint32_t> labels = readLabels(d / "y.label");
  ASSERT_EQ(labels.size(), kind.size());
  EXPECT_GT(share(labels, kind, 'g', 1), 0.95);
  EXPECT_GT(share(labels, kind, 'w', 0), 0.95);
  EXPECT_GT(share(labels, kind, 'b', 0), 0.8);
  EXPECT_TRUE(contains(slurp(d / "y.label.params.yaml"), "up: -y")) << slurp(d / "y.label.params.yaml");
  EXPECT_EQ(slurp(d / "cam.pcd"), before);
  // The same through a pipeline stage key, and the TIN written in the cloud's frame (y down:
  // every TIN vertex is on the floor, y = +1.2).
  writeRaw(d / "p.yaml", "terramap_pipeline: 1\nitems:\n  scan: cam.pcd\nstages:\n"
                         "  - ground:\n      input: \"{scan}\"\n      output: \"{stem}.label\"\n      up: -y\n");
  const CliRun p = runShell(d, exe() + " run p.yaml --output-dir piped");
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(slurp(d / "piped/cam.label"), slurp(d / "y.label"));
  const CliRun t = runShell(d, exe() + " ground cam.pcd --output t.label --up -y --tin tin.ply");
  ASSERT_EQ(t.code, 0) << t.err;
  const io::Mesh tin = io::readMeshPly(d / "tin.ply");
  ASSERT_GT(tin.vertices.size(), 10u);
  size_t on_floor = 0;
  for (const Point& v : tin.vertices) on_floor += std::abs(v.y - 1.2f) < 0.05f && v.z > 1 ? 1 : 0;
  EXPECT_GT(double(on_floor), 0.9 * double(tin.vertices.size())) << on_floor << " of " << tin.vertices.size();
  // A bad axis is a usage error.
  const CliRun bad = runShell(d, exe() + " ground cam.pcd --output b.label --up w");
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_TRUE(contains(bad.err, "--up")) << bad.err;
  EXPECT_FALSE(fs::exists(d / "b.label"));
}

TEST(Issue22Rgbd, Finding17FewColumnsAndTallCloudsAreWarnedAbout) {
  const TempDir d("h22rgbd_f17_shapes");
  // A flat 1 m x 1 m patch (4 columns) with a post on it: few columns, and taller than wide.
  std::string text;
  size_t n = 0;
  char b[96];
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j, ++n) {
      std::snprintf(b, sizeof b, "%.3f %.3f 0\n", 0.05 * i, 0.05 * j);
      text += b;
    }
  for (int k = 0; k < 50; ++k, ++n) {
    std::snprintf(b, sizeof b, "0.5 0.5 %.3f\n", 0.1 * (k + 1));
    text += b;
  }
  writeRaw(d / "post.pcd", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                               std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
                               "\nDATA ascii\n" + text);
  const CliRun r = runShell(d, exe() + " ground post.pcd --output o.label");
  EXPECT_EQ(count(r.err, "terramap ground: post.pcd: warning: "), 2u) << r.err;
  EXPECT_TRUE(contains(r.err, "columns")) << r.err;
  EXPECT_TRUE(contains(r.err, "vertical extent")) << r.err;
  // The camera cloud unorganised (HEIGHT 1) and seen with z up: the vertical check alone is
  // about the shape; a z-up street scan-sized cloud gives no warning at all.
  std::string kind;
  writeCameraCloud(d / "flat.pcd", kind, false);
  const CliRun f = runShell(d, exe() + " ground flat.pcd --output f.label --up -y");
  EXPECT_EQ(f.code, 0) << f.err;
  EXPECT_FALSE(contains(f.err, "warning")) << f.err;
}

// ---- finding 15 (part) ---------------------------------------------------------------------

// "gt_2 that is a regular file is ignored (refuse). image_2/1.png beside 000001.png gives two
// frames numbered 1 (refuse: two files of one frame number)."
TEST(Issue22Rgbd, Finding15SequenceFoldersThatAreFilesAndTwoFilesOfOneFrame) {
  const TempDir d("h22rgbd_f15_seq");
  simulateForest(d, 2);
  fs::remove_all(d / "seq/gt_2");
  writeRaw(d / "seq/gt_2", "not a folder\n");
  expectRefused(runShell(d, exe() + " online --sequence seq --output-dir out"), d, "online", {"seq/gt_2", "not a folder"});
  fs::remove(d / "seq/gt_2");
  // velodyne/ as a file: the same (and not "frame needs a scan").
  fs::rename(d / "seq/velodyne", d / "velodyne.aside");
  writeRaw(d / "seq/velodyne", "x\n");
  expectRefused(runShell(d, exe() + " online --sequence seq --output-dir out"), d, "online", {"seq/velodyne", "not a folder"});
  fs::remove(d / "seq/velodyne");
  fs::rename(d / "velodyne.aside", d / "seq/velodyne");
  // Two files of frame number 1.
  fs::copy_file(d / "seq/image_2/000001.png", d / "seq/image_2/1.png");
  expectRefused(runShell(d, exe() + " online --sequence seq --output-dir out"), d, "online",
                {"image_2", "frame 1 has two images", "000001.png", "1.png"});
  fs::remove(d / "seq/image_2/1.png");
  fs::copy_file(d / "seq/velodyne/000000.bin", d / "seq/velodyne/0.bin");
  expectRefused(runShell(d, exe() + " online --sequence seq --output-dir out"), d, "online",
                {"velodyne", "frame 0 has two scans", "000000.bin", "0.bin"});
}

/// Patches `bytes` at `at` with a little-endian double.
void putDouble(std::string& bytes, size_t at, double v) { std::memcpy(&bytes[at], &v, 8); }

// "A LAS header with NaN bounds or a negative/zero scale is accepted (refuse)."
TEST(Issue22Rgbd, Finding15LasHeaderWithNanBoundsOrBadScaleIsRefused) {
  const TempDir d("h22rgbd_f15_las");
  simulateForest(d, 1);
  {
    const CliRun w = runShell(d, exe() + " ground seq/velodyne/000000.bin --output good.las");
    ASSERT_EQ(w.code, 0) << w.err;
    const CliRun g = runShell(d, exe() + " ground good.las --output g.label");
    ASSERT_EQ(g.code, 0) << g.err;
  }
  const std::string good = slurp(d / "good.las");
  ASSERT_GT(good.size(), 227u);
  const double nan = std::nan("");
  struct Case {
    const char* name;
    size_t at;
    double value;
    const char* needle;
  };
  // scale x y z at 131, max x 179, min x 187, max y 195, min y 203, max z 211, min z 219.
  for (const Case& c : {Case{"nan_max_x", 179, nan, "bounds"}, Case{"nan_min_z", 219, nan, "bounds"},
                        Case{"inf_min_y", 203, -INFINITY, "bounds"}, Case{"neg_scale_x", 131, -0.001, "scale"},
                        Case{"neg_scale_z", 147, -0.01, "scale"}, Case{"zero_scale_y", 139, 0.0, "scale"},
                        Case{"min_above_max", 187, 1e6, "bounds"}}) {
    SCOPED_TRACE(c.name);
    std::string bytes = good;
    putDouble(bytes, c.at, c.value);
    const std::string f = std::string(c.name) + ".las";
    writeRaw(d / f, bytes);
    expectRefused(runShell(d, exe() + " ground " + f + " --output out/x.label"), d, "ground", {f, "LAS", c.needle});
    EXPECT_EQ(slurp(d / f), bytes);
  }
}

// "view MESH.ply or a trajectory alone is refused with "--color-by height: no cloud given" (make
// view work with a mesh or trajectory alone)."
TEST(Issue22Rgbd, Finding15ViewShowsAMeshOrATrajectoryAlone) {
  const TempDir d("h22rgbd_f15_view");
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run is not installed";
  if (!fs::exists(fs::path(terramapExe()).parent_path().parent_path() / "lib/libterramap_viewer.so"))
    GTEST_SKIP() << "the viewer module is not built beside " << terramapExe();
  simulateForest(d, 1);
  {
    const CliRun g = runShell(d, exe() + " ground seq/velodyne/000000.bin --output g.label --tin tin.ply");
    ASSERT_EQ(g.code, 0) << g.err;
  }
  // Without leak checks in a sanitizer build: Mesa's GL driver leaks (as in test_view).
  const std::string xvfb = "ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" xvfb-run -a -n " +
                           std::to_string(100 + getpid() % 3000) + " ";
  const CliRun m = runShell(d, xvfb + exe() + " view tin.ply --screenshot mesh.png --size 320x200");
  EXPECT_EQ(m.code, 0) << m.err;
  EXPECT_TRUE(fs::exists(d / "mesh.png"));
  EXPECT_TRUE(contains(m.out, "triangles")) << m.out;
  const CliRun t = runShell(d, xvfb + exe() + " view seq/poses.txt --screenshot traj.png --size 320x200");
  EXPECT_EQ(t.code, 0) << t.err;
  EXPECT_TRUE(fs::exists(d / "traj.png"));
  // Asking for a point colouring with no cloud is still an error.
  const CliRun c = runShell(d, xvfb + exe() + " view tin.ply --color-by intensity --screenshot no.png");
  EXPECT_EQ(c.code, 2) << c.err;
  EXPECT_FALSE(fs::exists(d / "no.png"));
}

// ---- finding 16 (part) ---------------------------------------------------------------------

// "online on a full disk says "write failed" with no reason (give strerror: test with a small
// ulimit -f under trap '' XFSZ or /dev/full where possible)."
TEST(Issue22Rgbd, Finding16AFailedWriteSaysWhy) {
  const TempDir d("h22rgbd_f16_full");
  simulateForest(d, 2);
  // A 20 KB file size limit: the first PNG bigger than that fails (the signal ignored, so the
  // write gets EFBIG instead of killing the process).
  const CliRun r = runShell(d, "trap '' XFSZ; ulimit -f 40; " + exe() + " online --sequence seq --output-dir out");
  expectRefused(r, d, "online", {".png", "write error: ", std::strerror(EFBIG)});
  // rgbd-map's outputs under the same limit.
  simulateRgbd(d, 2, "rgbd");
  const CliRun m = runShell(d, "trap '' XFSZ; ulimit -f 40; " + exe() + " rgbd-map --sequence rgbd --output-dir out");
  expectRefused(m, d, "rgbd-map", {"write error: ", std::strerror(EFBIG)});
}

// "rgbd-map names the depth file when the colour frame has the wrong size (name the colour file).
// online calls a directory entry "missing" (say what it is: a directory). rgbd-map's estimated
// trajectory is headed "# ground truth trajectory" (fix the header)."
TEST(Issue22Rgbd, Finding16MessagesNameTheRightFileAndKind) {
  const TempDir d("h22rgbd_f16_names");
  simulateRgbd(d, 3);
  std::vector<std::string> rgb;
  for (const auto& e : fs::directory_iterator(d / "seq/rgb")) rgb.push_back(e.path().string());
  std::sort(rgb.begin(), rgb.end());
  ASSERT_EQ(rgb.size(), 3u);
  {
    const CliRun ok = rgbdMap(d);
    ASSERT_EQ(ok.code, 0) << ok.err;
    const std::string traj = slurp(d / "out/trajectory.txt");
    EXPECT_FALSE(contains(traj, "ground truth")) << traj.substr(0, 200);
    EXPECT_TRUE(contains(traj.substr(0, traj.find('\n')), "estimated")) << traj.substr(0, 200);
    EXPECT_TRUE(contains(slurp(d / "seq/groundtruth.txt"), "# ground truth trajectory"));
    fs::remove_all(d / "out");
  }
  // Frame 1's colour image at half size: the colour file is named, not its depth image.
  io::writeImage(rgb[1], cv::Mat(240, 320, CV_8UC3, cv::Scalar(30, 60, 90)));
  const CliRun c = rgbdMap(d);
  expectRefused(c, d, "rgbd-map", {fs::path(rgb[1]).filename().string(), "frame 1", "320x240", "640x480"});
  EXPECT_FALSE(contains(lastLine(c.err), "seq/depth/")) << c.err;

  // online: an image or a scan entry that is a folder is named as one, not "missing".
  simulateForest(d, 3, "fseq");
  fs::remove(d / "fseq/image_2/000001.png");
  fs::create_directories(d / "fseq/image_2/000001.png");
  const CliRun i = runShell(d, exe() + " online --sequence fseq --output-dir out");
  expectRefused(i, d, "online", {"fseq/image_2/000001.png", "is a folder"});
  EXPECT_FALSE(contains(lastLine(i.err), "missing")) << i.err;
  fs::remove_all(d / "fseq/image_2/000001.png");
  fs::remove(d / "fseq/velodyne/000001.bin");
  fs::remove(d / "fseq/gt_2/000001.png");
  fs::copy_file(d / "fseq/image_2/000000.png", d / "fseq/image_2/000001.png");
  fs::remove(d / "fseq/velodyne/000002.bin");
  fs::create_directories(d / "fseq/velodyne/000002.bin");
  const CliRun v = runShell(d, exe() + " online --sequence fseq --output-dir out --lidar-every 2");
  expectRefused(v, d, "online", {"fseq/velodyne/000002.bin", "is a folder"});
  EXPECT_FALSE(contains(lastLine(v.err), "missing")) << v.err;
}

}  // namespace
}  // namespace terramap::testing
