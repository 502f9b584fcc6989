#pragma once
// Mean shift clustering (Comaniciu & Meer 2002; Yi, Song & Cho 2014 §3.4 ref. [21]): every point
// climbs the density of a Gaussian (or flat) kernel to a mode; modes closer than merge_radius are
// one cluster. Used to cluster background candidates in the 11-d terrain feature space.
// Fast for a few thousand points: each climb keeps a neighbour list (points within the kernel's
// cut-off + h of an anchor; rebuilt when it moves farther) and stops once it reaches a mode found
// before (within merge_radius x bandwidth / 2); test_mean_shift SpeedOn3000x11 prints the time.
#include <cstddef>
#include <vector>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"

namespace terramap {

struct MeanShiftParams {
  double bandwidth = 0.5;       ///< kernel radius (feature units); > 0
  bool gaussian = true;         ///< Gaussian kernel of sigma = bandwidth (cut at 3 sigma), else flat of radius bandwidth
  int max_iterations = 100;     ///< per point; [1, 10000]
  double tolerance = 1e-3;      ///< stop when a shift is below tolerance x bandwidth; (0, 1)
  double merge_radius = 0.5;    ///< modes nearer than merge_radius x bandwidth merge; (0, 10]
  size_t min_cluster = 1;       ///< clusters with fewer points are dropped (label -1); >= 1
  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<MeanShiftParams>& settings();
  void validate() const;
};

struct MeanShiftResult {
  Status status = Status::kNotRun;
  std::vector<double> modes;    ///< clusters x dims, row-major, clusters by size descending
  std::vector<size_t> sizes;    ///< points per cluster
  std::vector<int> labels;      ///< cluster of every point, -1 dropped
  size_t iterations = 0;        ///< summed over points
  size_t scans = 0;             ///< full scans of all points (neighbour lists built)
  double ms = 0;
  size_t clusters() const { return sizes.size(); }
};

/// Clusters n = X.size() / dims points (row-major). Throws terramap::Error on dims < 1, a size not
/// a multiple of dims, a non-finite value or invalid params; no points gives kOk with no clusters.
MeanShiftResult meanShift(const std::vector<float>& X, int dims, const MeanShiftParams& params);

}  // namespace terramap
