#include "terramap/geometry/smrf.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

const Settings<SmrfParams>& SmrfParams::settings() {
  using P = SmrfParams;
  using setting::number;
  static const Settings<P> t = {
      number<P>("cell", [](auto& p) -> auto& { return p.cell; }, "m", range::closed(0.05, 100),
                "raster cell edge (Pingel et al. 1 m)"),
      number<P>("window", [](auto& p) -> auto& { return p.window; }, "m", range::closed(0.05, 500),
                "largest opening radius, at least the cell (Pingel et al. 18 m)"),
      number<P>("slope", [](auto& p) -> auto& { return p.slope; }, "", range::closed(0.01, 10),
                "slope threshold, rise over run (Pingel et al. 0.15)"),
  };
  return t;
}

void SmrfParams::validate() const {
  checkSettings(settings(), *this, "smrf");
  require(window >= cell, "smrf: window must be at least the cell");  // what one range cannot say
}

namespace {

// Sliding-window extremum of one row over [x - h, x + h] clipped to the row: van Herk /
// Gil-Werman, three comparisons a cell whatever h. `buf` is scratch.
template <bool kMax>
void rowExtremum(const float* in, int n, int h, float* out, std::vector<float>& buf) {
  if (h == 0) { std::copy_n(in, n, out); return; }
  const float pad = kMax ? -std::numeric_limits<float>::infinity() : std::numeric_limits<float>::infinity();
  auto ext = [](float a, float b) { return kMax ? std::max(a, b) : std::min(a, b); };
  const int k = 2 * h + 1;                  // window length
  const int m = ((n + 2 * h + k - 1) / k) * k;  // padded length, a multiple of k
  buf.resize(size_t(3) * size_t(m));
  float* v = buf.data();      // the row with h pad cells in front, pad cells behind
  float* g = v + m;           // prefix extremum within each block of k
  float* r = g + m;           // suffix extremum within each block of k
  std::fill(v, v + m, pad);
  std::copy_n(in, n, v + h);
  for (int b0 = 0; b0 < m; b0 += k) {
    g[b0] = v[b0];
    for (int i = 1; i < k; ++i) g[b0 + i] = ext(g[b0 + i - 1], v[b0 + i]);
    r[b0 + k - 1] = v[b0 + k - 1];
    for (int i = k - 2; i >= 0; --i) r[b0 + i] = ext(r[b0 + i + 1], v[b0 + i]);
  }
  // The window of out[x] is v[x .. x + 2h] (v is shifted by h): suffix of its first block and
  // prefix of its second.
  for (int x = 0; x < n; ++x) out[x] = ext(r[x], g[x + k - 1]);
}

template <bool kMax>
void morph(const std::vector<float>& in, int nx, int ny, int r, std::vector<float>& out) {
  const float init = kMax ? -std::numeric_limits<float>::infinity() : std::numeric_limits<float>::infinity();
  out.assign(in.size(), init);
  std::vector<float> tmp(in.size());
  std::vector<float> dq;
  for (int dy = 0; dy <= r; ++dy) {
    const int h = int(std::floor(std::sqrt(double(r) * r - double(dy) * dy) + 1e-9));
    for (int y = 0; y < ny; ++y)
      rowExtremum<kMax>(&in[size_t(y) * size_t(nx)], nx, h, &tmp[size_t(y) * size_t(nx)], dq);
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      if (dy == 0 && sgn > 0) break;
      const int off = sgn * dy;
      for (int y = 0; y < ny; ++y) {
        const int src = y + off;
        if (src < 0 || src >= ny) continue;
        float* o = &out[size_t(y) * size_t(nx)];
        const float* t = &tmp[size_t(src) * size_t(nx)];
        for (int x = 0; x < nx; ++x) o[x] = kMax ? std::max(o[x], t[x]) : std::min(o[x], t[x]);
      }
    }
  }
}

}  // namespace

void morphDisk(const std::vector<float>& in, int nx, int ny, int radius, bool dilate,
               std::vector<float>& out) {
  require(nx > 0 && ny > 0 && in.size() == size_t(nx) * size_t(ny), "morphDisk: raster size mismatch");
  require(radius >= 0, "morphDisk: radius must be >= 0");
  if (dilate) morph<true>(in, nx, ny, radius, out);
  else morph<false>(in, nx, ny, radius, out);
}

