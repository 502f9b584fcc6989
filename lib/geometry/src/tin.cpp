// The only translation unit that includes CGAL.
#include "terramap/geometry/tin.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Projection_traits_xy_3.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>

#include "terramap/core/error.hpp"

namespace terramap {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Gt = CGAL::Projection_traits_xy_3<K>;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<uint32_t, Gt>;
using Fb = CGAL::Triangulation_face_base_with_info_2<int32_t, Gt>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Delaunay = CGAL::Delaunay_triangulation_2<Gt, Tds>;
using P3 = K::Point_3;
}  // namespace

// Per finite face: barycentric map and plane, for a locate-free inside test and height.
struct FaceData {
  double ax, ay, m00, m01, m10, m11;  // (l1, l2) = M * (x - ax, y - ay)
  double pa, pb, pc;                  // z = pa * x + pb * y + pc (eq. 13-15)
  int32_t nb[3];                      // neighbour face ids (-1: infinite)
};

struct Tin::Impl {
  Delaunay dt;
  std::vector<Point> vertices;
  std::vector<FaceData> faces;
  std::vector<Delaunay::Face_handle> handles;
  mutable Delaunay::Face_handle hint;
  int32_t last = -1;  // face id of the last successful walk
};

Tin::Tin() : impl_(std::make_unique<Impl>()) {}
Tin::~Tin() = default;
Tin::Tin(Tin&&) noexcept = default;
Tin& Tin::operator=(Tin&&) noexcept = default;

void TinLabelParams::validate() const {
  require(std::isfinite(t1) && std::isfinite(t2) && t1 > t2,
          "TIN thresholds need T1 > T2 (got T1 " + std::to_string(t1) + " m, T2 " +
              std::to_string(t2) + " m)");
}

void Tin::build(const std::vector<Point>& vertices) {
  impl_ = std::make_unique<Impl>();
  // Vertices usually arrive in grid (row-major) order, already spatially coherent: insert them
  // one by one, each located from the face of the previous one, which is cheaper than CGAL's
  // Hilbert sort. Duplicate x-y positions keep the first vertex.
  Delaunay::Face_handle hint;
  for (size_t k = 0; k < vertices.size(); ++k) {
    const Point& v = vertices[k];
    const size_t before = impl_->dt.number_of_vertices();
    const auto vh = impl_->dt.insert(P3(v.x, v.y, v.z), hint);
    if (impl_->dt.number_of_vertices() > before) vh->info() = uint32_t(k);
    hint = vh->face();
  }
  impl_->vertices = vertices;
  impl_->hint = Delaunay::Face_handle();
  Delaunay& dt = impl_->dt;
  if (dt.dimension() < 2) return;
  for (auto f = dt.all_faces_begin(); f != dt.all_faces_end(); ++f) f->info() = -1;
  int32_t id = 0;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) f->info() = id++;
  impl_->faces.resize(size_t(id));
  impl_->handles.resize(size_t(id));
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    const P3& a = f->vertex(0)->point();
    const P3& b = f->vertex(1)->point();
    const P3& c = f->vertex(2)->point();
    FaceData& d = impl_->faces[size_t(f->info())];
    impl_->handles[size_t(f->info())] = f;
    const double ux = b.x() - a.x(), uy = b.y() - a.y(), uz = b.z() - a.z();
    const double vx = c.x() - a.x(), vy = c.y() - a.y(), vz = c.z() - a.z();
    const double det = ux * vy - uy * vx;  // > 0: CGAL faces are counter-clockwise
    d.ax = a.x();
    d.ay = a.y();
    d.m00 = vy / det;
    d.m01 = -vx / det;
    d.m10 = -uy / det;
    d.m11 = ux / det;
    // Eq. (13): n = (p2 - p1) x (p3 - p1) = (A, B, C); eq. (14) D = n . p1; eq. (15) solved for z.
    const double A = uy * vz - uz * vy, B = uz * vx - ux * vz, C = det;
    const double D = A * a.x() + B * a.y() + C * a.z();
    d.pa = -A / C;
    d.pb = -B / C;
    d.pc = D / C;
    for (int i = 0; i < 3; ++i) d.nb[i] = f->neighbor(i)->info();
  }
}

TinHeight Tin::height(float x, float y, float z, int32_t& slot) const {
  Impl& I = *impl_;
  if (!I.faces.empty()) {
    // Visibility walk over the face table from the cached face (or the last one found):
    // step across the edge the point lies most outside of, a few steps at most.
    int32_t f = slot >= 0 ? slot : I.last;
    if (f < 0) f = 0;
    for (int step = 0; step < 24; ++step) {
      const FaceData& d = I.faces[size_t(f)];
      const double dx = double(x) - d.ax, dy = double(y) - d.ay;
      const double l1 = d.m00 * dx + d.m01 * dy, l2 = d.m10 * dx + d.m11 * dy, l0 = 1.0 - l1 - l2;
      constexpr double eps = -1e-9;
      if (l0 >= eps && l1 >= eps && l2 >= eps) {
        slot = I.last = f;
        return TinHeight{float(double(z) - (d.pa * x + d.pb * y + d.pc)), true, 0.f,
                         float(std::sqrt(d.pa * d.pa + d.pb * d.pb))};
      }
      const int i = (l0 <= l1 && l0 <= l2) ? 0 : (l1 <= l2 ? 1 : 2);
      const int32_t nb = d.nb[i];
      if (nb < 0) break;  // walked out of the hull
      f = nb;
    }
    I.hint = I.handles[size_t(f)];
  }
  const TinHeight h = height(x, y, z);  // CGAL: exact location, or nearest vertex outside
  if (h.inside && I.hint != Delaunay::Face_handle() && I.hint->info() >= 0) slot = I.last = I.hint->info();
  return h;
}

