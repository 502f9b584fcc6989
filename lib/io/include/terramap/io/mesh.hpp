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

/// A triangle mesh as readMeshPly() returns it: local vertex coordinates (world = local +
/// origin; intensity unused, 0) and vertex-index triangles.
struct Mesh {
  std::vector<Point> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< from a "comment origin X Y Z" line
};

/// Reads a PLY triangle mesh: the layout writeMeshPly() writes, and more generally ascii or
/// binary (little / big endian) PLY with a vertex element holding x y z (any numeric type; other
/// properties skipped) and a face element whose first list property (uchar/ushort/uint count,
/// any integer index type) holds the vertex indices; polygons of more than 3 vertices are split
/// into a triangle fan. Other elements are skipped when their size is known (binary: no list
/// properties). Throws FileError("<path>: <problem>") on: unreadable file, not PLY, no vertex
/// element or no x/y/z, no face element or zero faces (a point cloud, not a mesh), a face with
/// fewer than 3 vertices, an index out of range, a non-finite coordinate, counts that the file
/// size cannot hold, truncated data, bad numbers (strict, terramap/core/parse.hpp).
Mesh readMeshPly(const std::string& path);

/// True when `path` is a PLY file whose header declares a face element with at least one face
/// (a mesh rather than a point cloud). False for anything else, unreadable files included.
bool plyHasFaces(const std::string& path);

}  // namespace terramap::io
