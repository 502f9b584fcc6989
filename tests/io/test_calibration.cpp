// Tests of terramap::io calibration files: terramap YAML round trip and every malformed case,
// KITTI object calib, RELLIS-3D calibration files and the shipped data/calib YAML, and the
// number of real LIDAR points that project into the real images (shared data; skipped if absent).
#include "terramap/io/calibration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"
#include "test_util.hpp"

namespace terramap::io {
namespace {

using terramap::testing::TempDir;

CameraModel sampleModel() {
  CameraModel c;
  c.width = 1920;
  c.height = 1200;
  c.fx = 2813.643275;
  c.fy = 2808.326079;
  c.cx = 969.285772;
  c.cy = 624.049972;
  c.skew = 0.1234567890123;
  c.k1 = -0.134313;
  c.k2 = -0.025905;
  c.p1 = 0.002181;
  c.p2 = 0.00084;
  c.k3 = 1e-17 / 3.0;
  c.R_cam_lidar =
      Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -0.7, 0.2).normalized()).toRotationMatrix();
  c.t_cam_lidar = Eigen::Vector3d(-0.13165462, 0.1 / 3.0, -1.0 / 7.0);
  return c;
}

void expectSame(const CameraModel& a, const CameraModel& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fy, b.fy);
  EXPECT_EQ(a.cx, b.cx);
  EXPECT_EQ(a.cy, b.cy);
  EXPECT_EQ(a.skew, b.skew);
  EXPECT_EQ(a.k1, b.k1);
  EXPECT_EQ(a.k2, b.k2);
  EXPECT_EQ(a.k3, b.k3);
  EXPECT_EQ(a.p1, b.p1);
  EXPECT_EQ(a.p2, b.p2);
  EXPECT_TRUE(a.R_cam_lidar == b.R_cam_lidar) << a.R_cam_lidar << "\n vs\n" << b.R_cam_lidar;
  EXPECT_TRUE(a.t_cam_lidar == b.t_cam_lidar) << a.t_cam_lidar.transpose() << " vs "
                                              << b.t_cam_lidar.transpose();
  ASSERT_EQ(a.P.has_value(), b.P.has_value());
  if (a.P) {
    EXPECT_TRUE(*a.P == *b.P);
  }
}

void writeRaw(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  ASSERT_TRUE(f.good()) << path;
}

