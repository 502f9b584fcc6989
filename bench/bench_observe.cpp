// Moving objects seen by a still camera (Yi, Song & Cho 2014 §3.1, §3.3; lib/observe) on the PETS
// 2009 S2.L1 video (768x576, 10 fps), one thread. The first 200 frames are decoded before the
// timings. BM_ObserveDetectTrack: MotionDetector::detect + Tracker::update per frame, over the
// frames after the detector's warm-up (the warm-up frames are fed outside the timing), at detection
// scales 0.5 (default) and 1; counters give the median and 90th percentile per frame, the frames/s
// of the median and the stage split. BM_ObserveOneShot: constructing a detector and a tracker
// and processing the first frame, repeated in one process (memory of earlier repeats reused).
// BM_ObserveDecode: cv::VideoCapture::read per frame. `bench_observe --first-call SCALE`: the
// same one-shot as the first call of a fresh process (it pays MOG2's first-touch page faults of
// its model, 5 Gaussians x 5 floats a pixel), beside the median of 20 in-process repeats;
// scripts/bench runs it in fresh processes. Issue 9 target: detection and tracking at least 100
// frames/s.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "terramap/core/timer.hpp"
#include "terramap/observe/motion.hpp"
#include "terramap/observe/tracker.hpp"

namespace {

using namespace terramap;
using namespace terramap;

constexpr int kFrames = 200;

std::string videoPath() { return std::string(TERRAMAP_SOURCE_DIR) + "/../shared/data/pets2009_vtest/vtest.avi"; }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

struct Frames {
  std::vector<cv::Mat> bgr;
  Frames() {
    cv::setNumThreads(1);  // one thread: OpenCV's resize, MOG2, morphology, the decoder's conversions
    if (!std::filesystem::exists(videoPath())) return;
    cv::VideoCapture cap(videoPath());
    if (!cap.isOpened()) return;
    std::vector<double> decode;
    cv::Mat f;
    for (int i = 0; i < kFrames; ++i) {
      Timer t;
      if (!cap.read(f)) break;
      decode.push_back(t.ms());
      bgr.push_back(f.clone());
    }
    if (!bgr.empty())
      std::printf("observe: %zu frames %dx%d of vtest.avi decoded before the timings, decode median %.2f ms/frame\n",
                  bgr.size(), bgr[0].cols, bgr[0].rows, percentile(decode, 0.5));
  }
};

const Frames& frames() {
  static Frames f;
  return f;
}

void BM_ObserveDetectTrack(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frames& f = frames();
  if (f.bgr.size() < size_t(kFrames)) {
    state.SkipWithError("shared PETS 2009 vtest.avi missing or undecodable");
    return;
  }
  MotionParams mp;
  mp.scale = double(state.range(0)) / 100.0;
  std::vector<double> total, subtract, morph, comps, track;
  double blobs = 0;
  int calls = 0;
  size_t next = f.bgr.size();
  MotionDetector det(mp);
  Tracker tracker;
  for (auto _ : state) {
    if (next == f.bgr.size()) {
      state.PauseTiming();
      det = MotionDetector(mp);
      tracker = Tracker();
      for (next = 0; next < size_t(mp.warmup); ++next) tracker.update(int(next), det.detect(f.bgr[next]));
      state.ResumeTiming();
    }
    Timer t;
    MotionResult mr;
    const std::vector<Blob> b = det.detect(f.bgr[next], &mr);
    const TrackerResult tr = tracker.update(int(next), b);
    total.push_back(t.ms());
    ++next;
    benchmark::DoNotOptimize(tr.active);
    subtract.push_back(mr.subtract_ms);  // resize + MOG2
    morph.push_back(mr.morphology_ms);
    comps.push_back(mr.components_ms);
    track.push_back(tr.ms);
    blobs += double(b.size());
    ++calls;
  }
  const double med = percentile(total, 0.5);
  state.counters["median_ms"] = med;
  state.counters["p90_ms"] = percentile(total, 0.9);
  state.counters["fps_median"] = med > 0 ? 1000.0 / med : 0;
  state.counters["subtract_median_ms"] = percentile(subtract, 0.5);
  state.counters["morphology_median_ms"] = percentile(morph, 0.5);
  state.counters["components_median_ms"] = percentile(comps, 0.5);
  state.counters["tracker_median_ms"] = percentile(track, 0.5);
  state.counters["blobs_per_frame"] = calls ? blobs / calls : 0;
  state.counters["frames_per_s"] = benchmark::Counter(double(calls), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ObserveDetectTrack)->ArgName("scale_pct")->Arg(50)->Arg(100)->Iterations(kFrames - 20)
    ->Unit(benchmark::kMillisecond);

void BM_ObserveOneShot(benchmark::State& state) {
  cv::setNumThreads(1);
  const Frames& f = frames();
  if (f.bgr.empty()) { state.SkipWithError("shared PETS 2009 vtest.avi missing or undecodable"); return; }
  MotionParams mp;
  mp.scale = double(state.range(0)) / 100.0;
  for (auto _ : state) {
    MotionDetector det(mp);
    Tracker tracker;
    const TrackerResult tr = tracker.update(0, det.detect(f.bgr[0]));
    benchmark::DoNotOptimize(tr.active);
  }
}
BENCHMARK(BM_ObserveOneShot)->ArgName("scale_pct")->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

void BM_ObserveDecode(benchmark::State& state) {
  cv::setNumThreads(1);
  if (!std::filesystem::exists(videoPath())) { state.SkipWithError("shared PETS 2009 vtest.avi missing"); return; }
  cv::VideoCapture cap(videoPath());
  cv::Mat f;
  int n = 0;
  for (auto _ : state) {
    if (!cap.read(f)) {
      state.PauseTiming();
      cap.open(videoPath());
      state.ResumeTiming();
      if (!cap.read(f)) { state.SkipWithError("vtest.avi: decode failed"); break; }
    }
    benchmark::DoNotOptimize(f.data);
    ++n;
  }
  state.counters["frames_per_s"] = benchmark::Counter(double(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ObserveDecode)->Iterations(kFrames)->Unit(benchmark::kMillisecond);

double oneShot(const cv::Mat& frame, double scale) {
  Timer t;
  MotionParams mp;
  mp.scale = scale;
  MotionDetector det(mp);
  Tracker tracker;
  const TrackerResult tr = tracker.update(0, det.detect(frame));
  benchmark::DoNotOptimize(tr.active);
  return t.ms();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--first-call") {
    cv::setNumThreads(1);
    cv::VideoCapture cap(videoPath());
    cv::Mat frame;
    if (!cap.isOpened() || !cap.read(frame)) {
      std::fprintf(stderr, "%s: cannot decode the first frame\n", videoPath().c_str());
      return 1;
    }
    const double scale = std::atof(argv[2]);
    const double first = oneShot(frame, scale);
    std::vector<double> warm;
    for (int k = 0; k < 20; ++k) warm.push_back(oneShot(frame, scale));
    std::printf("first %.3f warm %.3f\n", first, percentile(warm, 0.5));
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
