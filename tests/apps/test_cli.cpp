// Runs the terramap executable as a user would: exit codes, one-line errors naming the file,
// no partial outputs, and a small train / label / evaluate round on synthetic scans.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "terramap/core/types.hpp"
#include "terramap/io/calibration.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/trajectory.hpp"
#include "terramap/io/yaml.hpp"
#include "terramap/pipeline/ground.hpp"
#include "terramap/pipeline/selfsup.hpp"
#include "cli_util.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

namespace fs = std::filesystem;
using terramap::testing::TempDir;

const std::string kVehicleModel = TERRAMAP_SOURCE_DIR "/data/models/vehicle.model";

using terramap::testing::CliRun;
using terramap::testing::runShell;
using terramap::testing::slurp;

void writeRaw(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
  ASSERT_TRUE(f.good()) << path;
}

/// Runs `terramap ARGS` in `dir`.
CliRun run(const TempDir& dir, const std::string& args) { return runShell(dir, "'" TERRAMAP_EXE "' " + args); }

const std::string kExe = TERRAMAP_EXE;


size_t lineCount(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

/// The error output is exactly one line.
void expectOneLine(const CliRun& r) {
  EXPECT_EQ(lineCount(r.err), 1u) << "stderr:\n" << r.err;
  EXPECT_TRUE(!r.err.empty() && r.err.back() == '\n') << "stderr:\n" << r.err;
}

/// No temporary file of an atomic write is left in dir (or below it).
void expectNoTmpLeftovers(const TempDir& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir.path())) {
    const std::string n = e.path().filename().string();
    EXPECT_EQ(n.find(".tmp."), std::string::npos) << "leftover " << e.path();
    EXPECT_NE(n.rfind(".terramap-", 0), 0u) << "leftover " << e.path();
  }
}

/// Nothing named OUT or OUT.* exists.
void expectNoOutput(const TempDir& dir, const std::string& out) {
  EXPECT_FALSE(fs::exists(out)) << out;
  EXPECT_FALSE(fs::exists(out + ".params.yaml")) << out;
  expectNoTmpLeftovers(dir);
}

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

/// A synthetic scan in a vehicle sensor frame: a gently tilted plane 1.73 m below the sensor
/// (0.2 m spacing over 16 x 16 m), a 2 x 2 x 1.5 m box and a pole. Truth: class 1 ground,
/// class 0 object.
struct Synthetic {
  Scan scan;
  std::vector<uint32_t> classes;
};

Synthetic synthetic(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> jit(-0.04f, 0.04f), u(0.f, 1.f);
  Synthetic s;
  auto ground = [](float x, float y) { return -1.73f + 0.02f * x + 0.01f * y; };
  auto add = [&](float x, float y, float z, uint32_t c) {
    s.scan.points.push_back({x, y, z, u(rng)});
    s.classes.push_back(c);
  };
  const float bx = 4.f + u(rng), by = -1.f + 2.f * u(rng);  // box corner
  const float px = -5.f + u(rng), py = 3.f + u(rng);        // pole
  for (int i = 0; i < 80; ++i)
    for (int j = 0; j < 80; ++j) {
      const float x = -8.f + 0.2f * float(i) + 0.1f + jit(rng), y = -8.f + 0.2f * float(j) + 0.1f + jit(rng);
      if (x > bx - 0.1f && x < bx + 2.1f && y > by - 0.1f && y < by + 2.1f) continue;
      if (std::abs(x - px) < 0.2f && std::abs(y - py) < 0.2f) continue;
      add(x, y, ground(x, y) + 0.01f * jit(rng), 1);
    }
  const float g = ground(bx + 1.f, by + 1.f);
  for (float x = bx; x <= bx + 2.001f; x += 0.1f)
    for (float y = by; y <= by + 2.001f; y += 0.1f) add(x, y, g + 1.5f, 0);
  for (float z = g + 0.1f; z < g + 1.5f; z += 0.1f)
    for (float t = 0.f; t < 2.f; t += 0.1f) {
      add(bx + t, by, z, 0);
      add(bx + 2.f, by + t, z, 0);
      add(bx + 2.f - t, by + 2.f, z, 0);
      add(bx, by + 2.f - t, z, 0);
    }
  for (float z = ground(px, py) + 0.1f; z < ground(px, py) + 3.f; z += 0.05f) {
    add(px - 0.1f, py, z, 0);
    add(px + 0.1f, py, z, 0);
    add(px, py - 0.1f, z, 0);
    add(px, py + 0.1f, z, 0);
  }
  return s;
}

void writeSynthetic(const TempDir& dir, const std::string& stem, uint32_t seed, size_t* n = nullptr) {
  const Synthetic s = synthetic(seed);
  io::writeBin(dir / (stem + ".bin"), s.scan);
  io::writeLabelFile(dir / (stem + ".label"), s.classes);
  if (n) *n = s.scan.size();
}

std::vector<uint32_t> readLabels(const std::string& path) {
  const std::string b = slurp(path);
  std::vector<uint32_t> v(b.size() / 4);
  std::memcpy(v.data(), b.data(), v.size() * 4);
  return v;
}

std::string groundArgs(const std::string& in, const std::string& out, const std::string& model = kVehicleModel) {
  return "ground '" + in + "' --output '" + out + "' --model '" + model + "'";
}

// ---- usage -------------------------------------------------------------------------------

TEST(Cli, NoArgumentsFails) {
  TempDir dir("cli_noargs");
  const CliRun r = run(dir, "");
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(contains(r.err, "usage")) << r.err;
  const CliRun u = run(dir, "no-such-command");
  EXPECT_NE(u.code, 0);
  EXPECT_TRUE(contains(u.err, "no-such-command")) << u.err;
}

TEST(Cli, GroundHelp) {
  TempDir dir("cli_help");
  for (const char* cmd : {"ground", "ground-train", "ground-eval"}) {
    const CliRun r = run(dir, std::string(cmd) + " --help");
    EXPECT_EQ(r.code, 0) << cmd;
    EXPECT_EQ(r.out.rfind(std::string("usage: terramap ") + cmd, 0), 0u) << r.out;
    EXPECT_TRUE(r.err.empty()) << r.err;
  }
  const CliRun g = run(dir, "ground --help");
  EXPECT_TRUE(contains(g.out, "--output")) << g.out;
  EXPECT_TRUE(contains(g.out, "--model")) << g.out;
}

TEST(Cli, UnknownFlagExits2WithOneLine) {
  TempDir dir("cli_flag");
  const CliRun r = run(dir, "ground scan.bin --output out.label --bogus-flag 3");
  EXPECT_EQ(r.code, 2);
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, "--bogus-flag")) << r.err;
  const CliRun s = run(dir, "ground-eval -x");
  EXPECT_EQ(s.code, 2);
  expectOneLine(s);
  // A missing required flag and a bad number are usage errors as well.
  const CliRun m = run(dir, "ground scan.bin");
  EXPECT_EQ(m.code, 2);
  expectOneLine(m);
  EXPECT_TRUE(contains(m.err, "--output")) << m.err;
  const CliRun n = run(dir, "ground scan.bin --output out.label --ground-above abc");
  EXPECT_EQ(n.code, 2);
  expectOneLine(n);
  EXPECT_FALSE(fs::exists(dir / "out.label"));
}

// ---- bad input: one line naming the file, no output ---------------------------------------

