#pragma once
// Training-set generation (Zhou et al. 2012 §6.1): the TIN's three-way labels (eq. 16: ground /
// non-ground / uncertain) of every LIDAR point, projected into the camera image. Only points in
// front of the camera and inside the image count; a point hidden behind a nearer one in the same
// pixel neighbourhood (occlusion) and uncertain points are left out.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/geometry/camera.hpp"
#include "terramap/geometry/tin.hpp"

namespace terramap {

struct TrainingSetParams {
  /// Eq. (16) thresholds: T1 1.0 m, T2 0.01 m (paper).
  TinLabelParams tin;
  /// Occlusion test (px, [0, 20]): a point is dropped when a nearer point projects within this
  /// Chebyshev pixel distance and is nearer by more than occlusion_depth_margin. 0 = same pixel.
  int occlusion_radius = 2;
  /// m, >= 0 (finite).
  double occlusion_depth_margin = 0.5;
  /// Beyond the paper: a ground point is occluded only by a nearer non-ground point (labelled
  /// so by eq. 16). A nearer ground point within the radius is the same surface seen at a grazing
  /// angle (the road ahead, whose nearer part projects just below it): with a radius of a few
  /// pixels the plain test drops every road point beyond 15-20 m. Non-ground points are tested
  /// against every nearer point, as in the plain test. false = the plain test (default).
  bool ground_occluded_by_obstacles_only = false;
  /// Label purity test (beyond the paper): a labelled point is kept only when at least
  /// min_purity of ALL in-view points projecting within purity_radius pixels (Chebyshev) carry
  /// its label (uncertain, no-height and occluded points count against it). Ground seen by
  /// the LIDAR through gaps in a bush (which the camera sees as bush) is surrounded by the
  /// bush's uncertain returns and is dropped; ground in open terrain, where whole scan rings
  /// are ground, is kept. purity_radius in px, [0, 200] (0 = off); min_purity in [0, 1].
  int purity_radius = 0;
  double min_purity = 0.0;
  /// Its own settings (visual_train_settings.hpp; tin has its own).
  static const Settings<TrainingSetParams>& settings();
  /// Throws terramap::Error on an invalid value.
  void validate() const;
};

/// One training pixel: a kept LIDAR point and its label.
struct TrainingPixel {
  int u = 0, v = 0;     ///< column, row: the projected pixel rounded to the nearest integer
                        ///< (pixel centres at integer coordinates), clamped into the image
  int8_t label = 0;     ///< +1 ground, -1 non-ground
  float depth = 0.f;    ///< camera depth (m)
  int32_t point = -1;   ///< index into Scan::points
};

struct TrainingSetResult {
  Status status = Status::kNotRun;
  std::string message;  ///< why status is kFailed
  /// In scan order. Several points may share a pixel: all of them are kept (each one passed
  /// the occlusion test, so their depths lie within the margin of the nearest one there).
  std::vector<TrainingPixel> pixels;
  /// in_view = no_height + uncertain + occluded + impure + ground + non_ground. A point is
  /// counted under the first of these that applies: no_height (NaN height above the TIN),
  /// uncertain (eq. 16 gives 0), occluded, impure, otherwise ground / non_ground (kept).
  size_t in_view = 0, occluded = 0, uncertain = 0, no_height = 0, ground = 0, non_ground = 0;
  size_t impure = 0;  ///< dropped by the purity test (counted in neither ground nor non_ground)
  double ms = 0;
};

/// Projects every point with projectScan() (valid points, in front of the camera, inside the
/// image), labels it by tinThreeWay(height_above_tin[i]) and removes occluded points: a depth
/// buffer holds the minimum depth of every pixel over ALL in-view points (uncertain and
/// no-height points are real surfaces too, so they occlude); a labelled point is dropped when
/// its depth exceeds the minimum over its (2r+1)^2 neighbourhood by more than the margin.
/// Throws terramap::Error when height_above_tin.size() != scan.size(), on invalid params or an
/// invalid camera. No point in view gives status kFailed ("no LIDAR point in view"); otherwise
/// kOk (possibly with no pixels when every point is uncertain, occluded or without height).
TrainingSetResult makeTrainingSet(const Scan& scan, const std::vector<float>& height_above_tin,
                                  const CameraModel& camera, const TrainingSetParams& params);

/// A copy of `bgr` (CV_8UC3; CV_8UC1 is converted to BGR) with a filled square of half-width
/// `radius` (>= 0; 0 = one pixel) at each training pixel: ground green (0,255,0), non-ground red
/// (0,0,255). Farther points are drawn first, so the nearest point's colour is on top. Squares
/// are clipped at the image border. The input is not modified. Throws terramap::Error on an
/// empty image, another type, or a negative radius.
cv::Mat drawTrainingOverlay(const cv::Mat& bgr, const std::vector<TrainingPixel>& pixels,
                            int radius = 2);

}  // namespace terramap
