#pragma once
// An organised pcl::PointXYZRGB cloud of a colour + depth image pair, as an RGB-D driver gives it.
#include <memory>

#include <opencv2/core.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "terramap/geometry/pinhole.hpp"

namespace terramap::testing {

inline pcl::PointCloud<pcl::PointXYZRGB>::Ptr organisedCloud(const cv::Mat& color, const cv::Mat& depth,
                                                            const PinholeIntrinsics& K) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>(K.width, K.height);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      pcl::PointXYZRGB& p = cloud->at(u, v);
      const float z = depth.at<float>(v, u);
      p.x = static_cast<float>((u - K.cx) / K.fx * z);
      p.y = static_cast<float>((v - K.cy) / K.fy * z);
      p.z = z;
      const cv::Vec3b c = color.at<cv::Vec3b>(v, u);
      p.b = c[0];
      p.g = c[1];
      p.r = c[2];
    }
  return cloud;
}

}  // namespace terramap::testing
