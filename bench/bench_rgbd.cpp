// RGB-D odometry step() (Yi, Song & Cho 2014 Algorithm 3, lib/mapping) on ICL-NUIM living room 1
// frames 0-59 (640x480, depth in mm), one thread. Frames are decoded before the timed loop; each
// iteration is one step() on the next frame of the sequence (frame-to-keyframe state carried
// over; at the end of the frames the odometry is reset outside the timing). Counters give the
// median and 90th percentile of step() over all timed calls, and its stage split.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/io/rgbd_frames.hpp"
#include "terramap/mapping/rgbd_odometry.hpp"

namespace {

using namespace terramap;

struct Frames {
  std::vector<cv::Mat> color, depth;
  Frames() {
    const std::string d = std::string(TERRAMAP_SOURCE_DIR) + "/../shared/data/icl_livingroom1/sequence";
    if (!std::filesystem::is_directory(d)) return;
    const io::RgbdSequence seq = io::openRgbdSequence(d);
    for (size_t i = 0; i < std::min<size_t>(60, seq.frames.size()); ++i) {
      const io::RgbdImages f = io::readRgbdFrame(seq, i);
      color.push_back(f.color);
      depth.push_back(f.depth);
    }
  }
};

const Frames& frames() {
  static Frames f;
  return f;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

void BM_RgbdStep(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frames& f = frames();
  if (f.color.size() < 2) { state.SkipWithError("shared ICL living room 1 sequence missing"); return; }
  RgbdOdometryParams p;
  p.keyframe_translation_m = state.range(0) ? p.keyframe_translation_m : 0.0;  // 0: frame to frame
  RgbdOdometry odo(PinholeIntrinsics{}, p);
  size_t next = 0;
  std::vector<double> total, feat, ransac, icp;
  int ok = 0;
  for (auto _ : state) {
    if (next == 0 || next == f.color.size()) {
      state.PauseTiming();
      odo.reset();
      odo.step(f.color[0], f.depth[0]);
      next = 1;
      state.ResumeTiming();
    }
    const RgbdOdometryResult r = odo.step(f.color[next], f.depth[next]);
    ++next;
    benchmark::DoNotOptimize(r.T_world_cam);
    total.push_back(r.total_ms);
    feat.push_back(r.features_ms);
    ransac.push_back(r.ransac_ms);
    icp.push_back(r.icp_ms);
    ok += r.tracking == RgbdOdometryResult::Tracking::kOk;
  }
  state.counters["median_ms"] = percentile(total, 0.5);
  state.counters["p90_ms"] = percentile(total, 0.9);
  state.counters["features_median_ms"] = percentile(feat, 0.5);  // pyramid, normals, corners, ORB
  state.counters["ransac_median_ms"] = percentile(ransac, 0.5);   // matching + RANSAC
  state.counters["icp_median_ms"] = percentile(icp, 0.5);
  state.counters["tracked_ok"] = total.empty() ? 0 : double(ok) / total.size();
}
BENCHMARK(BM_RgbdStep)->ArgName("keyframes")->Arg(1)->Arg(0)->Iterations(177)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
