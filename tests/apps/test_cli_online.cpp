// terramap online as a user runs it (issue 8 part 4): a simulated 6-frame forest traverse end to
// end (masks, frames.csv, events.csv, accuracy.png, summary.json; --fixed never retrains), and bad
// input on small simulated sequences: a missing image, images of different sizes, a frame without
// calibration, an empty folder, a missing scan, an unreadable image. Each failure gives one line
// naming the frame, a non-zero exit and no output folder.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "camera_test_util.hpp"
#include "cli_util.hpp"
#include "terramap/io/calibration.hpp"
#include "terramap/io/image.hpp"

namespace terramap::testing {
namespace {

namespace fs = std::filesystem;

const std::string kExe = TERRAMAP_EXE;

/// A simulated forest sequence in `d`/seq (0.4 s a frame). Each test writes its own: ctest runs
/// the tests of this file as separate processes, maybe at the same time.
void simulateSequence(const TempDir& d, int frames = 3) {
  const CliRun r = runShell(d, "'" + kExe + "' simulate forest --frames " + std::to_string(frames) +
                                   " --seed 1 --output-dir seq");
  ASSERT_EQ(r.code, 0) << r.err;
}

void expectFailedCleanly(const CliRun& r, const TempDir& d, const std::vector<std::string>& names) {
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_EQ(count(r.err, "terramap online: "), 1u) << r.err;
  const std::string last = lastLine(r.err);
  EXPECT_EQ(last.rfind("terramap online: ", 0), 0u) << r.err;
  for (const std::string& n : names) EXPECT_NE(last.find(n), std::string::npos) << "no '" << n << "' in: " << r.err;
  EXPECT_FALSE(fs::exists(d / "out")) << "an output folder was left behind";
}

CliRun online(const TempDir& d, const std::string& extra = "", const std::string& out = "out") {
  return runShell(d, "'" + kExe + "' online --sequence seq --output-dir " + out + " " + extra);
}

TEST(OnlineCli, EmptyFolder) {
  const TempDir d("cli_online_EmptyFolder");
  fs::create_directories(d / "seq");
  expectFailedCleanly(online(d), d, {"seq: no image_2/ folder"});
  fs::create_directories(d / "seq/image_2");
  expectFailedCleanly(online(d), d, {"image_2: no images", "empty sequence"});
  expectFailedCleanly(runShell(d, "'" + kExe + "' online --sequence nowhere --output-dir out"), d,
                      {"nowhere: no such folder"});
}

TEST(OnlineCli, MissingImage) {
  // The scan of frame 000001 is there, its image is not (frame 000002 has both).
  const TempDir d("cli_online_MissingImage");
  simulateSequence(d);
  fs::remove(d / "seq/image_2/000001.png");
  expectFailedCleanly(online(d), d, {"image_2/000001.png: missing: frame 000001", "velodyne/000001.bin"});
}

TEST(OnlineCli, FrameWithoutCalibration) {
  // The KITTI object layout: calib/NNNNNN.txt a frame, 000001.txt missing. Found before any output.
  const TempDir d("cli_online_FrameWithoutCalibration");
  simulateSequence(d);
  const CameraModel cam = io::readCalibrationYaml(d / "seq/calib.yaml");
  fs::remove(d / "seq/calib.yaml");
  fs::create_directories(d / "seq/calib");
  const std::string text = kittiCalibText(cam);
  for (const char* n : {"000000.txt", "000002.txt"}) std::ofstream(d / ("seq/calib/" + std::string(n))) << text;
  // A valid KITTI object calibration (the simulator's pinhole and pose; KITTI has no distortion).
  const CameraModel k = io::readKittiCalib(d / "seq/calib/000000.txt", cam.width, cam.height);
  ASSERT_TRUE(k.P.has_value());
  EXPECT_EQ(k.fx, cam.fx);
  expectFailedCleanly(online(d), d, {"calib/000001.txt: missing: frame 000001 has no calibration"});
}

TEST(OnlineCli, ImagesOfDifferentSizes) {
  const TempDir d("cli_online_ImagesOfDifferentSizes");
  simulateSequence(d);
  io::writeImage(d / "seq/image_2/000001.png", cv::Mat(240, 320, CV_8UC3, cv::Scalar(40, 90, 60)));
  expectFailedCleanly(online(d), d, {"image_2/000001.png: frame 000001 is 320x240, frame 000000 is 640x480"});
}

TEST(OnlineCli, MissingScanAndUnreadableImage) {
  const TempDir d("cli_online_MissingScanAndUnreadableImage");
  simulateSequence(d);
  // --lidar-every 2 needs the scan of frame 000002 (found before any output).
  fs::remove(d / "seq/velodyne/000002.bin");
  expectFailedCleanly(online(d, "--lidar-every 2"), d, {"velodyne/000002.bin: missing: frame 000002 needs a scan"});
  // Frame 0 always needs its scan.
  fs::rename(d / "seq/velodyne/000000.bin", d / "seq/velodyne/000000.bin.aside");
  expectFailedCleanly(online(d), d, {"velodyne/000000.bin: missing: frame 000000 needs a scan"});
  fs::rename(d / "seq/velodyne/000000.bin.aside", d / "seq/velodyne/000000.bin");
  std::ofstream(d / "seq/image_2/000000.png") << "not a png";
  expectFailedCleanly(online(d), d, {"image_2/000000.png: frame 000000: "});
}

TEST(OnlineCli, BadFlags) {
  const TempDir d("cli_online_BadFlags");
  CliRun r = runShell(d, "'" + kExe + "' online --output-dir out");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--sequence is required"), std::string::npos) << r.err;
  fs::create_directories(d / "seq/image_2");
  r = online(d, "--margin 2");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("margin"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "out"));
}

/// frames.csv as rows of cells (header first).
std::vector<std::vector<std::string>> readCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(slurp(path));
  std::string line;
  while (std::getline(in, line)) rows.push_back(split(line, ','));
  return rows;
}

