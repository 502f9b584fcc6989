// The command registry (apps/command_list.hpp): every command is declared once, and main's
// table, its --help, `terramap run`'s stages and the camera module's dispatch agree with it.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "cli_util.hpp"
#include "commands.hpp"

namespace terramap::testing {
namespace {

namespace fs = std::filesystem;
using app::commands;
using app::CommandSpec;

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

CliRun tm(const TempDir& d, const std::string& args) { return runShell(d, "'" TERRAMAP_EXE "' " + args); }

void writeText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

TEST(CommandRegistry, EveryCommandOnceWithItsFlagTableAndOutputFlags) {
  std::set<std::string> names;
  for (const CommandSpec& c : commands()) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name << " declared twice";
    ASSERT_NE(c.run, nullptr) << c.name;
    ASSERT_NE(c.args, nullptr) << c.name;
    const cli::Args a = c.args();
    EXPECT_EQ(a.command(), c.name);
    for (const app::CommandOutput& o : c.outputs) {
      EXPECT_TRUE(a.knows(o.flag)) << c.name << " --" << o.flag;
      EXPECT_FALSE(a.isFlag(o.flag)) << c.name << " --" << o.flag << " takes a path";
      EXPECT_FALSE(o.suffixes.empty()) << c.name;
    }
    EXPECT_EQ(app::findCommand(c.name), &c);
  }
  EXPECT_EQ(app::findCommand("no-such-command"), nullptr);
  EXPECT_GE(names.size(), 18u);
  // Every command that writes outputs from inputs is a stage; run and view are not.
  for (const CommandSpec& c : commands()) EXPECT_TRUE(c.outputs.empty() || c.stage) << c.name;
  EXPECT_FALSE(app::findCommand("run")->stage);
  EXPECT_FALSE(app::findCommand("view")->stage);
}

TEST(CommandRegistry, HelpListsEveryCommandAndEachRuns) {
  TempDir d("registry_help");
  const CliRun h = tm(d, "--help");
  ASSERT_EQ(h.code, 0) << h.err;
  for (const CommandSpec& c : commands()) {
    EXPECT_TRUE(contains(h.out, std::string("  ") + c.name + " ")) << c.name;
    // --help of each: the executable's table for every command, the camera ones included
    // (without loading the module), and the module's dispatch for a camera command's usage error.
    const CliRun ch = tm(d, std::string(c.name) + " --help");
    EXPECT_EQ(ch.code, 0) << c.name << ": " << ch.err;
    EXPECT_TRUE(contains(ch.out, std::string("usage: terramap ") + c.name)) << c.name;
  }
}

TEST(CommandRegistry, EveryStageIsAcceptedByRunAndItsOutputsAreChecked) {
  TempDir d("registry_run");
  writeText(d / "trajs/a.txt", "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n");
  writeText(d / "trajs/b.txt", "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n");
  writeText(d / "ref.txt", "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n");
  // traj-eval and report were not stages before the registry.
  writeText(d / "p.yaml",
            "terramap_pipeline: 1\nitems: {est: trajs/*.txt}\noutput_dir: out\nstages:\n"
            "  - traj-eval: {est: \"{est}\", ref: ../ref.txt, json: \"{stem}/ate.json\"}\n"
            "  - report: {dir: \"{stem}\", output: \"{stem}/report.html\"}\n");
  const CliRun dry = tm(d, "run p.yaml --dry-run");
  ASSERT_EQ(dry.code, 0) << dry.err;
  EXPECT_TRUE(contains(dry.out, "a: terramap traj-eval")) << dry.out;
  EXPECT_TRUE(contains(dry.out, "b: terramap report")) << dry.out;
  const CliRun r = tm(d, "run p.yaml");
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_TRUE(fs::exists(d / "out/a/ate.json"));
  EXPECT_TRUE(fs::exists(d / "out/b/report.html"));
  // Two items writing one file: refused before anything runs, naming the stage's output key.
  writeText(d / "q.yaml",
            "terramap_pipeline: 1\nitems: {est: trajs/*.txt}\noutput_dir: out2\nstages:\n"
            "  - traj-eval: {est: \"{est}\", ref: ../ref.txt, json: same.json}\n");
  const CliRun clash = tm(d, "run q.yaml");
  EXPECT_NE(clash.code, 0);
  EXPECT_TRUE(contains(clash.err, "json")) << clash.err;
  EXPECT_FALSE(fs::exists(d / "out2/same.json"));
  // Not a stage: named with the list of stages.
  writeText(d / "v.yaml", "terramap_pipeline: 1\nitems: {est: trajs/*.txt}\noutput_dir: out3\nstages:\n  - view: {}\n");
  const CliRun v = tm(d, "run v.yaml");
  EXPECT_NE(v.code, 0);
  EXPECT_TRUE(contains(v.err, "unknown stage 'view'")) << v.err;
  EXPECT_TRUE(contains(v.err, "online")) << v.err;
}

TEST(FolderLister, OneOrderForSequencesBatchesAndPipelineItems) {
  // io::listFiles everywhere: natural order, hidden files and sub-folders left out, and a FIFO
  // named like an input reported instead of dropped.
  TempDir d("registry_lister");
  for (const char* n : {"10", "2", "1"}) writeText(d.path() / "trajs" / (std::string(n) + ".txt"), "0 0 0 0 0 0 0 1\n");
  writeText(d / "trajs/.hidden.txt", "x");
  fs::create_directories(d.path() / "trajs/sub");
  writeText(d / "ref.txt", "0 0 0 0 0 0 0 1\n");
  writeText(d / "p.yaml", "terramap_pipeline: 1\nitems: {est: trajs}\noutput_dir: out\nstages:\n"
                          "  - traj-eval: {est: \"{est}\", ref: ../ref.txt, json: \"{stem}.json\"}\n");
  const CliRun dry = tm(d, "run p.yaml --dry-run");
  ASSERT_EQ(dry.code, 0) << dry.err;
  const size_t a = dry.out.find("1: terramap"), b = dry.out.find("2: terramap"), c = dry.out.find("10: terramap");
  ASSERT_NE(a, std::string::npos) << dry.out;
  ASSERT_NE(c, std::string::npos) << dry.out;
  EXPECT_LT(a, b);
  EXPECT_LT(b, c);  // natural order: 2 before 10
  EXPECT_FALSE(contains(dry.out, "hidden")) << dry.out;
  EXPECT_FALSE(contains(dry.out, "sub")) << dry.out;
  ASSERT_EQ(::mkfifo((d / "trajs/3.txt").c_str(), 0644), 0);
  const CliRun fifo = tm(d, "run p.yaml --dry-run");
  EXPECT_NE(fifo.code, 0);
  EXPECT_TRUE(contains(fifo.err, "3.txt")) << fifo.err;
}

}  // namespace
}  // namespace terramap::testing
