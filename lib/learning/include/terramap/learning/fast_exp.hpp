#pragma once
// A branch-free float exponential, shared by the float RBF evaluator (terramap/vision/float_rbf.hpp)
// and mean shift's Gaussian kernel (mean_shift.cpp): loops over it vectorise.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace terramap {

/// e^x for x in [-87, 0], |relative error| < 2e-7: 2^x = 2^n 2^r, n = round(x log2 e),
/// r in [-1/2, 1/2], 2^r by its degree-6 Taylor series.
inline float fastExp(float x) {
  x = std::max(x, -87.0f);
  const float t = x * 1.44269504089f;
  const float n = std::floor(t + 0.5f);
  const float r = (t - n) * 0.693147180560f;  // e^r, r in [-0.35, 0.35]
  float p = 1.0f / 720.0f;
  p = p * r + 1.0f / 120.0f;
  p = p * r + 1.0f / 24.0f;
  p = p * r + 1.0f / 6.0f;
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
  const int32_t bits = (int32_t(n) + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return p * scale;
}

}  // namespace terramap
