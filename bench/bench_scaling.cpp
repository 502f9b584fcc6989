// Scaling of the whole ground pipeline with the size of the cloud (issue 11 part 3): KITTI 00
// 000000 copied 1, 2, 4 and 8 times side by side, 200 m apart along x, into one cloud in
// memory, labelled by one GroundEstimator with the vehicle and with the airborne model.
// `--first-call`: the first run() in a fresh process against warm runs. Run through scripts/bench, which prints ns/point medians and the 8-vs-1 ratio.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "terramap/core/timer.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/ground.hpp"

namespace {

std::string envOr(const char* name, const std::string& def) {
  const char* v = std::getenv(name);
  return v ? v : def;
}

constexpr float kSpacing = 200.f;  // m between the copies, as issue 11 measured

const terramap::Scan* baseScan() {
  static terramap::Scan scan;
  static bool tried = false, ok = false;
  if (!tried) {
    tried = true;
    const std::string path = envOr("TERRAMAP_BENCH_SCAN", std::string(TERRAMAP_SOURCE_DIR) +
                                                              "/../shared/data/kitti_odometry_00/velodyne/000000.bin");
    if (std::filesystem::exists(path)) {
      scan = terramap::io::readScan(path);
      ok = true;
    }
  }
  return ok ? &scan : nullptr;
}

/// `copies` copies of the base scan, copy k shifted by k * 200 m in x (no-returns stay put).
const terramap::Scan* mergedScan(int copies) {
  static std::map<int, terramap::Scan> cache;
  const terramap::Scan* base = baseScan();
  if (!base) return nullptr;
  auto it = cache.find(copies);
  if (it != cache.end()) return &it->second;
  terramap::Scan& m = cache[copies];
  m.points.reserve(base->size() * size_t(copies));
  for (int k = 0; k < copies; ++k)
    for (terramap::Point p : base->points) {
      if (!terramap::isInvalid(p)) p.x += kSpacing * float(k);
      m.points.push_back(p);
    }
  return &m;
}

const terramap::GroundModel* model(const std::string& name) {
  static std::map<std::string, terramap::GroundModel> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return &it->second;
  const std::string path = std::string(TERRAMAP_SOURCE_DIR) + "/data/models/" + name + ".model";
  if (!std::filesystem::exists(path)) return nullptr;
  return &(cache[name] = terramap::GroundModel::deserialize(terramap::io::readTextFile(path)));
}

void scaling(benchmark::State& state, const std::string& model_name) {
  const int copies = int(state.range(0));
  const terramap::Scan* scan = mergedScan(copies);
  const terramap::GroundModel* m = model(model_name);
  if (!scan || !m) { state.SkipWithError("KITTI 000000 or the model is missing"); return; }
  terramap::GroundEstimator est(*m);
  est.run(*scan);  // warm: buffers sized
  const terramap::GroundResult* rp = nullptr;
  for (auto _ : state) {
    rp = &est.run(*scan);
    benchmark::DoNotOptimize(rp->labels.data());
  }
  state.counters["points"] = double(scan->size());
  state.counters["features_ms"] = rp->features_ms;
  state.counters["seeds_ms"] = rp->seed_ms;
  state.counters["tin_ms"] = rp->tin_ms;
  state.counters["label_ms"] = rp->label_ms;
}

void BM_ScalingVehicle(benchmark::State& state) { scaling(state, "vehicle"); }
void BM_ScalingAirborne(benchmark::State& state) { scaling(state, "airborne"); }
BENCHMARK(BM_ScalingVehicle)->Arg(1)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->MinTime(0.2);
BENCHMARK(BM_ScalingAirborne)->Arg(1)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond)->MinTime(0.2);

}  // namespace

// `bench_scaling --first-call`: one process, one estimator: prints the first run() and the
// median of 20 warm runs on KITTI 000000 with the vehicle model (scripts/bench runs it in
// fresh processes, so the first call pays every first-touch page fault).
int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--first-call") {
    const terramap::Scan* scan = baseScan();
    const terramap::GroundModel* m = model("vehicle");
    if (!scan || !m) return 1;
    terramap::GroundEstimator est(*m);
    terramap::Timer t;
    const terramap::GroundResult r = est.run(*scan);
    const double first = t.ms();
    std::vector<double> warm;
    for (int k = 0; k < 20; ++k) {
      terramap::Timer w;
      est.run(*scan);
      warm.push_back(w.ms());
    }
    std::sort(warm.begin(), warm.end());
    std::printf("first %.3f warm %.3f (first call: grid %.2f features %.2f svm %.2f seeds %.2f tin %.2f label %.2f ms)\n",
                first, 0.5 * (warm[9] + warm[10]), r.grid_ms, r.features_ms, r.classify_ms, r.seed_ms,
                r.tin_ms, r.label_ms);
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
