// The only translation unit that includes CGAL. The triangulation is a plain 2D Delaunay
// triangulation of the x-y positions; each vertex's info is its index, and z lives beside it.
#include "terramap/geometry/tin.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/property_map.h>
#include <CGAL/spatial_sort.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "terramap/core/error.hpp"

namespace terramap {

namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Triangulation_vertex_base_with_info_2<uint32_t, K>;
using Fb = CGAL::Triangulation_face_base_with_info_2<int32_t, K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Delaunay = CGAL::Delaunay_triangulation_2<K, Tds>;
using P2 = K::Point_2;

struct Xyz {
  double x, y, z;
};

// Inserts points[k] for k in order, each located from the previous one's face (input in grid
// order is spatially coherent, which beats CGAL's Hilbert sort here). A duplicate x-y keeps the
// first vertex.
void insertAll(Delaunay& dt, const std::vector<Point>& pts, uint32_t first_index) {
  Delaunay::Face_handle hint;
  for (size_t k = 0; k < pts.size(); ++k) {
    const size_t before = dt.number_of_vertices();
    const auto vh = dt.insert(P2(pts[k].x, pts[k].y), hint);
    if (dt.number_of_vertices() > before) vh->info() = first_index + uint32_t(k);
    hint = vh->face();
  }
}

// Plane of a triangle, eq. (13)-(15): n = (p2 - p1) x (p3 - p1) = (A, B, C), D = n . p1,
// z = (D - A x - B y) / C. Returns (pa, pb, pc) with z = pa x + pb y + pc.
void plane(const Xyz& a, const Xyz& b, const Xyz& c, double& pa, double& pb, double& pc) {
  const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
  const double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
  const double A = uy * vz - uz * vy, B = uz * vx - ux * vz, C = ux * vy - uy * vx;
  const double D = A * a.x + B * a.y + C * a.z;
  pa = -A / C;
  pb = -B / C;
  pc = D / C;
}

}  // namespace

// Per finite face, relative to its first corner a: barycentric map and plane, for a
// locate-free inside test and height. Float keeps the table small (cache-resident); offsets
// from a keep it exact to ~1e-6 m over scan-sized coordinates.
struct FaceData {
  float ax, ay, az;            // corner a
  float m00, m01, m10, m11;    // (l1, l2) = M * (x - ax, y - ay)
  float pa, pb;                // z = az + pa * (x - ax) + pb * (y - ay)
  int32_t nb[3];               // neighbour face ids (-1: infinite)
  float height(float x, float y, float z) const { return z - (az + pa * (x - ax) + pb * (y - ay)); }
  float gradient() const { return std::sqrt(pa * pa + pb * pb); }
};

struct Tin::Impl {
  Delaunay dt;
  std::vector<Point> vertices;
  std::vector<FaceData> faces;
  std::vector<Delaunay::Face_handle> handles;
  mutable Delaunay::Face_handle hint;
  int32_t last = -1;  // face id of the last successful walk

  Xyz xyz(const Delaunay::Vertex_handle& v) const {
    const Point& p = vertices[v->info()];
    return {double(p.x), double(p.y), double(p.z)};
  }
};

namespace {
// Visibility walk over the face table from face `f`: step across the edge the point lies most
// outside of, 24 steps at most. Returns the face holding (x, y), or -1 with `f` left at the
// last face visited (walked out of the hull, or too far).
inline int32_t walk(const std::vector<FaceData>& faces, float x, float y, int32_t& f) {
  for (int step = 0; step < 24; ++step) {
    const FaceData& d = faces[size_t(f)];
    const float dx = x - d.ax, dy = y - d.ay;
    const float l1 = d.m00 * dx + d.m01 * dy, l2 = d.m10 * dx + d.m11 * dy, l0 = 1.f - l1 - l2;
    constexpr float eps = -1e-6f;
    if (l0 >= eps && l1 >= eps && l2 >= eps) return f;
    const int i = (l0 <= l1 && l0 <= l2) ? 0 : (l1 <= l2 ? 1 : 2);
    if (d.nb[i] < 0) return -1;  // walked out of the hull
    f = d.nb[i];
  }
  return -1;
}
}  // namespace