TEST(Cli, BinSizeNotMultipleOf16) {
  TempDir dir("cli_bin16");
  const std::string in = dir / "bad.bin", out = dir / "out.label";
  writeRaw(in, std::string(20, '\x01'));
  const CliRun r = run(dir, groundArgs(in, out));
  EXPECT_NE(r.code, 0);
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, in)) << r.err;
  EXPECT_TRUE(contains(r.err, "multiple of 16")) << r.err;
  expectNoOutput(dir, out);
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(Cli, LabelCountMismatch) {
  TempDir dir("cli_labelcount");
  size_t n = 0;
  writeSynthetic(dir, "scan", 1, &n);
  const std::string scan = dir / "scan.bin";
  io::writeLabelFile(dir / "long.label", std::vector<uint32_t>(n + 3, 1u));
  io::writeLabelFile(dir / "pred.label", std::vector<uint32_t>(n, 1u));
  io::writeLabelFile(dir / "short_pred.label", std::vector<uint32_t>(n - 1, 1u));

  // ground-eval: truth of another length.
  CliRun r = run(dir, "ground-eval --pred '" + dir / "pred.label" + "' --truth '" + dir / "long.label" +
                       "' --ground-classes 1 --scan '" + scan + "'");
  EXPECT_NE(r.code, 0);
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, dir / "long.label")) << r.err;
  // ground-eval without --scan: the truth is checked against the prediction.
  r = run(dir, "ground-eval --pred '" + dir / "pred.label" + "' --truth '" + dir / "long.label" + "' --ground-classes 1");
  EXPECT_NE(r.code, 0);
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, dir / "long.label")) << r.err;
  // ground-eval: prediction of another length than the scan.
  r = run(dir, "ground-eval --pred '" + dir / "short_pred.label" + "' --truth '" + dir / "scan.label" +
                   "' --ground-classes 1 --scan '" + scan + "'");
  EXPECT_NE(r.code, 0);
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, dir / "short_pred.label")) << r.err;

  // ground-train: labels of another length than the scan.
  const std::string model = dir / "m.model";
  r = run(dir, "ground-train --scan '" + scan + "' --labels '" + dir / "long.label" +
                   "' --ground-classes 1 --output '" + model + "'");
  EXPECT_NE(r.code, 0);
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, dir / "long.label")) << r.err;
  expectNoOutput(dir, model);
}

TEST(Cli, EmptyAndAllNaNClouds) {
  TempDir dir("cli_empty");
  const std::string out = dir / "out.label";
  // A 0-byte .bin.
  writeRaw(dir / "empty.bin", "");
  // A PCD with 0 points.
  writeRaw(dir / "empty.pcd",
           "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
           "COUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 0\nDATA ascii\n");
  // 50 NaN points and 50 (0,0,0) no-returns.
  {
    Scan s;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int k = 0; k < 100; ++k) s.points.push_back(k % 2 ? Point{nan, nan, nan, 0.f} : Point{});
    io::writeBin(dir / "nan.bin", s);
  }
  for (const char* f : {"empty.bin", "empty.pcd", "nan.bin"}) {
    const std::string in = dir / f;
    const CliRun r = run(dir, groundArgs(in, out));
    EXPECT_NE(r.code, 0) << f;
    expectOneLine(r);
    EXPECT_TRUE(contains(r.err, in)) << r.err;
    expectNoOutput(dir, out);
    // Also with a cloud output.
    const CliRun p = run(dir, groundArgs(in, dir / "out.pcd"));
    EXPECT_NE(p.code, 0) << f;
    expectOneLine(p);
    expectNoOutput(dir, dir / "out.pcd");
  }
}

TEST(Cli, BadModels) {
  TempDir dir("cli_models");
  writeSynthetic(dir, "scan", 2);
  const std::string in = dir / "scan.bin", out = dir / "out.label";
  const std::string garbage = dir / "garbage.model", v99 = dir / "v99.model";
  writeRaw(garbage, "this is not a model\n\x01\x02\n");
  {
    std::string text = slurp(kVehicleModel);
    ASSERT_EQ(text.rfind("terramap-ground-model 1\n", 0), 0u);
    text.replace(0, text.find('\n'), "terramap-ground-model 99");
    writeRaw(v99, text);
  }
  CliRun r = run(dir, groundArgs(in, out, garbage));
  EXPECT_NE(r.code, 0);
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, garbage)) << r.err;
  expectNoOutput(dir, out);

  r = run(dir, groundArgs(in, out, v99));
  EXPECT_NE(r.code, 0);
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, v99)) << r.err;
  EXPECT_TRUE(contains(r.err, "version")) << r.err;
  expectNoOutput(dir, out);

  // A model that does not exist.
  r = run(dir, groundArgs(in, out, dir / "missing.model"));
  EXPECT_NE(r.code, 0);
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, "missing.model")) << r.err;
  expectNoOutput(dir, out);
}

// ---- successful runs ----------------------------------------------------------------------

TEST(Cli, GroundOnSyntheticScan) {
  TempDir dir("cli_ground");
  size_t n = 0;
  writeSynthetic(dir, "scan", 3, &n);
  ASSERT_GT(n, 5000u);
  const std::string in = dir / "scan.bin", out = dir / "out.label";
  const CliRun r = run(dir, groundArgs(in, out));
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out));
  EXPECT_EQ(fs::file_size(out), 4 * n);
  const std::vector<uint32_t> labels = readLabels(out);
  ASSERT_EQ(labels.size(), n);
  size_t count[3] = {0, 0, 0};
  for (uint32_t l : labels) {
    ASSERT_LE(l, 2u);
    ++count[l];
  }
  EXPECT_GT(count[1], n / 2) << "ground labels";
  EXPECT_GT(count[0], 0u) << "non-ground labels";
  const std::string yaml = slurp(out + ".params.yaml");
  EXPECT_TRUE(contains(yaml, "ground_above:")) << yaml;
  EXPECT_TRUE(contains(yaml, "command: ground")) << yaml;
  EXPECT_EQ(lineCount(r.out), 1u) << r.out;
  EXPECT_EQ(r.out.rfind("ground:", 0), 0u) << r.out;
  expectNoTmpLeftovers(dir);

  // A .pcd output: every point with its label.
  const CliRun p = run(dir, groundArgs(in, dir / "out.pcd"));
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_EQ(io::readScanField(dir / "out.pcd", "label"), labels);
}

TEST(Cli, TrainThenGroundThenEval) {
  TempDir dir("cli_train");
  size_t n = 0;
  writeSynthetic(dir, "a", 4);
  writeSynthetic(dir, "b", 5);
  writeSynthetic(dir, "c", 6, &n);
  const std::string model = dir / "synthetic.model";
  CliRun r = run(dir, "ground-train --scan '" + dir / "a.bin" + "' --labels '" + dir / "a.label" + "' --scan '" +
                       dir / "b.bin" + "' --labels '" + dir / "b.label" +
                       "' --ground-classes 1 --folds 2 --name synth --output '" + model + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(model));
  const std::string text = slurp(model);
  EXPECT_EQ(text.rfind("terramap-ground-model 1\n", 0), 0u) << text;
  EXPECT_TRUE(contains(text, "\nname synth\n")) << text;
  EXPECT_TRUE(contains(slurp(model + ".params.yaml"), "ground_above:"));
  EXPECT_TRUE(contains(r.out, "ground-train:")) << r.out;
  expectNoTmpLeftovers(dir);

  const std::string out = dir / "c_pred.label";
  r = run(dir, groundArgs(dir / "c.bin", out, model));
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_EQ(readLabels(out).size(), n);
  EXPECT_EQ(r.out.rfind("ground:", 0), 0u) << r.out;

  r = run(dir, "ground-eval --pred '" + out + "' --truth '" + dir / "c.label" +
                   "' --ground-classes 1 --ignore-classes 99 --scan '" + dir / "c.bin" + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "precision")) << r.out;
  EXPECT_TRUE(contains(r.out, "Type I")) << r.out;
  EXPECT_TRUE(contains(r.out, "column analysis")) << r.out;
  // F1 printed with 4 decimals; the model trained on the same kind of scene does well.
  const size_t at = r.out.find("F1 ");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_GT(std::stod(r.out.substr(at + 3)), 0.9) << r.out;

  // Without --scan: metrics but no column analysis.
  r = run(dir, "ground-eval --pred '" + out + "' --truth '" + dir / "c.label" + "' --ground-classes 1 --ignore-classes 99");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "precision")) << r.out;
  EXPECT_FALSE(contains(r.out, "column analysis")) << r.out;
}

// ---- camera commands: selfsup, visual-classify, visual-eval ------------------------------

