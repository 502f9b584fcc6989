#include "terramap/io/mesh.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "terramap/core/error.hpp"
#include "terramap/io/io.hpp"

namespace terramap::io {

void writeMeshPly(const std::string& path, const std::vector<Point>& vertices,
                  const std::vector<std::array<uint32_t, 3>>& triangles, const Eigen::Vector3d& origin) {
  AtomicFile f(path);
  {
    std::ofstream out(f.tmpPath(), std::ios::binary);
    if (!out) throw FileError(path, "cannot open for writing");
    char org[128];
    std::snprintf(org, sizeof(org), "%.17g %.17g %.17g", origin.x(), origin.y(), origin.z());
    out << "ply\nformat binary_little_endian 1.0\ncomment terramap TIN\ncomment origin " << org
        << "\nelement vertex " << vertices.size()
        << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << triangles.size()
        << "\nproperty list uchar uint vertex_indices\nend_header\n";
    for (const Point& p : vertices) {
      const float v[3] = {p.x, p.y, p.z};
      out.write(reinterpret_cast<const char*>(v), sizeof(v));
    }
    for (const auto& t : triangles) {
      const unsigned char n = 3;
      out.write(reinterpret_cast<const char*>(&n), 1);
      out.write(reinterpret_cast<const char*>(t.data()), 12);
    }
    if (!out.good()) throw FileError(path, "write failed");
  }
  f.commit();
}

}  // namespace terramap::io
