// One frame of an RGB-D sequence: colour (CV_8UC3) and depth (CV_32FC1 metres).
#include "terramap/io/rgbd_frames.hpp"

#include <filesystem>

#include "terramap/core/error.hpp"
#include "terramap/io/image.hpp"

namespace terramap::io {

namespace {

/// Runs read(); its FileError "<path>: <problem>" becomes "<path>: frame N: <what> <problem>".
template <class F>
auto readNamed(const std::string& path, const std::string& frame, const char* what, F&& read) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw FileError(path, frame + what + " is missing");
  try {
    return read();
  } catch (const FileError& e) {
    std::string problem = e.what();
    const std::string prefix = e.path() + ": ";
    if (problem.rfind(prefix, 0) == 0) problem = problem.substr(prefix.size());
    throw FileError(path, frame + what + ": " + problem);
  }
}

}  // namespace

RgbdImages readRgbdFrame(const RgbdSequence& seq, size_t k, int expect_width, int expect_height) {
  if (k >= seq.frames.size())
    throw Error("readRgbdFrame: frame " + std::to_string(k) + " of a sequence of " + std::to_string(seq.frames.size()));
  require(seq.depth_scale > 0, "readRgbdFrame: depth_scale must be > 0");
  const RgbdFrameFiles& f = seq.frames[k];
  const std::string frame = "frame " + std::to_string(f.index) + ": ";
  RgbdImages out;
  // The sizes from the headers first: a small file declaring a huge image is refused before
  // anything is decoded.
  const ImageSize cs = readNamed(f.color, frame, "colour image", [&] { return readImageSize(f.color); });
  if (expect_width > 0 && expect_height > 0 && (cs.width != expect_width || cs.height != expect_height))
    throw FileError(f.color, frame + "image is " + sizeText(cs) + " but the intrinsics are for " +
                                 std::to_string(expect_width) + "x" + std::to_string(expect_height));
  const ImageSize ds = readNamed(f.depth, frame, "depth image", [&] { return readImageSize(f.depth); });
  if (ds != cs)
    throw FileError(f.depth, frame + "colour " + sizeText(cs) + " but depth " + sizeText(ds) + " (" + f.color + ")");
  // (The decoded sizes are the headers' sizes checked above.)
  out.color = readNamed(f.color, frame, "colour image", [&] { return readColorImage(f.color); });
  const cv::Mat raw = readNamed(f.depth, frame, "depth image", [&] { return readDepthImage(f.depth); });
  if (raw.type() != CV_16UC1) throw FileError(f.depth, frame + "depth image is not 16-bit single-channel");
  raw.convertTo(out.depth, CV_32FC1, 1.0 / seq.depth_scale);
  return out;
}

}  // namespace terramap::io
