// io::OutputSet and AtomicFile: outputs change together or not at all, short temporary names,
// rollback when a rename fails, inputs protected, stale temporaries swept.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/io/io.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

namespace fs = std::filesystem;
using terramap::testing::TempDir;

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

size_t entries(const fs::path& d) {
  size_t n = 0;
  for (auto it = fs::directory_iterator(d); it != fs::directory_iterator(); ++it) ++n;
  return n;
}

TEST(OutputSet, NothingChangesWhenAWriterFails) {
  TempDir dir("outset_fail");
  io::writeTextFile(dir / "a.txt", "old a");
  io::writeTextFile(dir / "b.txt", "old b");
  {
    io::OutputSet outs;
    outs.stage(dir / "a.txt");
    outs.stage(dir / "b.txt");
    outs.stage(dir / "c.txt");
    outs.write(dir / "a.txt", [](const std::string& f) { io::writeTextFile(f, "new a"); });
    outs.write(dir / "b.txt", [](const std::string& f) { io::writeTextFile(f, "new b"); });
    EXPECT_THROW(outs.write(dir / "c.txt", [](const std::string&) { throw std::runtime_error("disk full"); }),
                 std::runtime_error);
  }  // not committed
  EXPECT_EQ(slurp(dir / "a.txt"), "old a");
  EXPECT_EQ(slurp(dir / "b.txt"), "old b");
  EXPECT_FALSE(fs::exists(dir / "c.txt"));
  EXPECT_EQ(entries(dir.path()), 2u);  // no temporaries
}

TEST(OutputSet, CommitReplacesAllAndKeepsTheExtension) {
  TempDir dir("outset_commit");
  io::writeTextFile(dir / "a.txt", "old a");
  io::OutputSet outs;
  const std::string ta = outs.stage(dir / "a.txt"), tb = outs.stage(dir / "sub/b.png");
  EXPECT_EQ(fs::path(tb).extension(), ".png");  // writers that dispatch on the extension work
  EXPECT_EQ(fs::path(ta).parent_path(), dir.path());  // beside the target: same file system
  EXPECT_LE(fs::path(ta).filename().string().size(), 40u);
  io::writeTextFile(ta, "new a");
  io::writeTextFile(tb, "new b");
  EXPECT_EQ(slurp(dir / "a.txt"), "old a");  // nothing visible before commit
  outs.commit();
  EXPECT_EQ(slurp(dir / "a.txt"), "new a");
  EXPECT_EQ(slurp(dir / "sub/b.png"), "new b");
  EXPECT_EQ(entries(dir.path()), 2u);
  EXPECT_EQ(entries(dir.path() / "sub"), 1u);
}

TEST(OutputSet, CreatedFoldersRemovedWithoutCommit) {
  TempDir dir("outset_created");
  {
    io::OutputSet outs;
    io::writeTextFile(outs.stage(dir / "new/sub/a.txt"), "a");
    EXPECT_TRUE(fs::is_directory(dir.path() / "new/sub"));
  }  // a failed run: the folders it created go again
  EXPECT_FALSE(fs::exists(dir.path() / "new"));
  fs::create_directories(dir.path() / "kept");
  {
    io::OutputSet outs;
    io::writeTextFile(outs.stage(dir / "kept/b.txt"), "b");
  }
  EXPECT_TRUE(fs::is_directory(dir.path() / "kept"));  // one that existed stays
  EXPECT_TRUE(fs::is_empty(dir.path() / "kept"));
}

TEST(OutputSet, FailedRenameRollsBack) {
  TempDir dir("outset_rollback");
  io::writeTextFile(dir / "a.txt", "old a");
  fs::create_directories(dir.path() / "b");
  io::OutputSet outs;
  io::writeTextFile(outs.stage(dir / "a.txt"), "new a");
  io::writeTextFile(outs.stage(dir / "b/x.txt"), "new x");
  fs::remove_all(dir.path() / "b");  // the second rename must fail
  EXPECT_THROW(outs.commit(), FileError);
  EXPECT_EQ(slurp(dir / "a.txt"), "old a");  // the first one was put back
  EXPECT_FALSE(outs.committed());
}

