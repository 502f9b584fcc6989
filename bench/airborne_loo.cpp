// Leave-one-out choice of the airborne ground setting (issue 11, part 1).
//
// Data: the 7 shared ISPRS filter-test samples and the lidR Topography scan. For every fold f
// the SVM is trained on the other samples (the airborne feature set of scripts/train-models),
// every candidate setting is run on every sample, the candidate with the lowest mean total
// error over the samples other than f is chosen, and it is scored on f. The mean of those
// scores is the leave-one-out figure; the in-sample figure of the setting chosen on all samples
// is printed beside it. A candidate is a seeding method (SVM or none; SMRF window and slope;
// TIN densification off, on one grid, or voted over 4 shifted grids) and a labelling rule (ground_above, ground_above_slope,
// ground_below); the labelling rules are applied to one run's heights without re-running.
//
// Usage: airborne_loo [--voting-only] [SHARED_DATA_DIR]   (default ../shared/data)
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <mutex>
#include <thread>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/io.hpp"
#include "terramap/learning/metrics.hpp"
#include "terramap/pipeline/ground.hpp"

using namespace terramap;

namespace {

struct Sample {
  std::string name;
  Scan scan;
  std::vector<uint32_t> truth;
};

struct Structural {  // what needs a pipeline run
  bool svm = true;
  double smrf_window = 0, smrf_slope = 0.15, densify_cell = 0, densify_angle = 25;
  int densify_phases = 1, densify_votes = 1;  // 1/1: Axelsson's one grid; 4/v: v of 4 shifted grids
  std::string describe() const {
    char b[160];
    std::snprintf(b, sizeof b, "%s smrf %g/%.2f densify %g/%g %d/%d", svm ? "svm " : "none", smrf_window,
                  smrf_slope, densify_cell, densify_angle, densify_votes, densify_phases);
    return b;
  }
};
struct Labelling {
  double above, slope, below;
};

// What is not varied comes from the shipped airborne model (columns, features, pyramid, low
// outliers, hull, structure rule), so this tool and scripts/train-models cannot drift apart.
GroundParams baseParams() {
  return GroundModel::deserialize(io::readTextFile(TERRAMAP_SOURCE_DIR "/data/models/airborne.model")).params;
}

SvmModel trainSvm(const std::vector<Sample>& samples, int leave_out, const GroundParams& P) {
  GroundSamples S;
  for (int k = 0; k < int(samples.size()); ++k)
    if (k != leave_out) appendGroundSamples(samples[size_t(k)].scan, samples[size_t(k)].truth, P, S);
  subsampleGroundSamples(S, 5000, 1u);  // scripts/train-models: --max-samples 5000, --seed 1
  SvmModel m;
  SvmParams sp;
  m.train(S.X, S.y, S.dims, sp);
  return m;
}

double totalError(const std::vector<uint32_t>& pred, const std::vector<uint32_t>& truth) {
  return binaryMetrics(pred, truth).totalError();
}

}  // namespace

