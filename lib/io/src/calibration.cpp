// Camera calibration readers and writers. See calibration.hpp for the YAML format.
#include "terramap/io/calibration.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "terramap/core/clean_text.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/parse.hpp"
#include "terramap/io/io.hpp"
#include "terramap/io/yaml.hpp"

namespace terramap::io {

namespace {

/// A problem inside a file being parsed; rethrown as FileError(path, what).
struct ParseError {
  std::string what;
};

/// Messages quote the file's own text (keys, tokens): control bytes become \xNN.
std::string oneLine(const std::string& s) { return cleanText(s); }

/// Text files are written with a final newline: a file cut inside its last number ("-0.33" of
/// "-0.3321029") would otherwise be read with a changed value.
void requireFinalNewline(const std::string& text) {
  if (!text.empty() && text.back() != '\n')
    throw ParseError{"the file does not end with a newline (truncated?)"};
}

/// The shortest of %.15g, %.16g, %.17g that reads back as exactly v.
std::string fmt(double v) {
  char buf[40];
  for (int prec = 15; prec <= 17; ++prec) {
    std::snprintf(buf, sizeof(buf), "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

// ---- KITTI ---------------------------------------------------------------------------------

std::vector<double> kittiKey(const std::map<std::string, std::vector<std::string>>& keys,
                             const std::string& key, size_t n) {
  const auto it = keys.find(key);
  if (it == keys.end()) throw ParseError{"missing key " + key};
  if (it->second.size() != n)
    throw ParseError{key + ": expected " + std::to_string(n) + " numbers, got " +
                     std::to_string(it->second.size())};
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i)
    if (!parseDouble(it->second[i], v[i]))
      throw ParseError{key + ": bad number " + describeBadNumber(it->second[i])};
  return v;
}

/// A proper rotation: orthonormal within `tol` and determinant +1 (a reflection is refused).
void checkRotation(const Eigen::Matrix3d& R, double tol, const std::string& name) {
  const double ortho = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const double det = R.determinant();
  const auto g6 = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return std::string(b);
  };
  if (ortho <= tol && det < 0)
    throw ParseError{name + " is not a rotation (a reflection: determinant " + g6(det) + ")"};
  if (!(ortho <= tol) || !(std::abs(det - 1.0) <= tol))
    throw ParseError{name + " is not a rotation (not orthonormal within " + g6(tol) + ": |R^T R - I| = " +
                     g6(ortho) + ", determinant " + g6(det) + ")"};
}

/// A 3x3 whose smallest singular value is not negligible against the largest.
bool nonSingular(const Eigen::Matrix3d& M) {
  if (!M.allFinite()) return false;
  const Eigen::Vector3d sv = Eigen::JacobiSVD<Eigen::Matrix3d>(M).singularValues();
  return sv(0) > 0 && sv(2) > 1e-9 * sv(0);
}

// ---- YAML helpers --------------------------------------------------------------------------

void checkKeys(const YAML::Node& node, const std::string& ctx,
               std::initializer_list<const char*> allowed) {
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    bool ok = false;
    for (const char* a : allowed) ok = ok || k == a;
    if (!ok) throw ParseError{"unknown key " + (ctx.empty() ? k : ctx + "." + k)};
  }
}

YAML::Node mapKey(const YAML::Node& node, const std::string& key, const std::string& ctx) {
  const std::string name = ctx.empty() ? key : ctx + "." + key;
  const YAML::Node n = node[key];
  if (!n) throw ParseError{"missing key " + name};
  if (!n.IsMap()) throw ParseError{name + ": expected a map"};
  return n;
}

/// A number is a plain scalar: "420" in quotes is a string (yaml-cpp tags it "!").
void requirePlain(const YAML::Node& n, const std::string& name, const char* expected) {
  if (n.IsScalar() && n.Tag() != "?")
    throw ParseError{name + ": expected " + expected + ", got the string \"" + oneLine(n.Scalar().substr(0, 40)) +
                     "\" (a number is written without quotes)"};
}

double scalarValue(const YAML::Node& n, const std::string& name) {
  if (!n.IsScalar()) throw ParseError{name + ": expected a number"};
  requirePlain(n, name, "a number");
  double v = 0;
  const std::string s = n.Scalar();
  // terramap's strict parser: decimal only, no hex, no .inf / .nan, no overflow.
  if (!parseDouble(s, v)) throw ParseError{name + ": bad number " + describeBadNumber(s)};
  return v;
}

double number(const YAML::Node& node, const std::string& key, const std::string& ctx,
              bool required, double dflt = 0.0) {
  const std::string name = ctx + "." + key;
  const YAML::Node n = node[key];
  if (!n) {
    if (required) throw ParseError{"missing key " + name};
    return dflt;
  }
  return scalarValue(n, name);
}

std::vector<double> numbers(const YAML::Node& n, size_t count, const std::string& name) {
  if (!n.IsSequence() || n.size() != count)
    throw ParseError{name + ": expected a list of " + std::to_string(count) + " numbers"};
  std::vector<double> v(count);
  for (size_t i = 0; i < count; ++i) v[i] = scalarValue(n[i], name + "[" + std::to_string(i) + "]");
  return v;
}

int positiveInt(const YAML::Node& node, const std::string& key, const std::string& ctx) {
  const std::string name = ctx + "." + key;
  const YAML::Node n = node[key];
  if (!n) throw ParseError{"missing key " + name};
  int64_t v = 0;
  requirePlain(n, name, "a positive integer");
  if (!n.IsScalar() || !parseInt64(n.Scalar(), v, 1, 1000000))
    throw ParseError{name + ": expected a positive integer (at most 1000000)"};
  return int(v);
}

Eigen::Matrix3d quaternionRotation(double w, double x, double y, double z, const std::string& name) {
  Eigen::Quaterniond q(w, x, y, z);
  const double norm = q.norm();
  if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-3)
    throw ParseError{name + ": quaternion norm " + fmt(norm) + " is not 1"};
  return q.normalized().toRotationMatrix();
}

void validated(const CameraModel& cam) {
  try {
    cam.validate();
  } catch (const Error& e) {
    throw ParseError{e.what()};
  }
}

CameraModel parseCalibrationYaml(const YAML::Node& root) {
  if (!root.IsMap()) throw ParseError{"not a terramap calibration (expected a YAML map)"};
  const YAML::Node ver = root["terramap_calibration"];
  if (!ver) throw ParseError{"missing key terramap_calibration (not a terramap calibration file)"};
  if (!ver.IsScalar() || ver.Scalar() != "1")
    throw ParseError{"unsupported terramap_calibration version '" +
                     (ver.IsScalar() ? ver.Scalar() : std::string("?")) + "' (expected 1)"};
  checkKeys(root, "",
            {"terramap_calibration", "image", "intrinsics", "distortion", "T_cam_lidar",
             "projection"});
  CameraModel cam;
  const YAML::Node image = mapKey(root, "image", "");
  checkKeys(image, "image", {"width", "height"});
  cam.width = positiveInt(image, "width", "image");
  cam.height = positiveInt(image, "height", "image");

  const YAML::Node in = mapKey(root, "intrinsics", "");
  checkKeys(in, "intrinsics", {"fx", "fy", "cx", "cy", "skew"});
  cam.fx = number(in, "fx", "intrinsics", true);
  cam.fy = number(in, "fy", "intrinsics", true);
  cam.cx = number(in, "cx", "intrinsics", true);
  cam.cy = number(in, "cy", "intrinsics", true);
  cam.skew = number(in, "skew", "intrinsics", false);

  if (root["distortion"]) {
    const YAML::Node d = mapKey(root, "distortion", "");
    checkKeys(d, "distortion", {"k1", "k2", "p1", "p2", "k3"});
    cam.k1 = number(d, "k1", "distortion", false);
    cam.k2 = number(d, "k2", "distortion", false);
    cam.p1 = number(d, "p1", "distortion", false);
    cam.p2 = number(d, "p2", "distortion", false);
    cam.k3 = number(d, "k3", "distortion", false);
  }

  const YAML::Node T = mapKey(root, "T_cam_lidar", "");
  checkKeys(T, "T_cam_lidar", {"rotation", "quaternion", "translation"});
  const bool has_r = static_cast<bool>(T["rotation"]), has_q = static_cast<bool>(T["quaternion"]);
  if (has_r == has_q)
    throw ParseError{has_r ? "T_cam_lidar: give rotation or quaternion, not both"
                           : "missing key T_cam_lidar.rotation (or T_cam_lidar.quaternion)"};
  if (has_r) {
    const std::vector<double> r = numbers(T["rotation"], 9, "T_cam_lidar.rotation");
    for (int i = 0; i < 9; ++i) cam.R_cam_lidar(i / 3, i % 3) = r[i];
    checkRotation(cam.R_cam_lidar, 1e-6, "T_cam_lidar.rotation");
  } else {
    const YAML::Node q = mapKey(T, "quaternion", "T_cam_lidar");
    checkKeys(q, "T_cam_lidar.quaternion", {"w", "x", "y", "z"});
    const std::string c = "T_cam_lidar.quaternion";
    cam.R_cam_lidar = quaternionRotation(number(q, "w", c, true), number(q, "x", c, true),
                                         number(q, "y", c, true), number(q, "z", c, true), c);
  }
  if (!T["translation"]) throw ParseError{"missing key T_cam_lidar.translation"};
  const std::vector<double> t = numbers(T["translation"], 3, "T_cam_lidar.translation");
  cam.t_cam_lidar = Eigen::Vector3d(t[0], t[1], t[2]);

  if (root["projection"]) {
    const std::vector<double> p = numbers(root["projection"], 12, "projection");
    Eigen::Matrix<double, 3, 4> P;
    for (int i = 0; i < 12; ++i) P(i / 4, i % 4) = p[i];
    if (!nonSingular(P.leftCols<3>()))
      throw ParseError{"projection: its left 3x3 is singular (not a camera projection)"};
    cam.P = P;
  }
  validated(cam);
  return cam;
}

/// Parses `path` as YAML (io::loadYaml: duplicate keys, alias bombs and deep nesting refused).
/// `final_newline`: the text must end with a newline (terramap's own files always do).
YAML::Node loadYamlFile(const std::string& path, bool final_newline = false) {
  const std::string text = readTextFile(path);
  try {
    if (final_newline) requireFinalNewline(text);
  } catch (const ParseError& e) {
    throw FileError(path, oneLine(e.what));
  }
  return loadYaml(text, path);
}

}  // namespace

