// Dense visual classification on the real RELLIS-3D frame 000104 (Zhou et al. 2012 §6): a model
// is trained once by the selfsup pipeline (outside the timed loops), then the dense classifier
// (interpolation table, the default) runs on the 1920x1200 image and on the image resized to
// 640x480, one thread. The baselines are exact per-pixel libsvm prediction (svm_predict_values)
// at both sizes. Before the benchmarks, one line per size gives the agreement of the table with
// exact prediction and the accuracy of both against the pixel labels (1920x1200 only).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "terramap/io/calibration.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/selfsup.hpp"

namespace {

using namespace terramap;

struct Fixture {
  bool ok = false;
  cv::Mat big, small, truth;
  VisualModel model;
  Fixture() {
    const std::string d = std::string(TERRAMAP_SOURCE_DIR) + "/../shared/data/rellis3d_000104/";
    if (!std::filesystem::exists(d + "000104.bin")) return;
    const Scan scan = io::readScan(d + "000104.bin");
    const GroundModel gm = GroundModel::deserialize(io::readTextFile(std::string(TERRAMAP_SOURCE_DIR) + "/data/models/vehicle.model"));
    const CameraModel cam = io::readCalibrationYaml(std::string(TERRAMAP_SOURCE_DIR) + "/data/calib/rellis3d_000104.yaml");
    big = io::readColorImage(d + "frame000104-1581624663_149.jpg");
    truth = io::readGrayImage(d + "frame000104-1581624663_149.png");
    cv::resize(big, small, cv::Size(640, 480), 0, 0, cv::INTER_AREA);
    SelfSupResult r = runSelfSupervised(scan, gm, cam, big, SelfSupParams{});
    if (r.status != Status::kOk) return;
    model = r.model;
    ok = true;
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

/// Exact per-pixel libsvm decision of every pixel.
void libsvmMask(const VisualModel& m, const cv::Mat& img, cv::Mat& mask) {
  std::vector<cv::Mat> maps;
  computeVisualFeatures(img, m.features, visualFeatureMask(m.selected), maps);
  const size_t D = m.selected.size();
  std::vector<float> rows(size_t(img.cols) * D);
  std::vector<double> dec(size_t(img.cols));
  mask.create(img.size(), CV_8UC1);
  for (int y = 0; y < img.rows; ++y) {
    for (size_t k = 0; k < D; ++k) {
      const float* src = maps[size_t(m.selected[k])].ptr<float>(y);
      for (int x = 0; x < img.cols; ++x) rows[size_t(x) * D + k] = src[x];
    }
    m.svm.decisionsLibsvm(rows.data(), size_t(img.cols), dec.data());
    for (int x = 0; x < img.cols; ++x) mask.at<uint8_t>(y, x) = dec[size_t(x)] > 0 ? 255 : 0;
  }
}

double accuracy(const cv::Mat& mask, const cv::Mat& labels) {
  const std::set<int> ground = {1, 3, 10, 23, 31, 33};
  size_t ok = 0, n = 0;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) {
      const int v = labels.at<uint8_t>(y, x);
      if (v == 0 || v == 7) continue;
      ++n;
      ok += (mask.at<uint8_t>(y, x) == 255) == (ground.count(v) > 0);
    }
  return double(ok) / double(n);
}

void BM_DenseTable(benchmark::State& state) {
  Fixture& f = fixture();
  if (!f.ok) { state.SkipWithError("shared RELLIS-3D frame missing"); return; }
  const cv::Mat& img = state.range(0) == 1920 ? f.big : f.small;
  DenseClassifier dense(f.model);
  cv::Mat mask;
  DenseResult r = dense.classify(img, mask);  // warm-up: buffers allocated outside the timing
  state.counters["first_call_ms"] = r.total_ms;
  for (auto _ : state) {
    r = dense.classify(img, mask);
    benchmark::DoNotOptimize(mask.data);
  }
  state.counters["total_ms"] = r.total_ms;
  state.counters["features_ms"] = r.features_ms;
  state.counters["predict_ms"] = r.predict_ms;
  state.counters["exact_px"] = double(r.exact_pixels);
  state.counters["table_build_ms"] = dense.buildMs();
  state.counters["svs"] = double(f.model.svm.supportVectors().size());
}
BENCHMARK(BM_DenseTable)->Arg(640)->Arg(1920)->Unit(benchmark::kMillisecond);

void BM_MaskRefine(benchmark::State& state) {
  Fixture& f = fixture();
  if (!f.ok) { state.SkipWithError("shared RELLIS-3D frame missing"); return; }
  const cv::Mat& img = state.range(0) == 1920 ? f.big : f.small;
  DenseClassifier dense(f.model);
  cv::Mat mask, decision, refined;
  dense.classify(img, mask, &decision);
  MaskRefineParams p;
  p.decision_smoothing = scaledDecisionSmoothing(img.cols);
  for (auto _ : state) {
    refineGroundMask(decision, p, refined);
    benchmark::DoNotOptimize(refined.data);
  }
}
BENCHMARK(BM_MaskRefine)->Arg(640)->Arg(1920)->Unit(benchmark::kMillisecond);

void BM_ExactLibsvm(benchmark::State& state) {
  Fixture& f = fixture();
  if (!f.ok) { state.SkipWithError("shared RELLIS-3D frame missing"); return; }
  const cv::Mat& img = state.range(0) == 1920 ? f.big : f.small;
  cv::Mat mask;
  for (auto _ : state) {
    libsvmMask(f.model, img, mask);
    benchmark::DoNotOptimize(mask.data);
  }
}
BENCHMARK(BM_ExactLibsvm)->Arg(640)->Iterations(1)->Repetitions(3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ExactLibsvm)->Arg(1920)->Iterations(1)->Repetitions(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  Fixture& f = fixture();
  if (f.ok) {
    for (const cv::Mat* img : {&f.small, &f.big}) {
      DenseClassifier dense(f.model);
      cv::Mat table, exact;
      dense.classify(*img, table);
      libsvmMask(f.model, *img, exact);
      const double agree = double(cv::countNonZero(table == exact)) / double(img->total());
      if (img == &f.big)
        std::printf("agreement %dx%d: table vs exact libsvm %.5f; accuracy vs RELLIS pixel labels (per pixel, no refinement): table %.4f, exact libsvm %.4f\n",
                    img->cols, img->rows, agree, accuracy(table, f.truth), accuracy(exact, f.truth));
      else
        std::printf("agreement %dx%d: table vs exact libsvm %.5f\n", img->cols, img->rows, agree);
    }
    std::fflush(stdout);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
