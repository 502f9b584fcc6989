// RGB-D sequence folders (TUM RGB-D and Redwood / ICL-NUIM layouts), their frames and intrinsics:
// layouts built in scratch folders, the real ICL-NUIM living room when present, and every bad
// input as a FileError naming the folder / file, line and frame.
#include "terramap/io/rgbd_sequence.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "terramap/core/error.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/rgbd_frames.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

namespace fs = std::filesystem;

void put(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
}

std::string slurpFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

/// Colour k: every pixel (10k, 20, 30); depth k: raw value 1000 + k.
void writeFrameImages(const std::string& color, const std::string& depth, int k, int w = 8, int h = 6, int dw = 0,
                      int dh = 0) {
  io::writeImage(color, cv::Mat(h, w, CV_8UC3, cv::Scalar(10 * k, 20, 30)));
  io::writeImage(depth, cv::Mat(dh ? dh : h, dw ? dw : w, CV_16UC1, cv::Scalar(1000 + k)));
}

/// A TUM folder of `n` frames: colour at 1.0 + 0.1 k, depth 5 ms later.
void makeTum(const testing::TempDir& d, int n) {
  fs::create_directories(d.path() / "rgb");
  fs::create_directories(d.path() / "depth");
  std::string rgb = "# color images\n# timestamp filename\n", depth = "# depth maps\n# timestamp filename\n";
  for (int k = 0; k < n; ++k) {
    char a[32], b[32];
    std::snprintf(a, sizeof a, "%.6f", 1.0 + 0.1 * k);
    std::snprintf(b, sizeof b, "%.6f", 1.005 + 0.1 * k);
    writeFrameImages(d / ("rgb/" + std::string(a) + ".png"), d / ("depth/" + std::string(b) + ".png"), k);
    rgb += std::string(a) + " rgb/" + a + ".png\n";
    depth += std::string(b) + " depth/" + b + ".png\n";
  }
  put(d / "rgb.txt", rgb);
  put(d / "depth.txt", depth);
}

/// A Redwood folder of `n` frames in `color_sub`/.
void makeRedwood(const testing::TempDir& d, int n, const std::string& color_sub = "color") {
  fs::create_directories(d.path() / color_sub);
  fs::create_directories(d.path() / "depth");
  for (int k = 0; k < n; ++k) {
    char s[16];
    std::snprintf(s, sizeof s, "%05d", k);
    writeFrameImages(d / (color_sub + "/" + s + ".png"), d / ("depth/" + std::string(s) + ".png"), k);
  }
}

/// Runs f, expecting a FileError whose message contains every one of `parts`.
template <class F>
void expectFileError(F&& f, std::initializer_list<std::string> parts) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one with '" << *parts.begin() << "'";
  } catch (const FileError& e) {
    const std::string m = e.what();
    for (const std::string& p : parts) EXPECT_NE(m.find(p), std::string::npos) << "'" << p << "' not in: " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(RgbdSequence, TumLayoutAssociatesByNearestStamp) {
  testing::TempDir d("rgbd_tum");
  makeTum(d, 4);
  put(d / "groundtruth.txt", "# timestamp tx ty tz qx qy qz qw\n1.0 0 0 0 0 0 0 1\n");
  const io::RgbdSequence s = io::openRgbdSequence(d.path().string());
  EXPECT_EQ(s.layout, io::RgbdLayout::kTum);
  EXPECT_STREQ(io::toString(s.layout), "tum");
  ASSERT_EQ(s.frames.size(), 4u);
  EXPECT_EQ(s.depth_scale, 5000.0);
  EXPECT_EQ(s.truth, d / "groundtruth.txt");
  EXPECT_FALSE(s.intrinsics.has_value());
  EXPECT_EQ(s.unmatched_color, 0);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(s.frames[size_t(k)].index, k);
    EXPECT_NEAR(s.frames[size_t(k)].stamp, 1.0 + 0.1 * k, 1e-9);
    char b[32];
    std::snprintf(b, sizeof b, "%.6f.png", 1.005 + 0.1 * k);
    EXPECT_EQ(fs::path(s.frames[size_t(k)].depth).filename(), b);
  }
  // Frame 2: depth raw 1002 / 5000 = 0.2004 m, colour (20, 20, 30).
  const io::RgbdImages im = io::readRgbdFrame(s, 2, 8, 6);
  ASSERT_EQ(im.depth.type(), CV_32FC1);
  ASSERT_EQ(im.color.type(), CV_8UC3);
  EXPECT_NEAR(im.depth.at<float>(3, 4), 1002.0f / 5000.0f, 1e-7);
  EXPECT_EQ(im.color.at<cv::Vec3b>(3, 4)[0], 20);
  // An explicit depth scale wins.
  io::RgbdSequenceOptions o;
  o.depth_scale = 1000;
  EXPECT_NEAR(io::readRgbdFrame(io::openRgbdSequence(d.path().string(), o), 1).depth.at<float>(0, 0), 1.001f, 1e-6);
}

