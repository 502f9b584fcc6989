// RgbdIcp: organised PointXYZRGB clouds -> colour + depth images -> terramap::alignRgbdPair.
#include "terramap/registration/rgbd_icp.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "terramap/core/error.hpp"

namespace terramap {

namespace {

void toImages(const RgbdIcp::PointCloud& cloud, const PinholeIntrinsics& k, const char* what,
              cv::Mat& color, cv::Mat& depth) {
  require(cloud.isOrganized() && static_cast<int>(cloud.width) == k.width &&
              static_cast<int>(cloud.height) == k.height,
          std::string("RgbdIcp: the ") + what + " cloud must be organised " + std::to_string(k.width) +
              "x" + std::to_string(k.height) + " (got " + std::to_string(cloud.width) + "x" +
              std::to_string(cloud.height) + ")");
  color.create(k.height, k.width, CV_8UC3);
  depth.create(k.height, k.width, CV_32F);
  for (int r = 0; r < k.height; ++r) {
    cv::Vec3b* c = color.ptr<cv::Vec3b>(r);
    float* d = depth.ptr<float>(r);
    for (int x = 0; x < k.width; ++x) {
      const pcl::PointXYZRGB& p = cloud.at(x, r);
      c[x] = cv::Vec3b(p.b, p.g, p.r);
      d[x] = (std::isfinite(p.z) && p.z > 0) ? p.z : 0.f;
    }
  }
}

}  // namespace

void RgbdIcp::align(PointCloud& output, const Eigen::Matrix4f& guess) {
  estimate(guess);
  // Output: the source moved into the target frame (pcl::Registration semantics).
  output = *source_;
  transform(output);
}

void RgbdIcp::estimate(const Eigen::Matrix4f& guess) {
  require(source_ != nullptr && target_ != nullptr, "RgbdIcp: set the source and target clouds before align()");
  cv::Mat sc, sd, tc, td;
  toImages(*source_, intrinsics_, "source", sc, sd);
  toImages(*target_, intrinsics_, "target", tc, td);
  Eigen::Isometry3d g = Eigen::Isometry3d::Identity();
  g.matrix() = guess.cast<double>();
  g.makeAffine();
  result_ = alignRgbdPair(sc, sd, tc, td, intrinsics_, g, params_);
  final_ = result_.T_target_source.matrix().cast<float>();
}

void RgbdIcp::transform(PointCloud& output) const {
  const Eigen::Matrix3f R = final_.topLeftCorner<3, 3>();
  const Eigen::Vector3f t = final_.topRightCorner<3, 1>();
  for (auto& p : output.points) {
    if (!std::isfinite(p.z)) continue;
    p.getVector3fMap() = R * p.getVector3fMap() + t;
  }
}

double RgbdIcp::getFitnessScore() const {
  if (result_.status == Status::kNotRun) return std::numeric_limits<double>::max();
  return result_.dense_rms_m * result_.dense_rms_m;
}

}  // namespace terramap
