// The only translation unit that includes OpenCV imgcodecs.
#include "terramap/io/image.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"

namespace terramap::io {

namespace {

cv::Mat decode(const std::string& path, int flags) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw FileError(path, "no such file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw FileError(path, "cannot open for reading");
  std::vector<uchar> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (bytes.empty()) throw FileError(path, "empty file");
  // Truncated PNG / JPEG files are refused here: their decoders would print to stderr.
  static const uchar kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() >= 8 && std::equal(kPng, kPng + 8, bytes.begin())) {
    static const char kIend[4] = {'I', 'E', 'N', 'D'};
    const auto tail = bytes.end() - long(std::min<size_t>(bytes.size(), 12));
    if (std::search(tail, bytes.end(), kIend, kIend + 4) == bytes.end())
      throw FileError(path, "not a readable image (truncated PNG: no IEND chunk)");
  }
  if (bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == 0xD8) {
    size_t end = bytes.size();
    while (end > 2 && bytes[end - 1] == 0) --end;  // some writers pad
    if (end < 4 || bytes[end - 2] != 0xFF || bytes[end - 1] != 0xD9)
      throw FileError(path, "not a readable image (truncated JPEG: no end-of-image marker)");
  }
  cv::Mat m;
  try {
    m = cv::imdecode(bytes, flags);
  } catch (const cv::Exception&) {
    m.release();
  }
  if (m.empty()) throw FileError(path, "not a readable image (truncated or unknown format)");
  return m;
}

}  // namespace

cv::Mat readColorImage(const std::string& path) {
  cv::Mat m = decode(path, cv::IMREAD_UNCHANGED);
  if (m.depth() != CV_8U) throw FileError(path, "image is not 8-bit per channel");
  if (m.channels() == 1) cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
  else if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  else if (m.channels() != 3) throw FileError(path, "image has " + std::to_string(m.channels()) + " channels");
  return m;
}

cv::Mat readGrayImage(const std::string& path) {
  cv::Mat m = decode(path, cv::IMREAD_UNCHANGED);
  if (m.type() != CV_8UC1)
    throw FileError(path, "expected a single-channel 8-bit image, got " + std::to_string(m.channels()) +
                              " channel(s) of " + std::to_string(8 * m.elemSize1()) + "-bit");
  return m;
}

void writeImage(const std::string& path, const cv::Mat& image) {
  if (image.empty()) throw FileError(path, "refusing to write an empty image");
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext.empty()) throw FileError(path, "image file name needs an extension (.png)");
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(ext, image, bytes);
  } catch (const cv::Exception& e) {
    throw FileError(path, std::string("cannot encode image: ") + e.what());
  }
  if (!ok) throw FileError(path, "cannot encode image as " + ext);
  AtomicFile out(path);
  {
    std::ofstream f(out.tmpPath(), std::ios::binary);
    if (!f) throw FileError(path, "cannot open for writing");
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!f) throw FileError(path, "write failed");
  }
  out.commit();
}

}  // namespace terramap::io
