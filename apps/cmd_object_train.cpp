// terramap object-train: the human / vehicle classifier of Yi, Song & Cho 2014 (§3.2) trained on
// folders of crops: eq. (3) edge histograms, one-against-one RBF SVM, C and gamma by grouped
// k-fold cross-validation; prints the CV accuracy and confusion and, for a class whose crops come
// from several source folders, the accuracy on each folder held out.
// Part of the camera module libterramap_camera.so (camera_module.hpp); the flags are in camera_args.cpp.
#include <algorithm>
#include <array>
#include <cstdio>

#include "camera_module.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "object_crops.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/observe/object_classifier.hpp"

namespace terramap::app {

using namespace terramap;

int cameraObjectTrain(int argc, char** argv) {
  cli::Args a = objectTrainArgs();
  if (!a.parse(argc, argv)) return 0;
  for (const char* f : {"person", "vehicle", "output"})
    if (!a.has(f)) throw cli::UsageError(std::string("--") + f + " is required");
  const std::string out = a.str("output");
  if (out.empty()) throw cli::UsageError("--output is empty");
  for (const char* f : {"person", "vehicle", "other"})
    if (a.has(f) && a.str(f).empty()) throw cli::UsageError(std::string("--") + f + " is empty");
  ObjectFeatureParams fp;
  applySettingFlags(a, objectFeatureSettings(), fp);
  ObjectTrainParams tp;
  applySettingFlags(a, objectTrainSettings(), tp);
  const int group_size = a.integer("group-size");
  if (group_size < 1) throw cli::UsageError("--group-size must be >= 1, got " + a.str("group-size"));
  try {
    fp.validate();
    tp.validate();
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }
  std::vector<ClassFolder> dirs{{"person", kObjectPerson, a.str("person")}, {"vehicle", kObjectVehicle, a.str("vehicle")}};
  if (a.has("other")) dirs.push_back({"other", kObjectOther, a.str("other")});
  // Every folder walked (and checked) before any output is staged.
  const std::vector<std::vector<SourceFolder>> crops = listClassCrops(dirs);
  io::OutputSet outs;
  for (const ClassFolder& d : dirs) outs.protect(d.dir);
  outs.stage(out);
  outs.stage(paramsYamlPath(out));

  // Crops, features, groups: runs of group_size neighbouring files of one source folder.
  Timer t;
  ObjectSamples s;
  s.dims = fp.dims();
  std::vector<std::string> source_name;       // per source folder
  std::vector<int> source_class;
  std::vector<size_t> row_source;             // per row
  std::array<size_t, 3> folders{};
  int next_group = 0;
  for (size_t di = 0; di < dirs.size(); ++di) {
    const ClassFolder& d = dirs[di];
    for (const SourceFolder& sf : crops[di]) {
      const size_t src = source_name.size();
      source_name.push_back(sf.name);
      source_class.push_back(d.cls);
      ++folders[size_t(d.cls)];
      for (size_t k = 0; k < sf.files.size(); ++k) {
        throwIfInterrupted();
        const cv::Mat img = readCrop(sf.files[k]);
        const std::vector<float> f = blameFile(sf.files[k], [&] { return objectFeatures(img, cv::Mat(), fp); });
        s.X.insert(s.X.end(), f.begin(), f.end());
        s.y.push_back(uint8_t(d.cls));
        s.group.push_back(next_group + int(k / size_t(group_size)));
        row_source.push_back(src);
      }
      next_group += int((sf.files.size() + size_t(group_size) - 1) / size_t(group_size));
    }
  }
  const double read_ms = t.lap();

  ObjectModel model;
  const ObjectTrainResult r = trainObjectModel(s, fp, tp, model);
  if (r.status != Status::kOk) throw Error(r.message);
  const double train_ms = t.lap();

  // Leave one source folder out, for each class with several (C and gamma as chosen).
  struct HeldOut {
    std::string name;
    int cls = 0;
    size_t tested = 0, correct = 0;
  };
  std::vector<HeldOut> held;
  if (!a.on("no-holdout"))
    for (const ClassFolder& d : dirs) {
      if (folders[size_t(d.cls)] < 2) continue;
      for (size_t src = 0; src < source_name.size(); ++src) {
        if (source_class[src] != d.cls) continue;
        std::vector<size_t> tr, te;
        for (size_t k = 0; k < s.size(); ++k) (row_source[k] == src ? te : tr).push_back(k);
        const ObjectSplitResult sr = evaluateObjectSplit(s, tr, te, r.C, r.gamma, tp.weight_by_count);
        held.push_back({source_name[src], d.cls, sr.tested, sr.confusion[size_t(d.cls)][size_t(d.cls)]});
      }
    }
  const double holdout_ms = t.lap();

  cli::ParamsYaml y;
  y.add("command", "object-train");
  for (const ClassFolder& d : dirs) y.add(d.flag, d.dir);
  y.addYaml("crops", "{person: " + std::to_string(r.samples[0]) + ", vehicle: " + std::to_string(r.samples[1]) +
                     ", other: " + std::to_string(r.samples[2]) + "}");
  for (const auto& s : objectFeatureSettings()) y.add(s, s.get(fp));
  y.add("features", fp.dims());
  y.add("group_size", group_size);
  for (const auto& s : objectTrainSettings()) y.add(s, s.get(tp));
  y.add("C", r.C);
  y.add("gamma", r.gamma);
  y.add("cv_accuracy", r.cv_accuracy);
  for (const HeldOut& h : held)
    y.add("heldout_accuracy_" + h.name, h.tested ? double(h.correct) / double(h.tested) : 0.0);
  outs.write(out, [&](const std::string& f) { io::writeTextFile(f, model.serialize()); });
  outs.write(paramsYamlPath(out), [&](const std::string& f) { io::writeTextFile(f, y.text()); });
  outs.commit();

  const bool three = r.samples[2] > 0;
  const std::string other_text = three ? ", other " + std::to_string(r.samples[2]) : "";
  std::printf("object-train: %zu crops (person %zu, vehicle %zu%s) from %zu folders, %d groups of <= %d "
              "neighbouring files, %d features\n",
              s.size(), r.samples[0], r.samples[1], other_text.c_str(), source_name.size(), next_group, group_size,
              s.dims);
  std::printf("cross-validation accuracy %.4f (%d-fold, grouped); RBF C %g gamma %g, %zu SVs, training accuracy %.4f\n",
              r.cv_accuracy, tp.folds, r.C, r.gamma, r.support_vectors, r.train_accuracy);
  std::printf("confusion (rows truth, columns predicted):\n%-8s %8s %8s%s\n", "", "person", "vehicle", three ? "    other" : "");
  for (int i = 0; i < (three ? 3 : 2); ++i) {
    std::printf("%-8s %8zu %8zu", objectClassName(i), r.confusion[size_t(i)][0], r.confusion[size_t(i)][1]);
    if (three) std::printf(" %8zu", r.confusion[size_t(i)][2]);
    std::printf("\n");
  }
  if (!held.empty()) {
    std::printf("held-out source folders (trained on every other crop, C %g gamma %g):\n", r.C, r.gamma);
    size_t tested[3] = {}, correct[3] = {};
    for (const HeldOut& h : held) {
      std::printf("  %-28s %4zu crops, %s accuracy %.4f\n", h.name.c_str(), h.tested, objectClassName(h.cls),
                  h.tested ? double(h.correct) / double(h.tested) : 0.0);
      tested[h.cls] += h.tested;
      correct[h.cls] += h.correct;
    }
    for (int c = 0; c < 3; ++c)
      if (tested[c])
        std::printf("  %s, folders held out: accuracy %.4f (%zu of %zu)\n", objectClassName(c),
                    double(correct[c]) / double(tested[c]), correct[c], tested[c]);
  }
  std::printf("read + features %.0f ms, cross-validation %.0f ms, training %.0f ms, held-out %.0f ms\n", read_ms,
              r.cv_ms, r.train_ms, holdout_ms);
  (void)train_ms;
  return 0;
}

}  // namespace terramap::app
