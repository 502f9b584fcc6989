// Issue 22 (hostile-input probe), the `terramap run` and batch findings: an item's output that
// replaces another item's input or output, batch inputs of one stem, outputs that leave their
// output folder, resume markers that trust deleted outputs and changed inputs, and a false
// "no output was changed" after an interrupted run. Every test runs the executable that
// terramapExe() names, so it can be checked against the build before the fixes.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_util.hpp"
#include "terramap/core/types.hpp"
#include "terramap/io/io.hpp"

namespace terramap::testing {
namespace {

namespace fs = std::filesystem;

CliRun tm(const TempDir& d, const std::string& args) { return runShell(d, "'" + terramapExe() + "' " + args); }

void writeText(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream f(path, std::ios::binary);
  f << text;
  ASSERT_TRUE(f.good()) << path;
}

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

/// A small vehicle-frame scan the shipped vehicle model labels: a tilted plane 1.73 m below the
/// sensor (side x side points over 12 x 12 m) and a box on it.
Scan plane(uint32_t seed, int side = 60) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> jit(-0.04f, 0.04f), u(0.f, 1.f);
  Scan s;
  auto ground = [](float x, float y) { return -1.73f + 0.02f * x + 0.01f * y; };
  const float bx = 3.f + u(rng), by = -1.f + u(rng);
  const float step = 12.f / float(side);
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      const float x = -6.f + step * float(i) + jit(rng) * step * 5.f, y = -6.f + step * float(j) + jit(rng) * step * 5.f;
      if (x > bx && x < bx + 2.f && y > by && y < by + 2.f) continue;
      s.points.push_back({x, y, ground(x, y) + 0.005f * jit(rng), u(rng)});
    }
  for (float x = bx; x <= bx + 2.001f; x += 0.1f)
    for (float y = by; y <= by + 2.001f; y += 0.1f) s.points.push_back({x, y, ground(bx, by) + 1.5f, u(rng)});
  return s;
}

/// Every regular file below `dir` (relative name -> content).
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) m[fs::relative(e.path(), dir).string()] = slurp(e.path().string());
  return m;
}

/// Refused before anything ran: non-zero exit, one stderr line starting `terramap CMD: ` and
/// holding every one of `what`, and not one file of `d` changed, added or removed.
void expectRefused(const CliRun& r, const std::string& cmd, const std::vector<std::string>& what,
                   const std::map<std::string, std::string>& before, const fs::path& d) {
  EXPECT_NE(r.code, 0) << r.out << r.err;
  EXPECT_EQ(count(r.err, "\n"), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("terramap " + cmd + ": ", 0), 0u) << r.err;
  for (const std::string& w : what) EXPECT_TRUE(contains(r.err, w)) << "no '" << w << "' in: " << r.err;
  const auto after = snapshot(d);
  EXPECT_EQ(after.size(), before.size()) << "files were added or removed; stderr: " << r.err;
  for (const auto& kv : before) {
    const auto it = after.find(kv.first);
    EXPECT_TRUE(it != after.end() && it->second == kv.second) << kv.first << " changed or went";
  }
  for (const auto& kv : after) EXPECT_TRUE(before.count(kv.first)) << kv.first << " was written";
}

const char* kHead = "terramap_pipeline: 1\nitems:\n  scan: ";

// ---- finding 2 ------------------------------------------------------------------------------

TEST(Issue22Runs, Finding2OutputReplacesAnotherItemsInput) {
  // "With items p/*.pcd, output_dir: p and a stage writing b.pcd, item a overwrites the input
  // b.pcd; the run exits 1, too late. Before anything runs, check every item's outputs against
  // every item's inputs, and against every other item's outputs."
  const TempDir d("hostile_runs_f2_input");
  fs::create_directories(d.path() / "p");
  for (const char* n : {"a", "b", "c"}) {
    const Scan s = plane(uint32_t(n[0]));
    io::writeLabeledCloud(d / (std::string("p/") + n + ".pcd"), s, std::vector<uint32_t>(s.size(), 0));
  }
  auto refused = [&](const std::string& name, const std::string& yaml, const std::vector<std::string>& what) {
    writeText(d / name, yaml);
    const auto before = snapshot(d.path());
    expectRefused(tm(d, "run " + name), "run", what, before, d.path());
    expectRefused(tm(d, "run " + name + " --dry-run"), "run", what, before, d.path());
  };
  const std::string items = std::string(kHead) + "p/*.pcd\n";
  // The finding: item a's output is item b's input.
  refused("lit.yaml", items + "output_dir: p\nstages:\n  - ground:\n      input: \"{scan}\"\n      output: b.pcd\n",
          {"lit.yaml: line 8:", "p/b.pcd", "would replace item b's input"});
  // The same through another output key (the TIN), another spelling of the folder, a var.
  refused("tin.yaml", items + "output_dir: q\nstages:\n  - ground:\n      input: \"{scan}\"\n      output: \"{stem}.label\"\n"
                              "      tin: ../q/../p/c.pcd\n",
          {"tin.yaml: line 9:", "p/c.pcd", "input"});
  writeText(d / "t/a.label", "x");
  writeText(d / "t/b.label", "y");
  writeText(d / "t/c.label", "z");
  refused("var.yaml", std::string(kHead) + "p/*.pcd\nvars:\n  truth: t/{stem}.label\noutput_dir: t\nstages:\n"
                                           "  - ground:\n      input: \"{scan}\"\n      output: \"{stem}x.label\"\n"
                                           "  - ground:\n      input: \"{scan}\"\n      output: b.label\n",
          {"var.yaml: line 13:", "t/b.label", "(vars: truth)"});
  // A stage writing the pipeline file itself, or the run's own log.
  refused("self.yaml", items + "output_dir: .\nstages:\n  - ground:\n      input: \"{scan}\"\n      output: \"{stem}.label\"\n"
                               "      tin: self.yaml\n",
          {"self.yaml: line 9:", "the pipeline file"});
  refused("log.yaml", items + "output_dir: lo\nstages:\n  - ground:\n      input: \"{scan}\"\n      output: logs/{stem}.log.pcd\n",
          {"log.yaml: line 8:", "log folder"});
}

