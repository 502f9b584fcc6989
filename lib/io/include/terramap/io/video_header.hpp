#pragma once
// The frame size a video file declares in its container, read before any frame is decoded (issue
// 22 finding 10: a 1.7 MB MJPEG AVI of 12000x12000 frames took `observe` to 5.95 GB, because
// FFmpeg decodes frames while it opens a file). OpenCV-free and FFmpeg-free: a bounded walk of
// the container's header structures, never of the frame data.
#include <cstdint>
#include <string>

namespace terramap::io {

struct VideoHeader {
  std::string container;  ///< "avi", "mp4" (ISO base media: MP4, MOV, 3GP), or "" when not recognised
  int width = 0;          ///< the largest frame width any header declares (0: none declares one)
  int height = 0;         ///< the largest frame height any header declares
  uint64_t frames = 0;    ///< the frame count the main header declares (0: not declared)
};

/// Reads the declared frame size of `path`:
///  - RIFF AVI: the main header `avih` (dwWidth, dwHeight, dwTotalFrames) and every video
///    stream's format `strf` (BITMAPINFOHEADER biWidth, |biHeight|), up to the `movi` list;
///  - ISO base media (MP4, MOV): every track header `tkhd` (16.16 width and height) and every
///    visual sample entry of `stsd` (16-bit width and height), the frame data (`mdat`) skipped.
/// The largest of the declared widths and heights is returned. A file of neither container gives
/// container "" and size 0 (FFmpeg may still read it; its frames are then checked one by one).
/// Throws FileError naming the file when it cannot be read, or when a recognised container's
/// header structure is cut short or inconsistent (a box or chunk larger than its parent).
VideoHeader readVideoHeader(const std::string& path);

}  // namespace terramap::io