TEST(RgbdSequence, TumAssociationUsesEachDepthOnceAndSkipsFarColour) {
  testing::TempDir d("rgbd_tum_assoc");
  fs::create_directories(d.path() / "rgb");
  fs::create_directories(d.path() / "depth");
  for (const char* f : {"rgb/a.png", "rgb/b.png", "rgb/c.png"}) writeFrameImages(d / f, d / "depth/x.png", 0);
  writeFrameImages(d / "rgb/a.png", d / "depth/d1.png", 0);
  writeFrameImages(d / "rgb/a.png", d / "depth/d2.png", 1);
  // b (1.011) and a (1.000) both want d1 (1.010): b is closer and takes it; a then takes nothing
  // within 0.02 s (d2 is 1.5). c (1.49) takes d2.
  put(d / "rgb.txt", "1.000 rgb/a.png\n1.011 rgb/b.png\n1.490 rgb/c.png\n");
  put(d / "depth.txt", "1.010 depth/d1.png\n1.500 depth/d2.png\n");
  const io::RgbdSequence s = io::openRgbdSequence(d.path().string());
  ASSERT_EQ(s.frames.size(), 2u);
  EXPECT_EQ(s.unmatched_color, 1);
  EXPECT_NE(s.frames[0].color.find("b.png"), std::string::npos);
  EXPECT_NE(s.frames[0].depth.find("d1.png"), std::string::npos);
  EXPECT_NE(s.frames[1].color.find("c.png"), std::string::npos);
  EXPECT_NE(s.frames[1].depth.find("d2.png"), std::string::npos);
  EXPECT_EQ(s.frames[1].index, 1);
  // Nothing within max_dt at all.
  put(d / "depth.txt", "5.0 depth/d1.png\n");
  expectFileError([&] { io::openRgbdSequence(d.path().string()); }, {d.path().string(), "within 0.02 s"});
}