Tin::Tin() : impl_(std::make_unique<Impl>()) {}
Tin::~Tin() = default;
Tin::Tin(Tin&&) noexcept = default;
Tin& Tin::operator=(Tin&&) noexcept = default;

const Settings<TinLabelParams>& TinLabelParams::settings() {
  using P = TinLabelParams;
  using setting::number;
  static const Settings<P> t = {
      number<P>("t1", [](auto& p) -> auto& { return p.t1; }, "m", range::above(0),
                "eq. (16) T1: points this far above the TIN are non-ground (paper 1 m)"),
      number<P>("t2", [](auto& p) -> auto& { return p.t2; }, "m", range::atLeast(0),
                "eq. (16) T2: points at most this far above the TIN are ground (paper 0.01 m)"),
  };
  return t;
}

void TinLabelParams::validate() const {
  checkSettings(settings(), *this, "TIN labels");
  require(t1 > t2,
          "TIN thresholds need T1 > T2 >= 0 (got T1 " + std::to_string(t1) + " m, T2 " +
              std::to_string(t2) + " m)");
}

void Tin::build(const std::vector<Point>& vertices) {
  impl_ = std::make_unique<Impl>();
  Impl& I = *impl_;
  I.vertices = vertices;
  insertAll(I.dt, vertices, 0);
  Delaunay& dt = I.dt;
  if (dt.dimension() < 2) return;
  for (auto f = dt.all_faces_begin(); f != dt.all_faces_end(); ++f) f->info() = -1;
  int32_t id = 0;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) f->info() = id++;
  I.faces.resize(size_t(id));
  I.handles.resize(size_t(id));
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    const Xyz a = I.xyz(f->vertex(0)), b = I.xyz(f->vertex(1)), c = I.xyz(f->vertex(2));
    FaceData& d = I.faces[size_t(f->info())];
    I.handles[size_t(f->info())] = f;
    const double ux = b.x - a.x, uy = b.y - a.y, vx = c.x - a.x, vy = c.y - a.y;
    const double det = ux * vy - uy * vx;  // > 0: CGAL faces are counter-clockwise
    d.ax = float(a.x);
    d.ay = float(a.y);
    d.az = float(a.z);
    d.m00 = float(vy / det);
    d.m01 = float(-vx / det);
    d.m10 = float(-uy / det);
    d.m11 = float(ux / det);
    double pa, pb, pc;
    plane(a, b, c, pa, pb, pc);
    d.pa = float(pa);
    d.pb = float(pb);
    for (int i = 0; i < 3; ++i) d.nb[i] = f->neighbor(i)->info();
  }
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
  const Impl& I = *impl_;
  const Delaunay& dt = I.dt;
  if (dt.number_of_vertices() == 0) {
    h.height = std::numeric_limits<float>::quiet_NaN();
    h.hull_dist = std::numeric_limits<float>::infinity();
    return h;
  }
  const P2 q(x, y);
  if (dt.dimension() == 2) {
    Delaunay::Locate_type lt;
    int li;
    const Delaunay::Face_handle f = dt.locate(q, lt, li, I.hint);
    I.hint = f;
    if (!dt.is_infinite(f)) {
      const FaceData& d = I.faces[size_t(f->info())];
      h.height = d.height(x, y, z);
      h.inside = true;
      h.gradient = d.gradient();
      return h;
    }
  }
  const Xyz p = I.xyz(dt.nearest_vertex(q, I.hint));
  h.height = float(double(z) - p.z);
  h.hull_dist = float(std::hypot(double(x) - p.x, double(y) - p.y));
  return h;
}