/// A flat plane 1.73 m below the sensor ahead of it (x 2..20 m, y -8..8 m): all ground.
void writePlaneScan(const std::string& path) {
  Scan s;
  for (float x = 2.f; x < 20.f; x += 0.2f)
    for (float y = -8.f; y < 8.f; y += 0.2f) s.points.push_back({x, y, -1.73f, 0.5f});
  io::writeBin(path, s);
}

/// 320 x 240 pinhole camera at the LIDAR, looking along +x (forward) unless `up`: then along
/// +z, away from every point of the plane.
void writeCalib(const std::string& path, bool up = false) {
  CameraModel c;
  c.width = 320;
  c.height = 240;
  c.fx = c.fy = 300;
  c.cx = 160;
  c.cy = 120;
  if (!up) c.R_cam_lidar << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  io::writeCalibrationYaml(path, c);
}

void writeImage(const std::string& path, int w, int h) {
  cv::Mat img(h, w, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(255));
  io::writeImage(path, img);
}

/// Failure of selfsup: exit 1, one line naming `names`, containing `what`, no output folder.
void expectSelfsupFails(const TempDir& dir, const std::string& args, const std::string& names,
                        const std::string& what) {
  const CliRun r = run(dir, "selfsup " + args + " --output-dir out");
  EXPECT_EQ(r.code, 1) << r.err;
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, names)) << r.err;
  EXPECT_TRUE(contains(r.err, what)) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out")) << "output folder left behind";
  expectNoTmpLeftovers(dir);
}

TEST(CliSelfsup, BadInputs) {
  TempDir dir("cli_selfsup_bad");
  writePlaneScan(dir / "plane.bin");
  writeCalib(dir / "fwd.yaml");
  writeCalib(dir / "up.yaml", true);
  writeImage(dir / "img.png", 320, 240);
  writeImage(dir / "small.png", 300, 200);
  writeRaw(dir / "broken.yaml", "terramap_calibration: 1\nimage: {width: [\n");
  writeRaw(dir / "broken.txt", "P2: 1 2 3\nnonsense\n");
  writeRaw(dir / "trunc.png", slurp(dir / "img.png").substr(0, 100));
  // Image size differs from the calibration's.
  expectSelfsupFails(dir, "--scan plane.bin --image small.png --calib fwd.yaml", "small.png", "320x240");
  // Unreadable calibrations (terramap YAML and KITTI text).
  expectSelfsupFails(dir, "--scan plane.bin --image img.png --calib broken.yaml", "broken.yaml", "broken.yaml");
  expectSelfsupFails(dir, "--scan plane.bin --image img.png --calib broken.txt", "broken.txt", "broken.txt");
  expectSelfsupFails(dir, "--scan plane.bin --image img.png --calib missing.yaml", "missing.yaml", "missing.yaml");
  // Unreadable image.
  expectSelfsupFails(dir, "--scan plane.bin --image trunc.png --calib fwd.yaml", "trunc.png", "not a readable image");
  // No LIDAR point in view.
  expectSelfsupFails(dir, "--scan plane.bin --image img.png --calib up.yaml", "plane.bin", "no LIDAR point in view");
  // A flat plane gives only ground training pixels.
  expectSelfsupFails(dir, "--scan plane.bin --image img.png --calib fwd.yaml", "plane.bin", "too few training pixels");
  // Usage errors exit 2.
  const CliRun u = run(dir, "selfsup --scan plane.bin --image img.png --calib fwd.yaml");
  EXPECT_EQ(u.code, 2);
  EXPECT_TRUE(contains(u.err, "--output-dir"));
  const CliRun sel = run(dir, "selfsup --scan plane.bin --image img.png --calib fwd.yaml --output-dir o --select 16");
  EXPECT_EQ(sel.code, 2) << sel.err;
  // The table's bool settings take on / off; --no-refine is --refine-mask off, not both at once.
  for (const char* bad : {" --no-refine --refine-mask on", " --scale-to-image maybe", " --refine-mask"}) {
    const CliRun b = run(dir, std::string("selfsup --scan plane.bin --image img.png --calib fwd.yaml --output-dir o") + bad);
    EXPECT_EQ(b.code, 2) << bad << ": " << b.err;
    expectOneLine(b);
  }
  EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST(CliSelfsup, ParamsYamlRecordsEveryPart) {
  // params.yaml holds the chain's settings (the flags), then each part's whole table, nested as
  // SelfSupParams nests them, with the values the run used: unscaled here (--scale-to-image off).
  TempDir dir("cli_selfsup_params");
  const std::string d = TERRAMAP_SOURCE_DIR "/data/";
  const std::string image = d + "images/rellis3d_000104.jpg";
  CliRun r = run(dir, "selfsup --scan " + d + "scans/rellis3d_000104.bin --image " + image + " --calib " + d +
                          "calib/rellis3d_000104.yaml --output-dir out --select 3 --scale-to-image off --no-refine "
                          "--t1 0.4");
  ASSERT_EQ(r.code, 0) << r.err;
  const YAML::Node y = io::loadYaml(slurp(dir / "out/params.yaml"), "params.yaml");
  EXPECT_EQ(y["command"].as<std::string>(), "selfsup");
  EXPECT_EQ(y["select"].as<int>(), 3);
  EXPECT_EQ(y["visual"]["selection"]["select"].as<int>(), 3);
  EXPECT_FALSE(y["refine_mask"].as<bool>());
  EXPECT_FALSE(y["scale_to_image"].as<bool>());
  EXPECT_EQ(y["t1"].as<double>(), 0.4);
  EXPECT_EQ(y["training"]["tin"]["t1"].as<double>(), 0.4);
  const SelfSupParams defaults;  // unscaled: the defaults themselves
  EXPECT_EQ(y["training"]["purity_radius"].as<int>(), defaults.training.purity_radius);
  EXPECT_EQ(y["visual"]["features"]["haar_sizes"][2].as<int>(), defaults.visual.features.haar_sizes[2]);
  EXPECT_EQ(y["refine"]["decision_smoothing"].as<int>(), defaults.refine.decision_smoothing);
  EXPECT_EQ(y["visual"]["selection"]["weak"]["kernel"].as<std::string>(), "rbf");
  EXPECT_EQ(y["dense"]["mode"].as<std::string>(), "fast");
  const std::vector<double> grid = y["visual"]["C_grid"].as<std::vector<double>>();
  EXPECT_NE(std::find(grid.begin(), grid.end(), y["C"].as<double>()), grid.end());
  EXPECT_TRUE(contains(slurp(dir / "out/summary.json"), "\"refined\": false"));
  EXPECT_EQ(slurp(dir / "out/mask.png"), slurp(dir / "out/mask_raw.png"));
  // visual-classify records its parts the same way: the table mode, and no refine section unrefined.
  r = run(dir, "visual-classify --model out/visual.model --image " + image + " --output m.png --no-refine --exact");
  ASSERT_EQ(r.code, 0) << r.err;
  const YAML::Node v = io::loadYaml(slurp(dir / "m.png.params.yaml"), "m.png.params.yaml");
  EXPECT_EQ(v["dense"]["mode"].as<std::string>(), "exact");
  EXPECT_FALSE(v["refine_mask"].as<bool>());
  EXPECT_FALSE(v["refine"]);
}

TEST(CliVisual, BadInputs) {
  TempDir dir("cli_visual_bad");
  writeImage(dir / "img.png", 64, 48);
  writeRaw(dir / "bad.model", "terramap-visual-model 1\nfeatures R G\n");
  CliRun r = run(dir, "visual-classify --model bad.model --image img.png --output m.png");
  EXPECT_EQ(r.code, 1);
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, "bad.model")) << r.err;
  EXPECT_FALSE(fs::exists(dir / "m.png"));
  r = run(dir, "visual-classify --model bad.model --image img.png --output m.jpg");
  EXPECT_EQ(r.code, 2);
  cv::Mat a(48, 64, CV_8UC1, cv::Scalar(255)), b(40, 64, CV_8UC1, cv::Scalar(0));
  io::writeImage(dir / "a.png", a);
  io::writeImage(dir / "b.png", b);
  r = run(dir, "visual-eval --mask a.png --truth b.png");
  EXPECT_EQ(r.code, 1);
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, "b.png") && contains(r.err, "64x40")) << r.err;
  r = run(dir, "visual-eval --mask img.png --truth a.png");  // colour mask
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.err, "img.png")) << r.err;
  // A mask against itself: accuracy 1.
  r = run(dir, "visual-eval --mask a.png --truth a.png");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "accuracy 1.0000")) << r.out;
  r = run(dir, "visual-eval --mask a.png --truth a.png --roc x");
  EXPECT_EQ(r.code, 2);
}

