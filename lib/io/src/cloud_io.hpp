#pragma once
// Internal: the strict PCD / PLY reader of terramap (cloud_io.cpp; no PCL).
// Every function throws terramap::FileError("<path>: <problem>") on failure: a header that is not
// well formed, a declared size that the file cannot hold (checked before anything is allocated,
// with overflow-checked arithmetic), a value that is not a number of its field's type, and any
// data beyond the declared points or elements.
#include <cstdint>
#include <string>
#include <vector>

namespace terramap::io::detail {

/// Throws FileError unless `path` is an existing, readable regular file; returns its size in
/// bytes. (Defined in io.cpp.)
uint64_t checkReadable(const std::string& path);

/// Writes `size` bytes to `path` atomically (a temporary beside it, renamed on success). A failed
/// write or close throws FileError(path, "write error: <strerror>") (a full disk: "No space left
/// on device"), the temporary removed. (Defined in io.cpp.)
void writeFileAtomically(const std::string& path, const void* data, size_t size);

/// x, y, z (and intensity when present) of a .pcd / .ply file, in point order, as stored
/// (float32 and float64 fields both converted exactly to double).
struct RawCloud {
  std::vector<double> x, y, z;
  std::vector<float> intensity;  ///< empty when the file has no intensity field
  bool has_intensity = false;
  std::vector<std::string> field_names;  ///< every field of the file, in file order
  uint64_t rows = 1;  ///< an organised cloud's rows (PCD HEIGHT, PLY range grid num_rows), else 1
  size_t size() const { return x.size(); }
};

/// Reads a .pcd (ascii / binary / binary_compressed) or .ply (ascii / binary little or big
/// endian) file, chosen by `ext` ("pcd" or "ply", lowercase). Throws when x/y/z are missing and
/// on any malformed, truncated or oversized data. Zero points is not checked here.
RawCloud readPclFile(const std::string& path, const std::string& ext);

/// One scalar field converted to uint32 (integer types; float types holding integer values).
/// Throws when the field is absent (naming the fields present) or a value is not a uint32.
std::vector<uint32_t> readPclField(const std::string& path, const std::string& ext,
                                   const std::string& field);

/// x, y, z as float32, 3 values a point (x0 y0 z0 x1 ...). Float32 fields are copied bit for bit;
/// other types are converted to float.
std::vector<float> readPclXyzFloat(const std::string& path, const std::string& ext);

/// One scalar field of any type converted to double (int64 / uint64 values beyond 2^53 are
/// rounded). Throws when the field is absent or not a scalar (count 1, not a PLY list).
std::vector<double> readCloudFieldAsDouble(const std::string& path, const std::string& ext,
                                           const std::string& field);

}  // namespace terramap::io::detail