TEST(Issue22Runs, Finding2EveryItemWritesTheSameFile) {
  // "Every item writing the same same.label gives '3/3 done', exit 0, and items 1..N-1 are lost.
  // An unclosed {stem.label is taken literally and collides the same way (refuse
  // unclosed/unknown placeholders)."
  const TempDir d("hostile_runs_f2_same");
  fs::create_directories(d.path() / "s");
  for (int k = 0; k < 3; ++k) io::writeBin(d / ("s/s" + std::to_string(k) + ".bin"), plane(uint32_t(10 + k)));
  const std::string head = std::string(kHead) + "s/*.bin\noutput_dir: o\nstages:\n  - ground:\n      input: \"{scan}\"\n";
  auto refused = [&](const std::string& name, const std::string& stage, const std::vector<std::string>& what) {
    writeText(d / name, head + stage);
    const auto before = snapshot(d.path());
    expectRefused(tm(d, "run " + name), "run", what, before, d.path());
    EXPECT_FALSE(fs::exists(d.path() / "o")) << name;
  };
  refused("same.yaml", "      output: same.label\n", {"same.yaml: line 8:", "are the same file", "o/same.label"});
  refused("unclosed.yaml", "      output: \"{stem.label\"\n", {"unclosed.yaml: line 8:", "'{' without '}'"});
  refused("lone.yaml", "      output: \"stem}.label\"\n", {"lone.yaml: line 8:", "'}' without '{'"});
  refused("unknown.yaml", "      output: \"{stme}.label\"\n", {"unknown.yaml: line 8:", "{stme} is not defined"});
  // One item's TIN is another item's labels, and the params.yaml beside an output.
  refused("cross.yaml", "      output: \"{stem}.label\"\n      tin: s1.label\n", {"cross.yaml: line ", "o/s1.label"});
  refused("params.yaml", "      output: \"{stem}.ply\"\n      tin: s0.ply.params.yaml\n", {"params.yaml: line ", "o/s0.ply.params.yaml"});
  // A folder output (simulate replaces it whole) holding another item's output.
  refused("tree.yaml", "      output: \"sim/{stem}.label\"\n  - simulate:\n      scene: forest\n      frames: 1\n"
                       "      output_dir: sim\n      force: true\n",
          {"tree.yaml: line 12:", "o/sim"});
}

// ---- finding 3 ------------------------------------------------------------------------------

