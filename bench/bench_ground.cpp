// Kernels of the LIDAR ground pipeline on a real KITTI scan (setup outside the timed loop).
// Run through scripts/bench, which prints the machine and the medians.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "terramap/geometry/column_grid.hpp"
#include "terramap/geometry/ground_features.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/ground.hpp"

namespace {

std::string envOr(const char* name, const std::string& def) {
  const char* v = std::getenv(name);
  return v ? v : def;
}

struct Fixture {
  terramap::Scan scan;
  terramap::GroundModel model;
  bool ok = false;
  Fixture() {
    const std::string scan_path = envOr("TERRAMAP_BENCH_SCAN", std::string(TERRAMAP_SOURCE_DIR) +
                                                                   "/../shared/data/kitti_odometry_00/velodyne/000000.bin");
    const std::string model_path = envOr("TERRAMAP_BENCH_MODEL", std::string(TERRAMAP_SOURCE_DIR) + "/data/models/vehicle.model");
    if (!std::filesystem::exists(scan_path) || !std::filesystem::exists(model_path)) return;
    scan = terramap::io::readScan(scan_path);
    model = terramap::GroundModel::deserialize(terramap::io::readTextFile(model_path));
    ok = true;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_GroundPipeline(benchmark::State& state) {
  Fixture& f = fixture();
  if (!f.ok) { state.SkipWithError("scan or model missing (TERRAMAP_BENCH_SCAN / TERRAMAP_BENCH_MODEL)"); return; }
  terramap::GroundEstimator est(f.model);
  const terramap::GroundResult* rp = nullptr;
  for (auto _ : state) {
    rp = &est.run(f.scan);
    benchmark::DoNotOptimize(rp->labels.data());
  }
  const terramap::GroundResult& r = *rp;
  state.counters["points"] = double(f.scan.size());
  state.counters["grid_ms"] = r.grid_ms;
  state.counters["features_ms"] = r.features_ms;
  state.counters["svm_ms"] = r.classify_ms;
  state.counters["seeds_ms"] = r.seed_ms;
  state.counters["tin_ms"] = r.tin_ms;
  state.counters["label_ms"] = r.label_ms;
}
BENCHMARK(BM_GroundPipeline)->Unit(benchmark::kMillisecond)->Repetitions(20)->ReportAggregatesOnly(true);

void BM_ColumnGrid(benchmark::State& state) {
  Fixture& f = fixture();
  if (!f.ok) { state.SkipWithError("scan missing"); return; }
  terramap::ColumnGrid g;
  for (auto _ : state) {
    g.build(f.scan, f.model.params.grid);
    benchmark::DoNotOptimize(g.minima().data());
  }
}
BENCHMARK(BM_ColumnGrid)->Unit(benchmark::kMillisecond)->Repetitions(20)->ReportAggregatesOnly(true);

void BM_GroundFeatures(benchmark::State& state) {
  Fixture& f = fixture();
  if (!f.ok) { state.SkipWithError("scan missing"); return; }
  terramap::ColumnGrid g;
  g.build(f.scan, f.model.params.grid);
  terramap::GroundFeatureMatrix F;
  terramap::GroundFeatureWorkspace ws;  // reused, as GroundEstimator does
  for (auto _ : state) {
    terramap::computeGroundFeatures(f.scan, g, f.model.params.features, F, &ws);
    benchmark::DoNotOptimize(F.values.data());
  }
}
BENCHMARK(BM_GroundFeatures)->Unit(benchmark::kMillisecond)->Repetitions(20)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