TEST(CliVisual, IouAndBestRowOracle) {
  // Issue 21: the non-ground IoU, the mIoU and the best-row oracle, hand-computed. Truth (255
  // ground) per row: 000, 001, 101, 111; the mask calls the bottom two rows ground:
  // TP 5 FP 1 TN 5 FN 1, both IoUs 5/7. The best row is 2 (the mask itself): mIoU 5/7, accuracy 10/12.
  TempDir dir("cli_visual_iou");
  cv::Mat truth(4, 3, CV_8UC1, cv::Scalar(0)), mask(4, 3, CV_8UC1, cv::Scalar(0));
  for (const cv::Point p : {cv::Point(2, 1), cv::Point(0, 2), cv::Point(2, 2), cv::Point(0, 3), cv::Point(1, 3), cv::Point(2, 3)})
    truth.at<uint8_t>(p) = 255;
  mask.rowRange(2, 4).setTo(255);
  io::writeImage(dir / "t.png", truth);
  io::writeImage(dir / "m.png", mask);
  const CliRun r = run(dir, "visual-eval --mask m.png --truth t.png");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "TP 5  FP 1  TN 5  FN 1")) << r.out;
  EXPECT_TRUE(contains(r.out, "ground IoU 0.7143  non-ground IoU 0.7143  mIoU 0.7143")) << r.out;
  EXPECT_TRUE(contains(r.out, "best-row oracle: row 2 of 4 (ground from it down), mIoU 0.7143  accuracy 0.8333")) << r.out;
}

/// Value after `key` in a line of `text` ("accuracy 0.9355 ..."), NaN when absent.
double metric(const std::string& text, const std::string& key) {
  const size_t at = text.find(key + " ");
  return at == std::string::npos ? std::nan("") : std::atof(text.c_str() + at + key.size() + 1);
}

TEST(CliSelfsup, KittiObjectFramesRun) {
  TERRAMAP_REQUIRE_SHARED(base, "kitti_object");
  TempDir dir("cli_selfsup_kitti");
  for (const std::string f : {"000000", "000001", "000002"}) {
    const CliRun r = run(dir, "selfsup --scan '" + base + "/velodyne/" + f + ".bin' --image '" + base + "/image_2/" + f +
                                  ".png' --calib '" + base + "/calib/" + f + ".txt' --output-dir " + f);
    ASSERT_EQ(r.code, 0) << f << ": " << r.err;
    std::printf("kitti %s: %s", f.c_str(), r.out.c_str());
    const cv::Mat img = io::readColorImage(base + "/image_2/" + f + ".png");
    const cv::Mat mask = io::readGrayImage(dir / (f + "/mask.png"));
    EXPECT_EQ(mask.size(), img.size());
    const double ground = double(cv::countNonZero(mask)) / double(mask.total());
    EXPECT_GT(ground, 0.05) << f;
    EXPECT_LT(ground, 0.8) << f;
    // The top rows of a road scene are never ground (horizon constraint).
    EXPECT_EQ(cv::countNonZero(mask.rowRange(0, mask.rows / 10)), 0) << f;
  }
}

TEST(CliSelfsup, Rellis000104EndToEnd) {
  TERRAMAP_REQUIRE_SHARED(scan, "rellis3d_000104/000104.bin");
  TERRAMAP_REQUIRE_SHARED(image, "rellis3d_000104/frame000104-1581624663_149.jpg");
  TERRAMAP_REQUIRE_SHARED(truth, "rellis3d_000104/frame000104-1581624663_149.png");
  TempDir dir("cli_selfsup_rellis");
  const std::string calib = TERRAMAP_SOURCE_DIR "/data/calib/rellis3d_000104.yaml";
  CliRun r = run(dir, "selfsup --scan '" + scan + "' --image '" + image + "' --calib '" + calib + "' --output-dir out");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"mask.png", "mask_raw.png", "training.png", "training.csv", "visual.model", "summary.json", "params.yaml"})
    EXPECT_TRUE(fs::exists(dir.path() / "out" / f)) << f;
  const cv::Mat mask = io::readGrayImage(dir / "out/mask.png");
  EXPECT_EQ(mask.cols, 1920);
  EXPECT_EQ(mask.rows, 1200);
  const std::string classes = " --ground-classes 1,3,10,23,31,33 --ignore-classes 0,7";
  r = run(dir, "visual-eval --mask out/mask.png --truth '" + truth + "'" + classes);
  ASSERT_EQ(r.code, 0) << r.err;
  std::printf("%s", r.out.c_str());
  EXPECT_GE(metric(r.out, "accuracy"), 0.93) << r.out;
  // visual-classify with the written model reproduces the per-pixel mask; refined, it is close
  // to selfsup's mask (which also used the LIDAR: horizon, supported regions).
  r = run(dir, "visual-classify --model out/visual.model --image '" + image + "' --output again.png --no-refine");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(dir / "again.png"), slurp(dir / "out/mask_raw.png"));
  r = run(dir, "visual-classify --model out/visual.model --image '" + image + "' --output refined.png");
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat refined = io::readGrayImage(dir / "refined.png");
  EXPECT_GT(double(cv::countNonZero(refined == mask)) / double(mask.total()), 0.95);
  // ROC curves of the selected / all / remaining-feature classifiers.
  r = run(dir, "visual-eval --mask out/mask_raw.png --truth '" + truth + "'" + classes + " --image '" + image +
                   "' --training out/training.csv --model out/visual.model --roc roc --roc-pixels 20000");
  ASSERT_EQ(r.code, 0) << r.err;
  std::printf("%s", r.out.c_str());
  const std::string csv = slurp(dir / "roc.csv");
  for (const char* c : {"selected,", "all,", "remaining,"}) EXPECT_TRUE(contains(csv, c)) << c;
  EXPECT_TRUE(fs::exists(dir / "roc.png"));
  EXPECT_TRUE(contains(slurp(dir / "roc.params.yaml"), "command: visual-eval"));
  EXPECT_TRUE(contains(slurp(dir / "refined.png.params.yaml"), "command: visual-classify"));
  EXPECT_TRUE(contains(slurp(dir / "out/params.yaml"), "t1: 0.3"));
  for (const char* c : {"ROC selected", "ROC all", "ROC remaining"}) EXPECT_TRUE(contains(r.out, c)) << r.out;
  expectNoTmpLeftovers(dir);
  // A rerun that fails part way (the disk "fills" after 1 MB: the masks fit, the training
  // overlay does not) changes none of the previous outputs: they change together or not at all.
  std::map<std::string, std::string> before;
  for (const auto& e : fs::directory_iterator(dir.path() / "out")) before[e.path().filename().string()] = slurp(e.path().string());
  r = runShell(dir, "trap '' XFSZ; ulimit -f 1024; '" TERRAMAP_EXE "' selfsup --scan '" + scan + "' --image '" + image +
                        "' --calib '" + calib + "' --output-dir out --select 4");
  EXPECT_EQ(r.code, 1) << r.err;
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, "out/")) << r.err;
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir.path() / "out")) {
    ++files;
    EXPECT_EQ(slurp(e.path().string()), before[e.path().filename().string()]) << e.path();
  }
  EXPECT_EQ(files, before.size());
  // visual-classify over a folder of frames (batch mode): each mask as the single-image run gives.
  fs::create_directories(dir.path() / "frames");
  fs::copy_file(image, dir.path() / "frames/a.jpg");
  fs::copy_file(image, dir.path() / "frames/b.jpg");
  r = run(dir, "visual-classify --model out/visual.model --image frames --output 'masks/{stem}.png' --jobs 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(dir / "masks/a.png"), slurp(dir / "refined.png"));
  EXPECT_EQ(slurp(dir / "masks/b.png"), slurp(dir / "refined.png"));
  // visual-classify too: a mask that cannot be written leaves the old mask and params.yaml.
  const std::string old_mask = slurp(dir / "refined.png"), old_yaml = slurp(dir / "refined.png.params.yaml");
  r = runShell(dir, "trap '' XFSZ; ulimit -f 1; '" TERRAMAP_EXE "' visual-classify --model out/visual.model --image '" +
                        image + "' --output refined.png --no-refine");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "refined.png")) << r.err;
  EXPECT_EQ(slurp(dir / "refined.png"), old_mask);
  EXPECT_EQ(slurp(dir / "refined.png.params.yaml"), old_yaml);
  expectNoTmpLeftovers(dir);
}

