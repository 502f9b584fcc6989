#pragma once
// The PCL point types the PCL plugins (filters/, features/) are instantiated for in the library:
// X(type) for each. Only names: this header includes no PCL (core stays PCL-free); the plugin
// headers that expand it include <pcl/point_types.h>. For another type with x, y, z, include the
// plugin's impl/ header and instantiate it yourself.

#define TERRAMAP_PCL_POINT_TYPES(X)                                                             \
  X(pcl::PointXYZ) X(pcl::PointXYZI) X(pcl::PointXYZL) X(pcl::PointXYZRGB) X(pcl::PointXYZRGBA) \
  X(pcl::PointXYZRGBL) X(pcl::PointXYZINormal) X(pcl::PointNormal)