/// Expects readCalibrationYaml(path) to throw one line "<path>: ...needle...".
void expectYamlError(const std::string& path, const std::string& needle) {
  try {
    readCalibrationYaml(path);
    ADD_FAILURE() << path << ": no error, expected '" << needle << "'";
  } catch (const FileError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg << "\n expected: " << needle;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

const char* kGood =
    "terramap_calibration: 1\n"
    "image: {width: 640, height: 480}\n"
    "intrinsics: {fx: 500, fy: 501, cx: 320, cy: 240}\n"
    "distortion: {k1: 0.1, p2: -0.01}\n"
    "T_cam_lidar:\n"
    "  rotation: [0, -1, 0, 0, 0, -1, 1, 0, 0]\n"
    "  translation: [0.1, 0.2, 0.3]\n";

TEST(Calibration, YamlRoundTripIsExact) {
  TempDir dir("calib_roundtrip");
  const CameraModel c = sampleModel();
  writeCalibrationYaml(dir / "a.yaml", c);
  expectSame(readCalibrationYaml(dir / "a.yaml"), c);

  CameraModel k = c;
  Eigen::Matrix<double, 3, 4> P;
  P << 707.0493, 0, 604.0814, 45.75831, 0, 707.0493, 180.5066, -0.3454157, 0, 0, 1, 1.0 / 3.0;
  k.P = P;
  writeCalibrationYaml(dir / "k.yaml", k);
  expectSame(readCalibrationYaml(dir / "k.yaml"), k);
  // Writing what was read gives the same text.
  writeCalibrationYaml(dir / "k2.yaml", readCalibrationYaml(dir / "k.yaml"));
  EXPECT_EQ(readTextFile(dir / "k.yaml"), readTextFile(dir / "k2.yaml"));
}

TEST(Calibration, YamlDefaultsAndQuaternion) {
  TempDir dir("calib_quat");
  writeRaw(dir / "r.yaml", kGood);
  const CameraModel r = readCalibrationYaml(dir / "r.yaml");
  EXPECT_EQ(r.width, 640);
  EXPECT_EQ(r.fy, 501);
  EXPECT_EQ(r.skew, 0);
  EXPECT_EQ(r.k1, 0.1);
  EXPECT_EQ(r.k2, 0);
  EXPECT_EQ(r.p2, -0.01);
  EXPECT_FALSE(r.P.has_value());
  EXPECT_EQ(r.t_cam_lidar, Eigen::Vector3d(0.1, 0.2, 0.3));

  // The same rotation as a quaternion (6 decimals: normalised on reading).
  const Eigen::Quaterniond q(r.R_cam_lidar);
  writeRaw(dir / "q.yaml",
           "terramap_calibration: 1\n"
           "image: {width: 640, height: 480}\n"
           "intrinsics: {fx: 500, fy: 501, cx: 320, cy: 240, skew: 0.5}\n"
           "T_cam_lidar:\n"
           "  quaternion: {w: " + std::to_string(q.w()) + ", x: " + std::to_string(q.x()) +
               ", y: " + std::to_string(q.y()) + ", z: " + std::to_string(q.z()) + "}\n"
           "  translation: [0.1, 0.2, 0.3]\n");
  const CameraModel qm = readCalibrationYaml(dir / "q.yaml");
  EXPECT_LT((qm.R_cam_lidar - r.R_cam_lidar).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(qm.skew, 0.5);
  EXPECT_EQ(qm.k1, 0);
}

TEST(Calibration, YamlMalformedFilesGiveOneLineErrors) {
  TempDir dir("calib_bad");
  const std::string good = kGood;
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, from.size(), to);
  };
  int n = 0;
  const auto check = [&](const std::string& text, const std::string& needle) {
    const std::string path = dir / ("bad" + std::to_string(n++) + ".yaml");
    writeRaw(path, text);
    expectYamlError(path, needle);
  };
  expectYamlError(dir / "absent.yaml", "");
  check("", "not a terramap calibration");
  check("hello\n", "not a terramap calibration");
  check(replaced("terramap_calibration: 1\n", ""), "missing key terramap_calibration");
  check(replaced("terramap_calibration: 1", "terramap_calibration: 2"),
        "unsupported terramap_calibration version '2'");
  check(replaced("image: {width: 640, height: 480}\n", ""), "missing key image");
  check(replaced("height: 480", "height: -480"), "image.height: expected a positive integer");
  check(replaced("height: 480", "height: 4.5"), "image.height: expected a positive integer");
  check(replaced("fx: 500, ", ""), "missing key intrinsics.fx");
  check(replaced("fx: 500", "fx: abc"), "intrinsics.fx: bad number 'abc'");
  check(replaced("fx: 500", "fx: 0"), "focal lengths");
  check(replaced("fx: 500", "fx: .nan"), "intrinsics.fx: bad number '.nan'");
  check(replaced("fx: 500", "fx: [1, 2]"), "intrinsics.fx: expected a number");
  check(replaced("k1: 0.1", "kk1: 0.1"), "unknown key distortion.kk1");
  check(replaced("distortion:", "distorsion:"), "unknown key distorsion");
  check(replaced("  translation: [0.1, 0.2, 0.3]\n", ""), "missing key T_cam_lidar.translation");
  check(replaced("[0.1, 0.2, 0.3]", "[0.1, 0.2]"),
        "T_cam_lidar.translation: expected a list of 3 numbers");
  check(replaced("  rotation: [0, -1, 0, 0, 0, -1, 1, 0, 0]\n", ""),
        "missing key T_cam_lidar.rotation");
  check(replaced("[0, -1, 0, 0, 0, -1, 1, 0, 0]", "[0, -1, 0, 0, 0, -1, 1, 0]"),
        "T_cam_lidar.rotation: expected a list of 9 numbers");
  check(replaced("[0, -1, 0, 0, 0, -1, 1, 0, 0]", "[0, -1, 0, 0, 0, -1, 1, 0, 0.001]"),
        "T_cam_lidar.rotation is not a rotation");
  check(replaced("[0, -1, 0, 0, 0, -1, 1, 0, 0]", "[0, 1, 0, 0, 0, -1, 1, 0, 0]"),
        "T_cam_lidar.rotation is not a rotation");  // a reflection
  check(replaced("  translation:", "  quaternion: {w: 1, x: 0, y: 0, z: 0}\n  translation:"),
        "not both");
  check(replaced("  rotation: [0, -1, 0, 0, 0, -1, 1, 0, 0]",
                 "  quaternion: {w: 1, x: 0.5, y: 0, z: 0}"),
        "quaternion norm");
  check(replaced("  rotation: [0, -1, 0, 0, 0, -1, 1, 0, 0]", "  quaternion: {w: 1, x: 0, y: 0}"),
        "missing key T_cam_lidar.quaternion.z");
  check(good + "projection: [1, 2, 3]\n", "projection: expected a list of 12 numbers");
  check(replaced("image: {width: 640", "image: {width: 640, [oops"), "YAML: ");
}

TEST(Calibration, WriteRejectsInvalidModelAndLeavesNoFile) {
  TempDir dir("calib_write_bad");
  CameraModel c = sampleModel();
  c.R_cam_lidar(0, 0) += 0.01;
  EXPECT_THROW(writeCalibrationYaml(dir / "x.yaml", c), FileError);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.yaml"));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(Calibration, KittiMalformed) {
  TempDir dir("calib_kitti_bad");
  const std::string p2 = "P2: 1 0 2 0 0 1 3 0 0 0 1 0\n";
  const std::string r0 = "R0_rect: 1 0 0 0 1 0 0 0 1\n";
  const std::string tr = "Tr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n";
  const auto expectErr = [&](const std::string& name, const std::string& text,
                             const std::string& needle) {
    const std::string path = dir / name;
    writeRaw(path, text);
    try {
      readKittiCalib(path, 100, 100);
      ADD_FAILURE() << name << ": no error";
    } catch (const FileError& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
      EXPECT_NE(msg.find(needle), std::string::npos) << msg;
    }
  };
  writeRaw(dir / "ok.txt", p2 + r0 + tr);
  const CameraModel ok = readKittiCalib(dir / "ok.txt", 100, 100);
  ASSERT_TRUE(ok.P.has_value());
  Eigen::Vector2d px;
  double depth = 0;
  ASSERT_TRUE(ok.project({4, -1, 2}, px, depth));  // camera (1, -2, 4)
  EXPECT_DOUBLE_EQ(depth, 4);
  EXPECT_DOUBLE_EQ(px.x(), 0.25 + 2);
  EXPECT_DOUBLE_EQ(px.y(), -0.5 + 3);
  expectErr("r0.txt", p2 + tr, "missing key R0_rect");
  expectErr("p2.txt", r0 + tr, "missing key P2");
  expectErr("tr.txt", p2 + r0, "missing key Tr_velo_to_cam");
  expectErr("short.txt", p2 + "R0_rect: 1 0 0 0 1 0 0 0\n" + tr, "R0_rect: expected 9 numbers, got 8");
  expectErr("nan.txt", "P2: 1 0 2 0 0 x 3 0 0 0 1 0\n" + r0 + tr, "P2: bad number 'x'");
  EXPECT_THROW(readKittiCalib(dir / "absent.txt", 100, 100), FileError);
  EXPECT_THROW(readKittiCalib(dir / "ok.txt", 0, 100), FileError);
}

TEST(Calibration, KittiObject000000ProjectsAbout19000Points) {
  TERRAMAP_REQUIRE_SHARED(calib, "kitti_object/calib/000000.txt");
  TERRAMAP_REQUIRE_SHARED(bin, "kitti_object/velodyne/000000.bin");
  const CameraModel c = readKittiCalib(calib, 1224, 370);
  ASSERT_TRUE(c.P.has_value());
  EXPECT_DOUBLE_EQ(c.fx, 707.0493);
  EXPECT_DOUBLE_EQ(c.cx, 604.0814);
  // P = P2 * R0_rect * Tr_velo_to_cam, checked on one point against a direct evaluation.
  Eigen::Matrix<double, 3, 4> P2;
  P2 << 7.070493e+02, 0, 6.040814e+02, 4.575831e+01, 0, 7.070493e+02, 1.805066e+02,
      -3.454157e-01, 0, 0, 1, 4.981016e-03;
  Eigen::Matrix4d R0 = Eigen::Matrix4d::Identity(), Tr = Eigen::Matrix4d::Identity();
  R0.topLeftCorner<3, 3>() << 9.999128e-01, 1.009263e-02, -8.511932e-03, -1.012729e-02,
      9.999406e-01, -4.037671e-03, 8.470675e-03, 4.123522e-03, 9.999556e-01;
  Tr.topRows<3>() << 6.927964e-03, -9.999722e-01, -2.757829e-03, -2.457729e-02, -1.162982e-03,
      2.749836e-03, -9.999955e-01, -6.127237e-02, 9.999753e-01, 6.931141e-03, -1.143899e-03,
      -3.321029e-01;
  const Eigen::Vector4d X(12.0, -1.5, -0.8, 1.0);
  const Eigen::Vector3d h = P2 * (R0 * (Tr * X));
  Eigen::Vector2d px;
  double depth = 0;
  ASSERT_TRUE(c.project(X.head<3>(), px, depth));
  EXPECT_NEAR(px.x(), h.x() / h.z(), 1e-9);
  EXPECT_NEAR(px.y(), h.y() / h.z(), 1e-9);

  const Scan scan = readScan(bin);
  const ProjectionResult r = projectScan(scan, c);
  std::cout << "KITTI 000000: " << r.size() << " of " << scan.size()
            << " points project into the 1224x370 image\n";
  EXPECT_GE(r.size(), 15000u);
  EXPECT_LE(r.size(), 23000u);
  for (size_t i = 0; i < r.size(); ++i) {
    ASSERT_GE(r.pixel[i].x(), 0.f);
    ASSERT_LT(r.pixel[i].x(), 1224.f);
    ASSERT_GE(r.pixel[i].y(), 0.f);
    ASSERT_LT(r.pixel[i].y(), 370.f);
    ASSERT_GT(r.depth[i], 0.f);
  }
}

const std::string kRellisYaml = std::string(TERRAMAP_SOURCE_DIR) + "/data/calib/rellis3d_000104.yaml";

TEST(Calibration, ShippedRellisYamlEqualsRawFiles) {
  TERRAMAP_REQUIRE_SHARED(info, "rellis3d_000104/camera_info.txt");
  TERRAMAP_REQUIRE_SHARED(tf, "rellis3d_000104/transforms.yaml");
  const CameraModel raw =
      calibrationFromRellis(info, tf, 1920, 1200, -0.134313, -0.025905, 0.002181, 0.00084, 0.0);
  const CameraModel shipped = readCalibrationYaml(kRellisYaml);
  expectSame(shipped, raw);
  EXPECT_EQ(shipped.fx, 2813.643275);
  EXPECT_EQ(shipped.cy, 624.049972);
  // The inversion: the camera centre in the LIDAR frame is transforms.yaml's t.
  const Eigen::Vector3d centre = -(shipped.R_cam_lidar.transpose() * shipped.t_cam_lidar);
  EXPECT_LT((centre - Eigen::Vector3d(-0.13165462, 0.03870398, -0.17253834)).norm(), 1e-12);
}

TEST(Calibration, RellisBadFiles) {
  TempDir dir("calib_rellis_bad");
  writeRaw(dir / "info.txt", "1 2 3\n");
  writeRaw(dir / "tf.yaml", "other: {q: {w: 1, x: 0, y: 0, z: 0}, t: {x: 0, y: 0, z: 0}}\n");
  writeRaw(dir / "info4.txt", "100 100 50 50\n");
  try {
    calibrationFromRellis(dir / "info.txt", dir / "tf.yaml", 100, 100, 0, 0, 0, 0, 0);
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()), dir / "info.txt" + ": expected 4 numbers (fx fy cx cy), got 3");
  }
  try {
    calibrationFromRellis(dir / "info4.txt", dir / "tf.yaml", 100, 100, 0, 0, 0, 0, 0);
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()),
              dir / "tf.yaml" + ": missing key os1_cloud_node-pylon_camera_node");
  }
}

