#pragma once
// Path extraction (Yi, Song & Cho 2014 §3.3, Algorithm 2): objects observed over at least M = 30
// frames are movers; the accumulated vote says human (l > 0: sidewalk map) or vehicle (l < 0:
// road map); lines between the path points are drawn into that map. The non-zero pixels of a map
// are the path data P_S / P_R. A path class is usable once its pixels span at least 0.4 of the
// image diagonal (the diagonal of their bounding box).
#include <cstddef>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/observe/tracker.hpp"

namespace terramap {

struct PathParams {
  int min_observations = 30;       ///< M of Algorithm 2 line 2: paper 30; [1, 100000]
  int line_thickness = 1;          ///< pixels of the drawn path lines; [1, 50]
  double min_span = 0.4;           ///< usable span as a share of the image diagonal; paper 0.4; [0, 1]
  /// |l| / n below this makes the object neither human nor vehicle (not drawn); [0, 1].
  double min_vote_share = 0.0;
  void validate() const;
};

/// PathParams' settings (observe_settings.hpp) bound to their fields; validate() reads them.
const Settings<PathParams>& pathSettings();

struct PathMaps {
  cv::Mat sidewalk, road;          ///< CV_8UC1, 255 on a path, image size
  size_t humans = 0, vehicles = 0, noise = 0, undecided = 0;  ///< objects by Algorithm 2's outcome
  size_t sidewalk_pixels = 0, road_pixels = 0;
  double sidewalk_span = 0, road_span = 0;    ///< bounding-box diagonal of the pixels / image diagonal
  bool sidewalkUsable(const PathParams& p) const { return sidewalk_pixels > 0 && sidewalk_span >= p.min_span; }
  bool roadUsable(const PathParams& p) const { return road_pixels > 0 && road_span >= p.min_span; }
};

/// Algorithm 2 over `objects` into maps of `size` (maps are recreated). Throws terramap::Error on
/// an empty size or invalid params.
PathMaps extractPaths(const std::vector<TrackedObject>& objects, cv::Size size, const PathParams& params);

/// A picture of the path maps over an image (BGR): sidewalk paths blue, road paths green.
cv::Mat drawPathMaps(const cv::Mat& bgr8, const PathMaps& maps);

}  // namespace terramap