TEST(OutputSet, RefusesBadNames) {
  TempDir dir("outset_names");
  io::writeTextFile(dir / "in.txt", "input");
  fs::create_symlink("in.txt", dir.path() / "link.txt");
  fs::create_directories(dir.path() / "folder");
  io::writeTextFile(dir / "file", "x");
  io::OutputSet outs;
  outs.protect(dir / "in.txt");
  EXPECT_THROW(outs.stage(dir / "in.txt"), FileError);
  EXPECT_THROW(outs.stage(dir / "link.txt"), FileError);
  EXPECT_THROW(outs.stage(dir / "folder"), FileError);
  EXPECT_THROW(outs.stage(dir / "folder/"), FileError);
  EXPECT_THROW(outs.stage(dir / "file/x.txt"), FileError);  // parent is a file
  EXPECT_THROW(outs.stage(dir / std::string(300, 'n')), FileError);
  outs.stage(dir / "o.txt");
  EXPECT_THROW(outs.stage(dir / "o.txt"), FileError);  // twice
  EXPECT_THROW(outs.stageFolder(dir.path().string()), FileError);  // holds the input
  try {
    outs.stage(dir / "in.txt");
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("in.txt: is the input"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(dir / "in.txt"), "input");
}

TEST(OutputSet, FolderReplacedWholeAndCurrentFolderRefused) {
  TempDir dir("outset_folder");
  fs::create_directories(dir.path() / "out/old");
  {
    io::OutputSet outs;
    const fs::path tmp = outs.stageFolder((dir.path() / "out/").string());  // trailing slash
    EXPECT_EQ(tmp.parent_path(), dir.path());
    io::writeTextFile((tmp / "new.txt").string(), "n");
    outs.commit();
  }
  EXPECT_TRUE(fs::exists(dir / "out/new.txt"));
  EXPECT_FALSE(fs::exists(dir / "out/old"));
  EXPECT_EQ(entries(dir.path()), 1u);
  {
    io::OutputSet outs;
    const fs::path tmp = outs.stageFolder(dir / "out");
    io::writeTextFile((tmp / "x.txt").string(), "x");
  }  // not committed: the old folder stays
  EXPECT_TRUE(fs::exists(dir / "out/new.txt"));
  EXPECT_EQ(entries(dir.path()), 1u);
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path() / "out");
  io::OutputSet outs;
  EXPECT_THROW(outs.stageFolder("."), FileError);
  EXPECT_THROW(outs.stageFolder(".."), FileError);
  EXPECT_THROW(outs.stageFolder("/"), FileError);
  fs::current_path(cwd);
  EXPECT_THROW(io::normalizeFolder(""), Error);
  EXPECT_EQ(io::normalizeFolder((dir.path() / "out//").string()), (dir.path() / "out").string());
}

// Issue 22 finding 1: a protected input folder (a sequence) is protected whole.
TEST(OutputSet, InputFolderProtectedWhole) {
  TempDir dir("outset_input_folder");
  fs::create_directories(dir / "seq/image_2");
  io::writeTextFile(dir / "seq/params.yaml", "x: 1\n");
  fs::create_directory_symlink(dir / "seq", dir / "link");
  io::OutputSet outs;
  outs.protect(dir / "link");  // through a link: the folder it names is protected
  EXPECT_THROW(outs.stage(dir / "seq/params.yaml"), FileError);
  EXPECT_THROW(outs.stage(dir / "seq/image_2/accuracy.png"), FileError);
  EXPECT_THROW(outs.stage(dir / "seq/new/frames.csv"), FileError);
  EXPECT_THROW(outs.stageFolder(dir / "seq/masks"), FileError);
  EXPECT_THROW(outs.stageFolder(dir / "seq"), FileError);
  EXPECT_THROW(outs.stageFolder(dir.path().string()), FileError);  // holds it
  EXPECT_THROW(outs.outputFolder(dir / "seq"), FileError);
  EXPECT_THROW(outs.outputFolder(dir / "seq/"), FileError);
  EXPECT_THROW(outs.outputFolder(dir / "seq/image_2/x"), FileError);
  EXPECT_THROW(outs.outputFolder(dir.path().string()), FileError);
  try {
    outs.outputFolder(dir / "seq/image_2");
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("inside the input folder"), std::string::npos) << e.what();
  }
  // Beside the input folder: fine, and a name that only starts like it ("seq2") too.
  EXPECT_NO_THROW(outs.outputFolder(dir / "out"));
  EXPECT_NO_THROW(outs.outputFolder(dir / "seq2"));
  EXPECT_NO_THROW(outs.stage(dir / "seq2/frames.csv"));
  EXPECT_FALSE(fs::exists(dir / "seq/new"));
  EXPECT_EQ(slurp(dir / "seq/params.yaml"), "x: 1\n");
}

