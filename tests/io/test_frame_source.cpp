// The frame source (terramap/io/frame_source.hpp): a folder of images, a camera + LIDAR sequence
// and an RGB-D sequence give their frames in order, read only the parts asked for, and name the
// file and the frame of every problem.
#include "terramap/io/frame_source.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <tuple>

#include "terramap/core/error.hpp"
#include "terramap/io/calibration.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

using testing::errorOf;

namespace fs = std::filesystem;
using testing::TempDir;

cv::Mat colour(int w, int h, int v) { return cv::Mat(h, w, CV_8UC3, cv::Scalar(v, 20, 30)); }

CameraModel camera64x48() {
  CameraModel c;
  std::tie(c.width, c.height, c.fx, c.fy, c.cx, c.cy) = std::make_tuple(64, 48, 50.0, 50.0, 32.0, 24.0);
  return c;
}

Scan points(int n) {
  Scan s;
  for (int i = 0; i < n; ++i) s.points.push_back({float(i), 1.f, -1.f, 0.5f});
  return s;
}

TEST(FrameSource, ImageFolderInNaturalOrderOfOneSize) {
  const TempDir t("fs_folder");
  for (int k : {10, 2, 1}) io::writeImage((t.path() / (std::to_string(k) + ".png")).string(), colour(16, 12, k));
  auto src = io::openImageFolderSource(t.path().string());
  EXPECT_EQ(src->size(), 3u);
  EXPECT_EQ(src->where(), t.path().string());
  io::Frame f;
  std::vector<std::string> names;
  while (src->next(f)) {
    names.push_back(f.name);
    EXPECT_EQ(f.image.type(), CV_8UC3);
    EXPECT_EQ(f.image.at<cv::Vec3b>(0, 0)[0], std::stoi(f.name));
    EXPECT_EQ(f.index + 1, names.size());
  }
  EXPECT_EQ(names, (std::vector<std::string>{"1", "2", "10"}));
  io::writeImage((t.path() / "11.png").string(), colour(8, 12, 0));
  auto again = io::openImageFolderSource(t.path().string());
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(again->next(f));
  EXPECT_EQ(errorOf([&] { again->next(f); }), (t.path() / "11.png").string() + ": frame 3 is 8x12, frame 0 is 16x12");
  EXPECT_NE(errorOf([&] { io::openImageFolderSource((t.path() / "1.png").string()); }).find("not a folder"), std::string::npos);
  const TempDir empty("fs_empty");
  EXPECT_NE(errorOf([&] { io::openImageFolderSource(empty.path().string()); }).find("no frame images"), std::string::npos);
}

TEST(FrameSource, CameraSequenceReadsScansOnlyWhenAskedWithCalibrationAndTruth) {
  const TempDir t("fs_camseq");
  const fs::path d = t.path();
  fs::create_directories(d / "image_2");
  for (const char* n : {"000000", "000001", "000002"}) io::writeImage((d / "image_2" / (std::string(n) + ".png")).string(), colour(64, 48, 5));
  fs::create_directories(d / "velodyne");
  io::writeBin((d / "velodyne/000000.bin").string(), points(7));
  io::writeBin((d / "velodyne/000002.bin").string(), Scan{});
  fs::create_directories(d / "gt_2");
  io::writeImage((d / "gt_2/000001.png").string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(1)));
  io::writeCalibrationYaml((d / "calib.yaml").string(), camera64x48());
  const io::CameraSequence seq = io::openCameraSequence(d.string());
  auto src = io::openCameraSequenceSource(seq);
  ASSERT_TRUE(src->imageSize());
  EXPECT_EQ(src->imageSize()->width, 64);
  ASSERT_TRUE(src->calibration());
  EXPECT_EQ(src->calibration()->fx, 50);
  io::Frame f;
  ASSERT_TRUE(src->next(f));
  EXPECT_EQ(f.name, "000000");
  ASSERT_TRUE(f.scan);
  EXPECT_EQ(f.scan->size(), 7u);
  ASSERT_TRUE(f.calibration);
  EXPECT_EQ(f.image.size(), cv::Size(64, 48));
  ASSERT_TRUE(src->next(f));
  EXPECT_FALSE(f.scan);  // frame 1 has none
  EXPECT_EQ(f.truth_path, (d / "gt_2/000001.png").string());
  // Frame 2's scan is empty: an error, but only when the scan is asked for.
  io::Frame g;
  auto skip = io::openCameraSequenceSource(seq);
  io::FrameParts no_scan;
  no_scan.scan = false;
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(skip->next(g, no_scan));
  EXPECT_FALSE(g.scan);
  EXPECT_FALSE(skip->next(g));
  const std::string empty_scan = errorOf([&] { src->next(f); });
  EXPECT_EQ(empty_scan.rfind((d / "velodyne/000002.bin").string() + ": frame 000002: ", 0), 0u) << empty_scan;
  EXPECT_NE(empty_scan.find("no points"), std::string::npos) << empty_scan;
  // A frame of another size: named by its header, before it is decoded.
  io::writeImage((d / "image_2/000001.png").string(), colour(32, 48, 5));
  auto sized = io::openCameraSequenceSource(seq);
  ASSERT_TRUE(sized->next(f));
  EXPECT_NE(errorOf([&] { sized->next(f); }).find("frame 000001 is 32x48, frame 000000 is 64x48"), std::string::npos);
  // The calibration is checked against frame 0's size when the source opens.
  io::writeImage((d / "image_2/000000.png").string(), colour(32, 24, 5));
  EXPECT_NE(errorOf([&] { io::openCameraSequenceSource(seq); }), "");
}

TEST(FrameSource, RgbdSequenceStampsDepthAndSizes) {
  const TempDir t("fs_rgbd");
  const fs::path d = t.path();
  fs::create_directories(d / "rgb");
  fs::create_directories(d / "depth");
  std::string rgb, depth;
  for (int k = 0; k < 3; ++k) {
    const std::string c = "rgb/" + std::to_string(k) + ".png", z = "depth/" + std::to_string(k) + ".png";
    io::writeImage((d / c).string(), colour(8, 6, k));
    io::writeImage((d / z).string(), cv::Mat(6, k == 2 ? 4 : 8, CV_16UC1, cv::Scalar(5000 + k)));
    rgb += std::to_string(1.5 + k) + " " + c + "\n";
    depth += std::to_string(1.5 + k) + " " + z + "\n";
  }
  std::ofstream(d / "rgb.txt") << rgb;
  std::ofstream(d / "depth.txt") << depth;
  const io::RgbdSequence seq = io::openRgbdSequence(d.string());
  auto src = io::openRgbdSource(seq);
  EXPECT_EQ(src->size(), 3u);
  io::Frame f;
  ASSERT_TRUE(src->next(f));
  EXPECT_DOUBLE_EQ(f.stamp, 1.5);
  EXPECT_EQ(f.depth.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(f.depth.at<float>(0, 0), 1.0f);  // 5000 units a metre (TUM)
  ASSERT_TRUE(src->next(f));
  EXPECT_FLOAT_EQ(f.depth.at<float>(0, 0), 5001.f / 5000.f);
  EXPECT_NE(errorOf([&] { src->next(f); }).find("frame 2"), std::string::npos);
  // Frame 0 of the intrinsics' size, when given.
  auto k = io::openRgbdSource(seq, 16, 12);
  EXPECT_NE(errorOf([&] { k->next(f); }).find("16x12"), std::string::npos);
}

}  // namespace
}  // namespace terramap
