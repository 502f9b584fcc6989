// Runs the terramap executable as a user would: exit codes, one-line errors naming the file,
// no partial outputs, and a small train / label / evaluate round on synthetic scans.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "terramap/core/types.hpp"
#include "terramap/io/io.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

namespace fs = std::filesystem;
using terramap::testing::TempDir;

const std::string kVehicleModel = TERRAMAP_SOURCE_DIR "/data/models/vehicle.model";

struct CliRun {
  int code = -1;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

void writeRaw(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
  ASSERT_TRUE(f.good()) << path;
}

/// Runs `terramap ARGS` in `dir`, stdout and stderr captured to files there.
CliRun run(const TempDir& dir, const std::string& args) {
  const std::string out = dir / "cli.stdout", err = dir / "cli.stderr";
  const std::string cmd = "cd '" + dir.path().string() + "' && '" TERRAMAP_EXE "' " + args + " > '" + out +
                          "' 2> '" + err + "' < /dev/null";
  const int st = std::system(cmd.c_str());
  CliRun r;
  r.code = (st != -1 && WIFEXITED(st)) ? WEXITSTATUS(st) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

size_t lineCount(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

/// The error output is exactly one line.
void expectOneLine(const CliRun& r) {
  EXPECT_EQ(lineCount(r.err), 1u) << "stderr:\n" << r.err;
  EXPECT_TRUE(!r.err.empty() && r.err.back() == '\n') << "stderr:\n" << r.err;
}

/// No temporary file of an atomic write is left in dir.
void expectNoTmpLeftovers(const TempDir& dir) {
  for (const auto& e : fs::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "leftover " << e.path();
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

}  // namespace
}  // namespace terramap
