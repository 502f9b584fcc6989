#pragma once
// One frame source: the recordings the camera commands read (KITTI-like camera + LIDAR
// sequences, TUM / Redwood RGB-D folders, folders of images; the video reader of `observe` in the
// camera module; and, to come, bags) yield their frames through this interface, in time order,
// one at a time: `online`, `rgbd-map` and `observe` read nothing else. Each source checks what it
// can before the first frame (the sequence's index, sizes from image headers, calibrations) and
// names the file and the frame of every problem (FileError "frame NAME: ...").
#include <cstddef>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "terramap/core/types.hpp"
#include "terramap/geometry/camera.hpp"
#include "terramap/geometry/pinhole.hpp"
#include "terramap/io/camera_sequence.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/rgbd_sequence.hpp"

namespace terramap::io {

/// The parts of the next frame a caller wants: parts not wanted are not read (a scan is read
/// only on the frames that use it).
struct FrameParts {
  bool image = true;
  bool scan = true;   ///< where the recording has a scan for the frame
  bool depth = true;  ///< where the recording has depth
};

struct Frame {
  size_t index = 0;   ///< 0, 1, 2, ... in the order given
  double stamp = 0;   ///< s; the frame index where the recording keeps no times
  std::string name;   ///< the frame's name: its image's stem ("000042"), or its index
  std::string image_path, scan_path, depth_path;  ///< the files ("" none; a video's path)
  std::string truth_path;  ///< a per-pixel truth image of the frame, when the recording has one (not read)
  cv::Mat image;           ///< CV_8UC3 BGR; empty when not wanted
  cv::Mat depth;           ///< CV_32FC1 metres, 0 = no measurement; empty when none or not wanted
  std::optional<Scan> scan;                     ///< the LIDAR scan taken with the image
  std::optional<CameraModel> calibration;       ///< the LIDAR-to-image calibration of the frame
  std::optional<PinholeIntrinsics> intrinsics;  ///< the depth camera's, when the recording has them
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame; false after the last. Throws FileError naming the file and the frame.
  virtual bool next(Frame& frame, const FrameParts& parts = {}) = 0;
  /// The frames the source holds (0: unknown, e.g. a video without a frame count).
  virtual size_t size() const = 0;
  /// The recording (folder or file), for messages.
  virtual std::string where() const = 0;
  /// The size of every frame's image when the source knows it before the first frame.
  virtual std::optional<ImageSize> imageSize() const { return std::nullopt; }
  /// The recording's LIDAR-to-image calibration (its first frame's) when it has one.
  virtual std::optional<CameraModel> calibration() const { return std::nullopt; }
};

/// A folder of .png / .jpg / .jpeg frames in natural name order (io::listFiles), all of frame 0's
/// size (checked on each header before it is decoded; larger than `options.max_pixels`: refused).
/// FileError: not a folder, no frame image.
std::unique_ptr<FrameSource> openImageFolderSource(const std::string& dir, const ImageReadOptions& options = {});

/// The frames of a camera + LIDAR sequence (openCameraSequence): images of frame 0's size, the
/// scan of each frame that has one, its calibration and its truth path. Frame 0's size is read
/// from its header and its calibration read and checked against it here (with calib/NNNNNN.txt:
/// every frame's), before the first frame. A scan without points is an error.
std::unique_ptr<FrameSource> openCameraSequenceSource(const CameraSequence& seq);

/// The frames of an RGB-D sequence (openRgbdSequence) as readRgbdFrame reads them: frame 0 of
/// `width` x `height` when those are > 0 (the intrinsics' size), every later frame of frame 0's;
/// the stamps of the sequence, its intrinsics when it has them.
std::unique_ptr<FrameSource> openRgbdSource(const RgbdSequence& seq, int width = 0, int height = 0);

}  // namespace terramap::io