namespace {

/// The "KEY: numbers" lines of a KITTI calibration file (a duplicated key refused).
std::map<std::string, std::vector<std::string>> kittiKeys(const std::string& text) {
  requireFinalNewline(text);
  std::map<std::string, std::vector<std::string>> keys;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;  // blank or foreign line
    std::istringstream toks(line.substr(colon + 1));
    std::vector<std::string> v;
    std::string tok;
    while (toks >> tok) v.push_back(tok);
    std::string key = line.substr(0, colon);
    while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
    if (keys.count(key)) throw ParseError{"duplicate key " + key};
    keys[key] = std::move(v);
  }
  return keys;
}

/// P = P2 * R0 * Tr, checked (`tr_name` names Tr in messages).
CameraModel kittiModel(const std::vector<double>& p2, const std::vector<double>* r0, const std::vector<double>& tr,
                       const std::string& tr_name, int width, int height) {
  Eigen::Matrix<double, 3, 4> P2;
  Eigen::Matrix4d R0 = Eigen::Matrix4d::Identity(), Tr = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 12; ++i) P2(i / 4, i % 4) = p2[i];
  if (r0)
    for (int i = 0; i < 9; ++i) R0(i / 3, i % 3) = (*r0)[i];
  for (int i = 0; i < 12; ++i) Tr(i / 4, i % 4) = tr[i];
  if (!(P2(0, 0) > 0) || !(P2(1, 1) > 0))
    throw ParseError{"P2: the focal lengths P2[0][0] = " + fmt(P2(0, 0)) + " and P2[1][1] = " + fmt(P2(1, 1)) +
                     " must be positive"};
  if (!nonSingular(P2.leftCols<3>()))
    throw ParseError{"P2: its left 3x3 is singular (not a camera projection)"};
  // KITTI prints 7 significant digits: its rotations are orthonormal to about 1e-7.
  if (r0) checkRotation(R0.topLeftCorner<3, 3>(), 1e-5, "R0_rect");
  checkRotation(Tr.topLeftCorner<3, 3>(), 1e-5, tr_name + " (its left 3x3)");
  CameraModel cam;
  cam.width = width;
  cam.height = height;
  cam.fx = P2(0, 0);
  cam.fy = P2(1, 1);
  cam.cx = P2(0, 2);
  cam.cy = P2(1, 2);
  cam.P = P2 * R0 * Tr;
  validated(cam);
  return cam;
}

}  // namespace

