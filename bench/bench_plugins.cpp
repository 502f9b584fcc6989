// The PCL plugins read the cloud in place (issue 23): ColumnMinFilter<PointXYZ> over a 10 M point
// cloud against the copying adapter it replaced (the cloud copied into terramap points, then the
// same column grid), one thread.
//   BM_ColumnMinima/view  the plugin: the grid reads the pcl::PointCloud through a PointView;
//   BM_ColumnMinima/copy  the old adapter: copy to std::vector<terramap::Point>, then the grid.
//   BM_GroundFeatures/view  GroundFeatureEstimation<PointXYZ> (a pcl::Feature): f1..f8 of the
//                           column minima, the cloud read through a PointView;
//   BM_GroundFeatures/copy  the old adapter: the cloud copied into a terramap::Scan, then the same.
// `bench_plugins --peak view|copy|features-view|features-copy` instead runs one of them in this
// fresh process and prints its peak RSS beyond the cloud's (scripts/bench takes all four), since a
// benchmark loop cannot show it.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdio>
#include <cstring>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "terramap/features/ground_feature_estimation.hpp"
#include "terramap/filters/column_min_filter.hpp"
#include "terramap/geometry/column_grid.hpp"

namespace {

constexpr size_t kPoints = 10'000'000;

pcl::PointCloud<pcl::PointXYZ>::Ptr bigCloud() {
  static pcl::PointCloud<pcl::PointXYZ>::Ptr c = [] {
    auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    cloud->resize(kPoints);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-200.f, 200.f), h(-2.f, 2.f);
    for (auto& p : *cloud) p = pcl::PointXYZ(u(rng), u(rng), h(rng));
    return cloud;
  }();
  return c;
}

size_t viaView(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud) {
  terramap::ColumnMinFilter<pcl::PointXYZ> f;
  f.setInputCloud(cloud);
  pcl::Indices out;
  f.filter(out);
  return out.size();
}

size_t viaCopy(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud) {
  // The adapter before issue 23: every selected point copied into terramap's layout.
  pcl::Indices sel(cloud->size());
  for (size_t k = 0; k < sel.size(); ++k) sel[k] = int(k);
  std::vector<terramap::Point> pts(sel.size());
  for (size_t k = 0; k < sel.size(); ++k) {
    const auto& p = (*cloud)[size_t(sel[k])];
    pts[k] = terramap::Point{p.x, p.y, p.z, 0.f};
  }
  terramap::ColumnGrid grid;
  grid.build(pts.data(), pts.size(), terramap::ColumnGridParams{});
  std::vector<char> is_min(sel.size(), 0);
  for (int32_t m : grid.minima()) is_min[size_t(m)] = 1;
  pcl::Indices out;
  for (size_t k = 0; k < sel.size(); ++k)
    if (is_min[k]) out.push_back(sel[k]);
  return out.size();
}

void BM_ColumnMinima(benchmark::State& state) {
  const auto cloud = bigCloud();
  size_t n = 0;
  for (auto _ : state) benchmark::DoNotOptimize(n = state.range(0) ? viaCopy(cloud) : viaView(cloud));
  state.counters["minima"] = double(n);
  state.counters["points"] = double(cloud->size());
}
BENCHMARK(BM_ColumnMinima)->ArgName("copy")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

size_t featuresViaView(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud) {
  terramap::GroundFeatureEstimation<pcl::PointXYZ> est;
  est.setInputCloud(cloud);
  pcl::PointCloud<terramap::GroundFeatureSignature> out;  // one row per point: NaN off the minima
  est.compute(out);
  return est.getColumnMinima().size();
}

size_t featuresViaCopy(const pcl::PointCloud<pcl::PointXYZ>::Ptr& cloud) {
  // The adapter before issue 23: the cloud copied into a terramap::Scan, then the same features,
  // scattered into the same per-point output.
  terramap::Scan scan;
  scan.points.resize(cloud->size());
  for (size_t k = 0; k < cloud->size(); ++k) {
    const auto& p = (*cloud)[k];
    scan.points[k] = terramap::Point{p.x, p.y, p.z, 0.f};
  }
  terramap::ColumnGrid grid;
  grid.build(scan, terramap::ColumnGridParams{});
  terramap::GroundFeatureMatrix m;
  computeGroundFeatures(scan, grid, terramap::GroundFeatureParams{}, m);
  pcl::PointCloud<terramap::GroundFeatureSignature> out;
  out.resize(cloud->size());
  for (auto& o : out) std::fill(std::begin(o.features), std::end(o.features), std::nanf(""));
  for (size_t r = 0; r < grid.minima().size(); ++r)
    std::copy(m.row(r), m.row(r) + m.dims, out[size_t(grid.minima()[r])].features);
  return grid.minima().size();
}

void BM_GroundFeatures(benchmark::State& state) {
  const auto cloud = bigCloud();
  size_t n = 0;
  for (auto _ : state) benchmark::DoNotOptimize(n = state.range(0) ? featuresViaCopy(cloud) : featuresViaView(cloud));
  state.counters["minima"] = double(n);
  state.counters["points"] = double(cloud->size());
}
BENCHMARK(BM_GroundFeatures)->ArgName("copy")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

long maxRssKb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--peak") == 0) {
    const auto cloud = bigCloud();
    const long before = maxRssKb();
    const std::string kind = argv[2];
    size_t n = 0;
    if (kind == "view") n = viaView(cloud);
    else if (kind == "copy") n = viaCopy(cloud);
    else if (kind == "features-view") n = featuresViaView(cloud);
    else if (kind == "features-copy") n = featuresViaCopy(cloud);
    else {
      std::fprintf(stderr, "bench_plugins: --peak view|copy|features-view|features-copy, not '%s'\n", argv[2]);
      return 2;
    }
    std::printf("%s %ld KB beyond the cloud's %ld KB (%zu points, %zu minima)\n", kind.c_str(), maxRssKb() - before,
                before, cloud->size(), n);
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
