// terramap object-eval: an object classifier (terramap object-train; by default the shipped
// data/models/object.model) scored on folders of crops it was not trained on: the accuracy of
// every source folder and class, and the confusion (rows truth, columns predicted), so a user can
// check a model on crops of their own camera before `terramap observe` relies on it.
// Part of the camera module libterramap_camera.so (camera_module.hpp); the flags are in camera_args.cpp.
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "camera_module.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "object_crops.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/interrupt.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/io.hpp"
#include "terramap/observe/object_classifier.hpp"
#include "vision_common.hpp"

namespace terramap::app {

namespace fs = std::filesystem;
using namespace terramap;

namespace {

struct FolderScore {
  std::string name;
  int cls = 0;
  size_t tested = 0, correct = 0;
  double accuracy() const { return tested ? double(correct) / double(tested) : 0.0; }
};

}  // namespace

int cameraObjectEval(int argc, char** argv) {
  cli::Args a = objectEvalArgs();
  if (!a.parse(argc, argv)) return 0;
  if (!a.has("person") && !a.has("vehicle") && !a.has("other"))
    throw cli::UsageError("give at least one of --person, --vehicle and --other (folders of crops)");
  for (const char* f : {"person", "vehicle", "other", "model", "json"})
    if (a.has(f) && a.str(f).empty()) throw cli::UsageError(std::string("--") + f + " is empty");
  const std::string model_path =
      objectModelPath(a.str("model"));

  std::vector<ClassFolder> dirs;
  if (a.has("person")) dirs.push_back({"person", kObjectPerson, a.str("person")});
  if (a.has("vehicle")) dirs.push_back({"vehicle", kObjectVehicle, a.str("vehicle")});
  if (a.has("other")) dirs.push_back({"other", kObjectOther, a.str("other")});

  Timer t;
  const ObjectModel model = readModelFile<ObjectModel>(model_path);
  if (!model.trained()) throw FileError(model_path, "object model has no trained classifier");
  const std::vector<std::vector<SourceFolder>> crops = listClassCrops(dirs);
  io::OutputSet outs;
  const std::string json_path = a.str("json");
  if (!json_path.empty()) {
    outs.protect(model_path);
    for (const ClassFolder& d : dirs) outs.protect(d.dir);
    outs.stage(json_path);
  }

  // Every crop classified exactly (ObjectModel::predict, double precision), as object-train's
  // cross-validation does.
  std::vector<FolderScore> folders;
  std::array<std::array<size_t, 3>, 3> confusion{};  // [truth][predicted]
  size_t total = 0, correct = 0;
  for (size_t di = 0; di < dirs.size(); ++di) {
    const int cls = dirs[di].cls;
    for (const SourceFolder& sf : crops[di]) {
      FolderScore fsc{sf.name, cls, 0, 0};
      for (const std::string& file : sf.files) {
        throwIfInterrupted();
        const cv::Mat img = readCrop(file);
        const int got = blameFile(file, [&] { return classifyObject(model, img, cv::Mat()); });
        ++confusion[size_t(cls)][size_t(got)];
        ++fsc.tested;
        fsc.correct += got == cls ? 1 : 0;
      }
      total += fsc.tested;
      correct += fsc.correct;
      folders.push_back(fsc);
    }
  }
  const double ms = t.ms();

  std::array<size_t, 3> tested{}, right{};
  for (const FolderScore& f : folders) {
    tested[size_t(f.cls)] += f.tested;
    right[size_t(f.cls)] += f.correct;
  }
  bool has_other = false;
  for (int c : model.classes) has_other = has_other || c == kObjectOther;
  for (const ClassFolder& d : dirs) has_other = has_other || d.cls == kObjectOther;
  const int ncls = has_other ? 3 : 2;

  if (!json_path.empty()) {
    Json j;
    j.beginObject();
    j.kv("command", "object-eval").kv("model", model_path);
    std::string classes;
    for (int c : model.classes) classes += (classes.empty() ? "" : ", ") + std::string(objectClassName(c));
    j.kv("model_classes", classes).kv("crops", total).kv("correct", correct)
        .kv("accuracy", total ? double(correct) / double(total) : 0.0);
    j.key("classes").beginObject();
    for (const ClassFolder& d : dirs)
      j.key(d.flag).beginObject().kv("folder", d.dir).kv("crops", tested[size_t(d.cls)])
          .kv("correct", right[size_t(d.cls)])
          .kv("accuracy", tested[size_t(d.cls)] ? double(right[size_t(d.cls)]) / double(tested[size_t(d.cls)]) : 0.0)
          .endObject();
    j.endObject();
    j.key("folders").beginArray();
    for (const FolderScore& f : folders)
      j.beginObject().kv("folder", f.name).kv("class", objectClassName(f.cls)).kv("crops", f.tested)
          .kv("correct", f.correct).kv("accuracy", f.accuracy()).endObject();
    j.endArray();
    j.key("confusion").beginObject();
    for (int i = 0; i < ncls; ++i) {
      j.key(objectClassName(i)).beginObject();
      for (int k = 0; k < ncls; ++k) j.kv(objectClassName(k), confusion[size_t(i)][size_t(k)]);
      j.endObject();
    }
    j.endObject();
    j.kv("ms", ms);
    j.endObject();
    outs.write(json_path, [&](const std::string& f) { io::writeTextFile(f, j.text()); });
    outs.commit();
  }

  std::printf("object-eval: %s on %zu crops from %zu folders: accuracy %.4f (%zu of %zu)\n", model_path.c_str(), total,
              folders.size(), total ? double(correct) / double(total) : 0.0, correct, total);
  for (const FolderScore& f : folders)
    std::printf("  %-28s %4zu crops, %s accuracy %.4f\n", f.name.c_str(), f.tested, objectClassName(f.cls),
                f.accuracy());
  for (const ClassFolder& d : dirs) {
    const size_t c = size_t(d.cls);
    std::printf("  %s: accuracy %.4f (%zu of %zu)\n", objectClassName(d.cls),
                tested[c] ? double(right[c]) / double(tested[c]) : 0.0, right[c], tested[c]);
  }
  std::printf("confusion (rows truth, columns predicted):\n%-8s %8s %8s%s\n", "", "person", "vehicle",
              ncls == 3 ? "    other" : "");
  for (int i = 0; i < ncls; ++i) {
    std::printf("%-8s %8zu %8zu", objectClassName(i), confusion[size_t(i)][0], confusion[size_t(i)][1]);
    if (ncls == 3) std::printf(" %8zu", confusion[size_t(i)][2]);
    std::printf("\n");
  }
  for (const ClassFolder& d : dirs) {
    bool known = false;
    for (int c : model.classes) known = known || c == d.cls;
    if (!known)
      std::printf("note: the model has no class %s (a %zu-class model): its --%s crops cannot be right\n",
                  objectClassName(d.cls), model.classes.size(), d.flag.c_str());
  }
  std::printf("%.0f ms%s\n", ms, json_path.empty() ? "" : (" -> " + json_path).c_str());
  return 0;
}

}  // namespace terramap::app
