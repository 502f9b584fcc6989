#pragma once
// The settings of RgbdOdometry (rgbd_odometry.hpp), without OpenCV: the terramap executable
// builds rgbd-map's flag table from settings() without loading the camera module.
#include <vector>

#include "terramap/core/settings.hpp"

namespace terramap {

struct RgbdOdometryParams {
  // --- Algorithm 3 lines (0)-(1): visual features -------------------------------------------
  int max_features = 500;             ///< Harris corners per frame, [3, 10000]
  int feature_level = 1;              ///< find corners at full size (0) or half size (1, 4x faster); descriptors at full size
  double harris_quality = 1e-4;       ///< corner response relative to the best one, (0, 1); low: weak texture (asphalt) still gives corners
  double harris_k = 0.04;             ///< Harris k, (0, 0.25); 0.04 the usual value
  int harris_block = 3;               ///< Harris window (pixels), odd, [3, 15]
  double min_corner_distance_px = 7;  ///< minimum distance between corners (pixels), [1, 100]
  double match_ratio = 0.8;           ///< Lowe ratio of best to second Hamming distance, (0, 1]
  int max_hamming = 64;               ///< largest accepted ORB Hamming distance (of 256 bits), [1, 256]
  double min_depth_m = 0.1;           ///< depths below are no measurement (m), [0, max_depth_m)
  double max_depth_m = 10.0;          ///< depths above are no measurement (m), (min_depth_m, 100]
  // --- line (2): RANSAC three-point alignment ------------------------------------------------
  int ransac_iterations = 200;        ///< hypotheses of three matches, [1, 100000]
  double ransac_inlier_m = 0.03;      ///< feature inlier distance after alignment (m), (0, 1]
  int min_inliers = 5;                ///< fewer RANSAC inliers: motion-model fallback, [3, 10000]
  unsigned ransac_seed = 1;           ///< random seed (runs are reproducible)
  // --- lines (3)-(6): ICP, alpha * feature + (1 - alpha) * dense point-to-plane --------------
  /// Weight of the feature term in line (5), [0, 1]. The paper gives no value. Both terms are
  /// means, so a small alpha lets the dense term decide wherever the depth constrains the motion
  /// and the features decide the directions it leaves free (a street seen as one ground plane);
  /// the ATE that chose 0.001 is in docs/results/defaults.md.
  double alpha = 0.001;
  int pyramid_levels = 3;             ///< depth pyramid levels (each halves the size), [1, 6]
  /// Gauss-Newton iterations per pyramid level, index 0 the finest; size pyramid_levels (a
  /// shorter list repeats its last value). Each >= 0.
  std::vector<int> icp_iterations = {6, 6, 8};
  int dense_stride = 2;               ///< sample every n-th pixel (each direction) at levels 0 and 1 (level l >= 2: n >> (l - 1)), [1, 16]
  double max_correspondence_m = 0.08; ///< projective association distance at level 0 (m), (0, 1]; doubles per level
  double max_normal_angle_deg = 30;   ///< normals further apart are no correspondence (degrees), (0, 90]
  double huber_m = 0.01;              ///< Huber threshold of the point-to-plane weight (m), > 0
  double depth_edge_ratio = 0.05;     ///< neighbour depth jump that breaks a normal (fraction of depth), (0, 1]
  /// Passes of a 3x3 binomial filter (each about a 0.7 px Gaussian) over the valid depths before
  /// the normals are taken, [0, 5]; 0 = raw depth. Noisy (Kinect-like) depth needs one.
  int normal_smoothing_passes = 1;
  /// Depth noise model sigma(z) = k z^2 (m, z in m), [0, 1]: widens the feature inlier distance
  /// and the Huber threshold and down-weights far points (Kinect: about 0.0015, Khoshelham &
  /// Elberink 2012). Default 0: better on ICL and on the simulated street alike
  /// (docs/results/defaults.md).
  double depth_sigma_k = 0.0;
  double converge_translation_m = 1e-5;  ///< stop a level when the update moves less (m), > 0
  double converge_rotation_rad = 1e-5;   ///< ... and rotates less (rad), > 0
  double damping = 1e-3;              ///< Levenberg damping, fraction of the mean Hessian diagonal, [0, 1]
  int min_dense_points = 500;         ///< fewer dense correspondences: dense term unused, [6, 1e7]
  // --- motion model and keyframes -------------------------------------------------------------
  double max_motion_m = 0.5;          ///< an alignment further than this from the prediction is rejected (m), (0, 100]
  bool constant_velocity = true;      ///< motion-model prediction = last motion (else identity)
  /// Frame-to-keyframe registration: the current frame becomes the keyframe once its motion from
  /// the keyframe exceeds these (0 = register frame to frame).
  double keyframe_translation_m = 0.10;  ///< [0, 10]
  double keyframe_rotation_deg = 5.0;    ///< [0, 180]
  double keyframe_min_overlap = 0.6;     ///< or when this fraction of dense samples still match, [0, 1]

