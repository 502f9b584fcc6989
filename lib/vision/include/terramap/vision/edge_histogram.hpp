#pragma once
// The edge types of Yi, Song & Cho 2014 eq. (3) (MPEG-7 edge histogram filters on 2x2 pixel
// blocks), shared by the terrain patch features (terrain_classifier.hpp) and the object features
// (terramap/observe/object_classifier.hpp). Header-only.
#include <cmath>
#include <cstdint>

namespace terramap {

/// Bins of the eq. (3) histogram: vertical, horizontal, 45 degrees, 135 degrees, no edge.
enum EdgeType : int { kEdgeVertical = 0, kEdgeHorizontal = 1, kEdge45 = 2, kEdge135 = 3, kEdgeNone = 4 };
constexpr int kEdgeBins = 5;

/// Eq. (3) edge type of the 2x2 block a b / c d (grey levels): 0 vertical, 1 horizontal, 2 45
/// degrees, 3 135 degrees (MPEG-7 edge filters [1 -1; 1 -1], [1 1; -1 -1], [r2 0; 0 -r2],
/// [0 r2; -r2 0]), 4 no edge (the strongest response <= threshold). Ties: the earlier type.
/// `threshold_sq` is edgeThresholdSq(threshold).
inline int edgeType(int a, int b, int c, int d, int32_t threshold_sq) {
  // Squared responses in integers (exact; at most 1020^2): the diagonal filters' r2 becomes 2.
  const int32_t v = a - b + c - d, h = a + b - c - d, p = a - d, q = b - c;
  const int32_t r[4] = {v * v, h * h, 2 * p * p, 2 * q * q};
  int best = 0;
  for (int k = 1; k < 4; ++k)
    if (r[k] > r[best]) best = k;
  return r[best] > threshold_sq ? best : kEdgeNone;
}

/// floor(threshold^2): r^2 > t^2 for integer r^2 exactly when r^2 > floor(t^2).
inline int32_t edgeThresholdSq(double threshold) { return int32_t(std::floor(threshold * threshold)); }

}  // namespace terramap
