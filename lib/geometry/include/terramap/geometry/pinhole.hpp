#pragma once
// A pinhole camera without distortion: the intrinsics of an RGB-D sensor's registered colour and
// depth images (TUM, ICL-NUIM, Redwood: depth already registered to colour). Eigen-free.
namespace terramap {

struct PinholeIntrinsics {
  double fx = 525.0, fy = 525.0;  ///< focal lengths (pixels), > 0 (TUM / ICL-NUIM: 525)
  double cx = 319.5, cy = 239.5;  ///< principal point (pixels, OpenCV convention: pixel centres at integers)
  int width = 640, height = 480;  ///< image size (pixels), > 0
  /// Throws terramap::Error unless every value is finite, fx, fy > 0, width, height > 0 and the
  /// principal point lies inside [0, width] x [0, height].
  void validate() const;
};

}  // namespace terramap
