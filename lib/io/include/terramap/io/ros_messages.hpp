#pragma once
// ROS 1 messages decoded from their serialized bytes (a bag's message data, io::Ros1Bag): so far
// sensor_msgs/PointCloud2 as a Scan. The serialization is ROS 1's: little-endian lengths, strings
// and arrays as a uint32 count then their items, no alignment.
#include <cstddef>
#include <cstdint>
#include <string>

#include "terramap/core/types.hpp"

namespace terramap::io {

struct PointCloud2Info {
  uint64_t stamp_ns = 0;       ///< header.stamp
  std::string frame_id;
  uint32_t width = 0, height = 0, point_step = 0, row_step = 0;
  bool big_endian = false, dense = false;
  std::string intensity_field;  ///< the field read as intensity ("" when none: intensity, i, reflectivity)
};

/// A sensor_msgs/PointCloud2 as a Scan: x, y, z as float32 or float64 (either endianness),
/// intensity from a field named intensity, i or reflectivity (any numeric type) when there is one;
/// an organised cloud keeps its rows (Scan::rows = height); a point whose x, y or z is not finite
/// (is_dense false) stays as an invalid point, as the file readers keep them. float64 coordinates
/// are shifted as readScan() shifts a file's (scanFromDoubles). Throws terramap::Error ("PointCloud2:
/// ...") on a message cut short, point_step x width x height or row_step x height not matching its
/// data, a field outside point_step, or no x, y, z of a float type.
Scan decodePointCloud2(const uint8_t* data, size_t size, PointCloud2Info* info = nullptr);

}  // namespace terramap::io
