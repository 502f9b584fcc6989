#pragma once
// Test inputs of the camera commands made on the fly: object crops for object-train / object-eval,
// a KITTI object-style calibration text for a simulated camera (calib/NNNNNN.txt).
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "terramap/geometry/camera.hpp"
#include "terramap/io/image.hpp"

namespace terramap::testing {

/// n synthetic crops of a class in `dir` (created): tall bright bars (0, person) or wide boxes
/// with horizontal bands (1, vehicle), with noise from `seed`.
inline void writeCrops(const std::string& dir, int cls, int n, unsigned seed) {
  std::filesystem::create_directories(dir);
  std::mt19937 rng(seed);
  for (int k = 0; k < n; ++k) {
    const int w = cls == 0 ? 40 + int(rng() % 20) : 64, h = cls == 0 ? 100 + int(rng() % 20) : 56 + int(rng() % 10);
    cv::Mat m(h, w, CV_8UC3, cv::Scalar(90, 90, 90));
    if (cls == 0) cv::rectangle(m, cv::Rect(w / 3, h / 10, w / 3, h * 8 / 10), cv::Scalar(230, 220, 210), cv::FILLED);
    else
      for (int y = h / 5; y < h * 4 / 5; y += 7) cv::rectangle(m, cv::Rect(2, y, w - 4, 3), cv::Scalar(10, 10, 10), cv::FILLED);
    cv::Mat noise(h, w, CV_8UC3);
    cv::randu(noise, 0, 20);
    m += noise;
    io::writeImage(dir + "/crop" + std::to_string(k) + ".png", m);
  }
}

/// The KITTI object calibration text (P2, R0_rect, Tr_velo_to_cam) of a pinhole camera.
inline std::string kittiCalibText(const CameraModel& cam) {
  char text[2048];
  const Eigen::Matrix3d& R = cam.R_cam_lidar;
  const Eigen::Vector3d& t = cam.t_cam_lidar;
  std::snprintf(text, sizeof text,
                "P2: %.17g %.17g %.17g 0 0 %.17g %.17g 0 0 0 1 0\nR0_rect: 1 0 0 0 1 0 0 0 1\n"
                "Tr_velo_to_cam: %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                cam.fx, cam.skew, cam.cx, cam.fy, cam.cy, R(0, 0), R(0, 1), R(0, 2), t(0), R(1, 0), R(1, 1), R(1, 2),
                t(1), R(2, 0), R(2, 1), R(2, 2), t(2));
  return text;
}

}  // namespace terramap::testing
