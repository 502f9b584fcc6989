// The PCL plugins read the cloud in place (issue 23): ColumnMinFilter<PointXYZ> over a 10 M point
// cloud against the copying adapter it replaced (the cloud copied into terramap points, then the
// same column grid), one thread.
//   BM_ColumnMinima/view  the plugin: the grid reads the pcl::PointCloud through a PointView;
//   BM_ColumnMinima/copy  the old adapter: copy to std::vector<terramap::Point>, then the grid.
// `bench_plugins --peak view|copy` instead runs one filter in this fresh process and prints its
// peak RSS beyond the cloud's (scripts/bench takes both), since a benchmark loop cannot show it.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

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
    const bool copy = std::strcmp(argv[2], "copy") == 0;
    const size_t n = copy ? viaCopy(cloud) : viaView(cloud);
    std::printf("%s %ld KB beyond the cloud's %ld KB (%zu points, %zu minima)\n", copy ? "copy" : "view",
                maxRssKb() - before, before, cloud->size(), n);
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
