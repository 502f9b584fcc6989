// pcl_rgbd_registration RGBD_DIR: the frames of an RGB-D folder (TUM, Redwood / ICL-NUIM with
// camera.json) as organised pcl::PointCloud<pcl::PointXYZRGB> clouds, as an RGB-D driver gives
// them, registered pairwise by a loop written for any pcl::Registration; here terramap's RGB-D
// ICP (Yi, Song & Cho 2014 Algorithm 3), terramap::RgbdRegistration. Prints each pair's motion
// and, when the folder has a truth trajectory (Redwood odometry.log), its error against it.
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "terramap/io/frame_source.hpp"
#include "terramap/io/rgbd_sequence.hpp"
#include "terramap/io/trajectory.hpp"
#include "terramap/registration/rgbd_registration.hpp"

using Cloud = pcl::PointCloud<pcl::PointXYZRGB>;

/// An organised cloud of the frame: the pixel (u, v) is point (u, v); no depth: NaN.
Cloud::Ptr toCloud(const terramap::io::Frame& f, const terramap::PinholeIntrinsics& K) {
  auto cloud = std::make_shared<Cloud>(uint32_t(K.width), uint32_t(K.height));
  cloud->is_dense = false;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      pcl::PointXYZRGB& p = cloud->at(u, v);
      const float z = f.depth.at<float>(v, u);
      const cv::Vec3b c = f.image.at<cv::Vec3b>(v, u);
      p.b = c[0], p.g = c[1], p.r = c[2];
      if (z > 0) {
        p.x = float((u - K.cx) / K.fx * z), p.y = float((v - K.cy) / K.fy * z), p.z = z;
      } else {
        p.x = p.y = p.z = std::numeric_limits<float>::quiet_NaN();
      }
    }
  return cloud;
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: pcl_rgbd_registration RGBD_DIR\n");
    return 2;
  }
  try {
    const terramap::io::RgbdSequence seq = terramap::io::openRgbdSequence(argv[1]);
    if (!seq.intrinsics) {
      std::fprintf(stderr, "pcl_rgbd_registration: %s has no camera.json\n", argv[1]);
      return 1;
    }
    const terramap::PinholeIntrinsics K = *seq.intrinsics;
    std::vector<Eigen::Isometry3d> truth;
    if (!seq.truth.empty())
      for (const terramap::io::StampedPose& p : terramap::io::readTrajectory(seq.truth)) truth.push_back(p.T_world_cam);

    // Any pcl::Registration<PointXYZRGB, PointXYZRGB> fits here (pcl::IterativeClosestPoint, ...).
    pcl::Registration<pcl::PointXYZRGB, pcl::PointXYZRGB>::Ptr reg = std::make_shared<terramap::RgbdRegistration>(K);
    std::printf("registration: %s, %zu frames %dx%d\n", reg->getClassName().c_str(), seq.frames.size(), K.width,
                K.height);
    auto source = terramap::io::openRgbdSource(seq, K.width, K.height);
    terramap::io::Frame frame;
    Cloud::Ptr previous;
    Cloud aligned;
    int converged = 0, pairs = 0;
    while (source->next(frame)) {
      Cloud::Ptr current = toCloud(frame, K);
      if (previous) {
        // T_previous_current: the current frame's points in the previous frame's camera.
        reg->setInputSource(current);
        reg->setInputTarget(previous);
        reg->align(aligned);
        ++pairs;
        converged += reg->hasConverged();
        const Eigen::Matrix4f T = reg->getFinalTransformation();
        const double angle = Eigen::AngleAxisf(Eigen::Matrix3f(T.topLeftCorner<3, 3>())).angle() * 180.0 / M_PI;
        std::printf("pair %zu-%zu: %s, moved %.4f m, turned %.3f deg, fitness %.2e m^2", frame.index - 1, frame.index,
                    reg->hasConverged() ? "converged" : "NOT converged", double(T.topRightCorner<3, 1>().norm()), angle,
                    reg->getFitnessScore(0.05 * 0.05));
        if (truth.size() > frame.index) {
          const Eigen::Isometry3d rel = truth[frame.index - 1].inverse() * truth[frame.index];
          const double err = (rel.translation() - T.topRightCorner<3, 1>().cast<double>()).norm();
          std::printf(", error against the truth %.4f m", err);
        }
        std::printf("\n");
      }
      previous = current;
    }
    std::printf("converged: %d of %d pairs\n", converged, pairs);
    return converged == pairs ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pcl_rgbd_registration: %s\n", e.what());
    return 1;
  }
}
