// io::readVideoHeader: the frame size AVI and MP4 containers declare, read without decoding
// (issue 22 finding 10), on files OpenCV writes and on headers built byte by byte.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "terramap/core/error.hpp"
#include "terramap/io/video_header.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

using terramap::testing::TempDir;

void put32le(std::string& s, uint32_t v) {
  for (int k = 0; k < 4; ++k) s += char((v >> (8 * k)) & 0xFF);
}
void put32be(std::string& s, uint32_t v) {
  for (int k = 3; k >= 0; --k) s += char((v >> (8 * k)) & 0xFF);
}
std::string chunk(const std::string& id, const std::string& body) {
  std::string s = id;
  put32le(s, uint32_t(body.size()));
  s += body;
  if (body.size() % 2) s += '\0';
  return s;
}
std::string list(const std::string& type, const std::string& body) { return chunk("LIST", type + body); }
std::string box(const std::string& type, const std::string& body) {
  std::string s;
  put32be(s, uint32_t(8 + body.size()));
  return s + type + body;
}

/// An AVI: main header of (w, h), one video stream of (sw, sh), then a movi list.
std::string avi(uint32_t w, uint32_t h, int32_t sw, int32_t sh) {
  std::string avih(56, '\0');
  auto set = [](std::string& s, size_t at, uint32_t v) {
    for (int k = 0; k < 4; ++k) s[at + size_t(k)] = char((v >> (8 * k)) & 0xFF);
  };
  set(avih, 16, 7);  // dwTotalFrames
  set(avih, 32, w);
  set(avih, 36, h);
  std::string strh = "vidsMJPG" + std::string(48, '\0');
  std::string strf(40, '\0');
  set(strf, 0, 40);
  set(strf, 4, uint32_t(sw));
  set(strf, 8, uint32_t(sh));
  const std::string body = "AVI " + list("hdrl", chunk("avih", avih) + list("strl", chunk("strh", strh) + chunk("strf", strf))) +
                           list("movi", chunk("00dc", std::string(100, 'x')));
  std::string s = "RIFF";
  put32le(s, uint32_t(body.size()));
  return s + body;
}

std::string write(const TempDir& d, const std::string& name, const std::string& bytes) {
  const std::string p = d / name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

TEST(VideoHeader, AviMainAndStreamHeaders) {
  const TempDir d("video_header_avi");
  io::VideoHeader h = io::readVideoHeader(write(d, "a.avi", avi(640, 480, 640, -480)));
  EXPECT_EQ(h.container, "avi");
  EXPECT_EQ(h.width, 640);
  EXPECT_EQ(h.height, 480);  // a top-down bitmap's negative height counts by its size
  EXPECT_EQ(h.frames, 7u);
  // The stream declares more than the main header: the larger size is the one to check.
  h = io::readVideoHeader(write(d, "b.avi", avi(64, 48, 12000, 12000)));
  EXPECT_EQ(h.width, 12000);
  EXPECT_EQ(h.height, 12000);
}

TEST(VideoHeader, Mp4TrackAndSampleEntry) {
  const TempDir d("video_header_mp4");
  std::string tkhd(84, '\0');  // version 0: width and height at 76 and 80 (16.16)
  auto set = [](std::string& s, size_t at, uint32_t v) {
    for (int k = 0; k < 4; ++k) s[at + size_t(k)] = char((v >> (8 * (3 - k))) & 0xFF);
  };
  set(tkhd, 76, 320u << 16);
  set(tkhd, 80, 240u << 16);
  std::string hdlr(24, '\0');
  hdlr.replace(8, 4, "vide");
  std::string entry(78, '\0');  // VisualSampleEntry: width, height at 24, 26 of the body
  entry[24] = char(0x27), entry[25] = char(0x10);  // 10000
  entry[26] = char(0x27), entry[27] = char(0x10);
  std::string stsd(8, '\0');
  stsd[7] = 1;
  stsd += box("avc1", entry);
  const std::string moov =
      box("moov", box("trak", box("tkhd", tkhd) + box("mdia", box("hdlr", hdlr) + box("minf", box("stbl", box("stsd", stsd))))));
  const io::VideoHeader h =
      io::readVideoHeader(write(d, "a.mp4", box("ftyp", "isom0000") + box("mdat", std::string(50, 'x')) + moov));
  EXPECT_EQ(h.container, "mp4");
  EXPECT_EQ(h.width, 10000);
  EXPECT_EQ(h.height, 10000);
}

TEST(VideoHeader, DamagedHeadersAreNamed) {
  const TempDir d("video_header_bad");
  std::string cut = avi(640, 480, 640, 480);
  cut.resize(40);  // inside hdrl
  EXPECT_THROW(io::readVideoHeader(write(d, "cut.avi", cut)), FileError);
  try {  // moov declares 4096 bytes; the file holds 8 of them
    io::readVideoHeader(write(d, "big.mp4", box("ftyp", "isom0000") + std::string("\x00\x00\x10\x00moov", 8)));
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("big.mp4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("moov"), std::string::npos) << e.what();
  }
  // Neither container: nothing declared, no error.
  const io::VideoHeader h = io::readVideoHeader(write(d, "x.mkv", std::string("\x1a\x45\xdf\xa3 matroska....", 18)));
  EXPECT_EQ(h.container, "");
  EXPECT_EQ(h.width, 0);
  EXPECT_THROW(io::readVideoHeader(d / "absent.avi"), FileError);
}

TEST(VideoHeader, FilesOpenCvWrites) {
  const TempDir d("video_header_opencv");
  const cv::Mat img(48, 64, CV_8UC3, cv::Scalar(10, 120, 200));
  {
    cv::VideoWriter vw(d / "m.avi", cv::CAP_OPENCV_MJPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, img.size());
    ASSERT_TRUE(vw.isOpened());
    for (int k = 0; k < 3; ++k) vw.write(img);
  }
  io::VideoHeader h = io::readVideoHeader(d / "m.avi");
  EXPECT_EQ(h.container, "avi");
  EXPECT_EQ(h.width, 64);
  EXPECT_EQ(h.height, 48);
  EXPECT_EQ(h.frames, 3u);
  {
    cv::VideoWriter vw(d / "m.mp4", cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 10.0, img.size());
    if (!vw.isOpened()) GTEST_SKIP() << "OpenCV's FFmpeg backend cannot write mp4v here";
    for (int k = 0; k < 3; ++k) vw.write(img);
  }
  h = io::readVideoHeader(d / "m.mp4");
  EXPECT_EQ(h.container, "mp4");
  EXPECT_EQ(h.width, 64);
  EXPECT_EQ(h.height, 48);
}

}  // namespace
}  // namespace terramap