TEST(Issue22Runs, Finding3BatchTwoInputsOfOneStem) {
  // "in/x.bin and in/x.pcd with --output 'o/{stem}.label' give exit 0 and '2 ok' with one result
  // lost. run already refuses this case; batch ground must too (and visual-classify batch shares
  // apps/batch.cpp runFolderBatch)."
  const TempDir d("hostile_runs_f3");
  fs::create_directories(d.path() / "in");
  const Scan s = plane(3);
  io::writeBin(d / "in/x.bin", s);
  io::writeLabeledCloud(d / "in/x.pcd", plane(4), std::vector<uint32_t>(plane(4).size(), 0));
  auto before = snapshot(d.path());
  expectRefused(tm(d, "ground in --output 'o/{stem}.label'"), "ground", {"in: ", "stem 'x'", "x.bin", "x.pcd"}, before,
                d.path());
  // visual-classify over a folder: x.png and x.jpg.
  fs::create_directories(d.path() / "img");
  const cv::Mat img(32, 48, CV_8UC3, cv::Scalar(40, 120, 60));
  ASSERT_TRUE(cv::imwrite(d / "img/x.png", img));
  ASSERT_TRUE(cv::imwrite(d / "img/x.jpg", img));
  writeText(d / "v.model", "not a model\n");
  before = snapshot(d.path());
  expectRefused(tm(d, "visual-classify --model v.model --image img --output 'm/{stem}.png'"), "visual-classify",
                {"img: ", "stem 'x'", "x.jpg", "x.png"}, before, d.path());
  // The same loss with other stems: item a's output in/ax.pcd is item ax's input.
  fs::remove(d.path() / "in/x.pcd");
  fs::rename(d.path() / "in/x.bin", d.path() / "in/a.bin");
  io::writeLabeledCloud(d / "in/ax.pcd", s, std::vector<uint32_t>(s.size(), 0));
  before = snapshot(d.path());
  expectRefused(tm(d, "ground in --output 'in/{stem}x.pcd'"), "ground", {"in: ", "in/ax.pcd", "would replace"}, before,
                d.path());
}

// ---- finding 5 ------------------------------------------------------------------------------

TEST(Issue22Runs, Finding5StageOutputOutsideOutputDir) {
  // "A stage output ../../x_{stem}.label or /tmp/x_{stem}.label ... writes outside the output
  // folder. Refuse absolute paths and .. in stage outputs unless --allow-outside."
  const TempDir d("hostile_runs_f5_run");
  fs::create_directories(d.path() / "w/a/b");
  fs::create_directories(d.path() / "elsewhere");
  io::writeBin(d / "w/a/b/one.bin", plane(5));
  const std::string head = std::string(kHead) + "one.bin\noutput_dir: out\nstages:\n  - ground:\n      input: \"{scan}\"\n";
  const std::string abs = (d.path() / "elsewhere").string();
  auto refused = [&](const std::string& name, const std::string& stage, const std::vector<std::string>& what) {
    writeText(d / ("w/a/b/" + name), head + stage);
    const auto before = snapshot(d.path());
    expectRefused(runShell(d, "cd w/a/b && '" + terramapExe() + "' run " + name), "run", what, before, d.path());
  };
  refused("up.yaml", "      output: \"../../x_{stem}.label\"\n", {"up.yaml: line 8:", "outside output_dir", "--allow-outside"});
  refused("abs.yaml", "      output: \"" + abs + "/x_{stem}.label\"\n", {"abs.yaml: line 8:", "absolute", "--allow-outside"});
  refused("tin.yaml", "      output: \"{stem}.label\"\n      tin: \"sub/../../../{stem}.ply\"\n", {"tin.yaml: line 9:", "outside"});
  // Through a symbolic link inside output_dir that leads out.
  fs::create_directories(d.path() / "w/a/b/out");
  fs::create_symlink(d.path() / "elsewhere", d.path() / "w/a/b/out/link");
  refused("link.yaml", "      output: \"link/x_{stem}.label\"\n", {"link.yaml: line 8:", "symbolic link"});
  // A pipeline file cannot give itself the flag.
  refused("key.yaml", "      output: \"../x.label\"\n      allow_outside: true\n", {"key.yaml: line 9:", "no key 'allow_outside'"});
  // The flag on the command line: written where it says.
  const CliRun r = runShell(d, "cd w/a/b && '" + terramapExe() + "' run abs.yaml --allow-outside");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d.path() / "elsewhere/x_one.label"));
  const CliRun h = tm(d, "run --help");
  EXPECT_TRUE(contains(h.out, "--allow-outside")) << h.out;
}

TEST(Issue22Runs, Finding5BatchOutputOutsideTheFolder) {
  // "... or ground FOLDER --output '../{stem}.label', writes outside the output folder. ... (and
  // batch --output templates relative to their output folder) ... unless --allow-outside."
  const TempDir d("hostile_runs_f5_batch");
  fs::create_directories(d.path() / "w/in");
  io::writeBin(d / "w/in/s0.bin", plane(6));
  io::writeBin(d / "w/in/s1.bin", plane(7));
  const std::string abs = (d.path() / "abs").string();
  auto refused = [&](const std::string& args, const std::vector<std::string>& what) {
    const auto before = snapshot(d.path());
    expectRefused(runShell(d, "cd w && '" + terramapExe() + "' ground in " + args), "ground", what, before, d.path());
  };
  refused("--output '../{stem}.label'", {"--output", "outside", "--allow-outside"});
  refused("--output '" + abs + "/{stem}.label'", {"--output", "absolute", "--allow-outside"});
  refused("--output 'o/{stem}.label' --tin 'o/../../{stem}_tin.ply'", {"--tin", "outside"});
  refused("--output 'o/{stem}{stme}.label'", {"--output", "not part of {stem}"});
  const CliRun r = runShell(d, "cd w && '" + terramapExe() + "' ground in --output '../{stem}.label' --allow-outside");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d.path() / "s0.label") && fs::exists(d.path() / "s1.label"));
  const CliRun h = tm(d, "ground --help");
  EXPECT_TRUE(contains(h.out, "--allow-outside")) << h.out;
}

