#pragma once
// Random draws that give the same numbers on every platform and standard library (std::
// uniform_int_distribution does not): sampling and fold splits stay reproducible by seed.
#include <cstddef>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace terramap {

/// Uniform index in [0, n) from one 32-bit draw (multiply-shift); n <= 2^32.
inline size_t uniformIndex(std::mt19937& rng, size_t n) { return size_t((uint64_t(rng()) * uint64_t(n)) >> 32); }

/// Keeps the first min(k, size) elements of a seeded shuffle of v (partial Fisher-Yates with
/// uniformIndex), in draw order.
template <class T>
void takeRandom(std::vector<T>& v, size_t k, std::mt19937& rng) {
  k = k < v.size() ? k : v.size();
  for (size_t i = 0; i < k; ++i) std::swap(v[i], v[i + uniformIndex(rng, v.size() - i)]);
  v.resize(k);
}

}  // namespace terramap
