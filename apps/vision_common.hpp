#pragma once
// What the camera commands share: calibration lookup by file type, the visual model file,
// a small JSON writer.
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "common.hpp"
#include "terramap/core/error.hpp"
#include "terramap/geometry/camera.hpp"
#include "terramap/io/bag_frames.hpp"
#include "terramap/io/image.hpp"
#include "terramap/io/io.hpp"
#include "terramap/pipeline/selfsup.hpp"
#include "terramap/vision/terrain_classifier.hpp"
#include "terramap/vision/visual_classifier.hpp"

namespace terramap::app {

/// Reads a calibration: .yaml/.yml terramap format, .txt KITTI object calib (the image gives
/// the size). Checks that the image size (from its header: io::readImageSize, before the image
/// is decoded) equals the calibration's; errors name the file.
CameraModel loadCamera(const std::string& calib_path, const io::ImageSize& image,
                       const std::string& image_path);

/// The bag frame source's options from --image-topic / --color-topic, --scan-topic /
/// --depth-topic, --camera-info-topic and --max-dt, those declared in `a`. With `from_bag` false a
/// topic flag given is a UsageError ("--image-topic is for --bag"); with it, a flag of `required`
/// not given is one.
io::BagSourceOptions bagSourceOptions(const cli::Args& a, bool from_bag, const std::vector<std::string>& required);

/// A bag frame's name: its image's rank in the topic, 6 digits (as BagFrameSource names it).
std::string bagFrameName(size_t rank);

/// Reads a model file with M::deserialize; its errors become FileError naming the file.
template <class M>
M readModelFile(const std::string& path) {
  return blameFile(path, [&] { return M::deserialize(io::readTextFile(path)); });
}

/// Reads a visual.model file; errors name the file.
/// The object classifier file: `given`, or the shipped <data>/models/object.model when empty.
std::string objectModelPath(const std::string& given);

VisualModel loadVisualModel(const std::string& path);

/// Reads a terrain model file (terramap terrain-train); errors name the file.
TerrainModel loadTerrainModelFile(const std::string& path);

/// Terrain class ids (CV_8UC1) as a colour picture (terrainClassColorBgr: red background, blue
/// sidewalk, green road).
cv::Mat terrainColorImage(const cv::Mat& labels);

/// Minimal JSON object writer (keys in insertion order, nesting by begin/end).
class Json {
 public:
  Json& key(const std::string& k);
  Json& value(const std::string& s);
  Json& value(const char* s) { return value(std::string(s)); }
  Json& value(double v);
  Json& value(size_t v);
  Json& value(int v) { return value(double(v)); }
  Json& value(bool v);
  Json& beginObject();
  Json& endObject();
  Json& beginArray();
  Json& endArray();
  template <class T> Json& kv(const std::string& k, const T& v) { return key(k).value(v); }
  std::string text() const { return o_.str() + "\n"; }

 private:
  void sep();
  void str(const std::string& s);
  std::ostringstream o_;
  std::vector<bool> first_{true};
  bool after_key_ = false;
};

/// The self-supervised chain's parameters, as a params.yaml records them: the chain's own settings
/// (selfSupSettings(): the selfsup flags) at the top, then each part's settings table as a section
/// named as its field: training (tin within it), visual (features, selection and its weak learner
/// within it), dense, refine.
void describeSelfSupParams(const SelfSupParams& p, cli::ParamsYaml& y);

}  // namespace terramap::app