// ---- simulate -----------------------------------------------------------------------------

TEST(CliSimulate, ForestLayoutDeterminismAndBadInput) {
  TempDir dir("cli_simulate");
  CliRun r = run(dir, "simulate forest --frames 2 --seed 4 --output-dir a");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"velodyne/000000.bin", "velodyne/000001.bin", "labels/000001.label", "image_2/000001.png",
                        "gt_2/000001.png", "calib.yaml", "poses.txt", "params.yaml"})
    EXPECT_TRUE(fs::exists(dir.path() / "a" / f)) << f;
  EXPECT_EQ(lineCount(slurp(dir / "a/poses.txt")), 2u);
  // The written files read back through the project's readers.
  const Scan s = io::readScan(dir / "a/velodyne/000001.bin");
  EXPECT_EQ(io::readLabelFile(dir / "a/labels/000001.label", s.size()).size(), s.size());
  const CameraModel cam = io::readCalibrationYaml(dir / "a/calib.yaml");
  EXPECT_EQ(io::readGrayImage(dir / "a/gt_2/000001.png").size(), cv::Size(cam.width, cam.height));
  // Same seed, same bytes.
  r = run(dir, "simulate forest --frames 2 --seed 4 --output-dir b");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const auto& e : fs::recursive_directory_iterator(dir.path() / "a")) {
    if (!e.is_regular_file() || e.path().filename() == "params.yaml") continue;
    const fs::path rel = fs::relative(e.path(), dir.path() / "a");
    EXPECT_EQ(slurp(e.path().string()), slurp((dir.path() / "b" / rel).string())) << rel;
  }
  // Bad input.
  for (const char* frames : {"0", "-3", "x"}) {
    r = run(dir, std::string("simulate forest --frames ") + frames + " --output-dir c");
    EXPECT_EQ(r.code, 2) << frames;
    expectOneLine(r);
    EXPECT_FALSE(fs::exists(dir / "c"));
  }
  r = run(dir, "simulate forest --frames 1 --output-dir a");  // exists, not empty
  EXPECT_EQ(r.code, 1);
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, "a: exists and is not empty")) << r.err;
  r = run(dir, "simulate forest --frames 1 --seed 9 --output-dir a --force");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(lineCount(slurp(dir / "a/poses.txt")), 1u);
  EXPECT_FALSE(fs::exists(dir / "a/velodyne/000001.bin"));  // replaced, not merged
  r = run(dir, "simulate alley --frames 1 --output-dir s");
  EXPECT_EQ(r.code, 2);
  r = run(dir, "simulate forest --frames 1 --output-dir t --lidar laser");
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(fs::exists(dir / "t"));
  expectNoTmpLeftovers(dir);
}

TEST(CliSimulate, RgbdTumLayout) {
  TempDir dir("cli_simulate_rgbd");
  CliRun r = run(dir, "simulate rgbd --frames 4 --seed 2 --output-dir a");
  ASSERT_EQ(r.code, 0) << r.err;
  // groundtruth.txt through the project's TUM reader; rgb.txt / depth.txt name existing files.
  const auto poses = io::readTumTrajectory(dir / "a/groundtruth.txt");
  ASSERT_EQ(poses.size(), 4u);
  EXPECT_NEAR(poses[1].stamp - poses[0].stamp, 1.0 / 30.0, 1e-5);
  EXPECT_NEAR((poses[3].T_world_cam.translation() - poses[0].T_world_cam.translation()).x(), 0.1, 1e-6);
  for (const char* list : {"rgb.txt", "depth.txt"}) {
    std::istringstream in(slurp(dir / (std::string("a/") + list)));
    std::string line;
    size_t n = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ls(line);
      double stamp = 0;
      std::string file;
      ASSERT_TRUE(bool(ls >> stamp >> file)) << line;
      EXPECT_NEAR(stamp, poses[n].stamp, 1e-6);
      EXPECT_TRUE(fs::exists(dir.path() / "a" / file)) << file;
      if (std::string(list) == "depth.txt") {
        const cv::Mat d = io::readDepthImage((dir.path() / "a" / file).string());
        EXPECT_EQ(d.size(), cv::Size(640, 480));
        EXPECT_GT(cv::countNonZero(d), 640 * 480 / 4);
      }
      ++n;
    }
    EXPECT_EQ(n, 4u) << list;
  }
  EXPECT_EQ(io::readGrayImage(dir / "a/terrain/" + std::string("1000.033333.png")).size(), cv::Size(640, 480));
  r = run(dir, "simulate rgbd --frames 4 --seed 2 --output-dir b");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const auto& e : fs::recursive_directory_iterator(dir.path() / "a")) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), dir.path() / "a");
    EXPECT_EQ(slurp(e.path().string()), slurp((dir.path() / "b" / rel).string())) << rel;
  }
  r = run(dir, "simulate rgbd --frames 0 --output-dir c");
  EXPECT_EQ(r.code, 2);
  r = run(dir, "simulate rgbd --frames 1 --output-dir a");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.err, "--force")) << r.err;
  expectNoTmpLeftovers(dir);
}

TEST(CliSimulate, StreetLayout) {
  TempDir dir("cli_simulate_street");
  CliRun r = run(dir, "simulate street --frames 3 --seed 5 --output-dir a");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(io::readColorImage(dir / "a/frames/000002.png").size(), cv::Size(768, 576));
  EXPECT_EQ(io::readGrayImage(dir / "a/terrain_gt.png").size(), cv::Size(768, 576));
  std::istringstream in(slurp(dir / "a/objects.txt"));
  std::string line;
  size_t n = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    int frame = -1, id = 0, x = 0, y = 0, w = 0, h = 0, vis = 0;
    std::string cls;
    ASSERT_TRUE(bool(ls >> frame >> id >> cls >> x >> y >> w >> h >> vis)) << line;
    EXPECT_TRUE(frame >= 0 && frame < 3);
    EXPECT_TRUE(cls == "person" || cls == "vehicle") << cls;
    EXPECT_GT(w * h, 0);
    ++n;
  }
  EXPECT_GT(n, 10u);
  r = run(dir, "simulate street --frames 3 --seed 5 --output-dir b");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(dir / "a/objects.txt"), slurp(dir / "b/objects.txt"));
  EXPECT_EQ(slurp(dir / "a/frames/000001.png"), slurp(dir / "b/frames/000001.png"));
  r = run(dir, "simulate street --frames -1 --output-dir c");
  EXPECT_EQ(r.code, 2);
  expectNoTmpLeftovers(dir);
}


// ---- reliability (issue 13): no lost user data, no partial output, strict flags ------------