TinHeight Tin::height(float x, float y, float z, int32_t& slot) const {
  Impl& I = *impl_;
  if (!I.faces.empty()) {
    int32_t f = slot >= 0 ? slot : std::max(I.last, 0);
    if (walk(I.faces, x, y, f) >= 0) {
      const FaceData& d = I.faces[size_t(f)];
      slot = I.last = f;
      return TinHeight{d.height(x, y, z), true, 0.f, d.gradient()};
    }
    I.hint = I.handles[size_t(f)];
  }
  const TinHeight h = height(x, y, z);  // CGAL: exact location, or nearest vertex outside
  if (h.inside && I.hint != Delaunay::Face_handle() && I.hint->info() >= 0) slot = I.last = I.hint->info();
  return h;
}

size_t Tin::heights(const Point* pts, const int32_t* slot_of, size_t n, int32_t* cache,
                    float hull_max_dist, float* height, float* gradient,
                    std::vector<uint32_t>* outside_points) const {
  const Impl& I = *impl_;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const FaceData* faces = I.faces.data();
  const bool have_faces = !I.faces.empty();
  size_t outside = 0;
  int32_t last = I.last >= 0 ? I.last : 0;
  for (size_t k = 0; k < n; ++k) {
    const int32_t s = slot_of[k];
    if (gradient) gradient[k] = 0.f;
    if (s < 0) {
      height[k] = nan;
      continue;
    }
    const Point& p = pts[k];
    // Walk from the column's cached face (see height(x, y, z, slot)).
    bool found = false;
    if (have_faces) {
      int32_t f = cache[s] >= 0 ? cache[s] : last;
      if (walk(I.faces, p.x, p.y, f) >= 0) {
        const FaceData& d = faces[size_t(f)];
        cache[s] = last = f;
        height[k] = d.height(p.x, p.y, p.z);
        if (gradient) gradient[k] = d.gradient();
        found = true;
      } else {
        I.hint = I.handles[size_t(f)];
      }
    }
    if (found) continue;
    if (outside_points && I.dt.dimension() == 2) {
      // Exact location; a point outside the hull is left to the caller.
      Delaunay::Locate_type lt;
      int li;
      const Delaunay::Face_handle f = I.dt.locate(P2(p.x, p.y), lt, li, I.hint);
      I.hint = f;
      if (I.dt.is_infinite(f)) {
        ++outside;
        height[k] = nan;
        outside_points->push_back(uint32_t(k));
        continue;
      }
      const FaceData& d = faces[size_t(f->info())];
      cache[s] = last = f->info();
      height[k] = d.height(p.x, p.y, p.z);
      if (gradient) gradient[k] = d.gradient();
      continue;
    }
    const TinHeight h = this->height(p.x, p.y, p.z);  // CGAL: exact location or nearest vertex
    if (h.inside && I.hint != Delaunay::Face_handle() && I.hint->info() >= 0) cache[s] = last = I.hint->info();
    outside += !h.inside;
    height[k] = (h.inside || h.hull_dist <= hull_max_dist) ? h.height : nan;
    if (gradient) gradient[k] = h.gradient;
  }
  impl_->last = last;
  return outside;
}

const Settings<TinDensifyParams>& TinDensifyParams::settings() {
  using P = TinDensifyParams;
  using setting::number;
  static const Settings<P> t = {
      number<P>("max_dist", [](auto& p) -> auto& { return p.max_dist; }, "m", range::above(0),
                "largest distance of an accepted point to the TIN"),
      number<P>("max_angle", [](auto& p) -> auto& { return p.max_angle; }, "degrees", range::open(0, 90),
                "largest angle of an accepted point to the facet's corners"),
      number<P>("max_iterations", [](auto& p) -> auto& { return p.max_iterations; }, "", range::atLeast(1),
                "densification passes at most"),
  };
  return t;
}

void TinDensifyParams::validate() const { checkSettings(settings(), *this, "TIN densification"); }

