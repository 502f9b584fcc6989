#include "vision_common.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/io/calibration.hpp"
#include "terramap/io/io.hpp"

namespace terramap::app {

CameraModel loadCamera(const std::string& calib_path, const io::ImageSize& image,
                       const std::string& image_path) {
  const CameraModel cam = io::readCalibrationFile(calib_path, image.width, image.height);
  if (cam.width != image.width || cam.height != image.height)
    throw FileError(image_path, "image is " + std::to_string(image.width) + "x" + std::to_string(image.height) +
                                    ", the calibration " + calib_path + " says " + std::to_string(cam.width) +
                                    "x" + std::to_string(cam.height));
  return cam;
}

std::string objectModelPath(const std::string& given) {
  return given.empty() ? (std::filesystem::path(cli::dataDir()) / "models" / "object.model").string() : given;
}

VisualModel loadVisualModel(const std::string& path) { return readModelFile<VisualModel>(path); }

TerrainModel loadTerrainModelFile(const std::string& path) { return readModelFile<TerrainModel>(path); }

cv::Mat terrainColorImage(const cv::Mat& labels) {
  cv::Mat c(labels.size(), CV_8UC3);
  for (int y = 0; y < labels.rows; ++y) {
    const uint8_t* l = labels.ptr<uint8_t>(y);
    cv::Vec3b* o = c.ptr<cv::Vec3b>(y);
    for (int x = 0; x < labels.cols; ++x) {
      const auto k = terrainClassColorBgr(l[x]);
      o[x] = cv::Vec3b(k[0], k[1], k[2]);
    }
  }
  return c;
}

void Json::sep() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (!first_.back()) o_ << ",";
  if (first_.size() > 1) o_ << "\n" << std::string(2 * (first_.size() - 1), ' ');
  first_.back() = false;
}

Json& Json::key(const std::string& k) {
  sep();
  str(k);
  o_ << ": ";
  after_key_ = true;
  return *this;
}

Json& Json::value(const std::string& s) {
  if (after_key_) after_key_ = false; else sep();
  str(s);
  return *this;
}

void Json::str(const std::string& s) {
  o_ << '"';
  for (char c : s) {
    if (c == '"' || c == '\\') o_ << '\\' << c;
    else if (c == '\n') o_ << "\\n";
    else if (static_cast<unsigned char>(c) < 0x20) o_ << ' ';
    else o_ << c;
  }
  o_ << '"';
}

Json& Json::value(double v) {
  if (after_key_) after_key_ = false; else sep();
  if (!std::isfinite(v)) {
    o_ << "null";
  } else {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    o_ << buf;
  }
  return *this;
}

Json& Json::value(size_t v) {
  if (after_key_) after_key_ = false; else sep();
  o_ << v;
  return *this;
}

Json& Json::value(bool v) {
  if (after_key_) after_key_ = false; else sep();
  o_ << (v ? "true" : "false");
  return *this;
}

Json& Json::beginObject() {
  if (after_key_) after_key_ = false; else if (first_.size() > 1 || !first_.back()) sep();
  o_ << "{";
  first_.push_back(true);
  return *this;
}

Json& Json::endObject() {
  first_.pop_back();
  o_ << "\n" << std::string(2 * (first_.size() - 1), ' ') << "}";
  return *this;
}

Json& Json::beginArray() {
  if (after_key_) after_key_ = false; else sep();
  o_ << "[";
  first_.push_back(true);
  return *this;
}

Json& Json::endArray() {
  first_.pop_back();
  o_ << "]";
  return *this;
}

void describeSelfSupParams(const SelfSupParams& p, cli::ParamsYaml& y) {
  y.addSettings(selfSupSettings(), p);
  cli::ParamsYaml training = cli::ParamsYaml::of(TrainingSetParams::settings(), p.training);
  training.addSection("tin", TinLabelParams::settings(), p.training.tin);
  y.addSection("training", training);
  cli::ParamsYaml visual = cli::ParamsYaml::of(VisualTrainParams::settings(), p.visual);
  visual.addSection("features", VisualFeatureParams::settings(), p.visual.features);
  cli::ParamsYaml selection = cli::ParamsYaml::of(FeatureSelectionParams::settings(), p.visual.selection);
  selection.addSection("weak", FuzzySvmParams::settings(), p.visual.selection.weak);
  visual.addSection("selection", selection);
  y.addSection("visual", visual);
  y.addSection("dense", DenseClassifierParams::settings(), p.dense);
  y.addSection("refine", MaskRefineParams::settings(), p.refine);
}

io::BagSourceOptions bagSourceOptions(const cli::Args& a, bool from_bag, const std::vector<std::string>& required) {
  io::BagSourceOptions o;
  const std::vector<std::string> flags = {"image-topic", "color-topic", "scan-topic", "depth-topic", "camera-info-topic", "max-dt"};
  for (const std::string& f : flags) {
    if (!a.knows(f) || !a.has(f)) continue;
    if (!from_bag) throw cli::UsageError("--" + f + " is for --bag");
  }
  if (!from_bag) return o;
  for (const std::string& f : required)
    if (!a.has(f)) throw cli::UsageError("--bag needs --" + f + " (terramap bag-info BAG lists the topics)");
  const auto get = [&](const char* f) { return a.knows(f) && a.has(f) ? a.str(f) : std::string(); };
  o.image_topic = a.knows("color-topic") ? get("color-topic") : get("image-topic");
  o.scan_topic = get("scan-topic");
  o.depth_topic = get("depth-topic");
  o.camera_info_topic = get("camera-info-topic");
  if (a.knows("max-dt")) {
    o.sync.max_dt = a.num("max-dt");
    try {
      o.sync.validate();
    } catch (const Error& e) {
      throw cli::UsageError(std::string("--max-dt: ") + e.what());
    }
  }
  return o;
}

std::string bagFrameName(size_t rank) {
  char b[24];
  std::snprintf(b, sizeof b, "%06zu", rank);
  return b;
}

}  // namespace terramap::app
