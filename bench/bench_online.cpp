// Online learning (Zhou et al. 2012 §7), one thread, on two traverses: a simulated 640x480 forest
// (seed 1, a scan every frame) and the real KITTI raw traverse ../shared/data/kitti_raw_0926
// (1242x375, frames 0-30; skipped with a message when the data is absent). The learner is trained
// from the LIDAR at frame 0 outside the timed loops, then
//   BM_OnlineStep/<scene>       one step() without retraining, with the frame's scan: features,
//                               dense table, self-evaluation and the scan's labels (ground
//                               stage, eq. 16, painting); frames 1-30 in turn. Issue 21: <= 30 ms
//                               at 640x480, <= 45 ms at 1242x375 (median);
//   BM_OnlineStepNoScan/<scene> the same without scans (the classifier alone, as between scans);
//   BM_OnlineRefresh/<scene>    one LIDAR refresh (the whole selfsup chain on the frame: ground,
//                               training pixels, AdaBoost reselection and CV on refresh_samples
//                               pixels, SVM, dense table, refinement), frames 1-30; issue 21: <= 1 s;
//   BM_OnlineRetrain/<scene>    one vision retraining (SVM fit on the bounded database + table).
// `bench_online --first-call` instead prints one line for a fresh process: the first frame
// (construct + selfsup: ground, training set, AdaBoost selection, CV, SVM, table) and the first
// vision step after it (first touch of the buffers), for scripts/bench to take medians of.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/timer.hpp"
#include "terramap/io/camera_sequence.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/online.hpp"
#include "terramap/sim/forest.hpp"