int main(int argc, char** argv) try {
  // --voting-only: the seeding fixed as shipped (no SVM cut, SMRF 18 m / 0.15, densify 20 m /
  // 35 degrees) and only the densification's grid voting and the labelling rule varied (9 of
  // the 126 seeding methods' time).
  bool voting_only = false;
  std::string shared = "../shared/data";
  for (int k = 1; k < argc; ++k) {
    if (std::string(argv[k]) == "--voting-only") voting_only = true;
    else shared = argv[k];
  }
  std::vector<Sample> samples;
  for (const char* s : {"11", "21", "31", "41", "51", "61", "71"}) {
    Sample x;
    x.name = std::string("samp") + s;
    const std::string all = shared + "/isprs_filter_test/samp" + s + "-utm.pcd";
    x.scan = io::readScan(all);
    x.truth = io::readGroundPointList(all, shared + "/isprs_filter_test/samp" + s + "-utm-ground.pcd");
    samples.push_back(std::move(x));
  }
  {
    Sample x;
    x.name = "lidR";
    const std::string p = shared + "/lidr_topography/Topography_converted.pcd";
    x.scan = io::readScan(p);
    x.truth = groundTruthFromClasses(io::readScanField(p, "classification"), {2}, {9});
    samples.push_back(std::move(x));
  }
  const int S = int(samples.size());
  Timer timer;
  const GroundParams base = baseParams();
  std::vector<SvmModel> svms(size_t(S) + 1);  // svms[f]: trained without sample f; svms[S]: all
  for (int f = 0; f <= S; ++f) svms[size_t(f)] = trainSvm(samples, f < S ? f : -1, base);
  std::fprintf(stderr, "loaded %d samples, trained %d SVMs: %.1f s\n", S, S + 1, timer.ms() / 1000);

  std::vector<Structural> structs;
  // Densification on one grid (Axelsson) or voted over 4 half-cell-shifted grids (issue 26).
  const std::vector<std::pair<int, int>> votings{{1, 1}, {4, 2}, {4, 3}, {4, 4}};
  if (voting_only)
    for (const auto& pv : votings) structs.push_back({false, 18.0, 0.15, 20, 35, pv.first, pv.second});
  for (bool svm : {true, false})
    for (const auto& d : std::vector<std::pair<double, double>>{{0, 25}, {20, 25}, {20, 35}})
      for (const auto& pv : votings) {
        if (voting_only) break;
        if (d.first == 0 && pv.first != 1) continue;
        structs.push_back({svm, 0, 0.15, d.first, d.second, pv.first, pv.second});
        for (double w : {18.0, 24.0})
          for (double sl : {0.15, 0.2, 0.3}) structs.push_back({svm, w, sl, d.first, d.second, pv.first, pv.second});
      }
  std::vector<Labelling> labs;
  for (double a : {0.3, 0.4, 0.5, 0.6})
    for (double sl : {0.0, 0.5, 1.0, 1.5})
      for (double b : {0.5, 1.0, 2.0, 10.0}) labs.push_back({a, sl, b});
  const size_t C = structs.size() * labs.size();
  // err[f][c][j]: candidate c with SVM f on sample j (f = S: the all-sample SVM).
  std::vector<std::vector<std::vector<double>>> err(size_t(S) + 1,
      std::vector<std::vector<double>>(C, std::vector<double>(size_t(S), 0.0)));
  // Seeding methods run on `threads` workers (TERRAMAP_THREADS, default 2); each writes its own
  // rows of err.
  std::atomic<size_t> next{0}, finished{0};
  std::mutex print;
  auto worker = [&] {
    std::vector<uint32_t> pred;
    for (size_t si = next++; si < structs.size(); si = next++) {
    const Structural& st = structs[si];
    for (int f = 0; f <= S; ++f) {
      if (!st.svm && f > 0) {  // no SVM: the same for every fold
        for (size_t li = 0; li < labs.size(); ++li) err[size_t(f)][si * labs.size() + li] = err[0][si * labs.size() + li];
        continue;
      }
      GroundModel m;
      m.params = base;
      m.params.decision_threshold = st.svm ? 0.0 : -1e30;
      m.params.smrf_window = st.smrf_window;
      m.params.smrf_slope = st.smrf_slope;
      m.params.densify_cell = st.densify_cell;
      m.params.densify_max_angle = st.densify_angle;
      m.params.densify_phases = st.densify_phases;
      m.params.densify_votes = st.densify_votes;
      m.params.ground_above_slope = 1.0;  // so the gradient is computed
      m.svm = svms[size_t(f)];
      GroundEstimator est(m);
      for (int j = 0; j < S; ++j) {
        const GroundResult& r = est.run(samples[size_t(j)].scan);
        const auto& grad = est.gradient();
        for (size_t li = 0; li < labs.size(); ++li) {
          GroundParams P = m.params;
          P.ground_above = labs[li].above;
          P.ground_above_slope = labs[li].slope;
          P.ground_below = labs[li].below;
          pred.assign(r.labels.size(), kUnclassified);
          for (size_t k = 0; k < pred.size(); ++k)
            if (r.height[k] == r.height[k]) pred[k] = groundByHeight(r.height[k], grad[k], false, P) ? kGround : kNonGround;
          err[size_t(f)][si * labs.size() + li][size_t(j)] = totalError(pred, samples[size_t(j)].truth);
        }
      }
    }
      const size_t done = ++finished;
      std::lock_guard<std::mutex> lock(print);
      std::fprintf(stderr, "\r%zu / %zu seeding methods (%.0f s)", done, structs.size(), timer.ms() / 1000);
    }
  };
  const char* env = std::getenv("TERRAMAP_THREADS");
  const int threads = std::max(1, env ? std::atoi(env) : 2);
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  std::fprintf(stderr, "\n");
  std::printf("leave-one-out over %d samples, %zu candidate settings (%zu seeding x %zu labelling)\n", S, C,
              structs.size(), labs.size());
  auto describe = [&](size_t c) {
    const Labelling& l = labs[c % labs.size()];
    char b[256];
    std::snprintf(b, sizeof b, "%s | above %.2f slope %.2f below %.1f", structs[c / labs.size()].describe().c_str(),
                  l.above, l.slope, l.below);
    return std::string(b);
  };
  // Criterion "all": mean over every training sample; "isprs": over the ISPRS ones only (lidR's
  // class 2 is a sparse subset of its ground, see README), lidR still scored as a fold.
  auto meanExcept = [&](int f, size_t c, int skip, bool isprs_only) {
    double s = 0;
    int n = 0;
    for (int j = 0; j < S; ++j)
      if (j != skip && (!isprs_only || j < 7)) { s += err[size_t(f)][c][size_t(j)]; ++n; }
    return s / n;
  };
  for (bool isprs_only : {false, true}) {
    std::printf("\n== criterion: mean total error over the %s training samples\n", isprs_only ? "ISPRS" : "");
    std::printf("%-8s %-66s %10s %10s\n", "left out", "setting chosen on the others", "train mean", "left-out");
    double loo = 0, loo_isprs = 0;
    for (int f = 0; f < S; ++f) {
      size_t best = 0;
      double bv = 1e9;
      for (size_t c = 0; c < C; ++c) {
        const double v = meanExcept(f, c, f, isprs_only);
        if (v < bv) { bv = v; best = c; }
      }
      const double e = err[size_t(f)][best][size_t(f)];
      loo += e;
      if (f < 7) loo_isprs += e;
      std::printf("%-8s %-66s %9.2f%% %9.2f%%\n", samples[size_t(f)].name.c_str(), describe(best).c_str(), 100 * bv, 100 * e);
    }
    std::printf("leave-one-out mean total error: %.2f %% (8 samples), %.2f %% (the 7 ISPRS samples)\n", 100 * loo / S,
                100 * loo_isprs / 7);
    std::vector<size_t> order(C);
    std::iota(order.begin(), order.end(), size_t(0));
    std::partial_sort(order.begin(), order.begin() + 5, order.end(), [&](size_t a, size_t b) {
      return meanExcept(S, a, -1, isprs_only) < meanExcept(S, b, -1, isprs_only);
    });
    for (int k = 0; k < 5; ++k) {
      const size_t c = order[size_t(k)];
      std::printf("%s on all samples: %s\n  in-sample total error:", k == 0 ? "chosen" : "next", describe(c).c_str());
      double isprs = 0, all = 0;
      for (int j = 0; j < S; ++j) {
        std::printf(" %s %.2f%%", samples[size_t(j)].name.c_str(), 100 * err[size_t(S)][c][size_t(j)]);
        all += err[size_t(S)][c][size_t(j)];
        if (j < 7) isprs += err[size_t(S)][c][size_t(j)];
      }
      std::printf("; mean %.2f %% (8), %.2f %% (7 ISPRS)\n", 100 * all / S, 100 * isprs / 7);
    }
  }
  // The shipped setting before this change (for comparison): svm, no smrf, densify 20/25, 0.6/0.5/10.
  for (size_t c = 0; c < C; ++c) {
    const Structural& st = structs[c / labs.size()];
    const Labelling& l = labs[c % labs.size()];
    if (st.svm && st.smrf_window == 0 && st.densify_cell == 20 && st.densify_angle == 25 && st.densify_phases == 1 && l.above == 0.6 &&
        l.slope == 0.5 && l.below == 10.0) {
      double s7 = 0;
      std::printf("previous setting (%s):", describe(c).c_str());
      for (int j = 0; j < S; ++j) {
        std::printf(" %s %.2f%%", samples[size_t(j)].name.c_str(), 100 * err[size_t(S)][c][size_t(j)]);
        if (j < 7) s7 += err[size_t(S)][c][size_t(j)];
      }
      std::printf("; 7 ISPRS mean %.2f %%\n", 100 * s7 / 7);
    }
  }
  std::printf("%.1f s\n", timer.ms() / 1000);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "airborne_loo: %s\n", e.what());
  return 1;
}
