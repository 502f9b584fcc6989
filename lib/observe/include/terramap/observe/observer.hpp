#pragma once
// Terrain learned by watching, the whole of Yi, Song & Cho 2014 §3 over one still camera's
// frames: moving objects (motion.hpp, §3.1), each classified as human or vehicle
// (object_classifier.hpp, §3.2) and tracked (tracker.hpp, Algorithm 1); after the last frame the
// paths (path_map.hpp, Algorithm 2), the terrain data (terrain_data.hpp, §3.4), the terrain SVM
// (terrain_classifier.hpp, §3.5) trained on MOG2's background image, and the whole scene
// classified into 0 background, 1 sidewalk, 2 road. With one usable path class the model is a
// 2-class one; with none the result is kFailed "not enough paths observed".
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/types.hpp"
#include "terramap/observe/motion.hpp"
#include "terramap/observe/object_classifier.hpp"
#include "terramap/observe/path_map.hpp"
#include "terramap/core/settings.hpp"
#include "terramap/observe/terrain_data.hpp"
#include "terramap/observe/tracker.hpp"
#include "terramap/vision/terrain_classifier.hpp"

namespace terramap {

struct ObserveParams {
  MotionParams motion;
  TrackerParams tracker;
  PathParams path;
  TerrainDataParams data;
  TerrainClassifierParams terrain;
  /// Each side of a blob's box grows by this share of its size before the object classifier
  /// sees the crop (the training crops have a margin around the object); [0, 1].
  double crop_margin = 0.1;
  /// Blobs touching the image border are tracked but not classified (part of the object is out
  /// of view: its shape says little).
  bool skip_border_blobs = true;
  void validate() const;
};

/// ObserveParams' settings (observeSettingInfo(), observe_settings.hpp) bound to their fields;
/// `seed` sets both the patch sampling's and the terrain classifier's.
const Settings<ObserveParams>& observeSettings();

struct ObserveFrameResult {
  MotionResult motion;
  TrackerResult tracker;
  size_t classified = 0;                 ///< blobs the object classifier saw
  std::array<size_t, 3> classes{};       ///< their classes: person, vehicle, other
  double classify_ms = 0, total_ms = 0;
};

struct ObserveResult {
  Status status = Status::kNotRun;
  std::string message;                   ///< why kFailed
  size_t frames = 0, objects = 0;        ///< frames fed, objects tracked
  PathMaps paths;
  TerrainDataResult data;
  TerrainTrainResult train;
  TerrainResult terrain;
  bool two_class = false;                ///< one path class only: a 2-class model
  std::array<size_t, 3> classified{};    ///< blob classifications over the video: person, vehicle, other
  double detect_ms = 0, classify_ms = 0, track_ms = 0;  ///< summed over the frames
  double paths_ms = 0, data_ms = 0, train_ms = 0, classify_scene_ms = 0;
};

class Observer {
 public:
  /// Throws terramap::Error on invalid params or an untrained object model.
  Observer(const ObserveParams& params, const ObjectModel& objects);
  /// The next frame (CV_8UC3 BGR, same size every call); throws terramap::Error as MotionDetector.
  ObserveFrameResult feed(const cv::Mat& bgr8);
  /// After the last frame: Algorithm 2, terrain data from MOG2's background image, training and
  /// dense classification of the background image into `terrain` (CV_8UC1 class ids). On kFailed
  /// `model` is left untrained and `terrain` empty.
  ObserveResult finish(TerrainModel& model, cv::Mat& terrain);
  /// The path maps (Algorithm 2) as of the last time an object's observations reached a multiple
  /// of T (Algorithm 1 step 3), extracted when asked for, so that a video pays for the drawing only
  /// as often as it looks; finish() extracts once more over every observation. Empty before.
  const PathMaps& paths() const;
  const Tracker& tracker() const { return tracker_; }
  const MotionDetector& detector() const { return detector_; }
  cv::Mat background() const { return detector_.backgroundImage(); }
  /// The patches finish() trained on (top-left corners over background()).
  const std::vector<TerrainPatch>& trainingPatches() const { return patches_; }
  const ObserveParams& params() const { return params_; }

 private:
  ObserveParams params_;
  ObjectClassifier objects_;
  MotionDetector detector_;
  Tracker tracker_;
  cv::Size size_;
  size_t frames_ = 0;
  std::array<size_t, 3> classified_{};
  double detect_ms_ = 0, classify_ms_ = 0, track_ms_ = 0;
  std::vector<TerrainPatch> patches_;
  mutable PathMaps paths_;             // cache of paths()
  mutable bool paths_due_ = false;      // an object became due since paths_ was drawn
};

}  // namespace terramap