namespace {

using namespace terramap;

constexpr int kFrames = 31;

GroundModel groundModel() {
  return GroundModel::deserialize(io::readTextFile(std::string(TERRAMAP_SOURCE_DIR) + "/data/models/vehicle.model"));
}

struct Scene {
  bool ok = false;
  std::string why;  // when not ok
  CameraModel camera;
  std::vector<cv::Mat> images;
  std::vector<Scan> scans;
};

Scene& simScene() {
  static Scene s = [] {
    Scene s;
    cv::setNumThreads(1);
    sim::ForestParams fp;
    fp.seed = 1;
    const sim::ForestSimulator sim(fp, kFrames);
    s.camera = sim.camera();
    for (int k = 0; k < kFrames; ++k) {
      sim::ForestFrame f = sim.frame(k);
      s.images.push_back(f.image);
      s.scans.push_back(std::move(f.scan));
    }
    s.ok = true;
    return s;
  }();
  return s;
}

Scene& kittiScene() {
  static Scene s = [] {
    Scene s;
    cv::setNumThreads(1);
    const std::string dir = std::string(TERRAMAP_SOURCE_DIR) + "/../shared/data/kitti_raw_0926";
    if (!std::filesystem::exists(dir)) {
      s.why = dir + " is absent";
      return s;
    }
    io::CameraSequenceOptions o;
    o.max_frames = kFrames;
    const io::CameraSequence seq = io::openCameraSequence(dir, o);
    for (const io::CameraSequenceFrame& f : seq.frames) {
      s.images.push_back(io::readColorImage(f.image));
      s.scans.push_back(io::readScan(f.scan));
    }
    s.camera = io::readFrameCalibration(seq, 0, s.images[0].cols, s.images[0].rows);
    s.ok = s.images.size() == size_t(kFrames);
    if (!s.ok) s.why = "fewer than 31 frames";
    return s;
  }();
  return s;
}

Scene& scene(const benchmark::State& state) { return state.range(0) == 0 ? simScene() : kittiScene(); }

/// A learner trained at frame 0 of `s`; nullptr (and the benchmark skipped) when it cannot be.
std::unique_ptr<OnlineLearner> trained(benchmark::State& state, Scene& s, const OnlineParams& p) {
  if (!s.ok) {
    state.SkipWithError(s.why.c_str());
    return nullptr;
  }
  auto learner = std::make_unique<OnlineLearner>(groundModel(), s.camera, p);
  if (learner->step(s.images[0], &s.scans[0]).status != Status::kOk) {
    state.SkipWithError("first frame failed");
    return nullptr;
  }
  return learner;
}

void stepBench(benchmark::State& state, bool scans) {
  Scene& s = scene(state);
  OnlineParams p;
  p.margin = 1.0;        // never triggers: the step alone
  p.lidar_every = 0;     // no refresh
  p.refresh_drop = 0;
  p.lidar_labels = scans;
  auto learner = trained(state, s, p);
  if (!learner) return;
  size_t k = 1;
  double feat = 0, cls = 0, ev = 0, lg = 0, ll = 0, lp = 0;
  size_t n = 0;
  for (auto _ : state) {
    OnlineStepResult r = learner->step(s.images[k], scans ? &s.scans[k] : nullptr);
    benchmark::DoNotOptimize(r.mask.data);
    feat += r.features_ms;
    cls += r.classify_ms;
    ev += r.eval_ms;
    lg += r.lidar_ground_ms;
    ll += r.lidar_labels_ms;
    lp += r.lidar_paint_ms;
    ++n;
    k = k + 1 < s.images.size() ? k + 1 : 1;
  }
  state.counters["features_ms"] = feat / double(n);
  state.counters["classify_ms"] = cls / double(n);
  state.counters["eval_ms"] = ev / double(n);
  if (scans) {
    state.counters["ground_ms"] = lg / double(n);
    state.counters["labels_ms"] = ll / double(n);
    state.counters["paint_ms"] = lp / double(n);
  }
  state.counters["svs"] = double(learner->model().svm.supportVectors().size());
}

void BM_OnlineStep(benchmark::State& state) { stepBench(state, true); }
void BM_OnlineStepNoScan(benchmark::State& state) { stepBench(state, false); }

void BM_OnlineRefresh(benchmark::State& state) {
  Scene& s = scene(state);
  OnlineParams p;
  p.lidar_every = 1;  // every step refreshes from its scan
  auto learner = trained(state, s, p);
  if (!learner) return;
  size_t k = 1, refreshed = 0;
  for (auto _ : state) {
    OnlineStepResult r = learner->step(s.images[k], &s.scans[k]);
    refreshed += r.lidar_trained ? 1 : 0;
    k = k + 1 < s.images.size() ? k + 1 : 1;
  }
  state.counters["refreshed"] = double(refreshed);
  state.counters["svs"] = double(learner->model().svm.supportVectors().size());
}

void BM_OnlineRetrain(benchmark::State& state) {
  Scene& s = scene(state);
  OnlineParams p;
  auto learner = trained(state, s, p);
  if (!learner) return;
  size_t retrained = 0;
  for (size_t k = 1; k < s.images.size(); ++k) retrained += learner->step(s.images[k], nullptr).retrained;
  for (auto _ : state) learner->retrain();
  state.counters["rows"] = double(learner->trainingSize());
  state.counters["svs"] = double(learner->model().svm.supportVectors().size());
  state.counters["retrainings_before"] = double(retrained);
}

// range(0): 0 the simulated 640x480 forest, 1 KITTI raw 1242x375.
BENCHMARK(BM_OnlineStep)->ArgName("kitti")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(30);
BENCHMARK(BM_OnlineStepNoScan)->ArgName("kitti")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(30);
BENCHMARK(BM_OnlineRefresh)->ArgName("kitti")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_OnlineRetrain)->ArgName("kitti")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

int firstCall() {
  cv::setNumThreads(1);
  sim::ForestParams fp;
  fp.seed = 1;
  const sim::ForestSimulator sim(fp, 2);
  const sim::ForestFrame f0 = sim.frame(0), f1 = sim.frame(1);
  Timer t;
  OnlineLearner learner(groundModel(), sim.camera(), OnlineParams{});
  const OnlineStepResult r0 = learner.step(f0.image, &f0.scan);
  const double first = t.lap();
  const OnlineStepResult r1 = learner.step(f1.image, nullptr);
  const double second = t.lap();
  if (r0.status != Status::kOk || r1.status != Status::kOk) return 1;
  std::printf("first-frame %.1f ms, first-vision-step %.2f ms%s\n", first, second, r1.retrained ? " (retrained)" : "");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::strcmp(argv[1], "--first-call") == 0) return firstCall();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