CameraModel readKittiCalib(const std::string& path, int width, int height) {
  const std::string text = readTextFile(path);
  try {
    const auto keys = kittiKeys(text);
    const std::vector<double> p2 = kittiKey(keys, "P2", 12);
    const std::vector<double> r0 = kittiKey(keys, "R0_rect", 9);
    const std::vector<double> tr = kittiKey(keys, "Tr_velo_to_cam", 12);
    return kittiModel(p2, &r0, tr, "Tr_velo_to_cam", width, height);
  } catch (const ParseError& e) {
    throw FileError(path, oneLine(e.what));
  }
}

CameraModel readKittiOdometryCalib(const std::string& path, int width, int height) {
  const std::string text = readTextFile(path);
  try {
    const auto keys = kittiKeys(text);
    const std::vector<double> p2 = kittiKey(keys, "P2", 12);
    const std::vector<double> tr = kittiKey(keys, "Tr", 12);
    return kittiModel(p2, nullptr, tr, "Tr", width, height);
  } catch (const ParseError& e) {
    throw FileError(path, oneLine(e.what));
  }
}

CameraModel readKittiCalibAnyStyle(const std::string& path, int width, int height) {
  const std::string text = readTextFile(path);
  bool object = false, odometry = false;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    object = object || line.rfind("Tr_velo_to_cam:", 0) == 0 || line.rfind("R0_rect:", 0) == 0;
    odometry = odometry || line.rfind("Tr:", 0) == 0;
  }
  return odometry && !object ? readKittiOdometryCalib(path, width, height) : readKittiCalib(path, width, height);
}