// ---- finding 15 -----------------------------------------------------------------------------

TEST(Issue22Runs, Finding15ResumeRedoesChangedItems) {
  // "run resume trusts done markers when an output was deleted or an input changed. Record the
  // inputs' and outputs' sizes and modification times in the marker, and redo what changed."
  const TempDir d("hostile_runs_f15");
  fs::create_directories(d.path() / "s");
  for (int k = 0; k < 3; ++k) io::writeBin(d / ("s/s" + std::to_string(k) + ".bin"), plane(uint32_t(20 + k)));
  writeText(d / "r.yaml", std::string(kHead) + "s/*.bin\noutput_dir: o\nstages:\n  - ground:\n      input: \"{scan}\"\n"
                                               "      output: \"{stem}.label\"\n");
  CliRun r = tm(d, "run r.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string s0 = slurp(d / "o/s0.label");
  ASSERT_FALSE(s0.empty());
  // An output deleted, an input changed (another scan of the same size, a later time).
  fs::remove(d.path() / "o/s0.label");
  const Scan other = plane(99);
  io::writeBin(d / "s/s2.bin", other);
  fs::last_write_time(d.path() / "s/s2.bin", fs::last_write_time(d.path() / "s/s2.bin") + std::chrono::seconds(5));
  r = tm(d, "run r.yaml");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "2 run (2 ok, 0 failed), 1 already done")) << r.out;
  EXPECT_EQ(slurp(d / "o/s0.label"), s0);
  EXPECT_EQ(slurp(d / "o/s2.label").size(), other.size() * 4);
  r = tm(d, "run r.yaml");
  EXPECT_TRUE(contains(r.out, "0 run (0 ok, 0 failed), 3 already done")) << r.out;
  // Batch ground resumes the same way: a params.yaml deleted redoes its item.
  r = tm(d, "ground s --output 'g/{stem}.label'");
  ASSERT_EQ(r.code, 0) << r.err;
  fs::remove(d.path() / "g/s1.label.params.yaml");
  r = tm(d, "ground s --output 'g/{stem}.label'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "1 run (1 ok, 0 failed), 2 already done")) << r.out;
  EXPECT_TRUE(fs::exists(d.path() / "g/s1.label.params.yaml"));
}

// ---- finding 16 -----------------------------------------------------------------------------

TEST(Issue22Runs, Finding16InterruptedRunSaysWhatItKept) {
  // "run interrupted after an item finished says 'no output was changed' - make the message true
  // (say how many items completed / that finished items' outputs are kept)."
  const TempDir d("hostile_runs_f16");
  fs::create_directories(d.path() / "s");
  // Dense scans (tens of ms an item), so the signal comes while most items are still to run.
  for (int k = 0; k < 80; ++k) io::writeBin(d / ("s/s" + std::to_string(k) + ".bin"), plane(uint32_t(30 + k), 250));
  writeText(d / "r.yaml", std::string(kHead) + "s\noutput_dir: o\nstages:\n  - ground:\n      input: \"{scan}\"\n"
                                               "      output: \"{stem}.label\"\n");
  // SIGTERM once the first item has finished (a hang guard of 60 s around it). --foreground: the
  // guard passes the signal on to terramap alone; without it, timeout also signals its process
  // group, terramap gets SIGTERM twice and (rightly) exits at once on the second.
  const CliRun r = runShell(d, "timeout --foreground 60 '" + terramapExe() + "' run r.yaml & P=$!; "
                               "for i in $(seq 1 2000); do ls o/.batch 2>/dev/null | grep -q done && break; sleep 0.01; done; "
                               "kill -TERM $P; wait $P");
  ASSERT_EQ(r.code, 143) << r.err;
  size_t done = 0;
  for (const auto& e : fs::directory_iterator(d.path() / "o/.batch")) done += e.path().extension() == ".done";
  ASSERT_GE(done, 1u);
  const std::string last = lastLine(r.err);
  EXPECT_EQ(last.rfind("terramap run: interrupted by SIGTERM; ", 0), 0u) << r.err;
  EXPECT_FALSE(contains(last, "no output was changed")) << last;
  EXPECT_TRUE(contains(last, std::to_string(done) + " of 80 items finished and keep their outputs")) << last;
  size_t labels = 0;
  for (const auto& e : fs::directory_iterator(d.path() / "o")) labels += e.path().extension() == ".label";
  EXPECT_EQ(labels, done);
}

}  // namespace
}  // namespace terramap::testing
