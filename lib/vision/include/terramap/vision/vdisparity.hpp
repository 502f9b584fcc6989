#pragma once
// V-disparity ground plane (Yi, Song & Cho 2014 sec. 4.1; Labayrade et al. 2002): from a depth
// image, a histogram of disparity per image row; the ground is the dominant slanted line of that
// map (Hough or RANSAC), which gives the ground plane in the camera frame. Points above the plane
// are obstacles; each connected ground region takes the terrain class with the most votes
// (MaxWins).
//
// Method (vdisparity.cpp):
//  1. The depth image is reduced to blocks of `subsample` x `subsample` pixels (mean inverse
//     depth of the valid pixels of a block; a block whose depths spread by more than
//     `block_spread` of their mean straddles an edge and is dropped).
//  2. Each block votes disparity D = fx * baseline / z (a virtual baseline: only the scale of the
//     axis) into the V-disparity map: one row per block row, one column per `disparity_bin_px`.
//  3. A plane n.X + d = 0 seen by a camera without roll is the line D(v) = a (v - cy) + c of that
//     map, a = -fx b n_y / (fy d), c = -fx b n_z / d (b the baseline). RANSAC over the cells of
//     the map with >= 2 votes, drawn by votes (seeded, deterministic), finds the line with the
//     most votes within `line_tolerance_bins`, among lines whose plane is a plausible ground
//     (camera height in [min_camera_height_m, max_camera_height_m], normal within max_tilt_deg
//     of the camera's -y).
//  4. The line's plane is refined by least squares in inverse depth, 1/z = alpha u' + beta v' +
//     gamma (u' = (u - cx) / fx, v' = (v - cy) / fy): exact for a plane, linear, with the roll
//     alpha the V-disparity line cannot see, and with the constant disparity noise of a
//     structured-light sensor. Blocks within `refine_band_px` of disparity are the inliers.
//  5. Pixels: no depth, obstacle (more than obstacle_height_m above the plane, or more than that
//     below it, or on a surface steeper than max_ground_slope_deg or a step above max_step_m: a
//     kerb face, which the paper's map also shows as obstacle, sec. 5.3; one block of dilation),
//     ground. The steps keep road and sidewalk in separate MaxWins regions.
// kFailed (with a message) when no plausible line, too few inliers, the refined plane is
// implausible, or much of the scene lies below it (max_below_share): no plane is invented where
// no floor is seen.
#include <Eigen/Core>
#include <string>

#include <opencv2/core.hpp>

#include "terramap/core/settings.hpp"
#include "terramap/core/types.hpp"
#include "terramap/geometry/pinhole.hpp"

