// terramap simulate forest --undergrowth as a user runs it (issue 21 part 5): an unknown value is
// one line naming the flag and its values, a non-zero exit and no output folder; `none` writes
// the default scene byte for byte (params.yaml included); `dense` records itself in params.yaml
// and its truth and point labels carry the new obstacle classes.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include <opencv2/core.hpp>

#include "cli_util.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"

namespace terramap::testing {
namespace {

namespace fs = std::filesystem;

CliRun simulate(const TempDir& d, const std::string& args) {
  return runShell(d, "'" + terramapExe() + "' simulate " + args);
}

TEST(SimulateCli, UnknownUndergrowth) {
  const TempDir d("cli_simulate_UnknownUndergrowth");
  for (const char* bad : {"thick", "Dense", "''"}) {
    const CliRun r = simulate(d, std::string("forest --frames 1 --undergrowth ") + bad + " --output-dir out");
    EXPECT_NE(r.code, 0) << bad;
    EXPECT_EQ(count(r.err, "\n"), 1u) << r.err;
    const std::string last = lastLine(r.err);
    EXPECT_EQ(last.rfind("terramap simulate: ", 0), 0u) << r.err;
    for (const char* word : {"--undergrowth", "none", "dense"})
      EXPECT_NE(last.find(word), std::string::npos) << "no '" << word << "' in: " << r.err;
    EXPECT_FALSE(fs::exists(d / "out")) << "an output folder was left behind";
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  // The flag is the forest's: refused for the other scenes, with no output either.
  const CliRun r = simulate(d, "street --frames 1 --undergrowth dense --output-dir out");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(lastLine(r.err).find("--undergrowth"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(SimulateCli, UndergrowthNoneIsTheDefaultSceneAndDenseIsRecorded) {
  const TempDir d("cli_simulate_Undergrowth");
  ASSERT_EQ(simulate(d, "forest --frames 2 --seed 3 --output-dir a").code, 0);
  const CliRun none = simulate(d, "forest --frames 2 --seed 3 --undergrowth none --output-dir b");
  ASSERT_EQ(none.code, 0) << none.err;
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(d.path() / "a")) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), d.path() / "a");
    EXPECT_EQ(slurp(e.path().string()), slurp((d.path() / "b" / rel).string())) << rel;  // params.yaml included
    ++files;
  }
  EXPECT_EQ(files, 11u);
  // params.yaml records every setting of the scene's table, the default undergrowth too.
  EXPECT_NE(slurp(d / "a/params.yaml").find("undergrowth: none\n"), std::string::npos);
  EXPECT_NE(slurp(d / "a/params.yaml").find("max_slope_deg: 15\n"), std::string::npos);

  const CliRun dense = simulate(d, "forest --frames 2 --seed 3 --undergrowth dense --output-dir c");
  ASSERT_EQ(dense.code, 0) << dense.err;
  const std::string yaml = slurp(d / "c/params.yaml");
  EXPECT_NE(yaml.find("undergrowth: dense\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("8: rock, 9: tall grass}"), std::string::npos) << yaml;
  EXPECT_EQ(slurp(d / "a/poses.txt"), slurp(d / "c/poses.txt"));  // the same terrain and path
  const cv::Mat truth = io::readGrayImage(d / "c/gt_2/000001.png");
  std::set<int> ids;
  for (int v = 0; v < truth.rows; ++v)
    for (int u = 0; u < truth.cols; ++u) ids.insert(truth.at<uint8_t>(v, u));
  EXPECT_TRUE(ids.count(8) && ids.count(9)) << "no rock or tall grass pixel";
  const Scan scan = io::readScan(d / "c/velodyne/000001.bin");
  const std::vector<uint32_t> labels = io::readLabelFile(d / "c/labels/000001.label", scan.size());
  const std::set<uint32_t> seen(labels.begin(), labels.end());
  EXPECT_TRUE(seen.count(8) && seen.count(9)) << "no rock or tall grass point";
  EXPECT_NE(slurp(d / "a/gt_2/000001.png"), slurp(d / "c/gt_2/000001.png"));
}

}  // namespace
}  // namespace terramap::testing
