// Mean shift clustering (Comaniciu & Meer 2002), as Yi, Song & Cho 2014 §3.4 use it on the
// background candidates. Every point climbs the kernel density estimate by the mean-shift update
//   y <- sum_j K(|y - x_j| / h) x_j / sum_j K(|y - x_j| / h)
// (Gaussian kernel of sigma = h cut at 3 sigma, or flat of radius h) until a step is below
// tolerance x h; end points nearer than merge_radius x h are one cluster.
//
// End points merge greedily in point order: an end point joins the nearest cluster whose mode
// (the mean of its members' end points) lies within merge_radius x h, else starts a cluster.
// The climbs' loops run in float (vectorised; exp by a polynomial, relative error < 1e-6).
// Two exact-or-merging speed-ups keep ~3000 points x 11 dims well under a second:
//  - Neighbour cut-off with a moving anchor: a climb keeps the list of points within
//    cut-off + slack of its anchor (slack = h); while y stays within slack of the anchor every point
//    inside the kernel's cut-off is on the list (triangle inequality), so the update is exact. When
//    y moves farther, the list is rebuilt around y by one full scan.
//  - A climb that starts or comes within merge_radius x h / 2 of a mode found earlier stops there:
//    its end point would merge with that mode anyway.
#include "terramap/learning/mean_shift.hpp"

#include "terramap/learning/fast_exp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <string>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

const Settings<MeanShiftParams>& MeanShiftParams::settings() {
  using P = MeanShiftParams;
  using setting::number;
  static const Settings<P> t = {
      number<P>("bandwidth", [](auto& p) -> auto& { return p.bandwidth; }, "", range::above(0),
                "kernel radius (feature units)"),
      setting::boolean<P>("gaussian", [](auto& p) -> auto& { return p.gaussian; },
                          "Gaussian kernel of sigma = bandwidth (cut at 3 sigma), else flat of radius bandwidth"),
      number<P>("max_iterations", [](auto& p) -> auto& { return p.max_iterations; }, "", range::closed(1, 10000),
                "shifts per point at most"),
      number<P>("tolerance", [](auto& p) -> auto& { return p.tolerance; }, "", range::open(0, 1),
                "stop when a shift is below this x bandwidth"),
      number<P>("merge_radius", [](auto& p) -> auto& { return p.merge_radius; }, "", range::leftOpen(0, 10),
                "modes nearer than this x bandwidth merge"),
      number<P>("min_cluster", [](auto& p) -> auto& { return p.min_cluster; }, "", range::atLeast(1),
                "clusters with fewer points are dropped (label -1)"),
  };
  return t;
}

void MeanShiftParams::validate() const { checkSettings(settings(), *this, "mean shift"); }

namespace {

struct Cluster {
  std::vector<double> sum;  // summed end points
  size_t count = 0;
  std::vector<double> mode;  // sum / count
};

}  // namespace