TEST(RgbdSequence, RedwoodLayoutPairsSortedFiles) {
  for (const std::string sub : {"color", "image", "rgb"}) {
    testing::TempDir d("rgbd_redwood_" + sub);
    makeRedwood(d, 3, sub);
    put(d / "other.log", "0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
    const io::RgbdSequence s = io::openRgbdSequence(d.path().string());
    EXPECT_EQ(s.layout, io::RgbdLayout::kRedwood);
    EXPECT_STREQ(io::toString(s.layout), "redwood");
    ASSERT_EQ(s.frames.size(), 3u);
    EXPECT_EQ(s.depth_scale, 1000.0);
    EXPECT_EQ(s.truth, d / "other.log");  // the one .log
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(s.frames[size_t(k)].stamp, double(k));
      EXPECT_EQ(fs::path(s.frames[size_t(k)].color).parent_path().filename(), sub);
    }
    const io::RgbdImages im = io::readRgbdFrame(s, 2);
    EXPECT_NEAR(im.depth.at<float>(0, 0), 1.002f, 1e-6);
    EXPECT_EQ(im.color.at<cv::Vec3b>(0, 0)[0], 20);
  }
  // Natural order (2 before 10), trajectory.log preferred over another .log, camera.json read.
  testing::TempDir d("rgbd_redwood_order");
  fs::create_directories(d.path() / "image");
  fs::create_directories(d.path() / "depth");
  for (int k : {10, 2, 1}) writeFrameImages(d / ("image/" + std::to_string(k) + ".jpg.png"), d / ("depth/" + std::to_string(k) + ".png"), k);
  put(d / "trajectory.log", "0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  put(d / "odometry.log", "");
  put(d / "camera.json", "{\"width\": 8, \"height\": 6, \"intrinsic_matrix\": [5, 0, 0, 0, 6, 0, 3.5, 2.5, 1]}");
  const io::RgbdSequence s = io::openRgbdSequence(d.path().string());
  ASSERT_EQ(s.frames.size(), 3u);
  EXPECT_EQ(fs::path(s.frames[0].color).filename(), "1.jpg.png");
  EXPECT_EQ(fs::path(s.frames[1].color).filename(), "2.jpg.png");
  EXPECT_EQ(fs::path(s.frames[2].color).filename(), "10.jpg.png");
  EXPECT_EQ(fs::path(s.frames[2].depth).filename(), "10.png");
  EXPECT_EQ(s.truth, d / "trajectory.log");
  ASSERT_TRUE(s.intrinsics.has_value());
  EXPECT_EQ(s.intrinsics->fx, 5);
  EXPECT_EQ(s.intrinsics->fy, 6);
  EXPECT_EQ(s.intrinsics->cx, 3.5);
  EXPECT_EQ(s.intrinsics->cy, 2.5);
  EXPECT_EQ(s.intrinsics->width, 8);
  EXPECT_EQ(s.intrinsics->height, 6);
}

TEST(RgbdSequence, IclLivingRoomSequence) {
  TERRAMAP_REQUIRE_SHARED(dir, "icl_livingroom1/sequence");
  const io::RgbdSequence s = io::openRgbdSequence(dir);
  EXPECT_EQ(s.layout, io::RgbdLayout::kRedwood);
  ASSERT_EQ(s.frames.size(), 211u);
  EXPECT_EQ(s.depth_scale, 1000.0);
  EXPECT_EQ(s.truth, "");
  EXPECT_EQ(fs::path(s.frames[0].color).filename(), "00000.jpg");
  EXPECT_EQ(fs::path(s.frames[210].depth).filename(), "00210.png");
  const io::RgbdImages im = io::readRgbdFrame(s, 0, 640, 480);
  EXPECT_EQ(im.color.size(), cv::Size(640, 480));
  ASSERT_EQ(im.depth.type(), CV_32FC1);
  double lo, hi;
  cv::minMaxLoc(im.depth, &lo, &hi);
  EXPECT_GE(lo, 0.0);
  EXPECT_GT(hi, 0.5);  // a living room: metres, not millimetres
  EXPECT_LT(hi, 20.0);
}

TEST(RgbdSequence, IclRgbd5HasTruthAndCameraJson) {
  TERRAMAP_REQUIRE_SHARED(dir, "icl_livingroom1/rgbd5");
  const io::RgbdSequence s = io::openRgbdSequence(dir);
  EXPECT_EQ(s.layout, io::RgbdLayout::kRedwood);
  ASSERT_EQ(s.frames.size(), 5u);
  EXPECT_EQ(fs::path(s.truth).filename(), "trajectory.log");  // not odometry.log
  ASSERT_TRUE(s.intrinsics.has_value());  // camera.json (415.69: not this data's, see data README)
  EXPECT_NEAR(s.intrinsics->fx, 415.69219381653068, 1e-9);
  EXPECT_EQ(s.intrinsics->cx, 319.5);
  EXPECT_EQ(s.intrinsics->width, 640);
  EXPECT_EQ(io::readRgbdFrame(s, 4).depth.size(), cv::Size(640, 480));
}

TEST(RgbdSequence, BadFolders) {
  testing::TempDir d("rgbd_bad");
  expectFileError([&] { io::openRgbdSequence(d / "nope"); }, {d / "nope", "no such folder"});
  put(d / "file", "x");
  expectFileError([&] { io::openRgbdSequence(d / "file"); }, {d / "file", "not a folder"});
  fs::create_directories(d.path() / "empty");
  expectFileError([&] { io::openRgbdSequence(d / "empty"); }, {d / "empty", "neither a TUM"});
  fs::create_directories(d.path() / "only_color/color");
  expectFileError([&] { io::openRgbdSequence(d / "only_color"); }, {"neither a TUM"});
  EXPECT_THROW(io::openRgbdSequence(""), Error);
  io::RgbdSequenceOptions o;
  o.max_dt = 0;
  EXPECT_THROW(o.validate(), Error);
  o.max_dt = 0.02;
  o.depth_scale = -1;
  EXPECT_THROW(io::openRgbdSequence(d / "empty", o), Error);
}

TEST(RgbdSequence, BadTumFolders) {
  testing::TempDir d("rgbd_bad_tum");
  makeTum(d, 3);
  const std::string dir = d.path().string();
  const std::string rgb = slurpFile(d / "rgb.txt");
  // depth.txt missing
  fs::rename(d / "depth.txt", d / "depth.txt.bak");
  expectFileError([&] { io::openRgbdSequence(dir); }, {d / "depth.txt", "missing"});
  fs::rename(d / "depth.txt.bak", d / "depth.txt");
  // Out-of-order timestamps, with the line.
  put(d / "rgb.txt", "# c\n1.1 rgb/1.100000.png\n1.0 rgb/1.000000.png\n");
  expectFileError([&] { io::openRgbdSequence(dir); }, {d / "rgb.txt", "line 3", "timestamps out of order", "1.000000 is not after 1.100000"});
  put(d / "rgb.txt", "1.0 rgb/1.000000.png\n1.0 rgb/1.000000.png\n");
  expectFileError([&] { io::openRgbdSequence(dir); }, {"line 2", "timestamps out of order"});
  // Bad numbers, wrong field counts, an empty list.
  put(d / "rgb.txt", "0x10 rgb/1.000000.png\n");
  expectFileError([&] { io::openRgbdSequence(dir); }, {d / "rgb.txt", "line 1", "bad timestamp '0x10'"});
  put(d / "rgb.txt", "1.0 inf\n");
  put(d / "depth.txt", "1.0\n");
  expectFileError([&] { io::openRgbdSequence(dir); }, {d / "depth.txt", "line 1", "expected 'timestamp filename'"});
  put(d / "rgb.txt", "# nothing\n\n");
  expectFileError([&] { io::openRgbdSequence(dir); }, {d / "rgb.txt", "no image listed"});
  // A listed depth image that does not exist: the frame, the file and the line.
  put(d / "rgb.txt", rgb);
  put(d / "depth.txt", "1.005 depth/1.005000.png\n1.105 depth/gone.png\n1.205 depth/1.205000.png\n");
  expectFileError([&] { io::openRgbdSequence(dir); }, {dir, "frame 1", "depth image depth/gone.png is missing", "depth.txt line 2"});
  put(d / "depth.txt", "1.005 depth/1.005000.png\n1.105 depth/1.105000.png\n1.205 depth/1.205000.png\n");
  put(d / "rgb.txt", "1.0 rgb/1.000000.png\n1.1 rgb/none.png\n");
  expectFileError([&] { io::openRgbdSequence(dir); }, {"frame 1", "colour image rgb/none.png is missing", "rgb.txt line 2"});
}

TEST(RgbdSequence, BadRedwoodFolders) {
  {
    testing::TempDir d("rgbd_bad_rw_count");
    makeRedwood(d, 4);
    fs::remove(d / "depth/00002.png");
    expectFileError([&] { io::openRgbdSequence(d.path().string()); },
                    {d.path().string(), "4 colour images in color/ but 3 depth images in depth/", "frame 2",
                     "depth image for color/00002.png is missing"});
    fs::remove(d / "color/00002.png");
    fs::remove(d / "color/00003.png");
    expectFileError([&] { io::openRgbdSequence(d.path().string()); }, {"2 colour images", "3 depth images",
                                                                      "colour image for depth/00003.png is missing"});
  }
  {
    testing::TempDir d("rgbd_bad_rw_empty");
    fs::create_directories(d.path() / "image");
    fs::create_directories(d.path() / "depth");
    put(d / "image/readme.txt", "not an image");
    expectFileError([&] { io::openRgbdSequence(d.path().string()); }, {d / "image", "no colour image"});
    writeFrameImages(d / "image/0.png", d / "x.png", 0);
    expectFileError([&] { io::openRgbdSequence(d.path().string()); }, {d / "depth", "no depth image"});
  }
}

TEST(RgbdFrames, BadImagesNameFrameAndFile) {
  testing::TempDir d("rgbd_bad_frames");
  makeRedwood(d, 3);
  io::RgbdSequence s = io::openRgbdSequence(d.path().string());
  // Size mismatch between colour and depth.
  writeFrameImages(d / "color/00001.png", d / "depth/00001.png", 1, 8, 6, 4, 3);
  expectFileError([&] { io::readRgbdFrame(s, 1); }, {d / "depth/00001.png", "frame 1", "colour 8x6 but depth 4x3"});
  // Not the intrinsics' size.
  expectFileError([&] { io::readRgbdFrame(s, 0, 640, 480); }, {d / "color/00000.png", "frame 0", "8x6", "640x480"});
  // Depth removed after opening: missing; an 8-bit depth image: refused.
  fs::remove(d / "depth/00002.png");
  expectFileError([&] { io::readRgbdFrame(s, 2); }, {d / "depth/00002.png", "frame 2", "depth image is missing"});
  io::writeImage(d / "depth/00002.png", cv::Mat(6, 8, CV_8UC1, cv::Scalar(3)));
  expectFileError([&] { io::readRgbdFrame(s, 2); }, {d / "depth/00002.png", "frame 2", "depth image"});
  put(d / "color/00000.png", "garbage");
  expectFileError([&] { io::readRgbdFrame(s, 0); }, {d / "color/00000.png", "frame 0", "colour image"});
  EXPECT_THROW(io::readRgbdFrame(s, 3), Error);
}

TEST(Intrinsics, TextFilesAndJson) {
  testing::TempDir d("intrinsics");
  PinholeIntrinsics K = io::parseIntrinsics("525,526,319.5,239.5");
  EXPECT_EQ(K.fx, 525);
  EXPECT_EQ(K.fy, 526);
  EXPECT_EQ(K.cx, 319.5);
  EXPECT_EQ(K.cy, 239.5);
  EXPECT_EQ(K.width, 640);
  EXPECT_EQ(K.height, 480);
  K = io::parseIntrinsics("100,100,40,30", 80, 60);
  EXPECT_EQ(K.width, 80);
  put(d / "k.txt", "# fx fy cx cy w h\n500 501 300 200\n 600 400\n");
  K = io::parseIntrinsics(d / "k.txt");
  EXPECT_EQ(K.fy, 501);
  EXPECT_EQ(K.width, 600);
  EXPECT_EQ(K.height, 400);
  put(d / "k4.txt", "500 500 300 200\n");
  EXPECT_EQ(io::parseIntrinsics(d / "k4.txt", 640, 480).width, 640);
  // Bad text: every one an Error naming the text or file.
  for (const char* bad : {"525,525,319.5", "525,525,319.5,239.5,1", "525,x,319.5,239.5", "525,525,0x10,239.5",
                          "-1,525,319.5,239.5", "525,525,9999,239.5", "nofile"}) {
    try {
      io::parseIntrinsics(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
  put(d / "bad.txt", "500 500 300\n");
  expectFileError([&] { io::parseIntrinsics(d / "bad.txt"); }, {d / "bad.txt", "fx fy cx cy"});
  put(d / "bad.txt", "500 500 300 nan\n");
  expectFileError([&] { io::parseIntrinsics(d / "bad.txt"); }, {d / "bad.txt", "bad number 'nan'"});
  put(d / "bad.txt", "500 500 300 200 640.5 480\n");
  expectFileError([&] { io::parseIntrinsics(d / "bad.txt"); }, {d / "bad.txt", "bad image size '640.5'"});
  put(d / "bad.txt", "500 500 3000 200 640 480\n");
  expectFileError([&] { io::parseIntrinsics(d / "bad.txt"); }, {d / "bad.txt"});
  // JSON: row-major by mistake, missing keys, bad syntax.
  put(d / "c.json", "{\"width\": 640, \"height\": 480, \"intrinsic_matrix\": [525, 0, 319.5, 0, 525, 239.5, 0, 0, 1]}");
  expectFileError([&] { io::parseIntrinsics(d / "c.json"); }, {d / "c.json", "column-major"});
  put(d / "c.json", "{\"width\": 640, \"height\": 480}");
  expectFileError([&] { io::parseIntrinsics(d / "c.json"); }, {d / "c.json", "intrinsic_matrix"});
  put(d / "c.json", "{\"width\": 640, \"height\": 480, \"intrinsic_matrix\": [525, 0, 0]}");
  expectFileError([&] { io::parseIntrinsics(d / "c.json"); }, {d / "c.json", "9 numbers"});
  put(d / "c.json", "{\"width\": 640 \"height\": 480}");
  expectFileError([&] { io::parseIntrinsics(d / "c.json"); }, {d / "c.json", "line 1"});
  put(d / "c.json", "{\"width\": -640, \"height\": 480, \"intrinsic_matrix\": [5, 0, 0, 0, 5, 0, 3, 2, 1]}");
  expectFileError([&] { io::parseIntrinsics(d / "c.json"); }, {d / "c.json", "width"});
}

}  // namespace
}  // namespace terramap
