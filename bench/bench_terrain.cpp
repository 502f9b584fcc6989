// Dense terrain classification (Yi, Song & Cho 2014 §3.5) of a 768x576 frame on one thread: the
// supervised model is trained once (outside the timed loop) on 400 background / 200 sidewalk /
// 200 road patches of the simulated street scene (seed 1) and its truth, then every pixel of
// the frame of another seed is classified (OpenCV held to one thread as well). One line before the benchmarks gives the model's
// support vectors and its error rate on that frame. Issue 9 target: at most 50 ms a frame.
#include <benchmark/benchmark.h>

#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "terramap/sim/street.hpp"
#include "terramap/vision/terrain_classifier.hpp"

namespace {

using namespace terramap;

struct Fixture {
  bool ok = false;
  cv::Mat image, truth;
  TerrainModel model;
  Fixture() {
    cv::setNumThreads(1);  // one thread: OpenCV's colour conversions too
    sim::StreetParams sp;
    sp.seed = 1;
    const sim::StreetSimulator train(sp, 1);
    const cv::Mat truth1 = train.terrainTruth();
    const TerrainTrainResult r =
        trainTerrainModel(train.frame(0).image, sampleTerrainPatches(truth1, TerrainSamplingParams{}), {}, model);
    if (r.status != Status::kOk) return;
    sp.seed = 2;
    const sim::StreetSimulator test(sp, 1);
    image = test.frame(0).image;
    truth = test.terrainTruth();
    cv::Mat labels;
    TerrainClassifier(model).classify(image, labels);
    std::printf("terrain model: %zu support vectors, C %g gamma %g, cv %.4f; error rate on seed 2 frame 0: %.2f %%\n",
                r.support_vectors, r.C, r.gamma, r.cv_accuracy,
                100.0 * (1.0 - double(cv::countNonZero(labels == truth)) / double(truth.total())));
    ok = true;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_TerrainDense768x576(benchmark::State& state) {
  Fixture& f = fixture();
  if (!f.ok) {
    state.SkipWithError("training failed");
    return;
  }
  TerrainClassifier tc(f.model);
  tc.setStride(int(state.range(0)));
  cv::Mat labels;
  TerrainResult r;
  for (auto _ : state) {
    r = tc.classify(f.image, labels);
    benchmark::DoNotOptimize(labels.data);
  }
  state.counters["patches"] = double(r.patches);
  state.counters["features_ms"] = r.features_ms;
  state.counters["predict_ms"] = r.predict_ms;
  state.counters["labels_ms"] = r.labels_ms;
}
BENCHMARK(BM_TerrainDense768x576)->Arg(6)->Arg(4)->Arg(12)->Unit(benchmark::kMillisecond);

/// The one-shot call rgbd-map makes per frame (a classifier and its buffers built each call), on
/// the frame resized to the RGB-D simulator's 640x480.
void BM_TerrainOneShot640x480(benchmark::State& state) {
  Fixture& f = fixture();
  if (!f.ok) {
    state.SkipWithError("training failed");
    return;
  }
  cv::Mat small;
  cv::resize(f.image, small, cv::Size(640, 480), 0, 0, cv::INTER_AREA);
  for (auto _ : state) {
    cv::Mat labels = classifyTerrainDense(small, f.model);
    benchmark::DoNotOptimize(labels.data);
  }
}
BENCHMARK(BM_TerrainOneShot640x480)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
