// Terrain data from observed paths (Yi, Song & Cho 2014 §3.4, eq. 5-7); see terrain_data.hpp for
// the reading of the equations (everything in the candidates' standardised feature space).
#include "terramap/observe/terrain_data.hpp"
#include "terramap/observe/observe_settings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "terramap/core/error.hpp"
#include "terramap/core/random.hpp"
#include "terramap/core/timer.hpp"

namespace terramap {

const Settings<TerrainDataParams>& terrainDataSettings() {
  using P = TerrainDataParams;
  static const Settings<P> t = [] {
    const auto& d = terrainDataSettingInfo();
    Settings<P> v = {
        setting::bound<P>(d, "patch", [](auto& p) -> auto& { return p.patch; }),
        setting::bound<P>(d, "sidewalk", [](auto& p) -> auto& { return p.sidewalk; }),
        setting::bound<P>(d, "road", [](auto& p) -> auto& { return p.road; }),
        setting::bound<P>(d, "background", [](auto& p) -> auto& { return p.background; }),
        setting::bound<P>(d, "candidates", [](auto& p) -> auto& { return p.candidates; }),
        setting::bound<P>(d, "lambda", [](auto& p) -> auto& { return p.lambda; }),
        setting::boundChoice<P>(d, "spread", [](auto& p) -> auto& { return p.robust_spread; },
                                std::vector<std::pair<std::string, bool>>{{"sd", false}, {"robust", true}}),
        setting::bound<P>(d, "min_feature_sd", [](auto& p) -> auto& { return p.min_feature_sd; }),
        setting::bound<P>(d, "gap_weight", [](auto& p) -> auto& { return p.gap_weight; }),
        setting::bound<P>(d, "edge_threshold", [](auto& p) -> auto& { return p.edge_threshold; }),
        setting::bound<P>(d, "exclude_paths", [](auto& p) -> auto& { return p.exclude_paths; }),
        setting::bound<P>(d, "seed", [](auto& p) -> auto& { return p.seed; }),
    };
    require(v.size() == d.size(), "terrainDataSettings: a described setting has no field");
    return v;
  }();
  return t;
}

void TerrainDataParams::validate() const {
  checkSettings(terrainDataSettings(), *this);  // each setting's range, from its description
  mean_shift.validate();
}

namespace {

constexpr int D = kTerrainFeatureDims;

void checkMap(const cv::Mat& map, const cv::Mat& scene, const char* name) {
  if (map.empty()) return;  // no path of this class
  require(map.type() == CV_8UC1, std::string("terrain data: the ") + name + " map must be CV_8UC1");
  require(map.size() == scene.size(), std::string("terrain data: the ") + name + " map is " +
                                          std::to_string(map.cols) + "x" + std::to_string(map.rows) +
                                          ", the scene " + std::to_string(scene.cols) + "x" +
                                          std::to_string(scene.rows));
}

/// Distinct top-left corners of the patches centred on the map's path pixels, clipped inside.
std::vector<int32_t> pathCorners(const cv::Mat& map, int W, int H, int P) {
  std::vector<int32_t> out;
  if (map.empty()) return out;
  for (int y = 0; y < H; ++y) {
    const uint8_t* m = map.ptr<uint8_t>(y);
    const int y0 = std::clamp(y - P / 2, 0, H - P);
    for (int x = 0; x < W; ++x)
      if (m[x]) out.push_back(y0 * W + std::clamp(x - P / 2, 0, W - P));
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

double dist(const float* a, const double* b) {
  double s = 0;
  for (int k = 0; k < D; ++k) s += (double(a[k]) - b[k]) * (double(a[k]) - b[k]);
  return std::sqrt(s);
}

}  // namespace

std::vector<TerrainPatch> sampleTerrainData(const cv::Mat& scene, const PathMaps& maps, const PathParams& path_params,
                                            const TerrainDataParams& params, TerrainDataResult* result) {
  params.validate();
  require(!scene.empty(), "terrain data: empty scene image");
  require(scene.type() == CV_8UC3, "terrain data: the scene must be 8-bit BGR (CV_8UC3)");
  checkMap(maps.sidewalk, scene, "sidewalk");
  checkMap(maps.road, scene, "road");
  const int W = scene.cols, H = scene.rows, P = params.patch;
  require(W >= P && H >= P, "terrain data: the scene (" + std::to_string(W) + "x" + std::to_string(H) +
                                ") is smaller than a patch (" + std::to_string(P) + ")");
  Timer timer;
  TerrainDataResult r;
  std::vector<TerrainPatch> out;
  const cv::Mat* map[3] = {nullptr, &maps.sidewalk, &maps.road};
  r.used[1] = maps.sidewalkUsable(path_params) && !maps.sidewalk.empty() && cv::countNonZero(maps.sidewalk) > 0;
  r.used[2] = maps.roadUsable(path_params) && !maps.road.empty() && cv::countNonZero(maps.road) > 0;
  if (!r.used[1] && !r.used[2]) {
    std::ostringstream m;
    m << "not enough paths observed: sidewalk " << maps.sidewalk_pixels << " pixels over " << maps.sidewalk_span
      << " of the diagonal, road " << maps.road_pixels << " over " << maps.road_span << " (need "
      << path_params.min_span << ")";
    r.status = Status::kFailed;
    r.message = m.str();
    r.ms = timer.ms();
    if (result) *result = r;
    return out;
  }

  std::mt19937 rng(params.seed);
  TerrainFeatureImage fimg;
  fimg.compute(scene, params.edge_threshold);

  // Path patches: random distinct patches centred on path pixels (§3.4).
  std::vector<int32_t> path[3];
  const size_t wanted[3] = {params.background, params.sidewalk, params.road};
  for (int c = 1; c <= 2; ++c) {
    if (!r.used[size_t(c)]) continue;
    path[c] = pathCorners(*map[c], W, H, P);
    takeRandom(path[c], wanted[c], rng);
  }

  // Background candidates: global random sampling of distinct positions, none covering a path
  // pixel (of either map) when exclude_paths.
  std::vector<int32_t> cand;
  {
    cv::Mat on_path = cv::Mat::zeros(H, W, CV_8UC1);
    for (int c = 1; c <= 2; ++c)
      if (!map[c]->empty()) on_path |= (*map[c] != 0) / 255;
    cv::Mat I;
    cv::integral(on_path, I, CV_32S);
    cand.reserve(size_t(W - P + 1) * size_t(H - P + 1));
    for (int y = 0; y + P <= H; ++y)
      for (int x = 0; x + P <= W; ++x) {
        if (params.exclude_paths) {
          const int s = I.at<int32_t>(y + P, x + P) - I.at<int32_t>(y, x + P) - I.at<int32_t>(y + P, x) + I.at<int32_t>(y, x);
          if (s > 0) continue;
        }
        cand.push_back(y * W + x);
      }
    takeRandom(cand, params.candidates, rng);
  }
  const size_t n = cand.size();
  r.candidates = n;

  // Eq. (8) features of the candidates, standardised by the candidates' own mean and standard
  // deviation, floored at min_feature_sd (a feature nearly constant over the candidates, such as
  // an edge bin of a smooth scene, must not turn small differences into many deviations).
  std::vector<float> Z(n * D);
  for (size_t i = 0; i < n; ++i) fimg.features(cand[i] % W, cand[i] / W, P, &Z[i * D]);
  double mean[D] = {}, scale[D];
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < D; ++k) mean[k] += Z[i * D + size_t(k)];
  for (int k = 0; k < D; ++k) mean[k] /= std::max<size_t>(n, 1);
  for (int k = 0; k < D; ++k) {
    double v = 0;
    for (size_t i = 0; i < n; ++i) v += (Z[i * D + size_t(k)] - mean[k]) * (Z[i * D + size_t(k)] - mean[k]);
    const double sd = n > 1 ? std::sqrt(v / double(n)) : 0.0;
    scale[k] = std::max(sd, params.min_feature_sd);
  }
  auto standardise = [&](float* f) {
    for (int k = 0; k < D; ++k) f[k] = float((f[k] - mean[k]) / scale[k]);
  };
  for (size_t i = 0; i < n; ++i) standardise(&Z[i * D]);

  // mu_T, sigma_T of each used path class (standardised) and eq. (6) Dist_T = sqrt(sum_j (lambda sigma_Tj)^2).
  double mu[3][D] = {};
  for (int c = 1; c <= 2; ++c) {
    if (!r.used[size_t(c)] || path[c].empty()) continue;
    std::vector<float> F(path[c].size() * D);
    for (size_t i = 0; i < path[c].size(); ++i) {
      fimg.features(path[c][i] % W, path[c][i] / W, P, &F[i * D]);
      standardise(&F[i * D]);
    }
    const double m = double(path[c].size());
    double s2 = 0;
    std::vector<float> col(path[c].size());
    for (int k = 0; k < D; ++k) {
      double sigma = 0;
      if (params.robust_spread) {
        // Median and 1.4826 x the median absolute deviation: the mean and standard deviation of
        // the Gaussian of eq. (6) estimated so that path patches on something else (a walker's
        // shadow, a box cut across the kerb) do not widen Dist.
        for (size_t i = 0; i < path[c].size(); ++i) col[i] = F[i * D + size_t(k)];
        auto mid = col.begin() + long(col.size() / 2);
        std::nth_element(col.begin(), mid, col.end());
        mu[c][k] = *mid;
        for (float& v : col) v = std::abs(v - float(mu[c][k]));
        std::nth_element(col.begin(), mid, col.end());
        sigma = 1.4826 * double(*mid);
      } else {
        double sum = 0, v = 0;
        for (size_t i = 0; i < path[c].size(); ++i) sum += F[i * D + size_t(k)];
        mu[c][k] = sum / m;
        for (size_t i = 0; i < path[c].size(); ++i) v += (F[i * D + size_t(k)] - mu[c][k]) * (F[i * D + size_t(k)] - mu[c][k]);
        sigma = std::sqrt(v / m);
      }
      s2 += params.lambda * params.lambda * sigma * sigma;
    }
    r.dist[size_t(c)] = std::sqrt(s2);
  }

  // Mean shift over the candidates; eq. (5) gaps of each mode; eq. (7) selection.
  std::vector<int32_t> background;
  if (n > 0) {
    const MeanShiftResult ms = meanShift(Z, D, params.mean_shift);
    r.mean_shift_ms = ms.ms;
    r.mean_shift_iterations = ms.iterations;
    r.mean_shift_scans = ms.scans;
    r.clusters = ms.clusters();
    r.gaps.resize(r.clusters);
    r.background.assign(r.clusters, 0);
    for (size_t k = 0; k < r.clusters; ++k) {
      std::vector<float> mode(ms.modes.begin() + long(k * D), ms.modes.begin() + long((k + 1) * D));
      r.gaps[k][0] = double(ms.sizes[k]);
      bool bg = true;
      for (int c = 1; c <= 2; ++c) {
        if (!r.used[size_t(c)]) {
          r.gaps[k][size_t(c)] = -1;
          continue;
        }
        r.gaps[k][size_t(c)] = params.gap_weight * dist(mode.data(), mu[c]);
        bg = bg && r.gaps[k][size_t(c)] > r.dist[size_t(c)];
      }
      r.background[k] = bg;
      r.background_clusters += bg;
    }
    for (size_t i = 0; i < n; ++i)
      if (ms.labels[i] >= 0 && r.background[size_t(ms.labels[i])]) background.push_back(cand[i]);
    r.selected_candidates = background.size();
    if (!background.empty()) {
      takeRandom(background, params.background, rng);
    } else {
      // Fallback: the candidates farthest from the path classes, by min_T |z - mu_T| / Dist_T.
      r.fallback = true;
      std::vector<double> score(n);
      for (size_t i = 0; i < n; ++i) {
        double s = INFINITY;
        for (int c = 1; c <= 2; ++c)
          if (r.used[size_t(c)]) s = std::min(s, dist(&Z[i * D], mu[c]) / std::max(r.dist[size_t(c)], 1e-9));
        score[i] = s;
      }
      std::vector<size_t> order(n);
      std::iota(order.begin(), order.end(), size_t(0));
      std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return score[a] > score[b]; });
      order.resize(std::min(n, params.background));
      for (size_t i : order) background.push_back(cand[i]);
      std::ostringstream m;
      m << "no cluster of " << r.clusters << " passed eq. (7); background: the " << background.size()
        << " candidates farthest from the path classes";
      if (!order.empty()) m << " (gap / Dist " << score[order.front()] << " to " << score[order.back()] << ")";
      r.message = m.str();
    }
  } else {
    r.message = "no background candidates: every patch position covers a path";
  }

  for (int32_t p : background) out.push_back({p % W, p / W, uint8_t(kTerrainBackground)});
  for (int c = 1; c <= 2; ++c)
    for (int32_t p : path[c]) out.push_back({p % W, p / W, uint8_t(c)});
  r.patches = {background.size(), path[1].size(), path[2].size()};
  r.status = Status::kOk;
  r.ms = timer.ms();
  if (result) *result = r;
  return out;
}

}  // namespace terramap
