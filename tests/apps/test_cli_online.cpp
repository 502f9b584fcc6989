// terramap online as a user runs it (issue 8 part 4): a simulated 6-frame forest traverse end to
// end (masks, frames.csv, events.csv, accuracy.png, summary.json; --fixed never retrains), and bad
// input on small simulated sequences: a missing image, images of different sizes, a frame without
// calibration, a calibration of another image size, an empty folder, a missing scan, an
// unreadable image. Each failure gives one line naming the frame, a non-zero exit and no output
// folder. Issue 21: the IoU columns of frames.csv, iou.png, and --truth DIR (hand-drawn masks of
// some frames: those frames scored, a mask of the wrong size, a folder matching no frame).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <yaml-cpp/yaml.h>

#include "camera_test_util.hpp"
#include "cli_util.hpp"
#include "terramap/io/yaml.hpp"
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

TEST(OnlineCli, CalibrationOfAnotherImageSize) {
  // Images of 320x240 with calibrations made for other sizes: named in one line, nothing written.
  const TempDir d("cli_online_CalibrationOfAnotherImageSize");
  simulateSequence(d);
  for (const char* n : {"000000.png", "000001.png", "000002.png"})
    io::writeImage(d / ("seq/image_2/" + std::string(n)), cv::Mat(240, 320, CV_8UC3, cv::Scalar(40, 90, 60)));
  // The terramap calibration names its size (640x480).
  expectFailedCleanly(online(d), d, {"seq/calib.yaml: is for 640x480 images, frame 000000 is 320x240"});
  // A KITTI calib.txt of the 1242x375 camera of kitti_raw_0926: its principal point (609.6, 172.9)
  // lies outside a 320x240 image.
  fs::remove(d / "seq/calib.yaml");
  std::ofstream(d / "seq/calib.txt")
      << "P2: 7.215377e+02 0.000000e+00 6.095593e+02 4.485728e+01 0.000000e+00 7.215377e+02 1.728540e+02 "
         "2.163791e-01 0.000000e+00 0.000000e+00 1.000000e+00 2.745884e-03\n"
         "R0_rect: 9.999239e-01 9.837760e-03 -7.445048e-03 -9.869795e-03 9.999421e-01 -4.278459e-03 7.402527e-03 "
         "4.351614e-03 9.999631e-01\n"
         "Tr_velo_to_cam: 7.533745e-03 -9.999714e-01 -6.166020e-04 -4.069766e-03 1.480249e-02 7.280733e-04 "
         "-9.998902e-01 -7.631618e-02 9.998621e-01 7.523790e-03 1.480755e-02 -2.717806e-01\n";
  const CliRun r = online(d);
  expectFailedCleanly(r, d, {"seq/calib.txt: frame 000000: ", "principal point", "outside the 320x240"});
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
  EXPECT_NE(r.err.find("give one of --sequence D and --bag BAG"), std::string::npos) << r.err;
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
                                           "horizon_accuracy", "ms", "ground_iou", "non_ground_iou", "miou",
                                           "fixed_ground_iou", "fixed_non_ground_iou", "fixed_miou", "horizon_miou",
                                           "oracle_miou", "oracle_row", "ground_share", "fixed_ground_share",
                                           "truth_ground_share", "rejected", "lidar_agreement", "lidar_pixels"};
  EXPECT_EQ(rows[0], header);
  for (size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), header.size()) << i;
    EXPECT_EQ(rows[i][0], std::to_string(i - 1));
    const double acc = std::stod(rows[i][11]), facc = std::stod(rows[i][12]);
    EXPECT_GT(acc, 0.5) << i;
    EXPECT_LE(acc, 1.0) << i;
    EXPECT_GT(facc, 0.5) << i;
    EXPECT_LE(facc, 1.0) << i;
    // obstacle recall (online, fixed), the horizon line's accuracy; the IoUs, the oracle's mIoU,
    // the ground shares
    for (size_t c : {13, 14, 15, 17, 18, 19, 20, 21, 22, 23, 24, 26, 27, 28}) {
      ASSERT_FALSE(rows[i][c].empty()) << i << " " << header[c];
      const double v = std::stod(rows[i][c]);
      EXPECT_GE(v, 0.0) << i << " " << header[c];
      EXPECT_LE(v, 1.0) << i << " " << header[c];
    }
    // mIoU is the mean of the two IoUs (the simulated frames hold both classes).
    EXPECT_NEAR(std::stod(rows[i][19]), 0.5 * (std::stod(rows[i][17]) + std::stod(rows[i][18])), 2e-6) << i;
    const int row = std::stoi(rows[i][25]);  // the oracle's row: a real line, not all / no ground
    EXPECT_GT(row, 0) << i;
    EXPECT_LT(row, 480) << i;
    // The truth's ground (soil, grass) fills a real share of the picture.
    EXPECT_GT(std::stod(rows[i][28]), 0.05) << i;
    // Every frame has its scan here: the LIDAR labels are painted, and the classifier's own mask
    // is judged against the scan's training pixels (at frame 0, its own: nearly all agree).
    EXPECT_TRUE(rows[i][29] == "0" || rows[i][29] == "1") << i;
    ASSERT_FALSE(rows[i][30].empty()) << i;
    EXPECT_GT(std::stod(rows[i][30]), i == 1 ? 0.9 : 0.0) << i;
    EXPECT_LE(std::stod(rows[i][30]), 1.0) << i;
    EXPECT_GT(std::stol(rows[i][31]), 1000) << i;
  }
  EXPECT_EQ(rows[1][8], "lidar");  // frame 0 trains from the LIDAR
  EXPECT_EQ(slurp(d / "out/events.csv").rfind("frame,trigger,candidates,added,removed,size,retrain_ms,kept\n", 0), 0u);
  const cv::Mat plot = io::readColorImage(d / "out/accuracy.png");
  EXPECT_EQ(plot.size(), cv::Size(800, 560));
  EXPECT_EQ(io::readColorImage(d / "out/iou.png").size(), cv::Size(800, 560));
  const std::string summary = slurp(d / "out/summary.json");
  EXPECT_NE(summary.find("\"frames\": 6"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"retrainings\": "), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"step_median\": "), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"horizon_line\": 0."), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"online_frames_1_40\": 0."), std::string::npos) << summary;
  for (const char* k : {"\"iou\": {", "\"miou\": {", "\"oracle\": {", "\"frames_1_40\": 0.", "\"ground_share\": {",
                        "\"oracle_row\": {", "\"truth\": \"gt_2\""})
    EXPECT_NE(summary.find(k), std::string::npos) << k << "\n" << summary;
  EXPECT_NE(r.out.find(", mIoU online 0."), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("best-row oracle 0."), std::string::npos) << r.out;
  // params.yaml: online's flags, and the first frame's whole chain as selfsup's own params.yaml
  // records it (each part's table; the values after scaling to the image), with its C and gamma.
  const YAML::Node y = io::loadYaml(slurp(d / "out/params.yaml"), "params.yaml");
  EXPECT_EQ(y["command"].as<std::string>(), "online");
  EXPECT_EQ(y["selfsup"]["select"].as<int>(), y["select"].as<int>());
  EXPECT_EQ(y["selfsup"]["visual"]["selection"]["select"].as<int>(), y["select"].as<int>());
  EXPECT_EQ(y["selfsup"]["training"]["tin"]["t1"].as<double>(), y["selfsup"]["t1"].as<double>());
  EXPECT_GT(y["selfsup"]["C"].as<double>(), 0);
  EXPECT_TRUE(y["selfsup"]["refine_mask"].as<bool>());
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
    ASSERT_EQ(rows[i].size(), 32u) << i;
    EXPECT_EQ(rows[i][7], "0") << i;
    EXPECT_EQ(rows[i][8], i == 1 ? "lidar" : "") << i;
    EXPECT_EQ(rows[i][11], rows[i][12]) << i;  // the mask is the fixed classifier's
    EXPECT_EQ(rows[i][13], rows[i][14]) << i;
    for (size_t c : {17, 18, 19, 26}) EXPECT_EQ(rows[i][c], rows[i][c + (c == 26 ? 1 : 3)]) << i << " " << c;
    EXPECT_GT(std::stod(rows[i][11]), 0.5) << i;
  }
  EXPECT_EQ(slurp(d / "out/events.csv"), "frame,trigger,candidates,added,removed,size,retrain_ms,kept\n");
  EXPECT_NE(slurp(d / "out/summary.json").find("\"retrainings\": 0"), std::string::npos);
}