TEST(Calibration, Rellis000104ProjectsAbout8748Points) {
  TERRAMAP_REQUIRE_SHARED(bin, "rellis3d_000104/000104.bin");
  const CameraModel c = readCalibrationYaml(kRellisYaml);
  const Scan scan = readScan(bin);
  const ProjectionResult r = projectScan(scan, c);
  std::cout << "RELLIS 000104: " << r.size() << " of " << scan.size()
            << " points project into the 1920x1200 image (data README: 8748)\n";
  EXPECT_GE(r.size(), 8000u);
  EXPECT_LE(r.size(), 9500u);
}

// ---- hostile calibrations (issue 13) --------------------------------------------------------

/// Expects `fn` to throw one line "<path>: ...needle...".
template <typename Fn>
void expectFileErr(Fn fn, const std::string& path, const std::string& needle) {
  try {
    fn();
    ADD_FAILURE() << path << ": no error, expected '" << needle << "'";
  } catch (const FileError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg << "\n expected: " << needle;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

std::string replacedIn(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

TEST(CalibrationHostile, YamlDuplicateKeysNameTheKeyAndTheFile) {
  // yaml-cpp keeps both entries and node[key] returns one: was silently accepted.
  TempDir dir("calib_dup");
  const std::string good = kGood;
  const auto check = [&](const std::string& name, const std::string& text, const std::string& needle) {
    writeRaw(dir / name, text);
    expectYamlError(dir / name, needle);
  };
  check("flow.yaml", replacedIn(good, "cy: 240}", "cy: 240, fx: 5}"), "duplicate key intrinsics.fx");
  check("block.yaml", good + "intrinsics: {fx: 50, fy: 50, cx: 320, cy: 240}\n", "duplicate key intrinsics");
  check("nested.yaml",
        replacedIn(good, "  translation: [0.1, 0.2, 0.3]\n", "  translation: [0.1, 0.2, 0.3]\n  translation: [9, 9, 9]\n"),
        "duplicate key T_cam_lidar.translation");
  check("version.yaml", good + "terramap_calibration: 1\n", "duplicate key terramap_calibration");
  // RELLIS transforms.yaml goes through the same reader.
  writeRaw(dir / "info.txt", "100 100 50 50\n");
  writeRaw(dir / "tf.yaml",
           "os1_cloud_node-pylon_camera_node: {q: {w: 1, x: 0, y: 0, z: 0, w: 0.5}, t: {x: 0, y: 0, z: 0}}\n");
  expectFileErr([&] { calibrationFromRellis(dir / "info.txt", dir / "tf.yaml", 100, 100, 0, 0, 0, 0, 0); },
                dir / "tf.yaml", "duplicate key os1_cloud_node-pylon_camera_node.q.w");
}

TEST(CalibrationHostile, YamlNumbersAreStrictAndTheFileEndsWithANewline) {
  TempDir dir("calib_strict");
  const std::string good = kGood;
  int n = 0;
  const auto check = [&](const std::string& text, const std::string& needle) {
    const std::string path = dir / ("bad" + std::to_string(n++) + ".yaml");
    writeRaw(path, text);
    expectYamlError(path, needle);
  };
  check(replacedIn(good, "fx: 500", "fx: 0x1F4"), "intrinsics.fx: bad number '0x1F4'");
  check(replacedIn(good, "fx: 500", "fx: .inf"), "intrinsics.fx: bad number '.inf'");
  check(replacedIn(good, "fx: 500", "fx: 1e400"), "intrinsics.fx: bad number '1e400'");
  check(replacedIn(good, "[0.1, 0.2, 0.3]", "[0.1, 0.2, 1e-400]"), "T_cam_lidar.translation[2]: bad number '1e-400'");
  check(replacedIn(good, "width: 640", "width: 0x280"), "image.width: expected a positive integer");
  check(replacedIn(good, "width: 640", "width: 99999999999"), "image.width: expected a positive integer");
  check(replacedIn(good, "height: 480", "height: 0"), "image.height: expected a positive integer");
  // Cut inside the last number: "cy: 24" of "cy: 240" would be read as 24.
  const std::string block =
      "terramap_calibration: 1\nimage: {width: 640, height: 480}\nT_cam_lidar:\n"
      "  rotation: [0, -1, 0, 0, 0, -1, 1, 0, 0]\n  translation: [0.1, 0.2, 0.3]\n"
      "intrinsics:\n  fx: 500\n  fy: 501\n  cx: 320\n  cy: 240\n";
  writeRaw(dir / "block.yaml", block);
  EXPECT_EQ(readCalibrationYaml(dir / "block.yaml").cy, 240);
  check(block.substr(0, block.size() - 2), "does not end with a newline");
}

TEST(CalibrationHostile, YamlSingularProjectionReflectionAndPrincipalPoint) {
  // Was: accepted, then "<scan>: no LIDAR point in view" (zero projection) or "too few
  // training pixels" (singular projection, principal point outside), blaming the scan.
  TempDir dir("calib_singular");
  const std::string good = kGood;
  int n = 0;
  const auto check = [&](const std::string& text, const std::string& needle) {
    const std::string path = dir / ("bad" + std::to_string(n++) + ".yaml");
    writeRaw(path, text);
    expectYamlError(path, needle);
  };
  check(good + "projection: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n", "projection: its left 3x3 is singular");
  check(good + "projection: [500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 0, 1]\n", "projection: its left 3x3 is singular");
  check(replacedIn(good, "cx: 320", "cx: 5000"), "principal point (cx, cy) = (5000, 240) is outside the 640x480 image");
  check(replacedIn(good, "cy: 240", "cy: -1"), "principal point");
  check(replacedIn(good, "[0, -1, 0, 0, 0, -1, 1, 0, 0]", "[0, -1, 0, 0, 0, -1, -1, 0, 0]"),
        "T_cam_lidar.rotation is not a rotation (a reflection: determinant -1)");
  // A proper projection still reads.
  writeRaw(dir / "ok.yaml", good + "projection: [500, 0, 320, 0, 0, 500, 240, 0, 0, 0, 1, 0]\n");
  EXPECT_TRUE(readCalibrationYaml(dir / "ok.yaml").P.has_value());
}

TEST(CalibrationHostile, CameraValidateRefusesSingularPAndPrincipalPointOutside) {
  CameraModel c = sampleModel();
  EXPECT_NO_THROW(c.validate());
  const auto msg = [](const CameraModel& m) {
    try {
      m.validate();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CameraModel pp = c;
  pp.cx = 1920.5;
  EXPECT_NE(msg(pp).find("principal point"), std::string::npos) << msg(pp);
  EXPECT_NE(msg(pp).find("1920x1200"), std::string::npos) << msg(pp);
  pp = c;
  pp.cy = -0.5;
  EXPECT_NE(msg(pp).find("principal point"), std::string::npos) << msg(pp);
  pp = c;
  pp.cx = 1920;  // on the border: accepted
  pp.cy = 0;
  EXPECT_NO_THROW(pp.validate());
  CameraModel k = c;
  Eigen::Matrix<double, 3, 4> P = Eigen::Matrix<double, 3, 4>::Zero();
  k.P = P;
  EXPECT_NE(msg(k).find("singular"), std::string::npos) << msg(k);
  P << 707, 0, 604, 45, 0, 707, 180, 0, 0, 0, 0, 1;  // no depth row
  k.P = P;
  EXPECT_NE(msg(k).find("singular"), std::string::npos) << msg(k);
  P << 707, 0, 604, 45, 0, 707, 180, 0, 0, 0, 1, 0.005;
  k.P = P;
  EXPECT_NO_THROW(k.validate());
}

const std::string kP2 = "P2: 7.070493e+02 0 6.040814e+02 4.575831e+01 0 7.070493e+02 1.805066e+02 -3.454157e-01 0 0 1 4.981016e-03\n";
const std::string kR0 = "R0_rect: 9.999128e-01 1.009263e-02 -8.511932e-03 -1.012729e-02 9.999406e-01 -4.037671e-03 8.470675e-03 4.123522e-03 9.999556e-01\n";
const std::string kTr = "Tr_velo_to_cam: 6.927964e-03 -9.999722e-01 -2.757829e-03 -2.457729e-02 -1.162982e-03 2.749836e-03 -9.999955e-01 -6.127237e-02 9.999753e-01 6.931141e-03 -1.143899e-03 -3.321029e-01\n";

TEST(CalibrationHostile, KittiCalibrationsAreValidated) {
  // Was: a reflection R0_rect, a singular P2 or a zero Tr_velo_to_cam read without complaint, then
  // "<scan>: no LIDAR point in view" or a silently wrong mask.
  TempDir dir("calib_kitti_hostile");
  const auto check = [&](const std::string& name, const std::string& text, const std::string& needle,
                         int w = 1224, int h = 370) {
    writeRaw(dir / name, text);
    expectFileErr([&] { readKittiCalib(dir / name, w, h); }, dir / name, needle);
  };
  writeRaw(dir / "ok.txt", kP2 + kR0 + kTr);
  const CameraModel ok = readKittiCalib(dir / "ok.txt", 1224, 370);
  EXPECT_DOUBLE_EQ(ok.cx, 604.0814);
  const std::string r0_reflect =
      "R0_rect: 9.999128e-01 1.009263e-02 -8.511932e-03 -1.012729e-02 9.999406e-01 -4.037671e-03 -8.470675e-03 "
      "-4.123522e-03 -9.999556e-01\n";
  check("reflection.txt", kP2 + r0_reflect + kTr, "R0_rect is not a rotation (a reflection");
  check("r0_scaled.txt", kP2 + "R0_rect: 2 0 0 0 2 0 0 0 2\n" + kTr, "R0_rect is not a rotation (not orthonormal");
  check("singular_p2.txt",
        "P2: 7.070493e+02 0 6.040814e+02 4.575831e+01 0 7.070493e+02 1.805066e+02 -3.454157e-01 0 0 0 0\n" + kR0 + kTr,
        "P2: its left 3x3 is singular");
  check("zero_tr.txt", kP2 + kR0 + "Tr_velo_to_cam: 0 0 0 0 0 0 0 0 0 0 0 0\n", "Tr_velo_to_cam (its left 3x3) is not a rotation");
  check("zero.txt", "P2: 0 0 0 0 0 0 0 0 0 0 0 0\nR0_rect: 0 0 0 0 0 0 0 0 0\nTr_velo_to_cam: 0 0 0 0 0 0 0 0 0 0 0 0\n",
        "P2: the focal lengths");
  check("negative_f.txt", replacedIn(kP2, "P2: 7.070493e+02", "P2: -7.070493e+02") + kR0 + kTr, "P2: the focal lengths");
  check("duplicate.txt", kP2 + kR0 + kTr + "P2: 1 0 0 0 0 1 0 0 0 0 1 0\n", "duplicate key P2");
  check("hex.txt", replacedIn(kP2, "7.070493e+02", "0x1.61p9") + kR0 + kTr, "P2: bad number '0x1.61p9'");
  check("inf.txt", kP2 + kR0 + replacedIn(kTr, "-3.321029e-01", "inf"), "Tr_velo_to_cam: bad number 'inf'");
  check("overflow.txt", kP2 + kR0 + replacedIn(kTr, "-3.321029e-01", "1e999"), "Tr_velo_to_cam: bad number '1e999'");
  // Cut inside the last number: "-3.32" would be read for "-3.321029e-01".
  const std::string whole = kP2 + kR0 + kTr;
  check("truncated.txt", whole.substr(0, whole.size() - 8), "does not end with a newline");
  // The KITTI calibration with an image of another size: refused, naming the calibration and the size.
  check("ok.txt", kP2 + kR0 + kTr, "principal point (cx, cy) = (604.081, 180.507) is outside the 2x2 image", 2, 2);
}

TEST(CalibrationHostile, RealKittiCalibrationsStillRead) {
  for (const char* f : {"000000", "000001", "000002"}) {
    TERRAMAP_REQUIRE_SHARED(calib, std::string("kitti_object/calib/") + f + ".txt");
    EXPECT_NO_THROW(readKittiCalib(calib, 1242, 375)) << calib;
    expectFileErr([&] { readKittiCalib(calib, 2, 2); }, calib, "outside the 2x2 image");
  }
}

bool cleanLine(const std::string& m) {
  for (unsigned char c : m)
    if (c < 0x20 || c == 0x7f) return false;
  return !m.empty();
}

TEST(CalibrationHostile, ControlBytesInKeysStayOneCleanLine) {
  TempDir dir("calib_ctrl");
  writeRaw(dir / "k.txt", kP2 + kR0 + kTr + "Tr\x1fv\r\x04: 1\nTr\x1fv\r\x04: 2\n");
  try {
    readKittiCalib(dir / "k.txt", 1242, 375);
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_TRUE(cleanLine(e.what())) << e.what();
    EXPECT_NE(std::string(e.what()).find("duplicate key Tr\\x1fv"), std::string::npos) << e.what();
  }
  writeRaw(dir / "y.yaml", std::string(kGood) + "p\x01ojection: [1]\n");
  try {
    readCalibrationYaml(dir / "y.yaml");
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_TRUE(cleanLine(e.what())) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown key p\\x01ojection"), std::string::npos) << e.what();
  }
  writeRaw(dir / "n.txt", kP2 + replacedIn(kR0, "9.999556e-01", "9.9\x02") + kTr);
  try {
    readKittiCalib(dir / "n.txt", 1242, 375);
    ADD_FAILURE() << "no error";
  } catch (const FileError& e) {
    EXPECT_TRUE(cleanLine(e.what())) << e.what();
    EXPECT_NE(std::string(e.what()).find("R0_rect: bad number '9.9\\x02'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace terramap::io
