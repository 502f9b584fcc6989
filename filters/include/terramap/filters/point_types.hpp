#pragma once
// The PCL point types the plugins are instantiated for in the library: X(type) for each. For
// another type with x, y, z, include the plugin's impl/ header and instantiate it yourself.
#include <pcl/point_types.h>

#define TERRAMAP_PCL_POINT_TYPES(X)                                                             \
  X(pcl::PointXYZ) X(pcl::PointXYZI) X(pcl::PointXYZL) X(pcl::PointXYZRGB) X(pcl::PointXYZRGBA) \
  X(pcl::PointXYZRGBL) X(pcl::PointXYZINormal) X(pcl::PointNormal)
