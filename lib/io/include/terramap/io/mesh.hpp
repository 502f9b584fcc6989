#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "terramap/core/types.hpp"

namespace terramap::io {

/// Writes a triangle mesh as binary little-endian PLY (float x y z per vertex, uchar-count
/// uint32 indices per face), atomically. Coordinates local; `origin` goes into a comment.
void writeMeshPly(const std::string& path, const std::vector<Point>& vertices,
                  const std::vector<std::array<uint32_t, 3>>& triangles,
                  const Eigen::Vector3d& origin = Eigen::Vector3d::Zero());

}  // namespace terramap::io