TEST(CliReliability, OutputEqualToInputIsRefused) {
  TempDir dir("cli_rel_same");
  writeSynthetic(dir, "s", 3);
  Scan s = io::readScan(dir / "s.bin");
  io::writeLabeledCloud(dir / "s.pcd", s, {});
  const std::string before = slurp(dir / "s.pcd");
  fs::create_symlink("s.pcd", dir.path() / "link.pcd");
  for (const std::string out : {"s.pcd", "./s.pcd", "link.pcd"}) {
    const CliRun r = run(dir, groundArgs("s.pcd", out));
    EXPECT_EQ(r.code, 1) << out << ": " << r.err;
    expectOneLine(r);
    EXPECT_TRUE(contains(r.err, "is the input")) << r.err;
    EXPECT_EQ(slurp(dir / "s.pcd"), before) << out;
    EXPECT_FALSE(fs::exists(dir / (out + ".params.yaml")));
  }
  // The model is an input too, and ground-train's output may not be its scan.
  CliRun r = run(dir, groundArgs("s.bin", "m.label", dir / "s.pcd") );
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(slurp(dir / "s.pcd"), before);
  const std::string bin = slurp(dir / "s.bin");
  r = run(dir, "ground-train --scan s.bin --labels s.label --ground-classes 1 --output s.bin");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "s.bin: is the input")) << r.err;
  EXPECT_EQ(slurp(dir / "s.bin"), bin);
  writeImage(dir / "i.png", 64, 48);
  const std::string img = slurp(dir / "i.png");
  writeRaw(dir / "v.model", "terramap-visual-model 1\n");
  r = run(dir, "visual-classify --model v.model --image i.png --output i.png");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "i.png: is the input")) << r.err;
  EXPECT_EQ(slurp(dir / "i.png"), img);
  expectNoTmpLeftovers(dir);
}

TEST(CliReliability, SimulateOutputFolderForms) {
  TempDir dir("cli_rel_simdir");
  fs::create_directories(dir.path() / "results");
  writeRaw(dir / "results/old.txt", "old");
  writeRaw(dir / "keep.txt", "user data");
  // A trailing slash names the same folder: replaced with --force, its parent untouched.
  CliRun r = run(dir, "simulate forest --frames 1 --output-dir results/ --force");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "results/poses.txt"));
  EXPECT_FALSE(fs::exists(dir / "results/old.txt"));
  EXPECT_EQ(slurp(dir / "keep.txt"), "user data");
  // A new folder with a trailing slash, without --force.
  r = run(dir, "simulate forest --frames 1 --output-dir new/");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "new/poses.txt"));
  // "." and the folder's parent are refused, and nothing is deleted.
  r = run(dir, "simulate forest --frames 1 --output-dir . --force");
  EXPECT_EQ(r.code, 1) << r.err;
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, "current folder")) << r.err;
  r = run(dir, "simulate forest --frames 1 --output-dir .. --force");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(slurp(dir / "keep.txt"), "user data");
  EXPECT_TRUE(fs::exists(dir / "results/poses.txt"));
  // Empty name: a usage error, not a bare filesystem error.
  r = run(dir, "simulate forest --frames 1 --output-dir ''");
  EXPECT_EQ(r.code, 2) << r.err;
  expectOneLine(r);
  // A parent that is a file: one line naming it.
  r = run(dir, "simulate forest --frames 1 --output-dir keep.txt/sub");
  EXPECT_EQ(r.code, 1) << r.err;
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, "keep.txt")) << r.err;
  EXPECT_FALSE(contains(r.err, "filesystem error")) << r.err;
  // Too many frames is a usage error before anything is allocated.
  r = run(dir, "simulate forest --frames 5000000 --output-dir big");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_FALSE(fs::exists(dir / "big"));
  expectNoTmpLeftovers(dir);
}

TEST(CliReliability, FailedRunKeepsPreviousOutputs) {
  TempDir dir("cli_rel_keep");
  writeSynthetic(dir, "s", 5);
  ASSERT_EQ(run(dir, groundArgs("s.bin", "o.label") + " --tin t.ply").code, 0);
  const std::string label = slurp(dir / "o.label"), tin = slurp(dir / "t.ply"),
                    yaml = slurp(dir / "o.label.params.yaml");
  // Writes fail (file size limit; SIGXFSZ ignored so write() reports EFBIG): exit 1, one line,
  // every old output as it was, no temporary left.
  CliRun r = runShell(dir, "trap '' XFSZ; ulimit -f 1; '" + kExe + "' " + groundArgs("s.bin", "o.label") +
                               " --tin t.ply --ground-above 0.2");
  EXPECT_EQ(r.code, 1) << r.err;
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, "o.label") || contains(r.err, "t.ply")) << r.err;
  EXPECT_EQ(slurp(dir / "o.label"), label);
  EXPECT_EQ(slurp(dir / "t.ply"), tin);
  EXPECT_EQ(slurp(dir / "o.label.params.yaml"), yaml);
  // An output that cannot be written at all (the TIN name is a folder; the params.yaml name is
  // a folder): refused before anything is written.
  fs::create_directories(dir.path() / "tdir.ply");
  r = run(dir, groundArgs("s.bin", "p.label") + " --tin tdir.ply");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "tdir.ply")) << r.err;
  EXPECT_FALSE(fs::exists(dir / "p.label"));
  fs::create_directories(dir.path() / "q.label.params.yaml");
  r = run(dir, groundArgs("s.bin", "q.label"));
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "q.label"));
  r = run(dir, "ground-train --scan s.bin --labels s.label --ground-classes 1 --folds 0 --output q.label");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_FALSE(fs::is_regular_file(dir / "q.label"));
  // Missing folders of an output are created, and removed again when the run fails.
  r = run(dir, groundArgs("missing.bin", "deep/er/o.label"));
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_FALSE(fs::exists(dir / "deep"));
  expectNoTmpLeftovers(dir);
}

TEST(CliReliability, LongOutputNames) {
  TempDir dir("cli_rel_long");
  writeSynthetic(dir, "s", 6);
  // 240 characters: OUT.params.yaml is 252, legal; temporaries must not push past NAME_MAX.
  const std::string n240 = std::string(240 - 6, 'a') + ".label";
  CliRun r = run(dir, groundArgs("s.bin", n240));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / n240));
  EXPECT_TRUE(fs::exists(dir / (n240 + ".params.yaml")));
  // 250: its params.yaml name (262) cannot exist; refused up front, nothing written.
  const std::string n250 = std::string(250 - 6, 'b') + ".label";
  r = run(dir, groundArgs("s.bin", n250));
  EXPECT_EQ(r.code, 1) << r.err;
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, "more than the file system allows")) << r.err;
  EXPECT_FALSE(fs::exists(dir / n250));
  expectNoTmpLeftovers(dir);
}

TEST(CliReliability, SignalCleansUpAndStaleTemporariesAreSwept) {
  TempDir dir("cli_rel_signal");
  // SIGTERM while simulate writes: exit 128 + 15, no output folder, no temporary folder.
  CliRun r = runShell(dir, "'" + kExe + "' simulate forest --frames 60 --output-dir sim & P=$!; "
                      "for i in $(seq 1 100); do ls -a | grep -q '^\\.terramap-' && break; sleep 0.1; done; "
                      "sleep 0.5; kill -TERM $P; wait $P");
  EXPECT_EQ(r.code, 143) << r.err;
  EXPECT_TRUE(contains(r.err, "interrupted by SIGTERM")) << r.err;
  EXPECT_FALSE(fs::exists(dir / "sim"));
  expectNoTmpLeftovers(dir);
  // A temporary of a process that is gone (say, killed with SIGKILL) is removed by the next
  // run that writes into the same folder; one of a live process is kept.
  int dead = 4194000;
  while (dead > 1000 && ::kill(dead, 0) == 0) --dead;
  const fs::path stale = dir.path() / (".terramap-" + std::to_string(dead) + "-0123abcd.d");
  const fs::path live = dir.path() / (".terramap-" + std::to_string(::getpid()) + "-0123abcd.tmp");
  fs::create_directories(stale / "velodyne");
  writeRaw((stale / "velodyne/x.bin").string(), "x");
  writeRaw(live.string(), "x");
  writeSynthetic(dir, "s", 7);
  r = run(dir, groundArgs("s.bin", "o.label"));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  fs::remove(live);
}

