// terramap visual-eval --mask M --truth T: pixel metrics of a ground mask (accuracy, precision,
// recall, F1, the ground and non-ground IoU and their mean, and the best-row oracle's); ROC curves of the
// selected / all / remaining-feature classifiers (Zhou et al. 2012 Fig. 14).
// Part of the camera module libterramap_camera.so (camera_module.hpp); the flags are in camera_args.cpp.
#include <cstdio>
#include <set>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "camera_module.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/learning/metrics.hpp"
#include "terramap/vision/visual_roc.hpp"
#include "vision_common.hpp"

namespace terramap::app {

namespace {

/// Truth per pixel: 1 ground, 0 non-ground, 2 ignored.
cv::Mat truthMask(const cv::Mat& truth, const cli::Args& a) {
  cv::Mat t(truth.size(), CV_8UC1);
  const bool classes = a.has("ground-classes");
  std::set<uint32_t> ground, ignore;
  if (classes)
    for (uint32_t c : cli::parseUintList("ground-classes", a.str("ground-classes"))) ground.insert(c);
  if (!a.str("ignore-classes").empty())
    for (uint32_t c : cli::parseUintList("ignore-classes", a.str("ignore-classes"))) ignore.insert(c);
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const uint32_t v = truth.at<uint8_t>(y, x);
      uint8_t o;
      if (ignore.count(v)) o = 2;
      else if (classes) o = ground.count(v) ? 1 : 0;
      else o = v > 127 ? 1 : 0;
      t.at<uint8_t>(y, x) = o;
    }
  return t;
}

std::vector<TrainingPixel> readTrainingCsv(const std::string& path, const cv::Size& size) {
  std::istringstream in(io::readTextFile(path));
  std::string line;
  std::vector<TrainingPixel> px;
  size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1 && line.rfind("u,", 0) == 0) continue;
    if (line.empty()) continue;
    std::istringstream ls(line);
    TrainingPixel p;
    int label = 0;
    char c1 = 0, c2 = 0;
    if (!(ls >> p.u >> c1 >> p.v >> c2 >> label) || c1 != ',' || c2 != ',' || (label != 1 && label != -1))
      throw FileError(path, "line " + std::to_string(n) + ": expected 'u,v,label,...' with label 1 or -1");
    if (p.u < 0 || p.v < 0 || p.u >= size.width || p.v >= size.height)
      throw FileError(path, "line " + std::to_string(n) + ": pixel (" + std::to_string(p.u) + ", " +
                                std::to_string(p.v) + ") is outside the " + std::to_string(size.width) + "x" +
                                std::to_string(size.height) + " image");
    p.label = int8_t(label);
    px.push_back(p);
  }
  if (px.empty()) throw FileError(path, "no training pixels");
  return px;
}