CameraModel readCalibrationYaml(const std::string& path) {
  const YAML::Node root = loadYamlFile(path, true);
  try {
    return parseCalibrationYaml(root);
  } catch (const ParseError& e) {
    throw FileError(path, oneLine(e.what));
  } catch (const YAML::Exception& e) {
    throw FileError(path, "YAML: " + oneLine(e.what()));
  }
}

void writeCalibrationYaml(const std::string& path, const CameraModel& c) {
  try {
    c.validate();
  } catch (const Error& e) {
    throw FileError(path, e.what());
  }
  std::ostringstream o;
  o << "terramap_calibration: 1\n";
  o << "image: {width: " << c.width << ", height: " << c.height << "}\n";
  o << "intrinsics: {fx: " << fmt(c.fx) << ", fy: " << fmt(c.fy) << ", cx: " << fmt(c.cx)
    << ", cy: " << fmt(c.cy) << ", skew: " << fmt(c.skew) << "}\n";
  o << "distortion: {k1: " << fmt(c.k1) << ", k2: " << fmt(c.k2) << ", p1: " << fmt(c.p1)
    << ", p2: " << fmt(c.p2) << ", k3: " << fmt(c.k3) << "}\n";
  o << "T_cam_lidar:  # maps LIDAR points into the camera frame: M_C = R M_L + t\n";
  o << "  rotation: [";
  for (int i = 0; i < 9; ++i) o << (i ? ", " : "") << fmt(c.R_cam_lidar(i / 3, i % 3));
  o << "]\n  translation: [" << fmt(c.t_cam_lidar.x()) << ", " << fmt(c.t_cam_lidar.y()) << ", "
    << fmt(c.t_cam_lidar.z()) << "]\n";
  if (c.P) {
    o << "projection: [";
    for (int i = 0; i < 12; ++i) o << (i ? ", " : "") << fmt((*c.P)(i / 4, i % 4));
    o << "]\n";
  }
  writeTextFile(path, o.str());
}

