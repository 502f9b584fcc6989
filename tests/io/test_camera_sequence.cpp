// Camera + LIDAR sequence folders (io::openCameraSequence, terramap online): frames in natural
// order, scans / truth / per-frame calibrations matched by name, every problem found up front as a
// FileError naming the path and the frame, and the calibration styles (terramap YAML, KITTI
// odometry and object calib.txt, calib/ a frame).
#include "terramap/io/camera_sequence.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "terramap/core/error.hpp"
#include "terramap/io/calibration.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

void touch(const fs::path& p, const std::string& text = "x") {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

CameraModel smallCamera() {
  CameraModel c;
  c.width = 64;
  c.height = 48;
  c.fx = c.fy = 50;
  c.cx = 32;
  c.cy = 24;
  return c;
}

/// image_2/ with `names`.png, a scan for each, calib.yaml.
void makeSequence(const fs::path& d, const std::vector<std::string>& names) {
  for (const std::string& n : names) {
    touch(d / "image_2" / (n + ".png"));
    touch(d / "velodyne" / (n + ".bin"));
  }
  io::writeCalibrationYaml((d / "calib.yaml").string(), smallCamera());
}

/// The FileError message of opening `dir` ("" when it opens).
std::string openError(const fs::path& dir, const io::CameraSequenceOptions& o = {}) {
  try {
    io::openCameraSequence(dir.string(), o);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

TEST(CameraSequence, FramesInNaturalOrderWithTheirFiles) {
  const TempDir t("camseq_order");
  const fs::path d = t.path() / "s";
  for (const char* n : {"10", "2", "0", "1"}) touch(d / "image_2" / (std::string(n) + ".png"));
  touch(d / "velodyne/0.bin");
  touch(d / "velodyne/10.bin");
  touch(d / "gt_2/1.png");
  io::writeCalibrationYaml((d / "calib.yaml").string(), smallCamera());
  const io::CameraSequence s = io::openCameraSequence(d.string());
  ASSERT_EQ(s.frames.size(), 4u);
  EXPECT_EQ(s.frames[0].name, "0");
  EXPECT_EQ(s.frames[1].name, "1");
  EXPECT_EQ(s.frames[2].name, "2");
  EXPECT_EQ(s.frames[3].name, "10");
  EXPECT_EQ(s.frames[3].index, 3u);
  EXPECT_EQ(s.frames[3].scan, (d / "velodyne/10.bin").string());
  EXPECT_TRUE(s.frames[1].scan.empty());
  EXPECT_EQ(s.frames[1].truth, (d / "gt_2/1.png").string());
  EXPECT_EQ(s.scans, 2u);
  EXPECT_EQ(s.truths, 1u);
  EXPECT_EQ(s.calibration, io::SequenceCalibration::kYaml);
  EXPECT_EQ(s.frames[2].calib, (d / "calib.yaml").string());
  // The YAML's image size must be the frame's.
  EXPECT_EQ(io::readFrameCalibration(s, 1, 64, 48).fx, 50);
  try {
    io::readFrameCalibration(s, 2, 640, 480);
    ADD_FAILURE() << "a 640x480 frame against a 64x48 calibration was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos) << e.what();
  }
}

TEST(CameraSequence, GapsAreFineMissingImagesAreNot) {
  const TempDir t("camseq_gaps");
  const fs::path d = t.path() / "s";
  makeSequence(d, {"000000", "000002", "000004"});
  EXPECT_EQ(openError(d), "");
  touch(d / "velodyne/000003.bin");
  EXPECT_EQ(openError(d), (d / "image_2/000003.png").string() +
                              ": missing: frame 000003 has a scan (velodyne/000003.bin) but no image");
  // Only the kept frames are checked: with the first two, 000003 lies beyond them.
  io::CameraSequenceOptions o;
  o.max_frames = 2;
  EXPECT_EQ(openError(d, o), "");
  EXPECT_EQ(io::openCameraSequence(d.string(), o).frames.size(), 2u);
  EXPECT_EQ(io::openCameraSequence(d.string(), o).total_frames, 3u);
  fs::remove(d / "velodyne/000003.bin");
  touch(d / "gt_2/000001.png");
  EXPECT_NE(openError(d).find("frame 000001 has a truth image (gt_2/000001.png) but no image"), std::string::npos);
}

TEST(CameraSequence, ScansWhereTheLidarTrains) {
  const TempDir t("camseq_scans");
  const fs::path d = t.path() / "s";
  makeSequence(d, {"000000", "000001", "000002", "000003"});
  fs::remove(d / "velodyne/000001.bin");
  fs::remove(d / "velodyne/000003.bin");
  io::CameraSequenceOptions o;
  EXPECT_EQ(openError(d, o), "");
  o.lidar_every = 2;
  EXPECT_EQ(openError(d, o), "");
  o.lidar_every = 3;
  EXPECT_EQ(openError(d, o), (d / "velodyne/000003.bin").string() +
                                 ": missing: frame 000003 needs a scan (LIDAR training every 3 frames)");
  fs::remove(d / "velodyne/000000.bin");
  EXPECT_NE(openError(d).find("velodyne/000000.bin: missing: frame 000000 needs a scan (the first frame"),
            std::string::npos);
}

TEST(CameraSequence, BadFolders) {
  const TempDir t("camseq_bad");
  EXPECT_NE(openError(t.path() / "none").find("none: no such folder"), std::string::npos);
  fs::create_directories(t.path() / "empty");
  EXPECT_NE(openError(t.path() / "empty").find("empty: no image_2/ folder"), std::string::npos);
  fs::create_directories(t.path() / "empty/image_2");
  EXPECT_NE(openError(t.path() / "empty").find("image_2: no images"), std::string::npos);
  const fs::path d = t.path() / "s";
  makeSequence(d, {"000000", "000001"});
  touch(d / "image_2/000001.jpg");
  EXPECT_NE(openError(d).find("frame 000001 has two images: 000001.jpg and 000001.png"), std::string::npos)
      << openError(d);
  fs::remove(d / "image_2/000001.jpg");
  touch(d / "calib.txt");
  EXPECT_NE(openError(d).find("two calibrations, calib.yaml and calib.txt"), std::string::npos) << openError(d);
  fs::remove(d / "calib.txt");
  fs::remove(d / "calib.yaml");
  EXPECT_NE(openError(d).find("s: no calibration"), std::string::npos) << openError(d);
  touch(d / "calib/000000.txt");
  EXPECT_EQ(openError(d), (d / "calib/000001.txt").string() +
                              ": missing: frame 000001 has no calibration (calib/ holds one KITTI calibration a frame)");
}

TEST(CameraSequence, KittiOdometryAndObjectCalibrations) {
  const TempDir t("camseq_kitti");
  const std::string p2 = "P2: 700 0 600 45 0 700 180 0.2 0 0 1 0.003\n";
  const std::string tr = "0 -1 0 0.1 0 0 -1 -0.08 1 0 0 -0.27\n";
  const fs::path odo = t.path() / "odo/calib.txt", obj = t.path() / "obj/calib/000000.txt";
  touch(odo, "P0: 700 0 600 0 0 700 180 0 0 0 1 0\n" + p2 + "Tr: " + tr);
  touch(obj, p2 + "R0_rect: 1 0 0 0 1 0 0 0 1\nTr_velo_to_cam: " + tr + "Tr_imu_to_velo: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  for (const fs::path& d : {t.path() / "odo", t.path() / "obj"}) touch(d / "image_2/000000.png"), touch(d / "velodyne/000000.bin");
  const io::CameraSequence so = io::openCameraSequence((t.path() / "odo").string());
  const io::CameraSequence sb = io::openCameraSequence((t.path() / "obj").string());
  EXPECT_EQ(so.calibration, io::SequenceCalibration::kKittiFile);
  EXPECT_EQ(sb.calibration, io::SequenceCalibration::kKittiFrames);
  const CameraModel a = io::readFrameCalibration(so, 0, 1242, 375), b = io::readFrameCalibration(sb, 0, 1242, 375);
  ASSERT_TRUE(a.P && b.P);
  EXPECT_LT((*a.P - *b.P).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR((*a.P)(0, 3), 700 * 0.1 + 600 * -0.27 + 45, 1e-9);
  // A bad rotation in Tr names the file and the frame.
  touch(odo, p2 + "Tr: 1 0 0 0 0 1 0 0 0 0 2 0\n");
  try {
    io::readFrameCalibration(so, 0, 1242, 375);
    ADD_FAILURE() << "a Tr that is no rotation was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("calib.txt: frame 000000: Tr (its left 3x3) is not a rotation"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace terramap
