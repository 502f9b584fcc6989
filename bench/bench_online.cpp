// Online learning (Zhou et al. 2012 §7) on a simulated 640x480 forest traverse (seed 1), one
// thread: the learner is trained from the LIDAR at frame 0 outside the timed loops, then
//   BM_OnlineStep     one step() without retraining (selected features, dense table,
//                     morphological self-evaluation), frames 1-30 in turn; issue 8: <= 30 ms;
//   BM_OnlineRetrain  one retraining (SVM fit on the bounded training database + the dense
//                     table) after 30 frames of online learning; issue 8: <= 1 s.
// `bench_online --first-call` instead prints one line for a fresh process: the first frame
// (construct + selfsup: ground, training set, AdaBoost selection, CV, SVM, table) and the first
// vision step after it (first touch of the buffers), for scripts/bench to take medians of.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/timer.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/online.hpp"
#include "terramap/sim/forest.hpp"

namespace {

using namespace terramap;

constexpr int kFrames = 31;

GroundModel groundModel() {
  return GroundModel::deserialize(io::readTextFile(std::string(TERRAMAP_SOURCE_DIR) + "/data/models/vehicle.model"));
}

struct Fixture {
  bool ok = false;
  std::unique_ptr<sim::ForestSimulator> sim;
  std::vector<cv::Mat> images;
  Scan scan0;
  Fixture() {
    cv::setNumThreads(1);
    sim::ForestParams fp;
    fp.seed = 1;
    sim = std::make_unique<sim::ForestSimulator>(fp, kFrames);
    for (int k = 0; k < kFrames; ++k) {
      sim::ForestFrame f = sim->frame(k);
      images.push_back(f.image);
      if (k == 0) scan0 = f.scan;
    }
    ok = true;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_OnlineStep(benchmark::State& state) {
  Fixture& f = fixture();
  OnlineParams p;
  p.margin = 1.0;  // never triggers: the step alone
  OnlineLearner learner(groundModel(), f.sim->camera(), p);
  if (learner.step(f.images[0], &f.scan0).status != Status::kOk) {
    state.SkipWithError("first frame failed");
    return;
  }
  size_t k = 1;
  double feat = 0, cls = 0, ev = 0;
  size_t n = 0;
  for (auto _ : state) {
    OnlineStepResult r = learner.step(f.images[k], nullptr);
    benchmark::DoNotOptimize(r.mask.data);
    feat += r.features_ms;
    cls += r.classify_ms;
    ev += r.eval_ms;
    ++n;
    k = k + 1 < f.images.size() ? k + 1 : 1;
  }
  state.counters["features_ms"] = feat / double(n);
  state.counters["classify_ms"] = cls / double(n);
  state.counters["eval_ms"] = ev / double(n);
  state.counters["svs"] = double(learner.model().svm.supportVectors().size());
}
BENCHMARK(BM_OnlineStep)->Unit(benchmark::kMillisecond)->Iterations(30);

void BM_OnlineRetrain(benchmark::State& state) {
  Fixture& f = fixture();
  OnlineLearner learner(groundModel(), f.sim->camera(), OnlineParams{});
  if (learner.step(f.images[0], &f.scan0).status != Status::kOk) {
    state.SkipWithError("first frame failed");
    return;
  }
  size_t retrained = 0;
  for (size_t k = 1; k < f.images.size(); ++k) retrained += learner.step(f.images[k], nullptr).retrained;
  for (auto _ : state) learner.retrain();
  state.counters["rows"] = double(learner.trainingSize());
  state.counters["svs"] = double(learner.model().svm.supportVectors().size());
  state.counters["retrainings_before"] = double(retrained);
}
BENCHMARK(BM_OnlineRetrain)->Unit(benchmark::kMillisecond)->Iterations(3);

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