cv::Mat drawRoc(const std::vector<std::pair<std::string, RocCurve>>& curves) {
  const int W = 640, H = 640, m = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar colours[] = {{0, 0, 220}, {200, 100, 0}, {0, 150, 0}};
  auto P = [&](double fpr, double tpr) {
    return cv::Point(m + int(fpr * (W - 2 * m) + 0.5), H - m - int(tpr * (H - 2 * m) + 0.5));
  };
  for (int k = 0; k <= 10; ++k) {
    const double v = k / 10.0;
    cv::line(img, P(v, 0), P(v, 1), cv::Scalar(225, 225, 225), 1);
    cv::line(img, P(0, v), P(1, v), cv::Scalar(225, 225, 225), 1);
    char b[8];
    std::snprintf(b, sizeof b, "%.1f", v);
    cv::putText(img, b, P(v, 0) + cv::Point(-12, 20), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, b, P(0, v) + cv::Point(-35, 5), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::rectangle(img, P(0, 1), P(1, 0), cv::Scalar(0, 0, 0), 1);
  cv::line(img, P(0, 0), P(1, 1), cv::Scalar(160, 160, 160), 1, cv::LINE_AA);
  cv::putText(img, "false positive rate", cv::Point(W / 2 - 70, H - 15), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "true positive rate", cv::Point(5, 30), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (size_t c = 0; c < curves.size(); ++c) {
    const auto& pts = curves[c].second.points;
    for (size_t i = 1; i < pts.size(); ++i)
      cv::line(img, P(pts[i - 1].fpr, pts[i - 1].tpr), P(pts[i].fpr, pts[i].tpr), colours[c % 3], 2, cv::LINE_AA);
    char b[96];
    std::snprintf(b, sizeof b, "%s (AUC %.3f)", curves[c].first.c_str(), curves[c].second.auc);
    cv::putText(img, b, P(0.45, 0.25 - 0.07 * double(c)), cv::FONT_HERSHEY_SIMPLEX, 0.5, colours[c % 3], 1, cv::LINE_AA);
  }
  return img;
}

}  // namespace

int cameraVisualEval(int argc, char** argv) {
  cli::Args a = visualEvalArgs();
  if (!a.parse(argc, argv)) return 0;
  if (!a.has("mask") || !a.has("truth")) throw cli::UsageError("--mask and --truth are required");
  const bool roc = a.has("roc");
  if (roc && !(a.has("image") && a.has("training") && a.has("model")))
    throw cli::UsageError("--roc needs --image, --training and --model");
  FeatureSetRocParams rp;
  applySettingFlags(a, FeatureSetRocParams::settings(), rp);
  io::OutputSet outs;
  const std::string prefix = a.str("roc");
  if (roc) {
    if (prefix.empty()) throw cli::UsageError("--roc is empty");
    for (const char* f : {"mask", "truth", "image", "training", "model"}) outs.protect(a.str(f));
    for (const char* e : {".csv", ".png", ".params.yaml"}) outs.stage(prefix + e);
  }
  const cv::Mat mask = io::readGrayImage(a.str("mask"));
  // The truth's and the image's sizes from their headers first: nothing huge is decoded.
  const io::ImageSize truth_size = io::readImageSize(a.str("truth"));
  if (truth_size.width != mask.cols || truth_size.height != mask.rows)
    throw FileError(a.str("truth"), "truth is " + io::sizeText(truth_size) + ", the mask is " +
                                        std::to_string(mask.cols) + "x" + std::to_string(mask.rows));
  const cv::Mat truth_raw = io::readGrayImage(a.str("truth"));
  if (mask.size() != truth_raw.size())
    throw FileError(a.str("truth"), "truth is " + std::to_string(truth_raw.cols) + "x" + std::to_string(truth_raw.rows) +
                                        ", the mask is " + std::to_string(mask.cols) + "x" + std::to_string(mask.rows));
  const cv::Mat truth = truthMask(truth_raw, a);
  const BinaryMetrics m = maskMetrics({mask.data, mask.cols, mask.rows, mask.step[0]},
                                      {truth.data, truth.cols, truth.rows, truth.step[0]});
  std::printf("pixels %zu, evaluated %zu, ignored %zu\n", size_t(mask.total()), m.total(), m.ignored);
  if (m.total() == 0)
    throw FileError(a.str("truth"), "every pixel is ignored (--ignore-classes " + a.str("ignore-classes") +
                                        "): nothing to evaluate");
  std::printf("TP %zu  FP %zu  TN %zu  FN %zu\n", m.tp, m.fp, m.tn, m.fn);
  std::printf("accuracy %.4f  precision %.4f  recall %.4f  F1 %.4f  IoU %.4f\n", m.accuracy(), m.precision(),
              m.recall(), m.f1(), m.iou());
  std::printf("ground IoU %.4f  non-ground IoU %.4f  mIoU %.4f\n", m.iou(), m.nonGroundIou(), m.miou());
  // The baseline a classifier must beat: the one row, chosen with the truth, below which all is ground.
  const BestRowResult oracle = bestRowOracle({truth.data, truth.cols, truth.rows, truth.step[0]});
  std::printf("best-row oracle: row %d of %d (ground from it down), mIoU %.4f  accuracy %.4f  ground IoU %.4f  "
              "non-ground IoU %.4f\n", oracle.row, truth.rows, oracle.metrics.miou(), oracle.metrics.accuracy(),
              oracle.metrics.iou(), oracle.metrics.nonGroundIou());
  if (!roc) return 0;

  const io::ImageSize image_size = io::readImageSize(a.str("image"));
  if (image_size.width != mask.cols || image_size.height != mask.rows)
    throw FileError(a.str("image"), "image is " + io::sizeText(image_size) + ", the mask is " +
                                        std::to_string(mask.cols) + "x" + std::to_string(mask.rows));
  const cv::Mat img = io::readColorImage(a.str("image"));
  if (img.size() != mask.size())
    throw FileError(a.str("image"), "image is " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                                        ", the mask is " + std::to_string(mask.cols) + "x" + std::to_string(mask.rows));
  const std::vector<TrainingPixel> px = readTrainingCsv(a.str("training"), img.size());
  const VisualModel sel_model = loadVisualModel(a.str("model"));

  const FeatureSetRocResult cmp = compareFeatureSets(img, px, sel_model, truth, rp);
  if (cmp.status != Status::kOk) throw FileError(a.str("training"), cmp.message);
  std::vector<std::pair<std::string, RocCurve>> curves;
  std::string csv = "classifier,threshold,fpr,tpr\n";
  for (const FeatureSetRoc& s : cmp.sets) {
    std::string names;
    for (int f : s.features) names += (names.empty() ? "" : ",") + visualFeatureNames()[size_t(f)];
    std::printf("ROC %-9s (%zu features: %s): AUC %.4f, accuracy at 0 %.4f on %zu sampled pixels, %zu SVs; %.0f ms\n",
                s.name.c_str(), s.features.size(), names.c_str(), s.curve.auc, s.accuracy, cmp.sampled,
                s.support_vectors, s.ms);
    for (const RocPoint& p : s.curve.points) {
      char b[128];
      std::snprintf(b, sizeof b, "%s,%.6g,%.6f,%.6f\n", s.name.c_str(), p.threshold, p.fpr, p.tpr);
      csv += b;
    }
    curves.emplace_back(s.name, s.curve);
  }
  cli::ParamsYaml y;
  y.add("command", "visual-eval");
  y.add("mask", a.str("mask"));
  y.add("truth", a.str("truth"));
  y.add("ground_classes", a.has("ground-classes") ? a.str("ground-classes") : std::string("mask > 127"));
  y.add("ignore_classes", a.str("ignore-classes"));
  y.add("image", a.str("image"));
  y.add("training", a.str("training"));
  y.add("model", a.str("model"));
  y.addSettings(FeatureSetRocParams::settings(), rp);
  y.add("sampled_pixels", double(cmp.sampled));
  outs.write(prefix + ".csv", [&](const std::string& f) { io::writeTextFile(f, csv); });
  outs.write(prefix + ".png", [&](const std::string& f) { io::writeImage(f, drawRoc(curves)); });
  outs.write(prefix + ".params.yaml", [&](const std::string& f) { io::writeTextFile(f, y.text()); });
  outs.commit();
  return 0;
}

}  // namespace terramap::app