MeanShiftResult meanShift(const std::vector<float>& X, int dims, const MeanShiftParams& params) {
  params.validate();
  require(dims >= 1, "mean shift: dims must be >= 1");
  const size_t d = size_t(dims);
  require(X.size() % d == 0, "mean shift: " + std::to_string(X.size()) + " values are not a multiple of dims " +
                                 std::to_string(dims));
  for (size_t i = 0; i < X.size(); ++i)
    require(std::isfinite(X[i]), "mean shift: non-finite value at point " + std::to_string(i / d) + ", dim " +
                                     std::to_string(i % d));
  Timer timer;
  MeanShiftResult r;
  const size_t n = X.size() / d;
  if (n == 0) {
    r.status = Status::kOk;
    r.ms = timer.ms();
    return r;
  }
  const double h = params.bandwidth;
  const double cut = params.gaussian ? 3.0 * h : h;  // kernel support
  const double cut2 = cut * cut;
  const double slack = h;
  const double list_r = cut + slack, list_r2 = list_r * list_r;
  const double inv2s2 = 1.0 / (2.0 * h * h);
  const double tol2 = (params.tolerance * h) * (params.tolerance * h);
  const double merge_r = params.merge_radius * h, merge_r2 = merge_r * merge_r;
  const double stop_r2 = (merge_r / 2) * (merge_r / 2);

  // Dim-major copy in float (the climbs' loops run in float, vectorised; y stays double).
  std::vector<float> soa(n * d);
  for (size_t i = 0; i < n; ++i)
    for (size_t k = 0; k < d; ++k) soa[k * n + i] = X[i * d + k];

  // The neighbour list of the current anchor, gathered dim-major (L[k * m + q]) so the loops
  // of a climb run over contiguous arrays.
  size_t m = 0;
  std::vector<float> L, d2(n), w(n);
  std::vector<uint32_t> idx(n);
  std::vector<float> yf(d);
  std::vector<double> y(d), anchor(d), next(d);
  std::vector<Cluster> clusters;
  std::vector<int> end_cluster(n, -1);

  // Squared distances from p of the first `count` points of the dim-major array A (stride count).
  auto distances = [&](const float* A, size_t count, const std::vector<double>& p) {
    for (size_t k = 0; k < d; ++k) yf[k] = float(p[k]);
    float* dd = d2.data();
    std::fill(dd, dd + count, 0.f);
    for (size_t k = 0; k < d; ++k) {
      const float* col = A + k * count;
      const float a = yf[k];
#pragma omp simd
      for (size_t q = 0; q < count; ++q) {
        const float t = col[q] - a;
        dd[q] += t * t;
      }
    }
  };
  auto rebuild = [&](const std::vector<double>& at) {
    ++r.scans;
    distances(soa.data(), n, at);
    m = 0;
    for (size_t j = 0; j < n; ++j)
      if (d2[j] <= float(list_r2)) idx[m++] = uint32_t(j);
    L.resize(m * d);
    for (size_t k = 0; k < d; ++k)
      for (size_t q = 0; q < m; ++q) L[k * m + q] = soa[k * n + idx[q]];
    anchor = at;
  };
  auto dist2 = [&](const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0;
    for (size_t k = 0; k < d; ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
    return s;
  };
  auto nearCluster = [&](const std::vector<double>& p, double r2) {
    int best = -1;
    double bd = r2;
    for (size_t c = 0; c < clusters.size(); ++c) {
      const double s = dist2(p, clusters[c].mode);
      if (s < bd) {
        bd = s;
        best = int(c);
      }
    }
    return best;
  };

  const float fcut2 = float(cut2), finv2s2 = float(inv2s2);
  for (size_t i = 0; i < n; ++i) {
    for (size_t k = 0; k < d; ++k) y[k] = X[i * d + k];
    int stopped_at = nearCluster(y, stop_r2);  // a start at a known mode needs no climb
    if (stopped_at < 0) rebuild(y);
    for (int it = 0; stopped_at < 0 && it < params.max_iterations; ++it) {
      ++r.iterations;
      if (dist2(y, anchor) > slack * slack) rebuild(y);
      // Squared distances of the listed points, then the kernel weights inside the cut-off.
      distances(L.data(), m, y);
      float wsum = 0;
      const float* dd = d2.data();
      float* ww = w.data();
      if (params.gaussian) {
#pragma omp simd reduction(+ : wsum)
        for (size_t q = 0; q < m; ++q) {
          const float e = fastExp(-dd[q] * finv2s2);
          ww[q] = dd[q] <= fcut2 ? e : 0.f;
          wsum += ww[q];
        }
      } else {
#pragma omp simd reduction(+ : wsum)
        for (size_t q = 0; q < m; ++q) {
          ww[q] = dd[q] <= fcut2 ? 1.f : 0.f;
          wsum += ww[q];
        }
      }
      if (!(wsum > 0)) break;  // nothing inside the kernel (cannot happen from a data point; safety)
      for (size_t k = 0; k < d; ++k) {
        const float* col = L.data() + k * m;
        float acc = 0;
#pragma omp simd reduction(+ : acc)
        for (size_t q = 0; q < m; ++q) acc += ww[q] * col[q];
        next[k] = double(acc) / double(wsum);
      }
      const double step2 = dist2(next, y);
      y.swap(next);
      if (step2 < tol2) break;
      stopped_at = nearCluster(y, stop_r2);
      if (stopped_at >= 0) break;
    }
    // Merge the end point (modes nearer than merge_radius x h are one cluster).
    int c = stopped_at >= 0 ? stopped_at : nearCluster(y, merge_r2);
    if (c < 0) {
      clusters.push_back({std::vector<double>(d, 0.0), 0, y});
      c = int(clusters.size()) - 1;
    }
    Cluster& cl = clusters[size_t(c)];
    // A stopped climb counts at the mode it joined (its own end point is not a converged mode).
    const std::vector<double>& at = stopped_at >= 0 ? cl.mode : y;
    for (size_t k = 0; k < d; ++k) cl.sum[k] += at[k];
    ++cl.count;
    for (size_t k = 0; k < d; ++k) cl.mode[k] = cl.sum[k] / double(cl.count);
    end_cluster[i] = c;
  }

  // Clusters by size descending (ties: first point), small ones dropped.
  std::vector<size_t> order(clusters.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return clusters[a].count > clusters[b].count; });
  std::vector<int> relabel(clusters.size(), -1);
  for (size_t o : order) {
    const Cluster& cl = clusters[o];
    if (cl.count < params.min_cluster) continue;
    relabel[o] = int(r.sizes.size());
    r.sizes.push_back(cl.count);
    r.modes.insert(r.modes.end(), cl.mode.begin(), cl.mode.end());
  }
  r.labels.resize(n);
  for (size_t i = 0; i < n; ++i) r.labels[i] = relabel[size_t(end_cluster[i])];
  r.status = Status::kOk;
  r.ms = timer.ms();
  return r;
}

}  // namespace terramap