CameraModel calibrationFromRellis(const std::string& camera_info_path,
                                  const std::string& transforms_yaml_path, int width, int height,
                                  double k1, double k2, double p1, double p2, double k3) {
  CameraModel cam;
  {
    std::istringstream in(readTextFile(camera_info_path));
    std::vector<double> v;
    std::string tok;
    while (in >> tok) {
      double d = 0;
      if (!parseDouble(tok, d))
        throw FileError(camera_info_path, "bad number " + oneLine(describeBadNumber(tok)) + " (expected fx fy cx cy)");
      v.push_back(d);
    }
    if (v.size() != 4)
      throw FileError(camera_info_path,
                      "expected 4 numbers (fx fy cx cy), got " + std::to_string(v.size()));
    cam.fx = v[0];
    cam.fy = v[1];
    cam.cx = v[2];
    cam.cy = v[3];
  }
  cam.width = width;
  cam.height = height;
  cam.k1 = k1;
  cam.k2 = k2;
  cam.p1 = p1;
  cam.p2 = p2;
  cam.k3 = k3;
  const YAML::Node root = loadYamlFile(transforms_yaml_path);
  try {
    const std::string key = "os1_cloud_node-pylon_camera_node";
    if (!root.IsMap()) throw ParseError{"expected a YAML map"};
    const YAML::Node pose = mapKey(root, key, "");
    const YAML::Node q = mapKey(pose, "q", key);
    const YAML::Node t = mapKey(pose, "t", key);
    const std::string qc = key + ".q", tc = key + ".t";
    // Camera pose in the LIDAR frame: M_L = R M_C + t.
    const Eigen::Matrix3d R = quaternionRotation(number(q, "w", qc, true), number(q, "x", qc, true),
                                                 number(q, "y", qc, true), number(q, "z", qc, true),
                                                 qc);
    const Eigen::Vector3d tl(number(t, "x", tc, true), number(t, "y", tc, true),
                             number(t, "z", tc, true));
    // Inverted: M_C = R^T M_L - R^T t.
    cam.R_cam_lidar = R.transpose();
    cam.t_cam_lidar = -(R.transpose() * tl);
    validated(cam);
  } catch (const ParseError& e) {
    throw FileError(transforms_yaml_path, oneLine(e.what));
  } catch (const YAML::Exception& e) {
    throw FileError(transforms_yaml_path, "YAML: " + oneLine(e.what()));
  }
  return cam;
}

CameraModel readCalibrationFile(const std::string& path, int width, int height) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".yaml" || ext == ".yml") return readCalibrationYaml(path);
  if (ext == ".txt") return readKittiCalib(path, width, height);
  throw FileError(path, "unknown calibration type (expected .yaml, .yml or KITTI .txt)");
}

}  // namespace terramap::io
