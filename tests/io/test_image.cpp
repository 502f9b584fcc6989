// Image files over libpng / libjpeg: round trips, agreement with OpenCV's decoder on the
// shipped JPEG, and every bad input as a FileError naming the file.
#include "terramap/io/image.hpp"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstdint>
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

// ---- hostile inputs (issue 13) --------------------------------------------------------------

uint32_t crc32(const std::string& bytes) {
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

std::string be32(uint32_t v) {
  return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

std::string pngChunk(const std::string& type, const std::string& data) {
  return be32(uint32_t(data.size())) + type + data + be32(crc32(type + data));
}

/// A PNG whose IHDR (valid CRC) declares width x height and whose IDAT holds a few bytes only.
std::string pngHeaderBomb(uint32_t width, uint32_t height, int bit_depth = 8, int colour_type = 2) {
  const std::string sig = "\x89PNG\r\n\x1a\n";
  const std::string ihdr = be32(width) + be32(height) + std::string{char(bit_depth), char(colour_type), 0, 0, 0};
  // zlib stream of a few zero bytes (stored block): far too little data for the image.
  const std::string idat("\x78\x01\x01\x04\x00\xfb\xff\x00\x00\x00\x00\x00\x04\x00\x01", 15);
  return sig + pngChunk("IHDR", ihdr) + pngChunk("IDAT", idat) + pngChunk("IEND", "");
}

/// A real 16 x 16 JPEG whose frame header (SOF0) is patched to say width x height.
std::string jpegHeaderBomb(uint16_t width, uint16_t height) {
  cv::Mat img(16, 16, CV_8UC3);
  cv::randu(img, cv::Scalar::all(0), cv::Scalar::all(256));
  std::vector<unsigned char> buf;
  EXPECT_TRUE(cv::imencode(".jpg", img, buf));
  std::string s(buf.begin(), buf.end());
  const size_t sof = s.find("\xff\xc0");
  EXPECT_NE(sof, std::string::npos);
  // FFC0, length (2), precision (1), height (2), width (2).
  s[sof + 5] = char(height >> 8);
  s[sof + 6] = char(height & 0xff);
  s[sof + 7] = char(width >> 8);
  s[sof + 8] = char(width & 0xff);
  return s;
}

TEST(ImageHostile, PngHeaderBombIsRefusedBeforeAllocating) {
  // Was: a bare "OpenCV ... Failed to allocate 3000000000000 bytes" (not a FileError).
  TempDir dir("image_png_bomb");
  put(dir / "bomb.png", pngHeaderBomb(1000000, 1000000));
  expectFileError([&] { io::readColorImage(dir / "bomb.png"); }, dir / "bomb.png",
                  "image is 1000000 x 1000000 (1000000 Mpx), more than the limit of 100 Mpx");
  expectFileError([&] { io::readGrayImage(dir / "bomb.png"); }, dir / "bomb.png", "more than the limit of 100 Mpx");
  // 16-bit depth PNG, full libpng API.
  put(dir / "bomb16.png", pngHeaderBomb(1000000, 1000000, 16, 0));
  expectFileError([&] { io::readDepthImage(dir / "bomb16.png"); }, dir / "bomb16.png",
                  "image is 1000000 x 1000000 (1000000 Mpx), more than the limit of 100 Mpx");
  // Just above the default limit: 10001 x 10000.
  put(dir / "over.png", pngHeaderBomb(10001, 10000));
  expectFileError([&] { io::readColorImage(dir / "over.png"); }, dir / "over.png",
                  "image is 10001 x 10000 (100.01 Mpx), more than the limit of 100 Mpx");
}

TEST(ImageHostile, PngBeyondLibpngsOwnLimitsIsAFileError) {
  // 2 Mpx, within the pixel limit, but wider than libpng's user limit (1e6): a FileError, no
  // abort, for both the simplified (8-bit) and the full (16-bit) libpng path.
  TempDir dir("image_png_wide");
  put(dir / "wide.png", pngHeaderBomb(2000000, 1));
  expectFileError([&] { io::readColorImage(dir / "wide.png"); }, dir / "wide.png", "image is 2000000 x 1");
  put(dir / "tall16.png", pngHeaderBomb(1, 2000000, 16, 0));
  expectFileError([&] { io::readDepthImage(dir / "tall16.png"); }, dir / "tall16.png", "image is 1 x 2000000");
  // A small declared size with missing pixel data: libpng's own error, as a FileError.
  put(dir / "short.png", pngHeaderBomb(64, 64));
  expectFileError([&] { io::readColorImage(dir / "short.png"); }, dir / "short.png", "PNG");
  put(dir / "short16.png", pngHeaderBomb(64, 64, 16, 0));
  expectFileError([&] { io::readDepthImage(dir / "short16.png"); }, dir / "short16.png", "depth image");
}

TEST(ImageHostile, JpegHeaderBombIsRefusedBeforeDecoding) {
  // Was: 65 s and 12.6 GB of memory before "truncated". Now refused on the header.
  TempDir dir("image_jpeg_bomb");
  put(dir / "bomb.jpg", jpegHeaderBomb(65500, 65500));
  expectFileError([&] { io::readColorImage(dir / "bomb.jpg"); }, dir / "bomb.jpg",
                  "image is 65500 x 65500 (4290 Mpx), more than the limit of 100 Mpx");
  expectFileError([&] { io::readGrayImage(dir / "bomb.jpg"); }, dir / "bomb.jpg", "more than the limit");
}

TEST(ImageHostile, PixelLimitIsAParameter) {
  TempDir dir("image_limit");
  cv::Mat img(10, 20, CV_8UC3, cv::Scalar(1, 2, 3));
  io::writeImage(dir / "a.png", img);
  put(dir / "a.jpg", [&] {
    std::vector<unsigned char> buf;
    cv::imencode(".jpg", img, buf);
    return std::string(buf.begin(), buf.end());
  }());
  cv::Mat d(10, 20, CV_16UC1, cv::Scalar(7));
  io::writeImage(dir / "d.png", d);
  io::ImageReadOptions exact;
  exact.max_pixels = 200;  // 20 x 10: exactly at the limit
  EXPECT_EQ(io::readColorImage(dir / "a.png", exact).size(), cv::Size(20, 10));
  EXPECT_EQ(io::readColorImage(dir / "a.jpg", exact).size(), cv::Size(20, 10));
  EXPECT_EQ(io::readDepthImage(dir / "d.png", exact).size(), cv::Size(20, 10));
  io::ImageReadOptions small;
  small.max_pixels = 199;
  for (const char* f : {"a.png", "a.jpg"})
    expectFileError([&] { io::readColorImage(dir / f, small); }, dir / f,
                    "image is 20 x 10 (0.0002 Mpx), more than the limit of 0.000199 Mpx");
  expectFileError([&] { io::readDepthImage(dir / "d.png", small); }, dir / "d.png", "more than the limit");
  io::ImageReadOptions zero;
  zero.max_pixels = 0;
  EXPECT_THROW(zero.validate(), Error);
  expectFileError([&] { io::readColorImage(dir / "a.png", zero); }, dir / "a.png", "max_pixels");
  EXPECT_EQ(io::ImageReadOptions{}.max_pixels, 100'000'000u);
}

TEST(ImageHostile, FolderAndFifoSayWhatTheyAre) {
  // Was: "no such file" for both.
  TempDir dir("image_not_file");
  std::filesystem::create_directories(dir / "folder.png");
  expectFileError([&] { io::readColorImage(dir / "folder.png"); }, dir / "folder.png", "is a folder, not a file");
  expectFileError([&] { io::readGrayImage(dir / "folder.png"); }, dir / "folder.png", "is a folder, not a file");
  expectFileError([&] { io::readDepthImage(dir / "folder.png"); }, dir / "folder.png", "is a folder, not a file");
  ASSERT_EQ(::mkfifo((dir / "pipe.png").c_str(), 0600), 0);
  // Not opened (that would block): refused on its type.
  expectFileError([&] { io::readColorImage(dir / "pipe.png"); }, dir / "pipe.png", "is a FIFO (named pipe)");
  expectFileError([&] { io::readDepthImage(dir / "pipe.png"); }, dir / "pipe.png", "is a FIFO (named pipe)");
  expectFileError([&] { io::readColorImage(dir / "none.png"); }, dir / "none.png", "no such file");
}

TEST(ImageHostile, SizeFromTheHeaderAndDamagedFiles) {
  // Issue 22: callers compare the declared size with what they need before decoding; a PNG cut
  // before IEND and a JPEG with damaged entropy data are refused, not concealed.
  TempDir dir("image_header_size");
  cv::Mat m(37, 53, CV_8UC3, cv::Scalar(10, 200, 30));
  cv::randu(m, 0, 255);
  io::writeImage(dir / "a.png", m);
  ASSERT_TRUE(cv::imwrite(dir / "a.jpg", m));
  for (const char* f : {"a.png", "a.jpg"}) EXPECT_EQ(io::readImageSize(dir / f), (io::ImageSize{53, 37})) << f;
  EXPECT_EQ(io::sizeText(io::readImageSize(dir / "a.png")), "53x37");
  // A JPEG whose frame header comes after a large APP segment.
  std::string jpg = bytesOf(dir / "a.jpg");
  const std::string app = std::string("\xff\xe5\xff\xf0", 4) + std::string(0xfff0 - 2, 'x');
  put(dir / "app.jpg", jpg.substr(0, 2) + app + jpg.substr(2));
  EXPECT_EQ(io::readImageSize(dir / "app.jpg"), (io::ImageSize{53, 37}));
  EXPECT_EQ(io::readColorImage(dir / "app.jpg").size(), cv::Size(53, 37));
  // Header errors: as readColorImage's.
  put(dir / "text.png", "hello\n");
  expectFileError([&] { io::readImageSize(dir / "text.png"); }, dir / "text.png", "only PNG and JPEG");
  put(dir / "sos.jpg", std::string("\xff\xd8\xff\xda\x00\x02", 6));
  expectFileError([&] { io::readImageSize(dir / "sos.jpg"); }, dir / "sos.jpg", "no frame header");
  expectFileError([&] { io::readImageSize(dir / "none.png"); }, dir / "none.png", "no such file");
  std::string png = bytesOf(dir / "a.png");
  png[16] = png[17] = char(0x7f);  // width 2^31-ish: beyond every limit, refused on the header
  put(dir / "wide.png", png);
  expectFileError([&] { io::readImageSize(dir / "wide.png"); }, dir / "wide.png", "more than the limit");
  // No IEND.
  png = bytesOf(dir / "a.png");
  put(dir / "cut.png", png.substr(0, png.size() - 12));
  expectFileError([&] { io::readColorImage(dir / "cut.png"); }, dir / "cut.png", "PNG: truncated");
  // Damaged entropy-coded data (no marker bytes): libjpeg resynchronises and pads; an error here.
  jpg = bytesOf(dir / "a.jpg");
  const size_t sos = jpg.find("\xff\xda");
  ASSERT_NE(sos, std::string::npos);
  // (Bytes that are 0xFF, or follow one, are left: no marker is made or removed, whatever the
  // image's content.)
  for (size_t k = sos + 40; k < jpg.size() - 10; k += 3)
    if (jpg[k] != char(0xFF) && jpg[k - 1] != char(0xFF)) jpg[k] = char(0x55);
  put(dir / "bad.jpg", jpg);
  expectFileError([&] { io::readColorImage(dir / "bad.jpg"); }, dir / "bad.jpg", "corrupt data");
}

}  // namespace
}  // namespace terramap
