// terramap visual-classify --model M --image I --output MASK.png: apply a visual model.
// Part of the camera module libterramap_camera.so (camera_module.hpp); the flags are in camera_args.cpp.
#include <cstdio>
#include <filesystem>

#include "batch.hpp"
#include "batch_args.hpp"

#include "camera_module.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/core/timer.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/vision/dense_classifier.hpp"
#include "terramap/vision/mask_refine.hpp"
#include "vision_common.hpp"

namespace terramap::app {

int cameraVisualClassify(int argc, char** argv) {
  cli::Args a = visualClassifyArgs();
  if (!a.parse(argc, argv)) return 0;
  for (const char* f : {"model", "image", "output"})
    if (!a.has(f)) throw cli::UsageError(std::string("--") + f + " is required");
  std::error_code dir_ec;
  if (std::filesystem::is_directory(a.str("image"), dir_ec))
    return runFolderBatch(a, a.str("image"), {".png", ".jpg", ".jpeg"}, "image", {"output"}, cameraVisualClassify);
  refuseBatchFlags(a);
  const std::string out = a.str("output");
  if (lowerExt(out) != ".png") throw cli::UsageError("--output must end in .png, got '" + out + "'");
  io::OutputSet outs;
  outs.protect(a.str("model"));
  outs.protect(a.str("image"));
  outs.stage(out);
  outs.stage(paramsYamlPath(out));
  Timer t;
  const VisualModel model = loadVisualModel(a.str("model"));
  const cv::Mat img = io::readColorImage(a.str("image"));
  const double read_ms = t.lap();
  ImageClassifyParams p;
  if (a.has("exact")) p.dense.mode = DenseClassifierParams::Mode::kExact;
  p.refine = !a.has("no-refine");
  cv::Mat mask;
  const ImageClassifyResult c = classifyImage(model, img, p, mask);
  const DenseResult& r = c.dense;
  cli::ParamsYaml y;
  y.add("command", "visual-classify");
  y.add("model", a.str("model"));
  y.add("image", a.str("image"));
  y.add("output", out);
  y.addBool("refine_mask", p.refine);  // selfsup's keys, the parts' tables as its sections
  y.addSection("dense", DenseClassifierParams::settings(), p.dense);
  if (p.refine) y.addSection("refine", MaskRefineParams::settings(), c.refine_params);
  outs.write(out, [&](const std::string& f) { io::writeImage(f, mask); });
  outs.write(paramsYamlPath(out), [&](const std::string& f) { io::writeTextFile(f, y.text()); });
  outs.commit();
  std::printf("visual-classify: %dx%d, %.1f %% ground (per pixel %.1f %%), %zu exact pixels; classify %.1f ms "
              "(features %.1f, predict %.1f), refine %.1f ms, table %.0f ms, read %.0f ms\n",
              img.cols, img.rows, 100.0 * double(cv::countNonZero(mask)) / double(r.pixels),
              100.0 * double(r.ground) / double(r.pixels), r.exact_pixels, r.total_ms, r.features_ms,
              r.predict_ms, c.refine.ms, c.table_ms, read_ms);
  return 0;
}

}  // namespace terramap::app
