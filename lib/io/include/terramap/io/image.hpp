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

/// Encodes `image` in the format of the path's extension (.png, .jpg, .ppm, ...) and writes it
/// atomically (temporary name, then rename): no partial file is left on failure.
void writeImage(const std::string& path, const cv::Mat& image);

}  // namespace terramap::io
