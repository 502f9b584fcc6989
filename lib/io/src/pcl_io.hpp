#pragma once
// Internal: the PCD / PLY readers backed by PCL. No PCL header here: only pcl_io.cpp sees PCL.
// Every function throws terramap::FileError("<path>: <problem>") on failure.
#include <cstdint>
#include <string>
#include <vector>

namespace terramap::io::detail {

/// Throws FileError unless `path` is an existing, readable regular file; returns its size in
/// bytes. (Defined in io.cpp.)
uint64_t checkReadable(const std::string& path);

/// x, y, z (and intensity when present) of a .pcd / .ply file, in point order, as stored
/// (float32 and float64 fields both converted exactly to double).
struct RawCloud {
  std::vector<double> x, y, z;
  std::vector<float> intensity;  ///< empty when the file has no intensity field
  bool has_intensity = false;
  std::vector<std::string> field_names;  ///< every field of the file, in file order
  size_t size() const { return x.size(); }
};

/// Reads a .pcd (ascii / binary / binary_compressed) or .ply (ascii / binary) file, chosen by
/// `ext` ("pcd" or "ply", lowercase). Throws when x/y/z are missing, on truncated data and on
/// PCL read failures. Zero points is not checked here.
RawCloud readPclFile(const std::string& path, const std::string& ext);

/// One scalar field converted to uint32 (integer types; float types holding integer values).
/// Throws when the field is absent (naming the fields present) or a value is not a uint32.
std::vector<uint32_t> readPclField(const std::string& path, const std::string& ext,
                                   const std::string& field);

/// x, y, z as float32, 3 values a point (x0 y0 z0 x1 ...). Float32 fields are copied bit for bit;
/// other types are converted to float.
std::vector<float> readPclXyzFloat(const std::string& path, const std::string& ext);

}  // namespace terramap::io::detail