TEST(OnlineCli, SimulatedTraverse) {
  const TempDir d("cli_online_SimulatedTraverse");
  simulateSequence(d, 6);
  const CliRun r = online(d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("online: 6 frames 640x480, "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("accuracy online 0."), std::string::npos) << r.out;
  size_t masks = 0;
  for (const auto& e : fs::directory_iterator(d / "out/masks")) {
    const cv::Mat m = io::readGrayImage(e.path().string());
    EXPECT_EQ(m.size(), cv::Size(640, 480));
    ++masks;
  }
  EXPECT_EQ(masks, 6u);
  EXPECT_TRUE(fs::exists(d / "out/masks/000005.png"));
  const auto rows = readCsv(d / "out/frames.csv");
  ASSERT_EQ(rows.size(), 7u);
  const std::vector<std::string> header = {"frame", "eafp", "eafn", "eaf", "t_afp", "t_afn", "t_af", "retrained",
                                           "trigger", "training_size", "support_vectors", "accuracy",
                                           "fixed_accuracy", "obstacle_recall", "fixed_obstacle_recall",
                                           "horizon_accuracy", "ms"};
  EXPECT_EQ(rows[0], header);
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), header.size()) << i;
    EXPECT_EQ(rows[i][0], std::to_string(i - 1));
    const double acc = std::stod(rows[i][11]), facc = std::stod(rows[i][12]);
    EXPECT_GT(acc, 0.5) << i;
    EXPECT_LE(acc, 1.0) << i;
    EXPECT_GT(facc, 0.5) << i;
    EXPECT_LE(facc, 1.0) << i;
    for (size_t c : {13, 14, 15}) {  // obstacle recall (online, fixed), the horizon line's accuracy
      const double v = std::stod(rows[i][c]);
      EXPECT_GE(v, 0.0) << i << " " << c;
      EXPECT_LE(v, 1.0) << i << " " << c;
    }
  }
  EXPECT_EQ(rows[1][8], "lidar");  // frame 0 trains from the LIDAR
  EXPECT_EQ(slurp(d / "out/events.csv").rfind("frame,trigger,candidates,added,removed,size,retrain_ms\n", 0), 0u);
  const cv::Mat plot = io::readColorImage(d / "out/accuracy.png");
  EXPECT_EQ(plot.size(), cv::Size(800, 560));
  const std::string summary = slurp(d / "out/summary.json");
  EXPECT_NE(summary.find("\"frames\": 6"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"retrainings\": "), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"step_median\": "), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"horizon_line\": 0."), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"online_frames_1_40\": 0."), std::string::npos) << summary;
  EXPECT_NE(slurp(d / "out/params.yaml").find("command: online"), std::string::npos);
}

TEST(OnlineCli, FixedNeverRetrains) {
  // --fixed: trained once at frame 0, never again, even with LIDAR scans due (--lidar-every 1).
  const TempDir d("cli_online_FixedNeverRetrains");
  simulateSequence(d, 3);
  const CliRun r = online(d, "--fixed --lidar-every 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("online: 3 frames 640x480, 0 retrainings, accuracy online n/a fixed 0."), std::string::npos)
      << r.out;
  const auto rows = readCsv(d / "out/frames.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 17u) << i;
    EXPECT_EQ(rows[i][7], "0") << i;
    EXPECT_EQ(rows[i][8], i == 1 ? "lidar" : "") << i;
    EXPECT_EQ(rows[i][11], rows[i][12]) << i;  // the mask is the fixed classifier's
    EXPECT_EQ(rows[i][13], rows[i][14]) << i;
    EXPECT_GT(std::stod(rows[i][11]), 0.5) << i;
  }
  EXPECT_EQ(slurp(d / "out/events.csv"), "frame,trigger,candidates,added,removed,size,retrain_ms\n");
  EXPECT_NE(slurp(d / "out/summary.json").find("\"retrainings\": 0"), std::string::npos);
}

}  // namespace
}  // namespace terramap::testing
