// terramap terrain-train / terrain-eval as a user runs them: train on one simulated street frame
// and its truth, evaluate on another seed's; bad input (sizes that differ, a truth without
// patches, an unreadable model) gives one line naming the file, a non-zero exit and no output.
#include <gtest/gtest.h>

#include <filesystem>

#include "cli_util.hpp"
#include "terramap/io/image.hpp"

namespace terramap::testing {
namespace {

namespace fs = std::filesystem;

const std::string kExe = TERRAMAP_EXE;

/// Simulated street scenes of seeds 1 and 2 (one frame each) in `d` (each test its own folder:
/// ctest runs the tests in separate processes, maybe in parallel).
void simulate(const TempDir& d) {
  const CliRun r = runShell(d, "'" + kExe + "' simulate street --frames 1 --seed 1 --output-dir s1 && '" + kExe +
                                   "' simulate street --frames 1 --seed 2 --output-dir s2");
  ASSERT_EQ(r.code, 0) << r.err;
}

TEST(TerrainCli, TrainThenEvaluateOnAnotherSeed) {
  const TempDir d("cli_terrain_TrainThenEvaluateOnAnotherSeed");
  simulate(d);
  if (HasFatalFailure()) return;
  CliRun r = runShell(d, "'" + kExe + "' terrain-train --image s1/frames/000000.png --truth s1/terrain_gt.png "
                          "--output m/terrain.model --per-class 100,50,50 --seed 3");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("cross-validation accuracy"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("200 patches (background 100, sidewalk 50, road 50)"), std::string::npos) << r.out;
  const std::string model = slurp(d / "m/terrain.model");
  EXPECT_EQ(model.rfind("terramap-terrain-model 1\n", 0), 0u);
  EXPECT_NE(model.find("classes 0 1 2\n"), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "m/terrain.model.params.yaml"));
  // The same seed gives the same model.
  r = runShell(d, "'" + kExe + "' terrain-train --image s1/frames/000000.png --truth s1/terrain_gt.png "
                  "--output m/again.model --per-class 100,50,50 --seed 3");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(d / "m/again.model"), model);

  r = runShell(d, "'" + kExe + "' terrain-eval --model m/terrain.model --image s2/frames/000000.png "
                  "--truth s2/terrain_gt.png --output-dir e");
  ASSERT_EQ(r.code, 0) << r.err;
  const size_t at = r.out.find("error rate ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const double err = std::stod(r.out.substr(at + 11));
  EXPECT_LT(err, 20.0) << r.out;
  EXPECT_NE(r.out.find("confusion"), std::string::npos);
  const cv::Mat labels = io::readGrayImage(d / "e/terrain.png");
  EXPECT_EQ(labels.cols, 768);
  EXPECT_EQ(labels.rows, 576);
  double lo = 0, hi = 0;
  cv::minMaxLoc(labels, &lo, &hi);
  EXPECT_LE(hi, 2.0);
  EXPECT_EQ(io::readColorImage(d / "e/terrain_color.png").size(), labels.size());
  const std::string summary = slurp(d / "e/summary.json");
  EXPECT_NE(summary.find("\"error_rate\""), std::string::npos);
  EXPECT_NE(summary.find("\"confusion\""), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "e/params.yaml"));
}

TEST(TerrainCli, TwoClassTruthGivesATwoClassModel) {
  const TempDir d("cli_terrain_TwoClassTruthGivesATwoClassModel");
  simulate(d);
  if (HasFatalFailure()) return;
  // Sidewalk pixels become 255 (no class): background and road remain.
  cv::Mat truth = io::readGrayImage(d / "s1/terrain_gt.png");
  truth.setTo(255, truth == 1);
  io::writeImage(d / "two.png", truth);
  const CliRun r = runShell(d, "'" + kExe + "' terrain-train --image s1/frames/000000.png --truth two.png "
                                "--output two.model --per-class 60");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("2-class model (background, road)"), std::string::npos) << r.out;
  EXPECT_NE(slurp(d / "two.model").find("classes 0 2\n"), std::string::npos);
}

TEST(TerrainCli, BadInputNamesTheFileAndWritesNothing) {
  const TempDir d("cli_terrain_BadInputNamesTheFileAndWritesNothing");
  simulate(d);
  if (HasFatalFailure()) return;
  // Truth of another size.
  io::writeImage(d / "small.png", cv::Mat(100, 100, CV_8UC1, cv::Scalar(1)));
  CliRun r = runShell(d, "'" + kExe + "' terrain-train --image s1/frames/000000.png --truth small.png --output bad1.model");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("small.png: truth is 100x100, the image is 768x576"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(d / "bad1.model"));
  EXPECT_FALSE(fs::exists(d / "bad1.model.params.yaml"));
  // A truth with no 12x12 patch of any class (class ids 7 only, or thin stripes).
  cv::Mat stripes(576, 768, CV_8UC1);
  for (int y = 0; y < stripes.rows; ++y) stripes.row(y).setTo((y / 4) % 3);
  io::writeImage(d / "stripes.png", stripes);
  r = runShell(d, "'" + kExe + "' terrain-train --image s1/frames/000000.png --truth stripes.png --output bad2.model");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("stripes.png: no 12x12 patch lies wholly inside one class"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "bad2.model"));
  // One class only.
  io::writeImage(d / "one.png", cv::Mat(576, 768, CV_8UC1, cv::Scalar(2)));
  r = runShell(d, "'" + kExe + "' terrain-train --image s1/frames/000000.png --truth one.png --output bad3.model");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("one.png: terrain training needs patches of at least two classes"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "bad3.model"));
  // An unreadable / broken model.
  r = runShell(d, "'" + kExe + "' terrain-eval --model missing.model --image s2/frames/000000.png "
                  "--truth s2/terrain_gt.png --output-dir bad4");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("missing.model"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "bad4"));
  r = runShell(d, "printf 'terramap-terrain-model 1\\npatch 12\\n' > broken.model && '" + kExe +
                  "' terrain-eval --model broken.model --image s2/frames/000000.png --truth s2/terrain_gt.png "
                  "--output-dir bad5");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("broken.model: terrain model:"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(d / "bad5"));
  r = runShell(d, "'" + kExe + "' terrain-eval --model s2/params.yaml --image s2/frames/000000.png --truth s2/terrain_gt.png");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("s2/params.yaml: not a terramap terrain model"), std::string::npos) << r.err;
  // Eval with a truth of another size.
  r = runShell(d, "'" + kExe + "' terrain-train --image s1/frames/000000.png --truth s1/terrain_gt.png --output ok.model "
                  "--per-class 20 && '" + kExe + "' terrain-eval --model ok.model --image s2/frames/000000.png --truth small.png "
                  "--output-dir bad6");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("small.png: truth is 100x100, the image is 768x576"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "bad6"));
  // Usage errors: exit 2.
  r = runShell(d, "'" + kExe + "' terrain-train --image a.png --truth b.png --output c.model --per-class 1,2");
  EXPECT_EQ(r.code, 2) << r.err;
  r = runShell(d, "'" + kExe + "' terrain-train --image a.png --truth b.png --output c.model --stride 13");
  EXPECT_EQ(r.code, 2) << r.err;
  r = runShell(d, "'" + kExe + "' terrain-eval --image a.png --truth b.png");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_FALSE(fs::exists(d / "c.model"));
}

}  // namespace
}  // namespace terramap::testing
