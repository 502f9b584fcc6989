#pragma once
// Random draws that give the same numbers on every platform and standard library (std::
// uniform_int_distribution does not): sampling and fold splits stay reproducible by seed.
#include <cstddef>
#include <cstdint>
#include <random>

namespace terramap {

/// Uniform index in [0, n) from one 32-bit draw (multiply-shift); n <= 2^32.
inline size_t uniformIndex(std::mt19937& rng, size_t n) { return size_t((uint64_t(rng()) * uint64_t(n)) >> 32); }

}  // namespace terramap
