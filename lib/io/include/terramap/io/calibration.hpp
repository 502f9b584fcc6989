#pragma once
// Camera calibration files: KITTI object calib, RELLIS-3D calibration files, and terramap's own
// YAML format. Every failure throws terramap::FileError("<path>: <problem>").
//
// terramap calibration YAML (version 1):
//
//   terramap_calibration: 1
//   image: {width: 1920, height: 1200}
//   intrinsics: {fx: 2813.6, fy: 2808.3, cx: 969.3, cy: 624.0, skew: 0}   # skew optional (0)
//   distortion: {k1: -0.134313, k2: -0.025905, p1: 0.002181, p2: 0.00084, k3: 0}
//   T_cam_lidar:            # maps LIDAR points into the camera frame: M_C = R M_L + t
//     rotation: [r00, r01, r02, r10, r11, r12, r20, r21, r22]   # row major, or instead
//     # quaternion: {w: ..., x: ..., y: ..., z: ...}             # normalised on reading
//     translation: [tx, ty, tz]
//   projection: [12 numbers]  # optional, row major 3x4 KITTI P (CameraModel::P); when present
//                             # it alone maps LIDAR points to pixels
//
// Required: terramap_calibration (must be 1), image, intrinsics fx fy cx cy, T_cam_lidar with
// translation and exactly one of rotation / quaternion. Optional: skew, the distortion block and
// each of its coefficients (0), projection. Unknown keys are rejected (they are usually typos),
// and so is a key given twice anywhere ("duplicate key intrinsics.fx": yaml-cpp would silently
// take one). Numbers are strict decimals (terramap/core/parse.hpp: no hex, no .inf / .nan, no
// overflow). The file must end with a newline (a file cut inside its last number is refused).
// Rotations must be proper (orthonormal within 1e-6, determinant +1: no reflection), the focal
// lengths positive, the image size positive, the principal point inside the image and the
// projection's left 3x3 non-singular (CameraModel::validate()).
#include <string>

#include "terramap/geometry/camera.hpp"

namespace terramap::io {

/// Reads a KITTI object calibration .txt (lines "KEY: numbers"; uses P2 (12), R0_rect (9) and
/// Tr_velo_to_cam (12)). Returns a model with P = P2 * [R0_rect 0; 0 1] * [Tr_velo_to_cam; 0 0 0 1]
/// and the given image size; fx fy cx cy are copied from P2 for information.
/// Refused (FileError naming the file): a missing or duplicated key, a number that is not a strict
/// decimal, no final newline, P2 with non-positive focal lengths or a singular left 3x3, R0_rect or
/// the left 3x3 of Tr_velo_to_cam not a proper rotation (orthonormal within 1e-5, determinant +1:
/// a reflection is refused), and P2's principal point outside the width x height image (the
/// calibration of another image size).
CameraModel readKittiCalib(const std::string& path, int width, int height);

/// Reads a KITTI odometry calib.txt (P0..P3 and Tr, the velodyne-to-rectified-camera-0 pose, 12
/// numbers): P = P2 * [Tr; 0 0 0 1]. Refused as readKittiCalib (Tr's left 3x3 a proper rotation).
CameraModel readKittiOdometryCalib(const std::string& path, int width, int height);

/// Either KITTI style by its keys: a file with Tr and neither R0_rect nor Tr_velo_to_cam is read
/// by readKittiOdometryCalib, any other by readKittiCalib (whose errors name the missing key).
CameraModel readKittiCalibAnyStyle(const std::string& path, int width, int height);

/// Reads terramap's YAML calibration (format above). The result is validated.
CameraModel readCalibrationYaml(const std::string& path);

/// A calibration by its file type, as the camera commands read one: .yaml / .yml terramap YAML,
/// .txt KITTI object calib (the image's width and height give the size). Another extension is a
/// FileError naming the file. The size is not checked against width x height here.
CameraModel readCalibrationFile(const std::string& path, int width, int height);

/// Writes terramap's YAML calibration (rotation as 9 numbers; every double in the shortest of
/// 15-17 significant digits that reads back exactly, so reading it gives the same model bit for
/// bit). Validates first (FileError naming the path). Atomic (io::writeTextFile).
void writeCalibrationYaml(const std::string& path, const CameraModel& camera);

/// Builds a model from the RELLIS-3D files: camera_info.txt ("fx fy cx cy") and transforms.yaml
/// (key os1_cloud_node-pylon_camera_node: q {w x y z}, t {x y z}: the camera-to-LIDAR pose, i.e.
/// the camera's pose in the LIDAR frame). The pose is INVERTED so that the model maps LIDAR
/// points into the camera: R_cam_lidar = R^T, t_cam_lidar = -R^T t.
CameraModel calibrationFromRellis(const std::string& camera_info_path,
                                  const std::string& transforms_yaml_path, int width, int height,
                                  double k1, double k2, double p1, double p2, double k3);

}  // namespace terramap::io
