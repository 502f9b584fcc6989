#pragma once
// RGB-D sequences on disk (issue 10, part 1). OpenCV-free: this is the index of a sequence (which
// colour and depth file make each frame, their stamps, the depth unit, the intrinsics and the
// truth trajectory when the folder has them); terramap/io/rgbd_frames.hpp reads the images.
//
// Layouts, detected from the folder:
//  - TUM RGB-D (Sturm et al. 2012): rgb.txt and depth.txt ("timestamp filename" lines, '#'
//    comments), each colour image associated with the depth image nearest in time (at most
//    max_dt apart; a depth image is used once), depth 16-bit PNG in units of 1/5000 m;
//    groundtruth.txt (TUM trajectory) when present. `terramap simulate rgbd` writes this.
//  - Redwood / ICL-NUIM (Choi et al. 2015): a colour folder `color/`, `image/` or `rgb/` and a
//    `depth/` folder of 16-bit PNGs in millimetres, paired by sorted order (equal counts);
//    frame index as stamp; a `.log` trajectory (trajectory.log, else the one .log) when present;
//    camera.json (Open3D PinholeCameraIntrinsic) when present gives intrinsics.
#include <optional>
#include <string>
#include <vector>

#include "terramap/geometry/pinhole.hpp"

namespace terramap::io {

enum class RgbdLayout { kTum, kRedwood };
const char* toString(RgbdLayout layout);  ///< "tum", "redwood"

struct RgbdFrameFiles {
  int index = 0;          ///< 0-based frame number in the sequence
  double stamp = 0;       ///< s (TUM: the colour image's stamp) or the frame index (Redwood)
  std::string color;      ///< full path
  std::string depth;      ///< full path
};

struct RgbdSequenceOptions {
  double max_dt = 0.02;     ///< TUM association: largest |t_rgb - t_depth| (s), (0, 1]
  double depth_scale = 0;   ///< depth units per metre; 0 = the layout's (TUM 5000, Redwood 1000)
  void validate() const;
};

struct RgbdSequence {
  std::string dir;
  RgbdLayout layout = RgbdLayout::kTum;
  std::vector<RgbdFrameFiles> frames;   ///< in time order, never empty
  double depth_scale = 5000;            ///< units per metre (resolved)
  std::optional<PinholeIntrinsics> intrinsics;  ///< from a file in the folder (camera.json), if any
  std::string truth;                    ///< truth trajectory file in the folder ("" = none)
  int unmatched_color = 0;              ///< TUM colour images with no depth within max_dt (skipped)
};

/// Opens a sequence folder. Throws FileError naming the folder or the file and line on: a folder
/// that is missing or has neither layout, an empty list or folder, a listed file that does not
/// exist ("frame N: depth image depth/x.png is missing"), timestamps out of order in rgb.txt or
/// depth.txt ("line L: timestamp T is not after T0"), bad numbers, colour / depth counts that
/// differ (Redwood), no colour image with a depth image within max_dt (TUM).
RgbdSequence openRgbdSequence(const std::string& dir, const RgbdSequenceOptions& options = {});

/// "fx,fy,cx,cy" (image size from `width` x `height`), or a file: Open3D camera.json
/// (width, height, intrinsic_matrix column-major) or a text file of "fx fy cx cy [width height]".
/// FileError / Error naming the text or file on anything else; the result is validate()d.
PinholeIntrinsics parseIntrinsics(const std::string& text_or_file, int width = 640, int height = 480);

}  // namespace terramap::io
