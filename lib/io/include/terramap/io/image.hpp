#pragma once
// Image files (OpenCV imgcodecs stays inside image.cpp). Every failure throws
// terramap::FileError("<path>: <problem>").
#include <string>

#include <opencv2/core.hpp>

namespace terramap::io {

/// A colour image as CV_8UC3 BGR (grey images are converted). Unreadable, missing, empty or
/// not 8-bit: FileError.
cv::Mat readColorImage(const std::string& path);

/// A single-channel 8-bit image read unchanged (label or mask PNG): FileError unless the file
/// decodes to CV_8UC1.
cv::Mat readGrayImage(const std::string& path);

/// A 16-bit single-channel PNG (depth image, e.g. TUM RGB-D: metres x 5000) read unchanged as
/// CV_16UC1. FileError on anything else.
cv::Mat readDepthImage(const std::string& path);

/// Encodes `image` in the format of the path's extension (.png, .jpg, .ppm, ...) and writes it
/// atomically (temporary name, then rename): no partial file is left on failure. PNG only:
/// 8-bit grey / BGR / BGRA, or 16-bit grey (CV_16UC1, values stored unchanged).
void writeImage(const std::string& path, const cv::Mat& image);

}  // namespace terramap::io
