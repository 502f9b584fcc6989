#pragma once
// Image files (OpenCV imgcodecs stays inside image.cpp). Every failure throws
// terramap::FileError("<path>: <problem>").
#include <cstdint>
#include <string>
#include <vector>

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

/// The size an image file's header declares, read without decoding a pixel.
struct ImageSize {
  int width = 0, height = 0;
  bool operator==(const ImageSize& o) const { return width == o.width && height == o.height; }
  bool operator!=(const ImageSize& o) const { return !(*this == o); }
  uint64_t pixels() const { return uint64_t(width) * uint64_t(height); }
};
/// "640x480".
std::string sizeText(const ImageSize& s);

/// The width and height in the header of a PNG (IHDR) or JPEG (SOFn) file: only the first bytes
/// of the file are read (a JPEG's markers up to its frame header), no pixel is decoded or
/// allocated. Callers compare it with what the run needs (the first frame's size, a crop limit)
/// before they read the image, so a small file declaring a huge image costs nothing. FileError
/// as readColorImage for a missing file, a folder, a FIFO, a device, a file that is neither PNG
/// nor JPEG, or a header without a size; also when the size exceeds options.max_pixels.
ImageSize readImageSize(const std::string& path, const ImageReadOptions& options = {});

/// A colour image as CV_8UC3 BGR (grey images are converted). Unreadable, missing, empty, not
/// 8-bit or larger than options.max_pixels: FileError. A folder or a FIFO given as the path is
/// reported as such ("is a folder, not a file", "is a FIFO (named pipe), ..."), never opened.
/// Damaged files are refused, not concealed: a PNG whose chunks stop before IEND ("truncated"),
/// a JPEG whose entropy-coded data libjpeg had to pad or resynchronise ("corrupt data").
cv::Mat readColorImage(const std::string& path, const ImageReadOptions& options = {});

/// The PNG or JPEG bytes of `name` (a bag's CompressedImage, named in errors as a file is) decoded
/// as readColorImage decodes a file's.
cv::Mat decodeColorImage(const std::string& name, const std::vector<unsigned char>& bytes, const ImageReadOptions& options = {});

/// A single-channel 8-bit image read unchanged (label or mask PNG): FileError unless the file
/// decodes to CV_8UC1 (or as readColorImage).
cv::Mat readGrayImage(const std::string& path, const ImageReadOptions& options = {});

/// A 16-bit single-channel PNG (depth image, e.g. TUM RGB-D: metres x 5000) read unchanged as
/// CV_16UC1. FileError on anything else (or as readColorImage).
cv::Mat readDepthImage(const std::string& path, const ImageReadOptions& options = {});
/// The bytes of a 16-bit single-channel PNG of `name` decoded as readDepthImage decodes a file's.
cv::Mat decodeDepthImage(const std::string& name, const std::vector<unsigned char>& bytes, const ImageReadOptions& options = {});

/// Encodes `image` in the format of the path's extension (.png, .jpg, .ppm, ...) and writes it
/// atomically (temporary name, then rename): no partial file is left on failure. PNG only:
/// 8-bit grey / BGR / BGRA, or 16-bit grey (CV_16UC1, values stored unchanged).
void writeImage(const std::string& path, const cv::Mat& image);

}  // namespace terramap::io
