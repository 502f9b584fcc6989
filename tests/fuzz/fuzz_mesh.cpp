// libFuzzer harness: PLY triangle meshes (the TIN that `terramap ground --tin` writes and
// `terramap view` reads) through terramap::io::readMeshPly, and io::plyHasFaces (documented
// never to throw; it must say true for every mesh readMeshPly accepts).
#include <cmath>

#include "fuzz_util.hpp"
#include "terramap/io/mesh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace terramap;
  const std::string path = fuzz::writeInput(data, size, ".ply");
  const bool has_faces = io::plyHasFaces(path);  // any exception escapes: it must not throw
  fuzz::run([&] {
    const io::Mesh m = io::readMeshPly(path);
    fuzz::expect(!m.triangles.empty(), "readMeshPly returned no triangle");
    fuzz::expect(has_faces, "plyHasFaces is false for a mesh readMeshPly accepts");
    fuzz::expect(m.origin.allFinite(), "readMeshPly returned a non-finite origin");
    for (const Point& p : m.vertices)
      fuzz::expect(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z),
                   "readMeshPly returned a non-finite vertex");
    for (const auto& t : m.triangles)
      for (const uint32_t k : t) fuzz::expect(k < m.vertices.size(), "readMeshPly returned an index out of range");
  });
  return 0;
}
