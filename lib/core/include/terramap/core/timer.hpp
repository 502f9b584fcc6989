#pragma once
#include <chrono>

namespace terramap {

/// Wall-clock stopwatch in milliseconds.
class Timer {
 public:
  Timer() : t0_(clock::now()) {}
  void reset() { t0_ = clock::now(); }
  double ms() const { return std::chrono::duration<double, std::milli>(clock::now() - t0_).count(); }
  /// Milliseconds since the last lap() (or construction), then restarts.
  double lap() {
    const auto now = clock::now();
    const double d = std::chrono::duration<double, std::milli>(now - t0_).count();
    t0_ = now;
    return d;
  }

 private:
  using clock = std::chrono::steady_clock;
  clock::time_point t0_;
};

}  // namespace terramap