namespace terramap {

struct VDisparityParams {
  int subsample = 4;                 ///< block size (pixels) of the reduced depth image, [1, 16]
  double block_spread = 0.05;        ///< a block whose depths spread by more than this share of their mean is dropped, (0, 1]
  double min_depth_m = 0.3;          ///< nearer depths are ignored (m), > 0
  double max_depth_m = 10.0;         ///< farther depths are ignored (m), > min_depth_m
  double baseline_m = 0.075;         ///< virtual baseline of D = fx b / z (m; Kinect's 7.5 cm), (0, 10]
  double disparity_bin_px = 0.25;    ///< V-disparity column width (pixels of disparity), (0, 10]
  double line_tolerance_bins = 2.0;  ///< a line's support: votes within this many columns of it, [0.5, 50]
  int ransac_iterations = 400;       ///< RANSAC line hypotheses, [1, 100000]
  unsigned seed = 1;                 ///< RANSAC seed (the result is deterministic for a seed)
  double min_camera_height_m = 0.2;  ///< plausible ground: camera height above it (m), > 0
  double max_camera_height_m = 3.0;  ///< ... at most (m), > min_camera_height_m
  double max_tilt_deg = 30.0;        ///< plausible ground: normal within this of the camera's -y axis (deg), (0, 90); ICL living room 1 reaches 18
  double refine_band_px = 0.5;       ///< plane inliers: within this disparity (pixels) of the plane, (0, 20]; 3x in the first pass
  int refine_iterations = 4;         ///< least-squares passes, [0, 20] (0: the V-disparity line's plane, no roll)
  double min_ground_share = 0.05;    ///< kFailed when plane inliers are fewer than this share of the valid blocks, [0, 1]
  int min_ground_blocks = 150;       ///< kFailed when plane inliers are fewer blocks than this, >= 3
  /// kFailed when more than this share of the valid blocks lie more than obstacle_height_m below
  /// the plane: the ground is the lowest surface in view (not a seat, a table top), [0, 1]
  double max_below_share = 0.02;
  double obstacle_height_m = 0.25;   ///< obstacle: farther than this from the plane (m; a 15 cm kerb is ground), > 0
  double max_ground_slope_deg = 40;  ///< obstacle: a block whose slope to a neighbour block exceeds this (deg), (0, 90]; 90 = off
  /// obstacle: a block more than this above or below a neighbour block of the same surface (m),
  /// > 0 (a large value: off). 5 cm: 8 sigma of the block-averaged Kinect height noise at 8 m.
  double max_step_m = 0.05;
  /// Ground heights are rounded to layers of this size (m; a kerb: 0.15), [0, 10], 0 = off; where
  /// two layers meet, the lower pixel becomes obstacle, so that a MaxWins region never spans
  /// road and sidewalk even where the step tests miss a kerb (far, seen edge-on).
  double layer_m = 0.15;
  /// Each setting described once (key, unit, range, help); validate() checks their ranges.
  static const Settings<VDisparityParams>& settings();
  void validate() const;
};

struct GroundPlaneResult {
  Status status = Status::kNotRun;
  std::string message;              ///< why kFailed (e.g. "no ground line in the V-disparity map")
  /// The plane n . X + d = 0 in the camera frame (x right, y down, z forward), |n| = 1, n
  /// pointing up (away from the ground, n.y < 0 for a level camera); d > 0 is the camera height.
  Eigen::Vector3d normal = Eigen::Vector3d(0, -1, 0);
  double d = 0;
  int ground_pixels = 0, obstacle_pixels = 0;
  double ms = 0;
  int no_depth_pixels = 0;          ///< pixels without a usable depth (when pixel_class was asked for)
  double pitch_deg = 0;             ///< camera pitch below the plane: atan2(-n.z, -n.y) (deg)
  double roll_deg = 0;              ///< camera roll: asin(n.x) (deg)
  double line_slope = 0;            ///< V-disparity line: disparity pixels per image row
  double line_disparity_at_cy = 0;  ///< V-disparity line: disparity (pixels) at row cy
  int line_votes = 0;               ///< blocks supporting the line
  int valid_blocks = 0;             ///< blocks with a depth
  int inlier_blocks = 0;            ///< blocks within refine_band_px of the final plane
  double rms_disparity_px = 0;      ///< RMS disparity residual of the inliers (pixels)
  double below_share = 0;           ///< share of the valid blocks more than obstacle_height_m below the plane
};

/// CV_8UC1 per pixel: kGround, kObstacle, kNoDepth.
enum : uint8_t { kPixelGround = 1, kPixelObstacle = 2, kPixelNoDepth = 0 };

/// Finds the ground plane of one depth image (CV_32FC1 metres, 0 = none) and, when `pixel_class`
/// is given, fills it (CV_8UC1, image size) with kPixelGround / kPixelObstacle / kPixelNoDepth.
/// When the result is kFailed, pixel_class is kPixelNoDepth where there is no depth and
/// kPixelObstacle elsewhere (nothing is known to be ground). Throws Error on a wrong type / size.
GroundPlaneResult estimateGroundPlane(const cv::Mat& depth, const PinholeIntrinsics& intrinsics,
                                      const VDisparityParams& params = {}, cv::Mat* pixel_class = nullptr);

/// The V-disparity map of step 2 (CV_32SC1, one row per block row, one column per disparity bin:
/// vote counts), for pictures and tests.
cv::Mat computeVDisparity(const cv::Mat& depth, const PinholeIntrinsics& intrinsics,
                          const VDisparityParams& params = {});

/// MaxWins: every connected region of ground pixels (pixel_class == kPixelGround) takes the terrain
/// class (CV_8UC1 ids of `terrain`, 255 = no vote) with the most votes in it. Returns CV_8UC1
/// per pixel: the region's class for ground pixels, 255 elsewhere.
/// Regions are 4-connected; a tie goes to the lower class id; a region without votes stays 255.
cv::Mat maxWinsTerrain(const cv::Mat& pixel_class, const cv::Mat& terrain);

}  // namespace terramap
