#pragma once
// Camera + LIDAR sequences on disk (issue 8, `terramap online`). OpenCV-free: the index of a
// sequence (which image, scan, truth and calibration make each frame); terramap/io/image.hpp
// reads the images, io.hpp the scans.
//
// Layout (KITTI-like, and what `terramap simulate forest` writes):
//   image_2/NNNNNN.png (or .jpg / .jpeg)  the frames: every image, in natural name order
//   velodyne/NNNNNN.bin (or .pcd / .ply)  the scan of the frame of the same name, optional except
//                                         on the frames that train from the LIDAR (see below)
//   gt_2/NNNNNN.png                       optional per-pixel truth (ForestClass ids)
//   and one calibration:
//     calib.yaml (or calib.yml)  terramap calibration YAML (calibration.hpp), one for all frames;
//     calib.txt                  one KITTI calibration, odometry style (P2, Tr) or object style
//                                (P2, R0_rect, Tr_velo_to_cam);
//     calib/NNNNNN.txt           one KITTI object calibration a frame (the KITTI object layout).
// Frame names need not be contiguous (a subsampled sequence is fine), but a scan, truth image or
// per-frame calibration without an image of the same name is a missing image.
#include <cstddef>
#include <string>
#include <vector>

#include "terramap/geometry/camera.hpp"

namespace terramap::io {

enum class SequenceCalibration {
  kYaml,        ///< calib.yaml / calib.yml
  kKittiFile,   ///< calib.txt (odometry or object style)
  kKittiFrames  ///< calib/NNNNNN.txt
};
const char* toString(SequenceCalibration c);  ///< "yaml", "kitti", "kitti-per-frame"

struct CameraSequenceFrame {
  size_t index = 0;     ///< 0-based position in the sequence
  std::string name;     ///< the image's stem, e.g. "000000"
  std::string image;    ///< full paths; "" when absent
  std::string scan;
  std::string truth;
  std::string calib;    ///< the frame's calibration file (the shared one, or calib/NAME.txt)
};

struct CameraSequenceOptions {
  /// Frames that must have a scan: 0, K, 2K, ... (0 = frame 0 only); [0, 1000000].
  int lidar_every = 0;
  /// Keep the first N frames (0 = all). Only the kept frames are checked.
  size_t max_frames = 0;
  void validate() const;
};

struct CameraSequence {
  std::string dir;
  std::vector<CameraSequenceFrame> frames;  ///< never empty
  SequenceCalibration calibration = SequenceCalibration::kYaml;
  std::string calib_path;   ///< the calibration file, or the calib/ folder
  size_t scans = 0;         ///< kept frames with a scan
  size_t truths = 0;        ///< kept frames with a truth image
  size_t total_frames = 0;  ///< images in image_2/ (before max_frames)
};

/// Opens a sequence folder. Every problem that can be seen without reading the files is found
/// here, before the caller writes anything. FileError naming the path and the frame on: a missing
/// folder or one that is not a folder, no image_2/ ("an empty folder"), no image in it, two
/// images for one frame (NAME.png and NAME.jpg), a scan / truth / per-frame calibration without
/// its image ("image_2/NAME.png: missing: frame NAME has a scan ... but no image"), a frame that
/// trains from the LIDAR without a scan ("velodyne/NAME.bin: missing: frame NAME needs a scan
/// ..."), no calibration or two of them, a frame without its per-frame calibration
/// ("calib/NAME.txt: missing: frame NAME has no calibration").
CameraSequence openCameraSequence(const std::string& dir, const CameraSequenceOptions& options = {});

/// The calibration of frame `frame` for its image of width x height: YAML (its image size must
/// be width x height, else FileError naming the file and the frame), KITTI (either style).
/// Errors name the calibration file and the frame.
CameraModel readFrameCalibration(const CameraSequence& seq, size_t frame, int width, int height);

}  // namespace terramap::io