std::vector<uint8_t> densifyTin(const std::vector<Point>& initial, const std::vector<Point>& cand,
                                const TinDensifyParams& prm) {
  prm.validate();
  std::vector<uint8_t> accepted(cand.size(), 0);
  // All points in one array: info() indexes it (initial first, then candidates).
  std::vector<Point> all(initial);
  all.insert(all.end(), cand.begin(), cand.end());
  const uint32_t c0 = uint32_t(initial.size());
  auto xyz = [&](const Delaunay::Vertex_handle& v) {
    const Point& p = all[v->info()];
    return Xyz{double(p.x), double(p.y), double(p.z)};
  };
  Delaunay dt;
  insertAll(dt, initial, 0);
  if (dt.dimension() < 2) return accepted;
  const double sin_max = std::sin(prm.max_angle * M_PI / 180.0);
  // Candidates are visited, and joins inserted, in Hilbert order, each located from the last
  // one's face: in the seeds' row order every row end of a long tile is a walk across the TIN
  // (5 M points: 10.9 s of seed vetting before, 8.5 s after). A pass judges every candidate
  // against the TIN as the pass found it, so the order changes a decision only where a point
  // lies exactly on an edge (48 of 5 M labels moved), and which of two joins at one x-y stays.
  std::vector<size_t> order(cand.size());
  std::iota(order.begin(), order.end(), size_t(0));
  {
    std::vector<P2> xy(cand.size());
    for (size_t k = 0; k < cand.size(); ++k) xy[k] = P2(cand[k].x, cand[k].y);
    using Map = CGAL::Pointer_property_map<P2>::type;
    using Traits = CGAL::Spatial_sort_traits_adapter_2<K, Map>;
    CGAL::spatial_sort(order.begin(), order.end(), Traits(CGAL::make_property_map(xy)));
  }
  std::vector<size_t> join;
  for (int it = 0; it < prm.max_iterations; ++it) {
    join.clear();
    Delaunay::Face_handle hint;
    for (const size_t k : order) {
      if (accepted[k]) continue;
      const Point& q = cand[k];
      const P2 pq(q.x, q.y);
      Delaunay::Locate_type lt;
      int li;
      const Delaunay::Face_handle f = dt.locate(pq, lt, li, hint);
      hint = f;
      if (dt.is_infinite(f)) {
        // Outside the hull: judged against the nearest vertex, so the TIN can grow outwards.
        const Xyz v = xyz(dt.nearest_vertex(pq, f));
        const double dz = std::abs(q.z - v.z);
        const double len = std::sqrt((q.x - v.x) * (q.x - v.x) + (q.y - v.y) * (q.y - v.y) + dz * dz);
        if (dz <= prm.max_dist && (len <= 0 || dz / len <= sin_max)) join.push_back(k);
        continue;
      }
      const Xyz a = xyz(f->vertex(0)), b = xyz(f->vertex(1)), c = xyz(f->vertex(2));
      const double ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z;
      const double vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
      const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
      const double nn = std::sqrt(nx * nx + ny * ny + nz * nz);
      if (nn <= 0) continue;
      // Perpendicular distance to the facet plane.
      const double d = std::abs((q.x - a.x) * nx + (q.y - a.y) * ny + (q.z - a.z) * nz) / nn;
      if (d > prm.max_dist) continue;
      bool ok = true;
      for (const Xyz& v : {a, b, c}) {
        const double ex = q.x - v.x, ey = q.y - v.y, ez = q.z - v.z;
        const double len = std::sqrt(ex * ex + ey * ey + ez * ez);
        if (len > 0 && d / len > sin_max) { ok = false; break; }  // sin of the facet-to-corner angle
      }
      if (ok) join.push_back(k);
    }
    if (join.empty()) break;
    Delaunay::Face_handle ih;
    for (size_t k : join) {
      accepted[k] = 1;
      const size_t before = dt.number_of_vertices();
      const auto vh = dt.insert(P2(cand[k].x, cand[k].y), ih);
      if (dt.number_of_vertices() > before) vh->info() = c0 + uint32_t(k);
      ih = vh->face();
    }
  }
  return accepted;
}

}  // namespace terramap