  /// Throws terramap::Error naming the first field out of its range.
  void validate() const;

  /// Every setting, which `terramap rgbd-map` takes as flags and writes to params.yaml, described once
  /// (terramap/core/settings.hpp); validate() checks their ranges from it. Inline: the
  /// executable's flag table needs no OpenCV.
  static const Settings<RgbdOdometryParams>& settings() {
    using P = RgbdOdometryParams;
    using setting::number;
    static const Settings<P> t = {
        number<P>("max_features", [](auto& p) -> auto& { return p.max_features; }, "", range::closed(3, 10000),
                  "Harris corners per frame"),
        number<P>("harris_quality", [](auto& p) -> auto& { return p.harris_quality; }, "", range::open(0, 1),
                  "corner response relative to the best one"),
        number<P>("match_ratio", [](auto& p) -> auto& { return p.match_ratio; }, "", range::leftOpen(0, 1),
                  "Lowe ratio of best to second ORB distance"),
        number<P>("ransac_iterations", [](auto& p) -> auto& { return p.ransac_iterations; }, "", range::closed(1, 100000),
                  "RANSAC hypotheses of three matches"),
        number<P>("ransac_inlier_m", [](auto& p) -> auto& { return p.ransac_inlier_m; }, "m", range::leftOpen(0, 1),
                  "RANSAC feature inlier distance"),
        number<P>("min_inliers", [](auto& p) -> auto& { return p.min_inliers; }, "", range::closed(3, 10000),
                  "fewer RANSAC inliers: motion-model fallback"),
        number<P>("alpha", [](auto& p) -> auto& { return p.alpha; }, "", range::closed(0, 1),
                  "weight of the feature term against the dense point-to-plane term"),
        number<P>("pyramid_levels", [](auto& p) -> auto& { return p.pyramid_levels; }, "", range::closed(1, 6),
                  "depth pyramid levels of the dense ICP"),
        number<P>("dense_stride", [](auto& p) -> auto& { return p.dense_stride; }, "", range::closed(1, 16),
                  "dense ICP: every n-th pixel in each direction"),
        number<P>("max_correspondence_m", [](auto& p) -> auto& { return p.max_correspondence_m; }, "m",
                  range::leftOpen(0, 1), "dense ICP association distance at full size"),
        number<P>("huber_m", [](auto& p) -> auto& { return p.huber_m; }, "m", range::above(0),
                  "Huber threshold of the point-to-plane residual"),
        number<P>("min_depth_m", [](auto& p) -> auto& { return p.min_depth_m; }, "m", range::closed(0, 100),
                  "nearer depths are no measurement (below max_depth_m)"),
        number<P>("max_depth_m", [](auto& p) -> auto& { return p.max_depth_m; }, "m", range::closed(0, 100),
                  "farther depths are no measurement for the odometry"),
        number<P>("max_motion_m", [](auto& p) -> auto& { return p.max_motion_m; }, "m", range::leftOpen(0, 100),
                  "an alignment farther than this from the prediction is rejected"),
        number<P>("keyframe_translation_m", [](auto& p) -> auto& { return p.keyframe_translation_m; }, "m",
                  range::closed(0, 10), "new keyframe after this motion; 0 = frame to frame"),
        number<P>("keyframe_rotation_deg", [](auto& p) -> auto& { return p.keyframe_rotation_deg; }, "degrees",
                  range::closed(0, 180), "new keyframe after this rotation"),
        number<P>("keyframe_min_overlap", [](auto& p) -> auto& { return p.keyframe_min_overlap; }, "",
                  range::closed(0, 1), "new keyframe when fewer dense samples match"),
        number<P>("feature_level", [](auto& p) -> auto& { return p.feature_level; }, "", range::closed(0, 1),
                  "find corners at full size (0) or half size (1, 4x faster)"),
        number<P>("harris_k", [](auto& p) -> auto& { return p.harris_k; }, "", range::open(0, 0.25),
                  "Harris k"),
        number<P>("harris_block", [](auto& p) -> auto& { return p.harris_block; }, "px", range::closed(3, 15),
                  "Harris window, odd"),
        number<P>("min_corner_distance_px", [](auto& p) -> auto& { return p.min_corner_distance_px; }, "px", range::closed(1, 100),
                  "least distance between corners"),
        number<P>("max_hamming", [](auto& p) -> auto& { return p.max_hamming; }, "", range::closed(1, 256),
                  "largest accepted ORB Hamming distance (of 256 bits)"),
        number<P>("ransac_seed", [](auto& p) -> auto& { return p.ransac_seed; }, "", range::closed(0, 4294967295.0),
                  "RANSAC seed (runs are reproducible)"),
        number<P>("max_normal_angle_deg", [](auto& p) -> auto& { return p.max_normal_angle_deg; }, "degrees", range::leftOpen(0, 90),
                  "dense ICP: normals further apart are no correspondence"),
        number<P>("depth_edge_ratio", [](auto& p) -> auto& { return p.depth_edge_ratio; }, "", range::leftOpen(0, 1),
                  "a neighbour depth jump beyond this share of the depth breaks a normal"),
        number<P>("normal_smoothing_passes", [](auto& p) -> auto& { return p.normal_smoothing_passes; }, "", range::closed(0, 5),
                  "3x3 binomial passes over the depths before the normals (0 = raw)"),
        number<P>("depth_sigma_k", [](auto& p) -> auto& { return p.depth_sigma_k; }, "", range::closed(0, 1),
                  "depth noise sigma(z) = k z^2 (m); 0 = none"),
        number<P>("converge_translation_m", [](auto& p) -> auto& { return p.converge_translation_m; }, "m", range::above(0),
                  "stop a pyramid level when the update moves less"),
        number<P>("converge_rotation_rad", [](auto& p) -> auto& { return p.converge_rotation_rad; }, "rad", range::above(0),
                  "... and rotates less"),
        number<P>("damping", [](auto& p) -> auto& { return p.damping; }, "", range::closed(0, 1),
                  "Levenberg damping, share of the mean Hessian diagonal"),
        number<P>("min_dense_points", [](auto& p) -> auto& { return p.min_dense_points; }, "", range::closed(6, 1e7),
                  "fewer dense correspondences: the dense term is unused"),
        setting::integers<P>(setting::info("icp_iterations", SettingType::kReals, "", range::closed(0, 1000),
                                           "Gauss-Newton iterations per pyramid level, finest first (a shorter list "
                                           "repeats its last)",
                                           ""),
                             [](auto& p) -> auto& { return p.icp_iterations; }),
        setting::boolean<P>("constant_velocity", [](auto& p) -> auto& { return p.constant_velocity; },
                            "motion-model prediction = the last motion (else none)"),
    };
    return t;
  }
};

}  // namespace terramap
