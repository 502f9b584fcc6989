#pragma once
// Data collection and association of moving objects (Yi, Song & Cho 2014 §3.3, Algorithm 1 and
// eq. 4): each detection is matched to a known object by size and position, or starts a new one.
// An object keeps its history of positions (the bottom centre of its box, the path point of
// Algorithm 2 line 5, in image pixels with y down), its last size, its count of observations n
// and its accumulated classifier vote l (+1 a human, -1 a vehicle, 0 other per observation).
// Every T observations of an object (Algorithm 1 step 3) it is due for path extraction.
#include <cstddef>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/observe/motion.hpp"

namespace terramap {

struct TrackerParams {
  /// A detection matches an object when its box centre is within this share of the object's box
  /// diagonal from the object's predicted centre; (0, 5].
  double max_centre_distance = 0.8;
  /// ... and its width and height are each within this ratio of the object's (1.8 = up to 80 %
  /// larger or smaller: two walkers merging into one blob and parting again keep their tracks);
  /// [1, 10].
  double max_size_ratio = 1.8;
  /// An object not matched for this many frames is finished (kept, no longer matched); 10 = 1 s
  /// at PETS 2009's 10 fps (a walker hidden by the lamp post); [0, 1000].
  int max_missed = 10;
  /// T of Algorithm 1 step 3: an object is due for path extraction every T observations; paper 5; [1, 1000].
  int extract_every = 5;
  void validate() const;
};

/// TrackerParams' settings (observe_settings.hpp) bound to their fields; validate() reads them.
const Settings<TrackerParams>& trackerSettings();

/// One object of eq. (4).
struct TrackedObject {
  int id = 0;                           ///< 1, 2, ... in order of first detection
  std::vector<cv::Point2f> path;        ///< bottom centre of the box at every observation
  std::vector<int> frames;              ///< frame index of every observation (same length as path)
  cv::Rect box;                         ///< last box
  int observations = 0;                 ///< n of eq. (4)
  double vote = 0;                      ///< l of eq. (4): summed classifier votes
  int missed = 0;                       ///< frames since the last match
  bool finished = false;                ///< missed > max_missed
  int first_frame = -1, last_frame = -1;
  cv::Point2f velocity;                 ///< box-centre velocity (pixels per frame), smoothed; 0 until matched twice
  /// Box centre expected at `frame` (constant velocity from the last box).
  cv::Point2f predictedCentre(int frame) const;
};

struct TrackerResult {
  Status status = Status::kNotRun;
  size_t matched = 0, created = 0, finished = 0, active = 0;
  std::vector<int> due;   ///< ids of objects whose observations reached a multiple of T this frame
  std::vector<int> blob_object;  ///< for every blob of the call: the id of its object
  double ms = 0;
};

class Tracker {
 public:
  /// Throws terramap::Error on invalid params.
  explicit Tracker(const TrackerParams& params = {});
  /// Associates the blobs of frame `frame` (frames must increase). `votes` is empty or has one
  /// classifier vote per blob (+1 human, -1 vehicle, 0 other); a size mismatch throws
  /// terramap::Error. Each object takes at most one blob (nearest first).
  TrackerResult update(int frame, const std::vector<Blob>& blobs, const std::vector<double>& votes = {});
  /// Every object seen so far (finished ones too), by id.
  const std::vector<TrackedObject>& objects() const { return objects_; }
  const TrackedObject* find(int id) const;
  const TrackerParams& params() const { return params_; }

 private:
  TrackerParams params_;
  std::vector<TrackedObject> objects_;
  int last_frame_ = -1;
};

}  // namespace terramap
