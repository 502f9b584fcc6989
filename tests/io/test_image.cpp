// Image files over libpng / libjpeg: round trips, agreement with OpenCV's decoder on the
// shipped JPEG, and every bad input as a FileError naming the file.
#include "terramap/io/image.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "test_util.hpp"

namespace terramap {
namespace {

using terramap::testing::TempDir;

std::string bytesOf(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

void put(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

void expectFileError(const std::function<void()>& f, const std::string& path, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no error for " << path;
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(Image, PngRoundTrips) {
  TempDir dir("image_png");
  cv::Mat grey(37, 53, CV_8UC1), bgr(37, 53, CV_8UC3), bgra(37, 53, CV_8UC4);
  cv::randu(grey, 0, 256);
  cv::randu(bgr, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::randu(bgra, cv::Scalar::all(0), cv::Scalar::all(256));
  io::writeImage(dir / "g.png", grey);
  io::writeImage(dir / "c.png", bgr);
  io::writeImage(dir / "a.png", bgra);
  EXPECT_EQ(cv::norm(io::readGrayImage(dir / "g.png"), grey, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(io::readColorImage(dir / "c.png"), bgr, cv::NORM_INF), 0.0);
  // Grey read as colour: three equal channels. BGRA read as colour: alpha dropped.
  cv::Mat g3;
  cv::cvtColor(grey, g3, cv::COLOR_GRAY2BGR);
  EXPECT_EQ(cv::norm(io::readColorImage(dir / "g.png"), g3, cv::NORM_INF), 0.0);
  cv::Mat a3;
  cv::cvtColor(bgra, a3, cv::COLOR_BGRA2BGR);
  EXPECT_EQ(cv::norm(io::readColorImage(dir / "a.png"), a3, cv::NORM_INF), 0.0);
  // OpenCV decodes our PNG to the same pixels (channel order included).
  EXPECT_EQ(cv::norm(cv::imread(dir / "c.png", cv::IMREAD_COLOR), bgr, cv::NORM_INF), 0.0);
  // A strided view (ROI) is written as its own pixels.
  const cv::Mat roi = bgr(cv::Rect(3, 4, 20, 10));
  io::writeImage(dir / "roi.png", roi);
  EXPECT_EQ(cv::norm(io::readColorImage(dir / "roi.png"), roi, cv::NORM_INF), 0.0);
}

TEST(Image, Depth16RoundTrip) {
  TempDir dir("image_depth");
  cv::Mat d(31, 47, CV_16UC1);
  cv::randu(d, 0, 65536);
  io::writeImage(dir / "d.png", d);
  EXPECT_EQ(cv::norm(io::readDepthImage(dir / "d.png"), d, cv::NORM_INF), 0.0);
  // OpenCV reads the same values (byte order).
  EXPECT_EQ(cv::norm(cv::imread(dir / "d.png", cv::IMREAD_UNCHANGED), d, cv::NORM_INF), 0.0);
  expectFileError([&] { io::readDepthImage(TERRAMAP_SOURCE_DIR "/data/images/rellis3d_000104_labels.png"); },
                  TERRAMAP_SOURCE_DIR "/data/images/rellis3d_000104_labels.png", "16-bit");
  const std::string png = bytesOf(dir / "d.png");
  put(dir / "t.png", png.substr(0, png.size() / 2));
  expectFileError([&] { io::readDepthImage(dir / "t.png"); }, dir / "t.png", "depth image");
  expectFileError([&] { io::readColorImage(dir / "d.png"); }, dir / "d.png", "16-bit");
}

TEST(Image, JpegMatchesOpenCv) {
  const std::string jpg = TERRAMAP_SOURCE_DIR "/data/images/rellis3d_000104.jpg";
  const cv::Mat ours = io::readColorImage(jpg), theirs = cv::imread(jpg, cv::IMREAD_COLOR);
  ASSERT_EQ(ours.size(), cv::Size(1920, 1200));
  ASSERT_EQ(ours.type(), CV_8UC3);
  EXPECT_LE(cv::norm(ours, theirs, cv::NORM_INF), 1.0);
}

TEST(Image, BadInputs) {
  TempDir dir("image_bad");
  const std::string jpg = TERRAMAP_SOURCE_DIR "/data/images/rellis3d_000104.jpg";
  const std::string data = bytesOf(jpg);
  put(dir / "half.jpg", data.substr(0, data.size() / 2));
  put(dir / "empty.png", "");
  put(dir / "text.png", "hello, not an image\n");
  cv::Mat img(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
  io::writeImage(dir / "ok.png", img);
  const std::string png = bytesOf(dir / "ok.png");
  put(dir / "trunc.png", png.substr(0, png.size() - 20));
  cv::Mat deep(10, 10, CV_16UC1, cv::Scalar(1000));
  cv::imwrite(dir / "deep.png", deep);
  expectFileError([&] { io::readColorImage(dir / "half.jpg"); }, dir / "half.jpg", "JPEG");
  expectFileError([&] { io::readColorImage(dir / "empty.png"); }, dir / "empty.png", "empty file");
  expectFileError([&] { io::readColorImage(dir / "text.png"); }, dir / "text.png", "not a readable image");
  expectFileError([&] { io::readColorImage(dir / "trunc.png"); }, dir / "trunc.png", "PNG");
  expectFileError([&] { io::readColorImage(dir / "missing.png"); }, dir / "missing.png", "no such file");
  expectFileError([&] { io::readColorImage(dir / "deep.png"); }, dir / "deep.png", "16-bit");
  expectFileError([&] { io::readGrayImage(dir / "ok.png"); }, dir / "ok.png", "single-channel");
  expectFileError([&] { io::writeImage(dir / "x.jpg", img); }, dir / "x.jpg", ".png");
  expectFileError([&] { io::writeImage(dir / "e.png", cv::Mat()); }, dir / "e.png", "empty");
  expectFileError([&] { io::writeImage(dir / "f.png", cv::Mat(4, 4, CV_32F)); }, dir / "f.png", "8-bit");
  EXPECT_FALSE(std::filesystem::exists(dir / "x.jpg"));
  EXPECT_FALSE(std::filesystem::exists(dir / "e.png"));
}

}  // namespace
}  // namespace terramap