TEST(CliSettings, FlagsAndParamsYamlComeFromTheSettingsTable) {
  TempDir dir("cli_settings");
  writeSynthetic(dir, "s", 8);
  // Every ground setting is a flag of ground-train; of ground all but those a model fixes.
  const CliRun train_help = run(dir, "ground-train --help");
  const CliRun ground_help = run(dir, "ground --help");
  ASSERT_EQ(train_help.code, 0);
  ASSERT_EQ(ground_help.code, 0);
  for (const auto& st : GroundParams::settings()) {
    EXPECT_TRUE(contains(train_help.out, "--" + st.flag() + " ")) << st.key;
    EXPECT_EQ(contains(ground_help.out, "--" + st.flag() + " "), !st.learned) << st.key;
  }
  const CliRun fixed = run(dir, groundArgs("s.bin", "o.label") + " --features f1,f2");
  EXPECT_EQ(fixed.code, 2) << fixed.err;
  // params.yaml is YAML: a path YAML would misread is quoted, lists are lists, every setting
  // is there with its effective value.
  const std::string out = dir / "a: b #c.label";
  const CliRun r = run(dir, groundArgs("s.bin", out) + " --ground-above 0.25 --sensor-origin 1,2,3 --up z");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string text = slurp(out + ".params.yaml");
  const YAML::Node y = io::loadYaml(text, out + ".params.yaml");
  EXPECT_EQ(y["output"].as<std::string>(), out) << text;
  EXPECT_EQ(y["ground_above"].as<double>(), 0.25);
  EXPECT_EQ(y["up"].as<std::string>(), "z");
  ASSERT_TRUE(y["sensor_origin"].IsSequence()) << text;
  EXPECT_EQ(y["sensor_origin"][2].as<double>(), 3.0);
  ASSERT_TRUE(y["features"].IsSequence()) << text;
  EXPECT_EQ(y["features"].size(), 8u);
  EXPECT_FALSE(y["rays_to_all_points"].as<bool>());
  for (const auto& st : GroundParams::settings()) EXPECT_TRUE(y[st.key].IsDefined()) << st.key << "\n" << text;
  // A value out of its range is named by its flag.
  const CliRun bad = run(dir, groundArgs("s.bin", "o.label") + " --densify-cell 0.5");
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(contains(bad.err, "--densify-cell must be 0 or in [1, 500] m, got 0.5")) << bad.err;
}

TEST(CliReliability, StrictFlags) {
  TempDir dir("cli_rel_flags");
  writeSynthetic(dir, "s", 8);
  const std::string g = groundArgs("s.bin", "o.label");
  for (const std::string& bad :
       {g + " --help=1", g + " --sensor-origin 1,2,3,", g + " --ground-above 0x10", g + " --ground-above ' 0.5'",
        g + " --ground-above 1e-400", g + " --ground-above 1e400", g + " --ground-above inf",
        g + " --column-size -1",
        std::string("ground-train --scan s.bin --labels s.label --ground-classes 1 --output m.model --C -1"),
        std::string("ground-train --scan s.bin --labels s.label --ground-classes 1 --output m.model --folds 1"),
        std::string("ground-train --scan s.bin --labels s.label --ground-classes 1, --output m.model"),
        std::string("ground-train --scan s.bin --labels s.label --ground-classes '' --output m.model"),
        std::string("ground-train --scan s.bin --labels s.label --ground-classes 1 --output m.model --tune-height 0.2,"),
        std::string("ground-eval --pred s.label --truth s.label --ground-classes 1 --column-size -1"),
        std::string("ground-eval --pred s.label --truth s.label --ground-classes ''"),
        std::string("selfsup --scan s.bin --image i.png --calib c.yaml --output-dir o --t2 -1"),
        std::string("visual-eval --mask a.png --truth a.png --roc-pixels 5")}) {
    const CliRun r = run(dir, bad);
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.err;
    expectOneLine(r);
  }
  EXPECT_FALSE(fs::exists(dir / "o.label"));
  EXPECT_FALSE(fs::exists(dir / "m.model"));
  // The README's ground flags exist, and land in params.yaml.
  CliRun r = run(dir, g + " --column-size 0.6 --voxel-size 0.6 --pyramid-levels 3");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string y = slurp(dir / "o.label.params.yaml");
  EXPECT_TRUE(contains(y, "column_size: 0.6")) << y;
  EXPECT_TRUE(contains(y, "pyramid_levels: 3")) << y;
  // visual-eval with every pixel ignored fails instead of printing zeros.
  cv::Mat a(8, 8, CV_8UC1, cv::Scalar(3));
  io::writeImage(dir / "a.png", a);
  r = run(dir, "visual-eval --mask a.png --truth a.png --ground-classes 1 --ignore-classes 3");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "a.png")) << r.err;
}

TEST(CliReliability, HugeZNamesTheScan) {
  TempDir dir("cli_rel_z");
  Scan s = synthetic(9).scan;
  s.points[10].z = -5e18f;
  io::writeBin(dir / "z.bin", s);
  const CliRun r = run(dir, groundArgs("z.bin", "o.label"));
  EXPECT_EQ(r.code, 1) << r.err;
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, "z.bin: scan coordinates exceed")) << r.err;
  EXPECT_FALSE(fs::exists(dir / "o.label"));
}

TEST(CliReliability, ImageArgumentThatIsNotAFile) {
  TempDir dir("cli_rel_notfile");
  writeSynthetic(dir, "s", 10);
  fs::create_directories(dir.path() / "folder.png");
  ASSERT_EQ(::mkfifo((dir / "fifo.png").c_str(), 0600), 0);
  writeCalib(dir / "c.yaml");
  for (const std::string img : {"folder.png", "fifo.png"}) {
    const CliRun r = run(dir, "selfsup --scan s.bin --image " + img + " --calib c.yaml --output-dir o");
    EXPECT_EQ(r.code, 1) << r.err;
    expectOneLine(r);
    EXPECT_TRUE(contains(r.err, img)) << r.err;
    EXPECT_FALSE(contains(r.err, "no such file")) << r.err;
    EXPECT_TRUE(contains(r.err, img == "folder.png" ? "is a folder" : "FIFO")) << r.err;
    EXPECT_FALSE(fs::exists(dir / "o"));
  }
}


// ---- pipelines and batches (issue 12) ------------------------------------------------------

TEST(CliRun, PipelineErrorsNameTheLine) {
  TempDir dir("cli_run_bad");
  writeSynthetic(dir, "s", 11);
  auto expectLine = [&](const std::string& name, const std::string& yaml, int line, const std::string& what) {
    writeRaw(dir / name, yaml);
    const CliRun r = run(dir, "run " + name + " --output-dir out_" + name);
    EXPECT_EQ(r.code, 1) << name << ": " << r.err;
    expectOneLine(r);
    EXPECT_TRUE(contains(r.err, name + ": line " + std::to_string(line) + ":")) << r.err;
    EXPECT_TRUE(contains(r.err, what)) << r.err;
    EXPECT_FALSE(fs::exists(dir / ("out_" + name))) << "nothing may run or be written";
  };
  const std::string head = "terramap_pipeline: 1\nitems:\n  scan: s.bin\nstages:\n";
  expectLine("stage.yaml", head + "  - grond:\n      input: \"{scan}\"\n", 5, "unknown stage 'grond'");
  expectLine("key.yaml", head + "  - ground:\n      input: \"{scan}\"\n      ground_abov: 0.3\n", 7,
             "stage ground has no key 'ground_abov'");
  expectLine("runkey.yaml", head + "  - ground:\n      input: \"{scan}\"\n      jobs: 2\n", 7, "has no key 'jobs'");
  expectLine("missing.yaml", "terramap_pipeline: 1\nitems:\n  scan: nowhere/*.bin\nstages:\n  - ground:\n      input: x\n", 3,
             "matches no file");
  expectLine("var.yaml",
             "terramap_pipeline: 1\nitems:\n  scan: s.bin\nvars:\n  image: img/{stem}.png\nstages:\n"
             "  - ground:\n      input: \"{scan}\"\n      output: o.label\n",
             5, "does not exist");
  expectLine("undef.yaml", head + "  - ground:\n      input: \"{scna}\"\n", 6, "{scna} is not defined");
  expectLine("dup.yaml", head + "  - ground:\n      input: \"{scan}\"\n      input: x\n", 7, "given twice");
  expectLine("switch.yaml", head + "  - selfsup:\n      exact: maybe\n", 6, "true or false");
  expectLine("version.yaml", "terramap_pipeline: 2\nitems:\n  scan: s.bin\nstages:\n  - ground: {}\n", 1, "version 1");
  // A stage that fails at run time: exit 1, the item named, its log kept, no marker.
  writeRaw(dir / "fails.yaml", head + "  - ground:\n      input: \"{scan}\"\n      output: o.txt\n");
  const CliRun r = run(dir, "run fails.yaml --output-dir of");
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(contains(r.err, "s: terramap ground: --output must end in")) << r.err;
  EXPECT_TRUE(fs::exists(dir / "of/logs/s.log"));
  EXPECT_FALSE(fs::exists(dir / "of/.batch/s.done"));
}

