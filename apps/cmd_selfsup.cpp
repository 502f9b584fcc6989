// terramap selfsup --scan S --image I --calib C --output-dir D: LIDAR labels train a camera
// classifier that then labels every pixel (Zhou et al. 2012 §6).
// Part of the camera module libterramap_camera.so (camera_module.hpp); the flags are in camera_args.cpp.
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "camera_module.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/selfsup.hpp"
#include "vision_common.hpp"

namespace terramap::app {

namespace {

std::string trainingCsv(const std::vector<TrainingPixel>& px) {
  std::ostringstream o;
  o << "u,v,label,depth,point\n";
  for (const auto& p : px) o << p.u << ',' << p.v << ',' << int(p.label) << ',' << p.depth << ',' << p.point << "\n";
  return o.str();
}

std::string summaryJson(const cli::Args& a, const cv::Mat& img, const SelfSupResult& r) {
  Json j;
  j.beginObject();
  j.kv("command", "selfsup").kv("scan", a.str("scan")).kv("image", a.str("image")).kv("calib", a.str("calib"));
  j.key("image_size").beginArray().value(img.cols).value(img.rows).endArray();
  j.key("ground").beginObject()
      .kv("points", r.ground.points).kv("ground", r.ground.ground).kv("non_ground", r.ground.non_ground)
      .kv("unclassified", r.ground.unclassified).kv("ms", r.ground.total_ms).endObject();
  j.key("training").beginObject()
      .kv("in_view", r.training.in_view).kv("no_height", r.training.no_height)
      .kv("uncertain", r.training.uncertain).kv("occluded", r.training.occluded)
      .kv("ground", r.training.ground).kv("non_ground", r.training.non_ground).kv("ms", r.training.ms).endObject();
  j.key("selection").beginObject();
  j.key("selected").beginArray();
  for (int f : r.visual.selection.selected) j.value(visualFeatureNames()[size_t(f)]);
  j.endArray();
  j.key("round_error").beginArray();
  for (double e : r.visual.selection.round_error) j.value(e);
  j.endArray();
  j.key("alpha").beginArray();
  for (double e : r.visual.selection.alpha) j.value(e);
  j.endArray();
  j.kv("samples", r.visual.selection.samples).kv("ms", r.visual.selection_ms).endObject();
  j.key("svm").beginObject().kv("kernel", "rbf").kv("C", r.visual.C).kv("gamma", r.visual.gamma)
      .kv("cv_accuracy", r.visual.cv_accuracy).kv("train_samples", r.visual.train_samples)
      .kv("support_vectors", r.visual.support_vectors).kv("train_accuracy", r.visual.train_accuracy);
  j.key("cv").beginArray();
  for (const CvCell& c : r.visual.cv) j.beginObject().kv("C", c.C).kv("gamma", c.gamma).kv("accuracy", c.accuracy).endObject();
  j.endArray().endObject();
  j.key("mask").beginObject().kv("pixels", r.dense.pixels).kv("ground", r.dense.ground)
      .kv("exact_pixels", r.dense.exact_pixels).kv("raw_ground", r.refine.ground_before)
      .kv("refined", r.used.refine_mask).kv("regions", r.refine.regions).kv("regions_kept", r.refine.regions_kept)
      .kv("holes_filled", r.refine.holes_filled).kv("above_horizon", r.refine.above_horizon);
  if (r.have_horizon) {
    j.key("horizon").beginArray().value(r.horizon.x()).value(r.horizon.y()).value(r.horizon.z()).endArray();
  }
  j.endObject();
  j.key("params").beginObject()
      .kv("t1", r.used.training.tin.t1).kv("t2", r.used.training.tin.t2)
      .kv("occlusion_radius", r.used.training.occlusion_radius).kv("purity_radius", r.used.training.purity_radius)
      .kv("min_purity", r.used.training.min_purity).kv("smoothing", r.used.visual.features.smoothing)
      .kv("horizon_margin", r.used.horizon_margin).kv("min_support", r.used.refine.min_support)
      .kv("cv_tolerance", r.used.visual.cv_tolerance);
  j.key("haar_sizes").beginArray();
  for (int h : r.used.visual.features.haar_sizes) j.value(h);
  j.endArray();
  j.kv("decision_smoothing", r.used.refine.decision_smoothing).kv("max_hole_fraction", r.used.refine.max_hole_fraction)
      .kv("select", r.used.visual.selection.select).endObject();
  j.key("timings_ms").beginObject()
      .kv("ground", r.ground.total_ms).kv("training_set", r.training.ms)
      .kv("features", r.visual.features_ms).kv("selection", r.visual.selection_ms).kv("cv", r.visual.cv_ms)
      .kv("svm_train", r.visual.train_ms).kv("table", r.table_ms).kv("classify", r.dense.total_ms)
      .kv("refine", r.refine.ms)
      .kv("total", r.total_ms).endObject();
  j.endObject();
  return j.text();
}

cli::ParamsYaml paramsYaml(const cli::Args& a, const SelfSupResult& r) {
  cli::ParamsYaml y;
  y.add("command", "selfsup");
  y.add("scan", a.str("scan"));
  y.add("image", a.str("image"));
  y.add("calib", a.str("calib"));
  y.add("ground_model", resolveModelPath(a.str("model")));
  describeSelfSupParams(r.used, y);  // the values used: after scaling to the image
  y.add("C", r.visual.C);
  y.add("gamma", r.visual.gamma);
  return y;
}

}  // namespace

int cameraSelfSup(int argc, char** argv) {
  cli::Args a = selfSupArgs();
  if (!a.parse(argc, argv)) return 0;
  for (const char* f : {"scan", "image", "calib", "output-dir"})
    if (!a.has(f)) throw cli::UsageError(std::string("--") + f + " is required");
  SelfSupParams p;
  applySettingFlags(a, selfSupSettings(), p);
  if (a.has("exact")) p.dense.mode = DenseClassifierParams::Mode::kExact;
  if (a.has("no-refine")) {
    if (a.has("refine-mask")) throw cli::UsageError("--no-refine and --refine-mask: give one of them");
    p.refine_mask = false;
  }
  try {
    p.validate();
  } catch (const Error& e) {
    throw cli::UsageError(e.what());
  }
  const std::string dir = a.str("output-dir");
  if (dir.empty()) throw cli::UsageError("--output-dir is empty");
  const std::string model_path = resolveModelPath(a.str("model"));
  // Every output is staged up front (names checked, inputs protected); they appear together, and
  // a failed run leaves the folder as it was (a folder it created is removed again).
  io::OutputSet outs;
  for (const char* f : {"scan", "image", "calib"}) outs.protect(a.str(f));
  outs.protect(model_path);
  const std::filesystem::path d(dir);
  for (const std::string& n : selfSupOutputNames()) outs.stage((d / n).string());
  auto target = [&](const char* n) { return (d / n).string(); };

  Timer t;
  const GroundModel gm = loadGroundModel(model_path);
  // The image's size from its header, checked against the calibration before it is decoded.
  const CameraModel cam = loadCamera(a.str("calib"), io::readImageSize(a.str("image")), a.str("image"));
  const cv::Mat img = io::readColorImage(a.str("image"));
  const Scan scan = io::readScan(a.str("scan"));
  if (scan.empty()) throw FileError(a.str("scan"), "scan has no points");
  const double read_ms = t.lap();
  SelfSupResult r = blameFile(a.str("scan"), [&] { return runSelfSupervised(scan, gm, cam, img, p); });
  if (r.status != Status::kOk) throw FileError(a.str("scan"), r.message);
  const double run_ms = t.lap();

  const int radius = std::max(1, img.cols / 640);
  outs.write(target("mask.png"), [&](const std::string& f) { io::writeImage(f, r.mask); });
  outs.write(target("mask_raw.png"), [&](const std::string& f) { io::writeImage(f, r.mask_raw); });
  outs.write(target("training.png"),
             [&](const std::string& f) { io::writeImage(f, drawTrainingOverlay(img, r.training.pixels, radius)); });
  outs.write(target("training.csv"), [&](const std::string& f) { io::writeTextFile(f, trainingCsv(r.training.pixels)); });
  outs.write(target("visual.model"), [&](const std::string& f) { io::writeTextFile(f, r.model.serialize()); });
  outs.write(target("summary.json"), [&](const std::string& f) { io::writeTextFile(f, summaryJson(a, img, r)); });
  outs.write(target("params.yaml"), [&](const std::string& f) { io::writeTextFile(f, paramsYaml(a, r).text()); });
  outs.commit();
  std::string sel;
  for (int f : r.model.selected) sel += (sel.empty() ? "" : ",") + visualFeatureNames()[size_t(f)];
  std::printf(
      "selfsup: %zu training pixels (%zu ground, %zu non-ground); features %s; RBF C %g gamma %g "
      "(cv %.4f, %zu SVs); mask %dx%d, %.1f %% ground (raw %.1f %%), %zu exact; %.0f ms (ground %.1f, training %.1f, "
      "selection %.0f, cv %.0f, svm %.0f, table %.0f, classify %.1f, refine %.1f); read %.0f ms, write %.0f ms\n",
      r.training.pixels.size(), r.training.ground, r.training.non_ground, sel.c_str(), r.visual.C, r.visual.gamma,
      r.visual.cv_accuracy, r.visual.support_vectors, img.cols, img.rows,
      100.0 * double(cv::countNonZero(r.mask)) / double(std::max<size_t>(1, r.dense.pixels)),
      100.0 * double(r.dense.ground) / double(std::max<size_t>(1, r.dense.pixels)), r.dense.exact_pixels,
      run_ms, r.ground.total_ms, r.training.ms, r.visual.selection_ms, r.visual.cv_ms, r.visual.train_ms,
      r.table_ms, r.dense.total_ms, r.refine.ms, read_ms, t.lap());
  return 0;
}

}  // namespace terramap::app
