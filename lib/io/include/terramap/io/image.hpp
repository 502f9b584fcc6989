#pragma once
// Image files (OpenCV imgcodecs stays inside image.cpp). Every failure throws
// terramap::FileError("<path>: <problem>").
#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace terramap::io {

/// The default pixel limit of image reading: 100 Mpx (a 100 Mpx BGR image is 300 MB).
inline constexpr uint64_t kDefaultMaxImagePixels = 100'000'000;

/// Limits of image reading, checked against the file's header BEFORE any pixel is decoded or
/// allocated: a small file whose header declares a huge image (a "decompression bomb": a 1 MB
/// JPEG saying 65500 x 65500) is refused with FileError "<path>: image is W x H (N Mpx), more
/// than the limit of L Mpx".
struct ImageReadOptions {
  uint64_t max_pixels = kDefaultMaxImagePixels;  ///< largest width x height accepted; >= 1
  /// Throws terramap::Error unless max_pixels >= 1.
  void validate() const;
};

/// A colour image as CV_8UC3 BGR (grey images are converted). Unreadable, missing, empty, not
/// 8-bit or larger than options.max_pixels: FileError. A folder or a FIFO given as the path is
/// reported as such ("is a folder, not a file", "is a FIFO (named pipe), ..."), never opened.
cv::Mat readColorImage(const std::string& path, const ImageReadOptions& options = {});

/// A single-channel 8-bit image read unchanged (label or mask PNG): FileError unless the file
/// decodes to CV_8UC1 (or as readColorImage).
cv::Mat readGrayImage(const std::string& path, const ImageReadOptions& options = {});

/// A 16-bit single-channel PNG (depth image, e.g. TUM RGB-D: metres x 5000) read unchanged as
/// CV_16UC1. FileError on anything else (or as readColorImage).
cv::Mat readDepthImage(const std::string& path, const ImageReadOptions& options = {});

/// Encodes `image` in the format of the path's extension (.png, .jpg, .ppm, ...) and writes it
/// atomically (temporary name, then rename): no partial file is left on failure. PNG only:
/// 8-bit grey / BGR / BGRA, or 16-bit grey (CV_16UC1, values stored unchanged).
void writeImage(const std::string& path, const cv::Mat& image);

}  // namespace terramap::io
