#pragma once
// Coloured, labelled point clouds (the 3D semantic map of Yi, Song & Cho 2014 sec. 5.3): a plain
// point struct (io does not depend on lib/mapping) and a writer / reader by extension.
#include <cstdint>
#include <string>
#include <vector>

namespace terramap::io {

struct ColorLabelPoint {
  float x = 0, y = 0, z = 0;    ///< m
  uint8_t r = 0, g = 0, b = 0;  ///< colour
  uint32_t label = 0;           ///< class id
};

/// Writes `points` by extension (any case), atomically (a temporary file renamed onto `path`):
///  - `.ply`: binary little endian, `element vertex N` with float x y z, uchar red green blue,
///    uint label (19 bytes a point);
///  - `.pcd`: binary PCD v0.7 in PCL's PointXYZRGBL layout, FIELDS x y z rgb label, SIZE 4 4 4 4 4,
///    TYPE F F F U U, rgb = 0xFF << 24 | r << 16 | g << 8 | b (pcl::io::loadPCDFile reads it).
/// Zero points give a valid empty file. Throws FileError("<path>: ...") on another extension or a
/// write failure (the target is then untouched).
void writeColorLabelCloud(const std::string& path, const std::vector<ColorLabelPoint>& points);

/// Reads a `.ply` (x y z, red green blue, label optional: 0) or `.pcd` (x y z, rgb or rgba,
/// label optional) cloud, e.g. one written by writeColorLabelCloud(). Throws FileError (also on zero
/// points, as readScan()).
std::vector<ColorLabelPoint> readColorLabelCloud(const std::string& path);

}  // namespace terramap::io