TEST(OutputSet, SweepsStaleTemporariesOnly) {
  TempDir dir("outset_sweep");
  int dead = 4194000;
  while (dead > 1000 && ::kill(dead, 0) == 0) --dead;
  const std::string stale = dir / (".terramap-" + std::to_string(dead) + "-deadbeef.tmp");
  const std::string mine = dir / (".terramap-" + std::to_string(::getpid()) + "-deadbeef.tmp");
  const std::string user = dir / ".terramap-notes.txt";  // not our naming: never touched
  for (const auto& f : {stale, mine, user}) io::writeTextFile(f, "x");
  EXPECT_EQ(io::sweepStaleTemporaries(dir.path().string()), 1u);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(mine));
  EXPECT_TRUE(fs::exists(user));
}

TEST(AtomicFile, ShortTemporaryNameForLongTargets) {
  TempDir dir("atomic_long");
  const std::string name(255, 'x');
  io::writeTextFile(dir / name, "ok");  // the longest legal name still works
  EXPECT_EQ(slurp(dir / name), "ok");
  EXPECT_EQ(entries(dir.path()), 1u);
}

// ---- strict number parsing (core/parse.hpp): one parser for every text format ------------

TEST(Parse, DecimalOnly) {
  double d = 7;
  for (const char* bad : {"", " 1", "1 ", "0x10", "0x1p3", "inf", "-inf", "nan", "1e400", "-1e400", "1e-400",
                          "1,5", "1e", "e5", ".", "+", "--1", "1..2", "12a"})
    EXPECT_FALSE(parseDouble(bad, d)) << bad;
  EXPECT_EQ(d, 7);
  EXPECT_TRUE(parseDouble("-0.77115678", d));
  EXPECT_DOUBLE_EQ(d, -0.77115678);
  EXPECT_TRUE(parseDouble("+.5e-3", d));
  EXPECT_DOUBLE_EQ(d, 0.0005);
  EXPECT_TRUE(parseDouble("0e-500", d));  // zero is not an underflow
  EXPECT_EQ(d, 0.0);
  EXPECT_TRUE(parseDouble("nan", d, true));
  EXPECT_TRUE(std::isnan(d));
  float f = 0;
  EXPECT_FALSE(parseFloat("1e39", f));
  EXPECT_TRUE(parseFloat("3.5", f));
  EXPECT_EQ(f, 3.5f);
  int64_t i = 0;
  uint64_t u = 0;
  EXPECT_FALSE(parseInt64("1.0", i));
  EXPECT_FALSE(parseInt64("9223372036854775808", i));
  EXPECT_TRUE(parseInt64("-9223372036854775808", i));
  EXPECT_EQ(i, INT64_MIN);
  EXPECT_FALSE(parseInt64("300", i, 0, 255));
  EXPECT_FALSE(parseUint64("-5", u));
  EXPECT_FALSE(parseUint64("18446744073709551616", u));
  EXPECT_TRUE(parseUint64("4294967295", u, 0xFFFFFFFFull));
  EXPECT_FALSE(parseUint64("4294967296", u, 0xFFFFFFFFull));
}

}  // namespace
}  // namespace terramap
