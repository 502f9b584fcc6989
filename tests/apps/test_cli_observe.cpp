// terramap observe as a user runs it: PETS 2009 (people on a paved square) end to end, and bad
// input: a file that is no video, a missing one, a truncated one, frames of two sizes, a video in
// which nothing moves ("not enough paths observed"). Each failure gives one line naming the input,
// a non-zero exit and no output folder (so no model).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "cli_util.hpp"
#include "terramap/io/image.hpp"

namespace terramap::testing {
namespace {

namespace fs = std::filesystem;

const std::string kExe = TERRAMAP_EXE;

/// A still scene with texture (so MOG2 has something to model), BGR 320x240.
cv::Mat stillScene() {
  cv::Mat img(240, 320, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(img, cv::RNG::UNIFORM, cv::Scalar(60, 60, 60), cv::Scalar(200, 200, 200));
  cv::GaussianBlur(img, img, cv::Size(5, 5), 1.5);
  cv::rectangle(img, cv::Rect(0, 150, 320, 90), cv::Scalar(90, 90, 90), cv::FILLED);
  return img;
}

void expectFailedCleanly(const CliRun& r, const TempDir& d, const std::string& names) {
  EXPECT_NE(r.code, 0) << r.out;
  // One error line, the last (progress lines and the decoder's warnings may come before it).
  EXPECT_EQ(count(r.err, "terramap observe: "), 1u) << r.err;
  const std::string last = lastLine(r.err);
  EXPECT_EQ(last.rfind("terramap observe: ", 0), 0u) << r.err;
  EXPECT_NE(last.find(names), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out")) << "an output folder was left behind";
}

TEST(ObserveCli, FileThatIsNoVideo) {
  const TempDir d("cli_observe_FileThatIsNoVideo");
  {
    std::ofstream f(d / "garbage.avi", std::ios::binary);
    for (int i = 0; i < 4096; ++i) f.put(char((i * 131 + 7) & 0xff));
  }
  const CliRun r = runShell(d, "'" + kExe + "' observe --video garbage.avi --output-dir out");
  expectFailedCleanly(r, d, "garbage.avi");
}

TEST(ObserveCli, MissingVideo) {
  const TempDir d("cli_observe_MissingVideo");
  const CliRun r = runShell(d, "'" + kExe + "' observe --video nowhere.avi --output-dir out");
  expectFailedCleanly(r, d, "nowhere.avi: no such file");
}

TEST(ObserveCli, NeedsOneInput) {
  const TempDir d("cli_observe_NeedsOneInput");
  CliRun r = runShell(d, "'" + kExe + "' observe --output-dir out");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("give one of --video, --frames and --bag"), std::string::npos) << r.err;
  fs::create_directories(d / "f");
  r = runShell(d, "'" + kExe + "' observe --video a.avi --frames f --output-dir out");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--video, --frames and --bag are exclusive"), std::string::npos) << r.err;
}

TEST(ObserveCli, NothingMovesWritesNoModel) {
  const TempDir d("cli_observe_NothingMovesWritesNoModel");
  const cv::Mat img = stillScene();
  cv::VideoWriter w(d / "still.avi", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, img.size());
  ASSERT_TRUE(w.isOpened()) << "OpenCV cannot write an MJPG AVI here";
  for (int k = 0; k < 80; ++k) w.write(img);
  w.release();
  const CliRun r = runShell(d, "'" + kExe + "' observe --video still.avi --output-dir out");
  expectFailedCleanly(r, d, "still.avi: not enough paths observed");
  EXPECT_NE(r.err.find("no model written"), std::string::npos) << r.err;
}

TEST(ObserveCli, FramesOfTwoSizes) {
  const TempDir d("cli_observe_FramesOfTwoSizes");
  fs::create_directories(d / "f");
  const cv::Mat img = stillScene();
  for (int k = 0; k < 5; ++k) io::writeImage(d / ("f/00" + std::to_string(k) + ".png"), img);
  cv::Mat small;
  cv::resize(img, small, cv::Size(160, 120));
  io::writeImage(d / "f/005.png", small);
  const CliRun r = runShell(d, "'" + kExe + "' observe --frames f --output-dir out");
  expectFailedCleanly(r, d, "005.png: frame 5 is 160x120, frame 0 is 320x240");
}

TEST(ObserveCli, UnreadableFrame) {
  const TempDir d("cli_observe_UnreadableFrame");
  fs::create_directories(d / "f");
  const cv::Mat img = stillScene();
  for (int k = 0; k < 3; ++k) io::writeImage(d / ("f/00" + std::to_string(k) + ".png"), img);
  std::ofstream(d / "f/003.png") << "not a png";
  const CliRun r = runShell(d, "'" + kExe + "' observe --frames f --output-dir out");
  expectFailedCleanly(r, d, "003.png");
}

TEST(ObserveCli, TruncatedVideo) {
  TERRAMAP_REQUIRE_SHARED(video, "pets2009_vtest/vtest.avi");
  const TempDir d("cli_observe_TruncatedVideo");
  const std::string bytes = slurp(video);
  ASSERT_GT(bytes.size(), 1000000u);
  {
    std::ofstream f(d / "cut.avi", std::ios::binary);
    f.write(bytes.data(), std::streamsize(bytes.size() / 5));
  }
  const CliRun r = runShell(d, "'" + kExe + "' observe --video cut.avi --output-dir out");
  expectFailedCleanly(r, d, "cut.avi: truncated");
}

TEST(ObserveCli, PetsPeopleMakeASidewalk) {
  TERRAMAP_REQUIRE_SHARED(video, "pets2009_vtest/vtest.avi");
  const TempDir d("cli_observe_PetsPeopleMakeASidewalk");
  const CliRun r = runShell(d, "'" + kExe + "' observe --video '" + video + "' --output-dir out");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("observe: 795 frames 768x576"), std::string::npos) << r.out;
  // No vehicle moves in this clip: a 2-class model (background, sidewalk), and it says so.
  EXPECT_NE(r.out.find("2-class (background, sidewalk)"), std::string::npos) << r.out;
  const std::string summary = slurp(d / "out/summary.json");
  EXPECT_NE(summary.find("\"two_class\": true"), std::string::npos) << summary;
  EXPECT_NE(summary.find("only one path class was observed"), std::string::npos) << summary;
  const cv::Mat terrain = io::readGrayImage(d / "out/terrain.png");
  ASSERT_EQ(terrain.size(), cv::Size(768, 576));
  double lo = 0, hi = 0;
  cv::minMaxLoc(terrain, &lo, &hi);
  EXPECT_LE(hi, 1.0) << "a road class without a vehicle path";
  const double sidewalk_share = double(cv::countNonZero(terrain == 1)) / double(terrain.total());
  EXPECT_GT(sidewalk_share, 0.15);
  EXPECT_LT(sidewalk_share, 0.85);
  for (const char* f : {"terrain_color.png", "paths.png", "background.png"})
    EXPECT_EQ(io::readColorImage(d / (std::string("out/") + f)).size(), terrain.size()) << f;
  const std::string tracks = slurp(d / "out/tracks.csv");
  EXPECT_EQ(tracks.rfind("object,frame,x,y,observations,vote,role\n", 0), 0u);
  EXPECT_NE(tracks.find(",human\n"), std::string::npos);
  EXPECT_EQ(slurp(d / "out/terrain.model").rfind("terramap-terrain-model 1\n", 0), 0u);
  EXPECT_NE(slurp(d / "out/params.yaml").find("command: observe"), std::string::npos);
  // The model scores the scene it was learnt on (terrain-eval reads it).
  const CliRun e = runShell(d, "'" + kExe + "' terrain-eval --model out/terrain.model --image out/background.png "
                                "--truth out/terrain.png");
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_NE(e.out.find("error rate 0.00 %"), std::string::npos) << e.out;
}

}  // namespace
}  // namespace terramap::testing