size_t Tin::numVertices() const { return impl_->dt.number_of_vertices(); }
size_t Tin::numTriangles() const {
  return impl_->dt.dimension() == 2 ? impl_->dt.number_of_faces() : 0;
}
const std::vector<Point>& Tin::vertices() const { return impl_->vertices; }

std::vector<std::array<uint32_t, 3>> Tin::triangles() const {
  std::vector<std::array<uint32_t, 3>> out;
  if (impl_->dt.dimension() < 2) return out;
  out.reserve(impl_->dt.number_of_faces());
  for (auto f = impl_->dt.finite_faces_begin(); f != impl_->dt.finite_faces_end(); ++f)
    out.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
  return out;
}

TinHeight Tin::height(float x, float y, float z) const {
  TinHeight h;
  const Delaunay& dt = impl_->dt;
  if (dt.number_of_vertices() == 0) {
    h.height = std::numeric_limits<float>::quiet_NaN();
    h.hull_dist = std::numeric_limits<float>::infinity();
    return h;
  }
  const P3 q(x, y, z);
  if (dt.dimension() == 2) {
    Delaunay::Locate_type lt;
    int li;
    Delaunay::Face_handle f = dt.locate(q, lt, li, impl_->hint);
    if (!dt.is_infinite(f)) {
      impl_->hint = f;
      // Eq. (13)-(15): plane of the enclosing triangle, n = (p2 - p1) x (p3 - p1).
      const P3& a = f->vertex(0)->point();
      const P3& b = f->vertex(1)->point();
      const P3& c = f->vertex(2)->point();
      const double ux = b.x() - a.x(), uy = b.y() - a.y(), uz = b.z() - a.z();
      const double vx = c.x() - a.x(), vy = c.y() - a.y(), vz = c.z() - a.z();
      const double A = uy * vz - uz * vy, B = uz * vx - ux * vz, C = ux * vy - uy * vx;
      const double D = A * a.x() + B * a.y() + C * a.z();
      const double zq = (D - A * double(x) - B * double(y)) / C;
      h.height = float(double(z) - zq);
      h.inside = true;
      h.gradient = float(std::hypot(A / C, B / C));
      return h;
    }
    impl_->hint = f;
  }
  const auto v = dt.nearest_vertex(q, impl_->hint);
  const P3& p = v->point();
  h.height = float(double(z) - p.z());
  h.hull_dist = float(std::hypot(double(x) - p.x(), double(y) - p.y()));
  return h;
}

void TinDensifyParams::validate() const {
  require(max_dist > 0 && std::isfinite(max_dist), "densify max_dist must be > 0");
  require(max_angle > 0 && max_angle < 90, "densify max_angle must be in (0, 90) degrees");
  require(max_iterations >= 1, "densify max_iterations must be >= 1");
}

std::vector<uint8_t> densifyTin(const std::vector<Point>& initial, const std::vector<Point>& cand,
                                const TinDensifyParams& prm) {
  prm.validate();
  std::vector<uint8_t> accepted(cand.size(), 0);
  Delaunay dt;
  for (const Point& v : initial) dt.insert(P3(v.x, v.y, v.z));
  if (dt.dimension() < 2) return accepted;
  const double sin_max = std::sin(prm.max_angle * M_PI / 180.0);
  std::vector<size_t> join;
  for (int it = 0; it < prm.max_iterations; ++it) {
    join.clear();
    Delaunay::Face_handle hint;
    for (size_t k = 0; k < cand.size(); ++k) {
      if (accepted[k]) continue;
      const Point& q = cand[k];
      const P3 pq(q.x, q.y, q.z);
      Delaunay::Locate_type lt;
      int li;
      const Delaunay::Face_handle f = dt.locate(pq, lt, li, hint);
      if (dt.is_infinite(f)) continue;  // outside the hull: never a ground seed here
      hint = f;
      const P3& a = f->vertex(0)->point();
      const P3& b = f->vertex(1)->point();
      const P3& c = f->vertex(2)->point();
      const double ux = b.x() - a.x(), uy = b.y() - a.y(), uz = b.z() - a.z();
      const double vx = c.x() - a.x(), vy = c.y() - a.y(), vz = c.z() - a.z();
      const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
      const double nn = std::sqrt(nx * nx + ny * ny + nz * nz);
      if (nn <= 0) continue;
      // Perpendicular distance to the facet plane.
      const double d = std::abs((q.x - a.x()) * nx + (q.y - a.y()) * ny + (q.z - a.z()) * nz) / nn;
      if (d > prm.max_dist) continue;
      bool ok = true;
      for (int i = 0; i < 3 && ok; ++i) {
        const P3& v = f->vertex(i)->point();
        const double ex = q.x - v.x(), ey = q.y - v.y(), ez = q.z - v.z();
        const double len = std::sqrt(ex * ex + ey * ey + ez * ez);
        ok = len <= 0 || d / len <= sin_max;  // sin of the facet-to-corner angle
      }
      if (ok) join.push_back(k);
    }
    if (join.empty()) break;
    Delaunay::Face_handle ih;
    for (size_t k : join) {
      accepted[k] = 1;
      ih = dt.insert(P3(cand[k].x, cand[k].y, cand[k].z), ih)->face();
    }
  }
  return accepted;
}

}  // namespace terramap