TEST(CliRun, BatchResumesAndShardsUnionToTheWholeRun) {
  TempDir dir("cli_run_batch");
  fs::create_directories(dir.path() / "scans");
  for (uint32_t k = 0; k < 5; ++k) {
    const Synthetic s = synthetic(20 + k);
    io::writeBin(dir / ("scans/s" + std::to_string(k) + ".bin"), s.scan);
  }
  writeRaw(dir / "p.yaml", "terramap_pipeline: 1\nitems:\n  scan: scans/*.bin\noutput_dir: whole\nstages:\n"
                           "  - ground:\n      input: \"{scan}\"\n      output: \"{stem}.label\"\n"
                           "      model: " + kVehicleModel + "\n      tin: \"{stem}_tin.ply\"\n");
  CliRun r = run(dir, "run p.yaml --jobs 2");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "5 run (5 ok, 0 failed)")) << r.out;
  EXPECT_TRUE(contains(slurp(dir / "whole/run.yaml"), "ground:")) << "effective configuration beside the outputs";
  // Resume: a finished item is not redone; a removed marker makes it run again.
  fs::remove(dir.path() / "whole/.batch/s3.done");
  r = run(dir, "run p.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "1 run (1 ok, 0 failed), 4 already done")) << r.out;
  // Shards 1/3, 2/3, 3/3 into one folder: byte for byte the whole run.
  for (const char* k : {"1/3", "2/3", "3/3"}) {
    r = run(dir, std::string("run p.yaml --output-dir sharded --shard ") + k);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir.path() / "whole")) {
    if (!e.is_regular_file() || e.path().filename() == "run.yaml") continue;
    ++files;
    EXPECT_EQ(slurp(e.path().string()), slurp((dir.path() / "sharded" / e.path().filename()).string())) << e.path();
  }
  EXPECT_EQ(files, 15u);  // label, params.yaml and TIN of 5 scans
  // The per-item command: ground over a folder, with {stem} in the output names.
  r = run(dir, "ground scans --output 'per/{stem}.label' --model '" + kVehicleModel + "' --tin 'per/{stem}_tin.ply' --jobs 2");
  ASSERT_EQ(r.code, 0) << r.err;
  for (int k = 0; k < 5; ++k)
    EXPECT_EQ(slurp(dir / ("per/s" + std::to_string(k) + ".label")), slurp(dir / ("whole/s" + std::to_string(k) + ".label")));
  r = run(dir, "ground scans --output 'per/x.label'");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "{stem}")) << r.err;
  r = run(dir, "ground scans/s0.bin --output x.label --jobs 2");  // batch flags need a folder
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.label"));
  for (const char* bad : {"--shard 0/3", "--shard 4/3", "--shard 1/0", "--shard 1-3", "--jobs 0"}) {
    r = run(dir, std::string("run p.yaml ") + bad);
    EXPECT_EQ(r.code, 2) << bad << r.err;
  }
  expectNoTmpLeftovers(dir);
}

TEST(CliRun, InterruptedBatchResumes) {
  TempDir dir("cli_run_interrupt");
  fs::create_directories(dir.path() / "scans");
  for (uint32_t k = 0; k < 8; ++k) io::writeBin(dir / ("scans/s" + std::to_string(k) + ".bin"), synthetic(40 + k).scan);
  writeRaw(dir / "p.yaml", "terramap_pipeline: 1\nitems:\n  scan: scans\noutput_dir: o\nstages:\n"
                           "  - ground:\n      input: \"{scan}\"\n      output: \"{stem}.label\"\n      model: " +
                               kVehicleModel + "\n");
  // SIGTERM once the first item has finished: exit 143, finished items kept, no temporaries.
  CliRun r = runShell(dir, "'" + kExe + "' run p.yaml & P=$!; "
                      "for i in $(seq 1 200); do ls o/.batch 2>/dev/null | grep -q done && break; sleep 0.05; done; "
                      "kill -TERM $P; wait $P");
  EXPECT_EQ(r.code, 143) << r.err;
  size_t done = 0;
  for (const auto& e : fs::directory_iterator(dir.path() / "o/.batch")) done += e.path().extension() == ".done";
  EXPECT_GE(done, 1u);
  expectNoTmpLeftovers(dir);
  // The next run does the rest only.
  r = run(dir, "run p.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, std::to_string(done) + " already done")) << r.out;
  for (int k = 0; k < 8; ++k) EXPECT_TRUE(fs::exists(dir / ("o/s" + std::to_string(k) + ".label"))) << k;
}

TEST(CliRun, ShippedPipelinesCheckOut) {
  // The examples in data/pipelines parse and expand (--dry-run) wherever their data is present.
  TempDir dir("cli_run_shipped");
  CliRun r = run(dir, "run '" TERRAMAP_SOURCE_DIR "/data/pipelines/rellis_ground_selfsup.yaml' --dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "terramap selfsup")) << r.out;
  EXPECT_TRUE(contains(r.out, "--ground-classes=1,3,10,23,31,33")) << r.out;
  TERRAMAP_REQUIRE_SHARED(kitti, "kitti_odometry_00/velodyne/000000.bin");
  r = run(dir, "run '" TERRAMAP_SOURCE_DIR "/data/pipelines/kitti_ground_batch.yaml' --dry-run");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(lineCount(r.out), 9u) << r.out;
}

}  // namespace
}  // namespace terramap

namespace terramap {
namespace {

TEST(CliBagInfo, TopicsTypesCountsAndBadBags) {
  // The fuzz seed bag (written by tests/io/test_rosbag.cpp's writer): 2 topics, 3 chunks.
  TempDir dir("cli_bag_info");
  const std::string bag = TERRAMAP_SOURCE_DIR "/tests/fuzz/seeds/rosbag1/two.bag";
  CliRun r = run(dir, "bag-info '" + bag + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "messages:    8\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "chunks:      3 (none 1, bz2 1, lz4 1)\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "format:      ROS 1 bag 2.0\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "  /camera/image           4 msgs : sensor_msgs/Image        online --image-topic, observe --image-topic, "
                              "rgbd-map --color-topic\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "  /velodyne_points        4 msgs : sensor_msgs/PointCloud2  ground --topic, online --scan-topic\n")) << r.out;
  // The command lines for what it found, ready to run.
  EXPECT_TRUE(contains(r.out, "commands:\n  terramap ground " + bag + " --topic /velodyne_points --output 'labels/{index}.label'\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "  terramap observe --bag " + bag + " --image-topic /camera/image --output-dir observe_out\n")) << r.out;
  EXPECT_TRUE(contains(r.out, "start:       1581624663.000000050\n")) << r.out;
  // A truncated bag: one line naming it, exit 1.
  const std::string whole = slurp(bag);
  writeRaw(dir / "cut.bag", whole.substr(0, whole.size() - 40));
  r = run(dir, "bag-info cut.bag");
  EXPECT_EQ(r.code, 1);
  expectOneLine(r);
  EXPECT_TRUE(contains(r.err, "cut.bag: ")) << r.err;
  r = run(dir, "bag-info");
  EXPECT_EQ(r.code, 2);
}

}  // namespace
}  // namespace terramap