namespace {

// The filter proper over a raster whose border is already padded (see smrfRaster).
SmrfResult smrfPadded(const std::vector<float>& surface, int nx, int ny, const SmrfParams& P,
                      std::vector<uint8_t>& ground) {
  Timer timer;
  SmrfResult r;
  r.nx = nx; r.ny = ny;
  const size_t N = size_t(nx) * size_t(ny);
  const double cs = P.cell;
  std::vector<float> Z = surface;
  ground.assign(N, 0);
  std::vector<uint8_t> known(N, 0);
  for (size_t c = 0; c < N; ++c) known[c] = Z[c] == Z[c];
  for (size_t c = 0; c < N; ++c) r.occupied += known[c];
  if (r.occupied == 0) { r.status = Status::kFailed; return r; }
  // §2.1: empty cells (no point, or a low outlier the caller left out) inpainted, ring by ring outwards from the known cells:
  // each takes the mean of its already-filled 8-neighbours (a cheap stand-in for Pingel's
  // spring-metaphor inpainting; the filled values only shape the openings).
  {
    std::vector<uint8_t> filled = known;
    std::vector<size_t> front, next;
    for (size_t c = 0; c < N; ++c)
      if (!filled[c]) {
        const int x = int(c % size_t(nx)), y = int(c / size_t(nx));
        bool edge = false;
        for (int dy = -1; dy <= 1 && !edge; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= nx || yy >= ny) continue;
            if (filled[size_t(xx) + size_t(yy) * size_t(nx)]) { edge = true; break; }
          }
        if (edge) front.push_back(c);
      }
    std::vector<uint8_t> queued(N, 0);
    for (size_t c : front) queued[c] = 1;
    while (!front.empty()) {
      for (size_t c : front) {
        const int x = int(c % size_t(nx)), y = int(c / size_t(nx));
        double s = 0;
        int n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= nx || yy >= ny) continue;
            const size_t q = size_t(xx) + size_t(yy) * size_t(nx);
            if (filled[q]) { s += Z[q]; ++n; }
          }
        Z[c] = float(s / n);  // n >= 1: a front cell touches a filled one
      }
      for (size_t c : front) filled[c] = 1;
      next.clear();
      for (size_t c : front) {
        const int x = int(c % size_t(nx)), y = int(c / size_t(nx));
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = x + dx, yy = y + dy;
            if (xx < 0 || yy < 0 || xx >= nx || yy >= ny) continue;
            const size_t q = size_t(xx) + size_t(yy) * size_t(nx);
            if (!filled[q] && !queued[q]) { queued[q] = 1; next.push_back(q); }
          }
      }
      front.swap(next);
    }
  }
  // §2.2: progressive opening, radius 1 .. window / cell cells; a cell whose surface drops by
  // more than slope * radius (m) under the opening of that radius is an object.
  std::vector<uint8_t> object(N, 0);
  const int W = std::max(1, int(std::floor(P.window / cs + 1e-9)));
  std::vector<float> eroded, opened;
  for (int w = 1; w <= W; ++w) {
    morph<false>(Z, nx, ny, w, eroded);
    morph<true>(eroded, nx, ny, w, opened);
    const float thr = float(P.slope * w * cs);
    for (size_t c = 0; c < N; ++c)
      if (Z[c] - opened[c] > thr) object[c] = 1;
    Z.swap(opened);
  }
  for (size_t c = 0; c < N; ++c) {
    if (!known[c]) continue;
    if (object[c]) { ++r.objects; continue; }
    ground[c] = 1;
    ++r.ground;
  }
  r.ms = timer.ms();
  r.status = Status::kOk;
  return r;
}

}  // namespace

SmrfResult smrfRaster(const std::vector<float>& surface, int nx, int ny, const SmrfParams& P,
                      std::vector<uint8_t>& ground) {
  P.validate();
  require(nx > 0 && ny > 0 && surface.size() == size_t(nx) * size_t(ny), "smrf: raster size mismatch");
  // The raster is padded by the largest radius on every side with empty cells, which the
  // inpainting fills by extending the edge: at the raster's edges the openings then see level
  // ground beyond, not nothing, and a slope's upper edge is not cut away as an object.
  const int pad = std::max(1, int(std::floor(P.window / P.cell + 1e-9)));
  const int px = nx + 2 * pad, py = ny + 2 * pad;
  require(double(px) * double(py) <= double(1 << 28), "smrf raster of " + std::to_string(nx) + " x " +
                                                          std::to_string(ny) + " cells is too large");
  std::vector<float> padded(size_t(px) * size_t(py), std::numeric_limits<float>::quiet_NaN());
  for (int y = 0; y < ny; ++y)
    std::copy_n(&surface[size_t(y) * size_t(nx)], nx, &padded[size_t(y + pad) * size_t(px) + size_t(pad)]);
  std::vector<uint8_t> g;
  SmrfResult r = smrfPadded(padded, px, py, P, g);
  r.nx = nx;
  r.ny = ny;
  ground.assign(size_t(nx) * size_t(ny), 0);
  for (int y = 0; y < ny; ++y)
    std::copy_n(&g[size_t(y + pad) * size_t(px) + size_t(pad)], nx, &ground[size_t(y) * size_t(nx)]);
  return r;
}

}  // namespace terramap
