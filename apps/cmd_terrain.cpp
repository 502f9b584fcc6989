// terramap terrain-train / terrain-eval: the supervised terrain baseline of Yi, Song & Cho 2014
// (§3.5, Table 1): patches sampled from a truth image train the 3-class SVM; a model classifies
// an image, scored against its truth.
// Part of the camera module libterramap_camera.so (camera_module.hpp); the flags are in camera_args.cpp.
#include <cstdio>
#include <filesystem>

#include "camera_module.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/vision/terrain_classifier.hpp"
#include "vision_common.hpp"

namespace terramap::app {

namespace {

std::string sizeText(const cv::Mat& m) { return std::to_string(m.cols) + "x" + std::to_string(m.rows); }

void checkSameSize(const cv::Mat& img, const cv::Mat& truth, const std::string& truth_path) {
  if (img.size() != truth.size())
    throw FileError(truth_path, "truth is " + sizeText(truth) + ", the image is " + sizeText(img));
}

/// The truth read after its header's size was checked against the image (a small file declaring a
/// huge image is refused before it is decoded).
cv::Mat readTruthFor(const cv::Mat& img, const std::string& truth_path) {
  const io::ImageSize s = io::readImageSize(truth_path);
  if (s.width != img.cols || s.height != img.rows)
    throw FileError(truth_path, "truth is " + io::sizeText(s) + ", the image is " + sizeText(img));
  return io::readGrayImage(truth_path);
}

std::string classList(const std::vector<int>& classes) {
  std::string s;
  for (int c : classes) s += (s.empty() ? "" : ", ") + std::string(terrainClassName(c));
  return s;
}

}  // namespace

int cameraTerrainTrain(int argc, char** argv) {
  cli::Args a = terrainTrainArgs();
  if (!a.parse(argc, argv)) return 0;
  for (const char* f : {"image", "truth", "output"})
    if (!a.has(f)) throw cli::UsageError(std::string("--") + f + " is required");
  const std::string out = a.str("output");
  if (out.empty()) throw cli::UsageError("--output is empty");
  TerrainSamplingParams sp;
  const std::vector<uint32_t> per = cli::parseUintList("per-class", a.str("per-class"));
  if (per.size() == 1) sp.per_class = {per[0], per[0], per[0]};
  else if (per.size() == 3) sp.per_class = {per[0], per[1], per[2]};
  else throw cli::UsageError("--per-class takes N or B,S,R (background, sidewalk, road), got '" + a.str("per-class") + "'");
  TerrainClassifierParams p;
  applySettingFlags(a, terrainClassifierSettings(), p);
  sp.seed = p.seed;  // one seed for the patch sampling and the folds
  sp.patch = p.patch;
  try {
    sp.validate();
    p.validate();
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }
  io::OutputSet outs;
  outs.protect(a.str("image"));
  outs.protect(a.str("truth"));
  outs.stage(out);
  outs.stage(paramsYamlPath(out));

  Timer t;
  const cv::Mat img = io::readColorImage(a.str("image"));
  const cv::Mat truth = readTruthFor(img, a.str("truth"));
  checkSameSize(img, truth, a.str("truth"));
  const double read_ms = t.lap();
  TerrainSamplingResult sr;
  const std::vector<TerrainPatch> patches = sampleTerrainPatches(truth, sp, &sr);
  if (patches.empty())
    throw FileError(a.str("truth"), "no " + std::to_string(p.patch) + "x" + std::to_string(p.patch) +
                                        " patch lies wholly inside one class (0 background, 1 sidewalk, 2 road)");
  TerrainModel model;
  const TerrainTrainResult r = blameFile(a.str("truth"), [&] { return trainTerrainModel(img, patches, p, model); });
  if (r.status != Status::kOk) throw FileError(a.str("truth"), r.message);
  const double run_ms = t.lap();

  cli::ParamsYaml y;
  y.add("command", "terrain-train");
  y.add("image", a.str("image"));
  y.add("truth", a.str("truth"));
  y.addYaml("per_class", "{background: " + std::to_string(sp.per_class[0]) + ", sidewalk: " +
                         std::to_string(sp.per_class[1]) + ", road: " + std::to_string(sp.per_class[2]) + "}");
  y.addYaml("sampled", "{background: " + std::to_string(sr.sampled[0]) + ", sidewalk: " + std::to_string(sr.sampled[1]) +
                       ", road: " + std::to_string(sr.sampled[2]) + "}");
  for (const auto& s : terrainClassifierSettings()) y.add(s, s.get(p));
  y.addYaml("classes", "[" + classList(r.classes) + "]");
  y.add("C", r.C);
  y.add("gamma", r.gamma);
  y.add("cv_accuracy", r.cv_accuracy);
  outs.write(out, [&](const std::string& f) { io::writeTextFile(f, model.serialize()); });
  outs.write(paramsYamlPath(out), [&](const std::string& f) { io::writeTextFile(f, y.text()); });
  outs.commit();
  std::printf("terrain-train: %zu patches (background %zu, sidewalk %zu, road %zu)%s; RBF C %g gamma %g, %zu SVs\n",
              patches.size(), r.patches[0], r.patches[1], r.patches[2],
              r.two_class ? ("; 2-class model (" + classList(r.classes) + ")").c_str() : "", r.C, r.gamma,
              r.support_vectors);
  std::printf("cross-validation accuracy %.4f (%d-fold), training accuracy %.4f; %.0f ms (features %.1f, cv %.0f, "
              "svm %.0f); read %.0f ms, write %.0f ms\n",
              r.cv_accuracy, p.cv_folds, r.train_accuracy, run_ms, r.features_ms, r.cv_ms, r.train_ms, read_ms, t.lap());
  return 0;
}

int cameraTerrainEval(int argc, char** argv) {
  cli::Args a = terrainEvalArgs();
  if (!a.parse(argc, argv)) return 0;
  for (const char* f : {"model", "image", "truth"})
    if (!a.has(f)) throw cli::UsageError(std::string("--") + f + " is required");
  const bool write = a.has("output-dir");
  const std::string dir = a.str("output-dir");
  if (write && dir.empty()) throw cli::UsageError("--output-dir is empty");
  io::OutputSet outs;
  const std::filesystem::path d(dir);
  auto target = [&](const char* n) { return (d / n).string(); };
  if (write) {
    for (const char* f : {"model", "image", "truth"}) outs.protect(a.str(f));
    for (const char* n : {"terrain.png", "terrain_color.png", "summary.json", "params.yaml"}) outs.stage(target(n));
  }
  Timer t;
  const TerrainModel model = loadTerrainModelFile(a.str("model"));
  const cv::Mat img = io::readColorImage(a.str("image"));
  const cv::Mat truth = readTruthFor(img, a.str("truth"));
  checkSameSize(img, truth, a.str("truth"));
  const double read_ms = t.lap();
  TerrainClassifier tc(model);
  if (a.has("stride")) {
    const int s = a.integer("stride");
    if (s < 1 || s > model.patch)
      throw cli::UsageError("--stride must be in 1.." + std::to_string(model.patch) + ", got " + a.str("stride"));
    tc.setStride(s);
  }
  // --fill: the table's setting (its names and parser), over the model's value.
  const Setting<TerrainClassifierParams>& fill = *findSetting(terrainClassifierSettings(), "fill");
  TerrainClassifierParams fp;
  fp.fill = model.fill;
  applySettingFlag(a, fill, [&](const SettingValue& v) { fill.set(fp, v); });
  tc.setFill(fp.fill);
  if (img.cols < model.patch || img.rows < model.patch)
    throw FileError(a.str("image"), "image is " + sizeText(img) + ", smaller than the model's " +
                                        std::to_string(model.patch) + "x" + std::to_string(model.patch) + " patch");
  cv::Mat labels;
  const TerrainResult r = tc.classify(img, labels);
  size_t conf[3][3] = {}, ignored = 0;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      const uint8_t tv = truth.at<uint8_t>(y, x);
      if (tv > 2) { ++ignored; continue; }
      ++conf[tv][labels.at<uint8_t>(y, x)];
    }
  size_t evaluated = 0, correct = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      evaluated += conf[i][j];
      if (i == j) correct += conf[i][j];
    }
  if (evaluated == 0) throw FileError(a.str("truth"), "no pixel of class 0, 1 or 2: nothing to evaluate");
  const double error = 1.0 - double(correct) / double(evaluated);
  std::printf("terrain-eval: %s model (%s), %dx%d, stride %d, %zu patches; %.1f ms (features %.1f, predict %.1f, labels %.1f)\n",
              model.twoClass() ? "2-class" : "3-class", classList(model.classes).c_str(), img.cols, img.rows,
              tc.stride(), r.patches, r.total_ms, r.features_ms, r.predict_ms, r.labels_ms);
  std::printf("error rate %.2f %% (%zu of %zu pixels; %zu ignored)\n", 100.0 * error, evaluated - correct, evaluated,
              ignored);
  std::printf("confusion (rows truth, columns predicted):\n%-12s %12s %12s %12s\n", "", "background", "sidewalk", "road");
  for (int i = 0; i < 3; ++i)
    std::printf("%-12s %12zu %12zu %12zu\n", terrainClassName(i), conf[i][0], conf[i][1], conf[i][2]);
  if (!write) return 0;

  Json j;
  j.beginObject();
  j.kv("command", "terrain-eval").kv("model", a.str("model")).kv("image", a.str("image")).kv("truth", a.str("truth"));
  j.key("image_size").beginArray().value(img.cols).value(img.rows).endArray();
  j.kv("two_class", model.twoClass());
  j.key("classes").beginArray();
  for (int c : model.classes) j.value(terrainClassName(c));
  j.endArray();
  j.kv("stride", tc.stride()).kv("patches", r.patches).kv("evaluated_pixels", evaluated).kv("ignored_pixels", ignored);
  j.kv("error_rate", error).kv("accuracy", 1.0 - error);
  j.key("confusion").beginArray();
  for (int i = 0; i < 3; ++i) j.beginArray().value(conf[i][0]).value(conf[i][1]).value(conf[i][2]).endArray();
  j.endArray();
  j.key("predicted_pixels").beginObject().kv("background", r.counts[0]).kv("sidewalk", r.counts[1]).kv("road", r.counts[2]).endObject();
  j.key("timings_ms").beginObject().kv("features", r.features_ms).kv("predict", r.predict_ms).kv("labels", r.labels_ms)
      .kv("classify", r.total_ms).kv("read", read_ms).endObject();
  j.endObject();
  cli::ParamsYaml y;
  y.add("command", "terrain-eval");
  y.add("model", a.str("model"));
  y.add("image", a.str("image"));
  y.add("truth", a.str("truth"));
  y.add("patch", model.patch);
  y.add("edge_threshold", model.edge_threshold);
  y.add("stride", tc.stride());
  y.add(fill, fill.get(fp));
  y.addYaml("classes", "[" + classList(model.classes) + "]");
  outs.write(target("terrain.png"), [&](const std::string& f) { io::writeImage(f, labels); });
  outs.write(target("terrain_color.png"), [&](const std::string& f) { io::writeImage(f, terrainColorImage(labels)); });
  outs.write(target("summary.json"), [&](const std::string& f) { io::writeTextFile(f, j.text()); });
  outs.write(target("params.yaml"), [&](const std::string& f) { io::writeTextFile(f, y.text()); });
  outs.commit();
  return 0;
}

}  // namespace terramap::app