/// gt_2 of frame `name` as a hand-drawn mask would be (255 soil or grass, else 0).
cv::Mat maskFromTruth(const TempDir& d, const std::string& name) {
  const cv::Mat ids = io::readGrayImage(d / ("seq/gt_2/" + name + ".png"));
  return (ids == 1) | (ids == 2);
}

TEST(OnlineCli, TruthMasks) {
  // --truth DIR: masks of frames 000001 (ground_truth_NAME.png) and 000004 (NAME.png), and one of
  // a frame the sequence does not have (passed over). The sequence's gt_2/ is then unused.
  const TempDir d("cli_online_TruthMasks");
  simulateSequence(d, 6);
  fs::create_directories(d / "masks");
  io::writeImage(d / "masks/ground_truth_000001.png", maskFromTruth(d, "000001"));
  io::writeImage(d / "masks/000004.png", maskFromTruth(d, "000004"));
  io::writeImage(d / "masks/ground_truth_000777.png", maskFromTruth(d, "000002"));
  CliRun r = online(d, "--truth masks", "out_masks");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("accuracy online 0."), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mIoU online 0."), std::string::npos) << r.out;
  r = online(d, "", "out_gt2");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto m = readCsv(d / "out_masks/frames.csv"), g = readCsv(d / "out_gt2/frames.csv");
  ASSERT_EQ(m.size(), 7u);
  ASSERT_EQ(g.size(), 7u);
  EXPECT_EQ(m[0], g[0]);
  for (size_t i = 1; i < m.size(); ++i) {
    ASSERT_EQ(m[i].size(), 32u) << i;
    const bool scored = i == 2 || i == 5;  // frames 000001 and 000004
    for (size_t c : {11, 12, 15, 17, 18, 19, 23, 24, 25, 28})
      EXPECT_EQ(m[i][c].empty(), !scored) << i << " " << m[0][c];
    EXPECT_FALSE(m[i][26].empty()) << i;  // the mask's ground share: every frame
    if (!scored) continue;
    // The simulated truth has no class-0 pixel, so the pixel accuracy is gt_2's (sky counted
    // as non-ground in both); the IoUs differ (gt_2 leaves the sky out of them).
    EXPECT_EQ(m[i][11], g[i][11]) << i;
    EXPECT_EQ(m[i][12], g[i][12]) << i;
    for (size_t c : {17, 18, 19, 23, 24}) {
      const double v = std::stod(m[i][c]);
      EXPECT_GE(v, 0.0) << i << " " << m[0][c];
      EXPECT_LE(v, 1.0) << i << " " << m[0][c];
    }
  }
  const std::string summary = slurp(d / "out_masks/summary.json");
  EXPECT_NE(summary.find("\"truth_frames\": 2"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"truth\": \"masks masks\""), std::string::npos) << summary;
  EXPECT_TRUE(fs::exists(d / "out_masks/iou.png"));
  EXPECT_NE(slurp(d / "out_masks/params.yaml").find("truth: masks"), std::string::npos);

  // A mask of the wrong size: one line naming it, before any output.
  io::writeImage(d / "masks/000004.png", cv::Mat(240, 320, CV_8UC1, cv::Scalar(255)));
  expectFailedCleanly(online(d, "--truth masks"), d,
                      {"masks/000004.png: frame 000004: truth mask is 320x240, the images 640x480"});
  // Two masks of one frame.
  io::writeImage(d / "masks/000001.png", maskFromTruth(d, "000001"));
  fs::remove(d / "masks/000004.png");
  expectFailedCleanly(online(d, "--truth masks"), d, {"masks/000001.png: frame 000001 has two truth masks"});
  // A folder whose masks match no frame, a missing folder, a file.
  fs::create_directories(d / "other");
  io::writeImage(d / "other/ground_truth_000777.png", maskFromTruth(d, "000001"));
  expectFailedCleanly(online(d, "--truth other"), d, {"terramap online: other: no truth mask matches a frame of seq"});
  expectFailedCleanly(online(d, "--truth nowhere"), d, {"nowhere: no such folder"});
  expectFailedCleanly(online(d, "--truth seq/calib.yaml"), d, {"seq/calib.yaml: is a file, not a folder"});
  // The truth folder is an input: no output inside it or over it.
  expectFailedCleanly(online(d, "--truth other", "other"), d, {"other"});
  EXPECT_TRUE(fs::exists(d / "other/ground_truth_000777.png"));
}

}  // namespace
}  // namespace terramap::testing
