// LIDAR-to-camera projection, Zhou et al. 2012 §4 eq. (1)-(5). See camera.hpp.
#include "terramap/geometry/camera.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <string>

#include "terramap/core/error.hpp"
#include "terramap/geometry/pinhole.hpp"

namespace terramap {

namespace {

bool finite(double v) { return std::isfinite(v); }

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

void PinholeIntrinsics::validate() const {
  for (double v : {fx, fy, cx, cy}) require(finite(v), "intrinsics: fx, fy, cx, cy must be finite");
  require(fx > 0 && fy > 0, "intrinsics: focal lengths fx, fy must be positive, got " + num(fx) + ", " + num(fy));
  require(width > 0 && height > 0, "intrinsics: image size must be positive, got " + std::to_string(width) +
                                       "x" + std::to_string(height));
  require(cx >= 0 && cx <= width && cy >= 0 && cy <= height,
          "intrinsics: the principal point (" + num(cx) + ", " + num(cy) + ") is outside the " +
              std::to_string(width) + "x" + std::to_string(height) + " image");
}

void CameraModel::validate() const {
  require(width > 0 && height > 0, "camera: image size must be positive, got " +
                                       std::to_string(width) + "x" + std::to_string(height));
  for (double v : {fx, fy, cx, cy, skew, k1, k2, k3, p1, p2})
    require(finite(v), "camera: intrinsics and distortion must be finite");
  require(fx > 0 && fy > 0, "camera: focal lengths fx, fy must be positive");
  require(R_cam_lidar.allFinite() && t_cam_lidar.allFinite(),
          "camera: R_cam_lidar and t_cam_lidar must be finite");
  const double ortho = (R_cam_lidar.transpose() * R_cam_lidar - Eigen::Matrix3d::Identity())
                           .cwiseAbs()
                           .maxCoeff();
  require(ortho <= 1e-6, "camera: R_cam_lidar is not orthonormal (|R^T R - I| = " +
                             std::to_string(ortho) + ")");
  require(std::abs(R_cam_lidar.determinant() - 1.0) <= 1e-6,
          "camera: R_cam_lidar is a reflection (determinant -1)");
  require(cx >= 0 && cx <= width && cy >= 0 && cy <= height,
          "camera: the principal point (cx, cy) = (" + num(cx) + ", " + num(cy) + ") is outside the " +
              std::to_string(width) + "x" + std::to_string(height) +
              " image (a calibration for another image size?)");
  if (P) {
    require(P->allFinite(), "camera: projection matrix P must be finite");
    // A singular left 3x3 maps every point onto one image line or point (or none in front).
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(P->leftCols<3>());
    const Eigen::Vector3d sv = svd.singularValues();
    require(sv(0) > 0 && sv(2) > 1e-9 * sv(0),
            "camera: the left 3x3 of the projection matrix P is singular (not a camera)");
  }
}

bool CameraModel::project(const Eigen::Vector3d& p_lidar, Eigen::Vector2d& pixel,
                          double& depth) const {
  if (P) {
    // KITTI rectified projection: [u w, v w, w]^T = P [M_L; 1].
    const Eigen::Vector3d h = (*P) * p_lidar.homogeneous();
    depth = h.z();
    if (!(depth > 1e-6) || !h.allFinite()) return false;
    pixel = h.head<2>() / depth;
    return true;
  }
  // Eq. (2): M_C = R M_L + T.
  const Eigen::Vector3d mc = R_cam_lidar * p_lidar + t_cam_lidar;
  depth = mc.z();
  if (!(depth > 1e-6) || !mc.allFinite()) return false;
  // Eq. (3): normalised pinhole coordinates.
  const double x = mc.x() / depth, y = mc.y() / depth;
  // Eq. (4): radial distortion (1 + k1 r^2 + k2 r^4 + k3 r^6) plus the tangential vector dx
  // (the paper sets dx = 0; OpenCV plumb-bob: dx = [2 p1 x y + p2 (r^2 + 2 x^2),
  //                                                  p1 (r^2 + 2 y^2) + 2 p2 x y]).
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  // Eq. (5): [c r 1]^T = A [xd yd 1]^T, A = [[alpha gamma u0], [0 beta v0], [0 0 1]].
  pixel.x() = fx * xd + skew * yd + cx;
  pixel.y() = fy * yd + cy;
  return true;
}

bool horizonLine(const CameraModel& camera, const Eigen::Vector3d& normal, Eigen::Vector3d& line) {
  if (!(normal.norm() > 0) || !normal.allFinite()) return false;
  Eigen::Matrix3d M;
  if (camera.P) {
    M = camera.P->leftCols<3>();
  } else {
    Eigen::Matrix3d A;
    A << camera.fx, camera.skew, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1;
    M = A * camera.R_cam_lidar;
  }
  if (std::abs(M.determinant()) < 1e-12) return false;
  // A direction d of the plane (n . d = 0) images to the vanishing point M d; the line l
  // through all of them satisfies l^T M d = 0 for every such d, so M^T l is parallel to n.
  const Eigen::Vector3d l = M.transpose().inverse() * normal;
  const double ab = l.head<2>().norm();
  if (!(ab > 1e-12 * l.norm()) || !l.allFinite()) return false;
  line = l / ab;
  return true;
}

Eigen::Vector3d tiltStagePoint(double d, double sigma, double theta) {
  // Eq. (1): M_L = [sin s, cos s cos t, cos s sin t]^T d.
  const double cs = std::cos(sigma);
  return Eigen::Vector3d(std::sin(sigma), cs * std::cos(theta), cs * std::sin(theta)) * d;
}

ProjectionResult projectScan(const Scan& scan, const CameraModel& camera) {
  camera.validate();
  ProjectionResult out;
  const double w = camera.width, h = camera.height;
  Eigen::Vector2d px;
  double depth = 0;
  for (size_t i = 0; i < scan.points.size(); ++i) {
    const Point& p = scan.points[i];
    if (isInvalid(p)) continue;
    const Eigen::Vector3d pl = Eigen::Vector3d(p.x, p.y, p.z) + scan.origin;
    if (!camera.project(pl, px, depth)) continue;
    if (!(px.x() >= 0.0 && px.x() < w && px.y() >= 0.0 && px.y() < h)) continue;
    out.point_index.push_back(static_cast<int32_t>(i));
    out.pixel.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
    out.depth.push_back(static_cast<float>(depth));
  }
  return out;
}

}  // namespace terramap
