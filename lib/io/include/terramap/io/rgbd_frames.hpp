#pragma once
// Reading one frame of an RGB-D sequence (terramap_image: OpenCV core only; see rgbd_sequence.hpp).
#include <opencv2/core.hpp>

#include "terramap/io/rgbd_sequence.hpp"

namespace terramap::io {

struct RgbdImages {
  cv::Mat color;   ///< CV_8UC3 BGR
  cv::Mat depth;   ///< CV_32FC1 metres (raw / depth_scale), 0 = no measurement
};

/// Reads frame `k` of `seq`. FileError naming the frame and file on: a missing or unreadable
/// image, a depth image that is not 16-bit single-channel, an image of a size other than
/// `expect_width` x `expect_height` when those are > 0 (the intrinsics' size; the file of the
/// wrong size is named: "frame 12: colour image is 320x240 but the intrinsics are for 640x480"),
/// else colour and depth of different sizes ("frame 12: colour 640x480 but depth 320x240").
RgbdImages readRgbdFrame(const RgbdSequence& seq, size_t k, int expect_width = 0, int expect_height = 0);

}  // namespace terramap::io
